// Reports of a conformance run: Markdown (a table and the failures), JSON (every case, every
// divergence's fields) and JUnit XML (one testcase a case: FAIL a <failure>, ERROR and TIMEOUT
// an <error>, NOT_SUPPORTED <skipped>).
#pragma once

#include <string>
#include <vector>

#include "codec/status.h"
#include "conformance/manifest.h"
#include "conformance/runner.h"

namespace famc::conformance {

enum class ReportFormat { kMarkdown, kJson, kJunit };
// "md" (or "markdown"), "json", "junit".
StatusOr<ReportFormat> report_format(const std::string& name);

std::string render_report(ReportFormat format, const Suite& suite,
                          const std::vector<CaseResult>& results, const Summary& summary,
                          const std::string& decoder);
Status write_report(ReportFormat format, const std::string& path, const Suite& suite,
                    const std::vector<CaseResult>& results, const Summary& summary,
                    const std::string& decoder);

}  // namespace famc::conformance
