// Runs the cases of a suite against the built-in decoder (in process) or another decoder (a
// command template, one process a case, with a timeout), on N threads, and judges each one:
// SUCCESS, FAIL (naming the first divergence of every failed check), ERROR (the case cannot
// be judged: a missing reference file, an unreadable stream), NOT_SUPPORTED (a case this
// runner cannot run; none at present), TIMEOUT (the external decoder ran past the case's
// timeout). Encoder cases run the built-in encoder, then decode its stream with the decoder
// under test.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "codec/status.h"
#include "conformance/compare.h"
#include "conformance/manifest.h"

namespace famc::conformance {

enum class Verdict { kSuccess, kFail, kError, kNotSupported, kTimeout };
const char* verdict_name(Verdict v);

struct CaseResult {
  std::string name;
  CaseType type = CaseType::kDecode;
  Verdict verdict = Verdict::kSuccess;
  std::string message;                  // one line: why it is not SUCCESS
  std::vector<Divergence> divergences;  // the first divergence of each failed check
  std::vector<std::string> checks;      // the checks that ran ("stream-md5", "trace", ...)
  GeometryStats stats;
  double seconds = 0;
  std::string decoder_log;  // external decoder: the tail of its standard error

  // What the decoder produced, kept for --generate.
  std::string stream_md5;
  std::vector<uint8_t> stream_bytes;  // encoder cases: the stream made
  std::optional<std::string> decoded_text, trace_text;
  double bbox_diag = 0;
  std::optional<std::string> error_message;  // the decoder rejected the stream
  int64_t error_offset = -1;
  std::string error_code;
};

struct RunOptions {
  // "" runs the built-in decoder in process. Otherwise a shell command with placeholders
  // {stream} {mesh} {out} (the canonical decoded text it must write), {trace} (optional: the
  // trace it writes, then compared), {options} (decode options as famc flags), {name}.
  std::string decoder_cmd;
  int jobs = 0;                   // 0: one per hardware thread
  double timeout_seconds = 0;     // > 0 overrides the suite's and the cases'
  bool keep_outputs = false;      // --generate: keep the decoded text and trace in the results
  std::vector<std::string> only;  // case names or substrings to run ("" = all)
  // Called as each case ends (from worker threads, serialised).
  std::function<void(const CaseResult&)> on_case;
};

// The results in the suite's order (cases filtered out by `only` are left out).
std::vector<CaseResult> run_suite(const Suite& suite, const RunOptions& options);
CaseResult run_case(const Suite& suite, const Case& c, const RunOptions& options);

struct Summary {
  size_t total = 0, success = 0, fail = 0, error = 0, not_supported = 0, timeout = 0;
  size_t values = 0, exact = 0;
  double seconds = 0;
  bool passed() const { return fail == 0 && error == 0 && timeout == 0; }
};
Summary summarize(const std::vector<CaseResult>& results, double seconds);

// Fills the expectations of the manifest at `suite_path` from `results` (run with
// keep_outputs): stream md5s; for decode cases the decoded text and trace files (written
// beside the manifest's base as NAME.decoded.txt and NAME.trace.tsv unless a path is given),
// their md5 and the frame-0 bbox diagonal; for invalid cases the error and its offset; for
// encoder cases the stream (to <stream path>, when given) and, when the case has them, the
// decoded text and trace as for decode cases.
// Existing expectation files are overwritten only with `force`. Writes the manifest to
// `out_path` (the suite itself when empty).
Status generate_suite(const Suite& suite, const std::vector<CaseResult>& results,
                      const std::string& out_path, bool force, std::vector<std::string>* log);

// The canonical decoded text of `g` (conformance README), as CanonicalTextSink writes it.
std::string geometry_text(const Geometry& g);

}  // namespace famc::conformance
