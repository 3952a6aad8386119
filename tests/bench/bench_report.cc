#include "tests/bench/bench_report.h"

#include <cstdio>

namespace famc::bench {

void RatioReporter::ReportRuns(const std::vector<Run>& runs) {
  ConsoleReporter::ReportRuns(runs);
  for (const Run& r : runs) {
    auto it = r.counters.find(counter_);
    if (it != r.counters.end()) rates_.emplace_back(r.benchmark_name(), it->second.value);
  }
}

void RatioReporter::Finalize() {
  ConsoleReporter::Finalize();
  double base = 0;
  for (const auto& [name, v] : rates_)
    if (name == baseline_) base = v;
  if (base <= 0) {
    std::printf("\n(no baseline '%s' in this run: no ratios)\n", baseline_.c_str());
    return;
  }
  std::printf("\n%s relative to %s (same run, same machine):\n", counter_.c_str(),
              baseline_.c_str());
  for (const auto& [name, v] : rates_)
    std::printf("  %-40s %10.3g x   (the baseline is %.3g x faster)\n", name.c_str(), v / base,
                base / v);
}

int run_with_ratios(int argc, char** argv, const std::string& baseline,
                    const std::string& counter) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  RatioReporter reporter(baseline, counter);
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  return 0;
}

}  // namespace famc::bench
