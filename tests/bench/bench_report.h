// A console reporter that, after the run, prints each benchmark's throughput as a ratio
// against a baseline benchmark measured in the same run.
#pragma once

#include <benchmark/benchmark.h>

#include <map>
#include <string>
#include <vector>

namespace famc::bench {

class RatioReporter : public benchmark::ConsoleReporter {
 public:
  // `baseline`: the benchmark name (as reported) whose counter `counter` is the reference.
  RatioReporter(std::string baseline, std::string counter)
      : baseline_(std::move(baseline)), counter_(std::move(counter)) {}
  void ReportRuns(const std::vector<Run>& runs) override;
  void Finalize() override;

 private:
  std::string baseline_, counter_;
  std::vector<std::pair<std::string, double>> rates_;  // name -> counter value
};

// Runs the registered benchmarks with a RatioReporter.
int run_with_ratios(int argc, char** argv, const std::string& baseline, const std::string& counter);

}  // namespace famc::bench
