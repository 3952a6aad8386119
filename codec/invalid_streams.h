// The validator's regression suite, streams/syntax/invalid (written by `famc demo`): broken
// variants of the demo stream and of small streams built the same way, each breaking one rule
// of codec/validate/rules.h, and together every one of them. Each is made with the generated
// writer and the project's entropy coders (a CABAC payload that breaks a decoding rule is
// coded on purpose); where the writer refuses a rule of the table, the bytes are patched.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "codec/mesh/static_mesh.h"
#include "codec/status.h"

namespace famc {

struct InvalidStream {
  std::string name;  // the file is NAME.famc
  std::vector<uint8_t> bytes;
  std::string mesh;  // the static mesh to check it with: one of InvalidSuite::meshes, or ""
                     // for the demo's (make_demo_mesh)
  std::string rule;  // the first violation famc validate reports: its rule, element and byte
  std::string element;
  size_t byte_offset = 0;
};

struct InvalidMesh {
  std::string name;  // "no-normals.static.wrl"
  StaticMesh mesh;
};

struct InvalidSuite {
  std::vector<InvalidStream> streams;
  std::vector<InvalidMesh> meshes;
};

StatusOr<InvalidSuite> make_invalid_streams();

}  // namespace famc
