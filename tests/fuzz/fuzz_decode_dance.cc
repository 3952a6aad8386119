// fuzz_decode_demo against the conformance streams' "dance" mesh (../shared), so that the
// reference streams are meaningful seeds.
#define FAMC_FUZZ_MESH FAMC_SHARED_DIR "/conformance/streams/dance_t0_K4.static.wrl"
#include "tests/fuzz/fuzz_decode_demo.cc"
