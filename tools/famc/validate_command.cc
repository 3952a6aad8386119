// famc validate: the strict conformance check of a stream; exit 0 only when it conforms.

#include <cstdio>

#include "codec/io/file_io.h"
#include "codec/validate/validator.h"
#include "tools/famc/commands.h"
#include "tools/famc/limit_options.h"

namespace famc::cli {

int cmd_validate(const Command& c, int argc, char** argv) {
  std::vector<char*> rest;
  bool json = false;
  for (int i = 0; i < argc; ++i) {
    if (std::string(argv[i]) == "--json")
      json = true;
    else
      rest.push_back(argv[i]);
  }
  Args a;
  int rc = 0;
  if (!parse_args(c, static_cast<int>(rest.size()), rest.data(),
                  with_limit_options({"--static-mesh"}), a, rc))
    return rc;
  decoder::DecodeLimits limits;
  if (!parse_limit_options(c, a, limits, rc)) return rc;
  if (a.positional.size() != 1) return usage_error(c, "expects one STREAM");
  const std::string& stream = a.positional[0];
  auto bytes = read_file(stream);
  if (!bytes.ok()) return report(bytes.status(), "validate");
  auto mesh = find_static_mesh(a, stream, false);
  if (!mesh.ok()) return report(mesh.status(), "validate");
  const ValidationReport r =
      validate_stream(bytes->data(), bytes->size(), mesh->has_value() ? &**mesh : nullptr, limits);
  if (json) {
    std::fputs(validation_json(stream, r).c_str(), stdout);
  } else {
    for (const StreamViolation& v : r.violations)
      std::printf("%s: violation [%s] %s\n", stream.c_str(), v.rule.c_str(), v.message.c_str());
    std::printf("%s: %s (%zu bytes, %zu segment(s)%s)\n", stream.c_str(),
                r.conforms() ? "conforms" : "does not conform", r.bytes, r.segments,
                r.mesh_checked      ? ", syntax, entropy coding and decoding checked"
                : mesh->has_value() ? ", stopped at the first violation"
                                    : ", syntax checked; give the static mesh to check the rest");
  }
  return r.conforms() ? 0 : 1;
}

}  // namespace famc::cli
