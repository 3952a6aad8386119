#include "tests/fuzz/fuzz_util.h"

#include <cstdio>
#include <cstdlib>
#include <map>

#include "codec/mesh/mesh_io.h"

namespace famc::fuzz {

const StaticMesh& load_mesh(const std::string& path) {
  static std::map<std::string, StaticMesh> meshes;
  auto it = meshes.find(path);
  if (it != meshes.end()) return it->second;
  auto m = read_static_mesh(path);
  if (!m.ok()) {
    std::fprintf(stderr, "fuzz: cannot read %s: %s\n", path.c_str(), m.status().message().c_str());
    std::abort();
  }
  return meshes.emplace(path, std::move(*m)).first->second;
}

decoder::DecodeLimits fuzz_limits() {
  decoder::DecodeLimits l;
  l.max_memory_bytes = size_t{256} << 20;
  return l;
}

}  // namespace famc::fuzz
