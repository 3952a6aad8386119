// The static-mesh readers on hostile bytes: the first byte picks the format (VRML, OFF, OBJ,
// PLY, Draco), the rest is the file. What reads must pass validate_static_mesh or be
// rejected by it cleanly, and encode again.
#include <cstddef>
#include <cstdint>

#include "codec/mesh/mesh_io.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  static const famc::MeshFormat kFormats[] = {famc::MeshFormat::kVrml, famc::MeshFormat::kOff,
                                              famc::MeshFormat::kObj, famc::MeshFormat::kPly,
                                              famc::MeshFormat::kDraco};
  const famc::MeshFormat format = kFormats[data[0] % 5];
  auto mesh = famc::parse_static_mesh(format, data + 1, size - 1, "fuzz");
  if (mesh.ok() && famc::validate_static_mesh(*mesh).ok() && mesh->num_vertices() < 100000) {
    auto bytes = famc::encode_static_mesh(famc::MeshFormat::kPly, *mesh);
    (void)bytes;
  }
  return 0;
}
