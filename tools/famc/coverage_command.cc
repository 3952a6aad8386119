// famc coverage: which syntax cases, decoding-process branches and CABAC contexts a set of
// streams (or a suite's) exercises; --report writes the whole table as Markdown or JSON.

#include <cstdio>
#include <string>
#include <utility>
#include <vector>

#include "codec/io/file_io.h"
#include "conformance/coverage_report.h"
#include "conformance/manifest.h"
#include "tools/famc/commands.h"

namespace famc::cli {

namespace fc = famc::conformance;

Status write_coverage_report(const std::string& format, const std::string& path,
                             const fc::CoverageRun& run) {
  if (format != "md" && format != "json")
    return Status(StatusCode::kInvalidArgument,
                  "coverage report format '" + format + "' is not md or json");
  return write_file_atomic(path,
                           format == "md" ? fc::coverage_markdown(run) : fc::coverage_json(run));
}

int cmd_coverage(const Command& c, int argc, char** argv) {
  std::vector<std::string> inputs;
  std::vector<std::pair<std::string, std::string>> reports;
  std::string mesh;
  bool points = false, strict = false, rules = false;
  int jobs = 0;
  for (int i = 0; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "-h" || a == "--help") {
      print_command_help(c, stdout);
      return 0;
    } else if (a == "--report") {
      if (i + 2 >= argc) return usage_error(c, "--report takes a format (md, json) and a FILE");
      reports.emplace_back(argv[i + 1], argv[i + 2]);
      if (reports.back().first != "md" && reports.back().first != "json")
        return usage_error(c, "--report takes md or json, not '" + reports.back().first + "'");
      i += 2;
    } else if (a == "--static-mesh") {
      if (i + 1 >= argc) return usage_error(c, "--static-mesh takes a FILE");
      mesh = argv[++i];
    } else if (a == "-j" || a == "--jobs") {
      if (i + 1 >= argc) return usage_error(c, a + " takes a count");
      jobs = std::atoi(argv[++i]);
      if (jobs < 1 || jobs > 1024) return usage_error(c, a + " takes a count 1..1024");
    } else if (a == "--points") {
      points = true;
    } else if (a == "--complete") {
      strict = true;
    } else if (a == "--rules") {
      rules = true;
    } else if (a.size() > 1 && a[0] == '-') {
      return usage_error(c, "unknown option '" + a + "'");
    } else {
      inputs.push_back(a);
    }
  }
  if (inputs.empty()) return usage_error(c, "expects STREAM... or one SUITE.xml");

  std::vector<fc::CoverageStream> streams;
  const bool suite = inputs.size() == 1 && inputs[0].size() > 4 &&
                     inputs[0].compare(inputs[0].size() - 4, 4, ".xml") == 0;
  if (suite) {
    if (!mesh.empty()) return usage_error(c, "--static-mesh is for streams, not a suite");
    auto s = fc::load_suite(inputs[0]);
    if (!s.ok()) return report(s.status(), "coverage");
    streams = rules ? fc::invalid_streams(*s) : fc::coverage_streams(*s);
  } else {
    for (const std::string& path : inputs) {
      Args a;
      if (!mesh.empty()) a.options["--static-mesh"] = mesh;
      const std::string mesh_path = static_mesh_path(a, path);
      streams.push_back({path, path, mesh_path});
    }
  }
  if (rules) {
    // Which rule of famc validate each stream breaks.
    const fc::RuleRun run = fc::run_rule_coverage(streams);
    std::fputs(fc::rule_coverage_text(run).c_str(), stdout);
    int rc = 0;
    for (const auto& [format, path] : reports) {
      Status st = write_file_atomic(
          path, format == "md" ? fc::rule_coverage_markdown(run) : fc::rule_coverage_json(run));
      if (!st.ok()) rc = report(st, "coverage");
    }
    if (strict && !fc::rule_coverage_complete(run)) rc = 1;
    return rc;
  }
  const fc::CoverageRun run = fc::run_coverage(streams, jobs);
  std::fputs(fc::coverage_text(run, points).c_str(), stdout);
  int rc = 0;
  for (const auto& [format, path] : reports) {
    Status st = write_coverage_report(format, path, run);
    if (!st.ok()) rc = report(st, "coverage");
  }
  // A stream that could not be read or decoded to its end is an error, though the points it
  // reached before count.
  for (size_t s = 0; s < run.errors.size(); ++s)
    if (!run.errors[s].empty()) {
      std::fprintf(stderr, "famc: coverage: %s: %s\n", run.streams[s].name.c_str(),
                   run.errors[s].c_str());
      rc = 1;
    }
  if (strict && !fc::coverage_complete(run)) rc = 1;
  return rc;
}

}  // namespace famc::cli
