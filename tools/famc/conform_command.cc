// famc conform: runs a conformance suite (conformance/README.md) against the built-in decoder
// or another one, writes reports, or fills a suite's expectations (--generate).

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <utility>
#include <vector>

#include "conformance/coverage_report.h"
#include "conformance/manifest.h"
#include "conformance/report.h"
#include "conformance/runner.h"
#include "tools/famc/commands.h"

namespace famc::cli {

namespace {
// "md" or "json" from a report file's extension; null for another.
const char* coverage_format(const std::string& path) {
  auto ends = [&](const char* ext) {
    const std::string e = ext;
    return path.size() > e.size() && path.compare(path.size() - e.size(), e.size(), e) == 0;
  };
  return ends(".md") ? "md" : ends(".json") ? "json" : nullptr;
}
}  // namespace

int cmd_conform(const Command& c, int argc, char** argv) {
  namespace fc = famc::conformance;
  std::vector<std::string> positional;
  std::vector<std::pair<fc::ReportFormat, std::string>> reports;
  fc::RunOptions opt;
  bool generate = false, force = false, quiet = false;
  std::string out_suite, coverage_path;
  for (int i = 0; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&](int n) { return i + n < argc; };
    if (a == "-h" || a == "--help") {
      print_command_help(c, stdout);
      return 0;
    } else if (a == "--report") {
      if (!value(2)) return usage_error(c, "--report takes a format (md, json, junit) and a FILE");
      auto f = fc::report_format(argv[i + 1]);
      if (!f.ok()) return usage_error(c, f.status().message());
      reports.emplace_back(*f, argv[i + 2]);
      i += 2;
    } else if (a == "--decoder-cmd") {
      if (!value(1)) return usage_error(c, "--decoder-cmd takes a command template");
      opt.decoder_cmd = argv[++i];
    } else if (a == "-j" || a == "--jobs") {
      if (!value(1)) return usage_error(c, a + " takes a count");
      char* end = nullptr;
      const long n = std::strtol(argv[++i], &end, 10);
      if (*end || n < 1 || n > 1024) return usage_error(c, a + " takes a count 1..1024");
      opt.jobs = static_cast<int>(n);
    } else if (a.size() > 2 && a.compare(0, 2, "-j") == 0) {
      char* end = nullptr;
      const long n = std::strtol(a.c_str() + 2, &end, 10);
      if (*end || n < 1 || n > 1024) return usage_error(c, "-jN takes a count 1..1024");
      opt.jobs = static_cast<int>(n);
    } else if (a == "--timeout") {
      if (!value(1)) return usage_error(c, "--timeout takes seconds");
      char* end = nullptr;
      const double s = std::strtod(argv[++i], &end);
      if (*end || !(s > 0)) return usage_error(c, "--timeout takes a positive number of seconds");
      opt.timeout_seconds = s;
    } else if (a == "--case") {
      if (!value(1)) return usage_error(c, "--case takes a name");
      opt.only.push_back(argv[++i]);
    } else if (a == "--coverage") {
      if (!value(1)) return usage_error(c, "--coverage takes a FILE (.md or .json)");
      coverage_path = argv[++i];
      if (!coverage_format(coverage_path))
        return usage_error(c, "--coverage takes a FILE ending in .md or .json");
    } else if (a == "--generate") {
      generate = true;
    } else if (a == "--force") {
      force = true;
    } else if (a == "-o") {
      if (!value(1)) return usage_error(c, "-o takes a FILE");
      out_suite = argv[++i];
    } else if (a == "-q" || a == "--quiet") {
      quiet = true;
    } else if (a.size() > 1 && a[0] == '-') {
      return usage_error(c, "unknown option '" + a + "'");
    } else {
      positional.push_back(a);
    }
  }
  if (positional.size() != 1) return usage_error(c, "expects one SUITE.xml");
  if (!generate && (force || !out_suite.empty()))
    return usage_error(c, "-o and --force go with --generate");

  auto suite = fc::load_suite(positional[0]);
  if (!suite.ok()) return report(suite.status(), "conform");
  const std::string decoder =
      opt.decoder_cmd.empty() ? std::string("famc ") + kVersion + " (built-in)" : opt.decoder_cmd;
  opt.keep_outputs = generate;
  opt.on_case = [&](const fc::CaseResult& r) {
    if (quiet && r.verdict == fc::Verdict::kSuccess) return;
    std::string exact;
    if (r.stats.values)
      exact = ", " + std::to_string(r.stats.exact) + "/" + std::to_string(r.stats.values) +
              " values bit-exact";
    std::printf("%-13s %s (%.2f s%s)%s%s\n", fc::verdict_name(r.verdict), r.name.c_str(), r.seconds,
                exact.c_str(), r.message.empty() ? "" : ": ", r.message.c_str());
    std::fflush(stdout);
  };
  const auto start = std::chrono::steady_clock::now();
  std::vector<fc::CaseResult> results = fc::run_suite(*suite, opt);
  const double secs =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const fc::Summary s = fc::summarize(results, secs);
  std::printf(
      "%s: %zu cases: %zu SUCCESS, %zu FAIL, %zu ERROR, %zu NOT_SUPPORTED, %zu TIMEOUT "
      "in %.2f s",
      suite->name.empty() ? positional[0].c_str() : suite->name.c_str(), s.total, s.success, s.fail,
      s.error, s.not_supported, s.timeout, secs);
  if (s.values) std::printf("; %zu of %zu decoded values bit-exact", s.exact, s.values);
  std::printf("\n");

  int rc = s.passed() ? 0 : 1;
  for (const auto& [format, path] : reports) {
    Status st = fc::write_report(format, path, *suite, results, s, decoder);
    if (!st.ok()) rc = report(st, "conform");
  }
  if (!coverage_path.empty()) {
    // The suite's own streams, as famc coverage SUITE.xml measures them.
    const fc::CoverageRun run = fc::run_coverage(fc::coverage_streams(*suite), opt.jobs);
    Status st = write_coverage_report(coverage_format(coverage_path), coverage_path, run);
    if (!st.ok()) rc = report(st, "conform --coverage");
  }
  if (generate) {
    std::vector<std::string> log;
    Status st = fc::generate_suite(*suite, results, out_suite, force, &log);
    for (const std::string& line : log) std::printf("famc conform: %s\n", line.c_str());
    if (!st.ok()) return report(st, "conform --generate");
    // Generating records what the decoder does: the verdicts against old expectations are
    // informative only.
    rc = 0;
  }
  return rc;
}

}  // namespace famc::cli
