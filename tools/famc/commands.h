// The subcommands of the famc command line.
#pragma once

#include <cstdio>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "codec/mesh/static_mesh.h"
#include "codec/status.h"

namespace famc::conformance {
struct CoverageRun;
}

namespace famc::cli {

inline constexpr const char* kVersion = "0.1.0";

struct Args {
  std::vector<std::string> positional;
  std::map<std::string, std::string> options;
  std::string option(const std::string& name, const std::string& fallback = "") const {
    auto it = options.find(name);
    return it == options.end() ? fallback : it->second;
  }
};

struct Command {
  const char* name;
  const char* synopsis;
  const char* summary;
  const char* options;
  int (*run)(const Command&, int argc, char** argv);
};

// Fills `out`; returns false when the command must stop with `exit_code` (help, usage error).
bool parse_args(const Command& c, int argc, char** argv,
                const std::vector<std::string>& value_options, Args& out, int& exit_code);
void print_command_help(const Command& c, FILE* out);
int usage_error(const Command& c, const std::string& what);
// Prints "famc: CONTEXT: MESSAGE (code)" on stderr and returns exit code 1; "famc: MESSAGE
// (code)" when the message already begins with "CONTEXT:" (a file's errors name the file).
int report(const Status& st, const std::string& context);

int cmd_info(const Command&, int argc, char** argv);
int cmd_trace(const Command&, int argc, char** argv);
int cmd_rewrite(const Command&, int argc, char** argv);
int cmd_validate(const Command&, int argc, char** argv);
int cmd_demo(const Command&, int argc, char** argv);
int cmd_decode(const Command&, int argc, char** argv);
int cmd_conform(const Command&, int argc, char** argv);
int cmd_encode(const Command&, int argc, char** argv);
int cmd_metrics(const Command&, int argc, char** argv);
int cmd_bench(const Command&, int argc, char** argv);
int cmd_synth(const Command&, int argc, char** argv);
int cmd_convert(const Command&, int argc, char** argv);
int cmd_rd(const Command&, int argc, char** argv);
int cmd_coverage(const Command&, int argc, char** argv);
int cmd_inspect(const Command&, int argc, char** argv);

// The static mesh of a command: --static-mesh, else NAME.static.wrl beside NAME.famc when it
// exists (`required`: its absence is an error). static_mesh_path gives its path ("" for none).
std::string static_mesh_path(const Args& a, const std::string& stream);
StatusOr<std::optional<StaticMesh>> find_static_mesh(const Args& a, const std::string& stream,
                                                     bool required);

// Writes a coverage report (conformance/coverage_report.h), `format` md or json.
Status write_coverage_report(const std::string& format, const std::string& path,
                             const conformance::CoverageRun& run);

// Shared by info and demo.
std::string stream_summary(const std::string& name, const std::vector<uint8_t>& bytes, Status& st);

}  // namespace famc::cli
