// Coverage of a set of streams (famc coverage, famc conform --coverage): which points of
// codec/coverage/coverage.h each stream reaches, the first stream that reaches each point,
// the points never reached, and the totals per category, as text, Markdown or JSON.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "codec/coverage/coverage.h"
#include "conformance/manifest.h"

namespace famc::conformance {

struct CoverageStream {
  std::string name;    // as reported: the case name, or the path
  std::string stream;  // path
  std::string mesh;    // path; "" measures the syntax only
};

// The streams of a suite's decode cases, and of its encoder cases that name their stream,
// each file once.
std::vector<CoverageStream> coverage_streams(const Suite& suite);

struct CoverageRun {
  std::vector<CoverageStream> streams;
  std::vector<std::string> errors;  // per stream: "" or why it stopped (the points before count)
  std::vector<int> first;           // per point: the first stream that reached it, or -1
  std::vector<size_t> count;        // per point: how many streams reached it
};

// Measures every stream (on `jobs` threads, 0 = one per hardware thread).
CoverageRun run_coverage(const std::vector<CoverageStream>& streams, int jobs = 0);

struct CoverageTotals {
  size_t total = 0;        // points
  size_t unreachable = 0;  // named by codec/coverage/unreachable.def
  size_t hit = 0;          // reachable points reached
  size_t reachable() const { return total - unreachable; }
};
CoverageTotals coverage_totals(const CoverageRun& run, coverage::Category category);
// All reachable points reached, in every category.
bool coverage_complete(const CoverageRun& run);

// The summary: totals per category, the points never reached and, with `points`, every point
// with the first stream reaching it.
std::string coverage_text(const CoverageRun& run, bool points);
std::string coverage_markdown(const CoverageRun& run);
std::string coverage_json(const CoverageRun& run);

// Which rule of famc validate (codec/validate/rules.h) each stream breaks: famc coverage
// --rules over a suite's invalid cases, or over streams.
std::vector<CoverageStream> invalid_streams(const Suite& suite);

struct RuleRun {
  std::vector<CoverageStream> streams;
  std::vector<std::vector<std::string>> broken;  // per stream: the rule ids validate reports
  std::vector<int> first;                        // per rule of validation_rules(): or -1
  std::vector<std::string> unknown;              // ids reported that the registry lacks
};
RuleRun run_rule_coverage(const std::vector<CoverageStream>& streams);
// Every rule broken by some stream, caps (RuleKind::kLimit) aside, and no unknown id.
bool rule_coverage_complete(const RuleRun& run);
std::string rule_coverage_text(const RuleRun& run);
std::string rule_coverage_markdown(const RuleRun& run);
std::string rule_coverage_json(const RuleRun& run);

}  // namespace famc::conformance
