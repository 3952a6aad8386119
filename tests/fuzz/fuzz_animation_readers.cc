// The single-file animation readers on hostile bytes: the first byte picks the format (VRML,
// pc2, mdd, canonical text), the rest is the file; point caches and text read against the
// demo's static mesh (8 bytes of it decide whether it is given to the VRML reader too).
#include <cstddef>
#include <cstdint>

#include "codec/mesh/animation_io.h"
#include "tests/fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  const famc::StaticMesh& mesh =
      famc::fuzz::load_mesh(FAMC_SOURCE_DIR "/streams/syntax/demo.static.wrl");
  static const famc::AnimationFormat kFormats[] = {
      famc::AnimationFormat::kVrml, famc::AnimationFormat::kPointCache2,
      famc::AnimationFormat::kMdd, famc::AnimationFormat::kCanonicalText};
  const famc::AnimationFormat format = kFormats[data[0] % 4];
  const bool vrml_with_mesh = (data[0] & 0x80) != 0;
  const famc::StaticMesh* m =
      format == famc::AnimationFormat::kVrml && !vrml_with_mesh ? nullptr : &mesh;
  auto a = famc::parse_animation(format, data + 1, size - 1, "fuzz", m);
  if (a.ok()) (void)famc::validate_animation(*a);
  return 0;
}
