// Float-to-text speed (codec/io/float_text.h) through each implementation path the processor
// has, in ns per value, with each path's rate relative to the SSSE3 path's in the same run:
//   vectors: "x y z\n" lines of the bench mesh's coordinates (../shared/bench/bigarm.static.wrl,
//            12,802 vertices; uniform values in +-300 when it cannot be read), 20 times over;
//   lines:   the same values one a line, as the decoder's MD5 dumps format them;
//   mixed:   the same lines with one value in 16 outside the fixed-notation binades (zeros,
//            tiny and huge values), so that most 8-value steps fall back.
//
//   build/tests/bench/float_text_bench [--benchmark_min_time=1]

#include <benchmark/benchmark.h>

#include <cstdio>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "codec/io/float_text.h"
#include "codec/io/float_text_paths.h"
#include "codec/mesh/mesh_io.h"

namespace famc {
namespace {

using float_text::Path;

const std::vector<float>& coordinates() {
  static const std::vector<float> values = [] {
    std::vector<float> v;
    auto mesh = read_static_mesh(std::string(FAMC_SHARED_DIR) + "/bench/bigarm.static.wrl");
    if (mesh.ok())
      for (const Vec3f& c : mesh->coords) v.insert(v.end(), c.begin(), c.end());
    if (v.empty()) {
      std::mt19937 rng(5);
      std::uniform_real_distribution<float> d(-300.0f, 300.0f);
      v.resize(3 * 12802);
      for (float& f : v) f = d(rng);
    }
    // 20 copies, each scaled slightly differently: as many values as a few decoded frames.
    std::vector<float> all;
    for (int r = 0; r < 20; ++r)
      for (float f : v) all.push_back(f * (1.0f + 0.001f * static_cast<float>(r)));
    return all;
  }();
  return values;
}

const std::vector<float>& mixed() {
  static const std::vector<float> values = [] {
    std::vector<float> v = coordinates();
    const float odd[] = {0.0f, -0.0f, 1e-7f, 3e9f, 1e-30f, 12345678.0f};
    for (size_t i = 7; i < v.size(); i += 16) v[i] = odd[(i / 16) % 6];
    return v;
  }();
  return values;
}

enum class Format { kVectors, kLines };

void BM_FloatText(benchmark::State& state, Path path, Format format,
                  const std::vector<float>& (*input)()) {
  if (!float_text::path_supported(path)) {
    state.SkipWithError("path not supported by this processor");
    return;
  }
  const std::vector<float>& values = input();
  const size_t count = format == Format::kVectors ? values.size() / 3 : values.size();
  std::vector<char> out(format == Format::kVectors ? vectors_text_capacity(count)
                                                   : values_lines_capacity(count));
  for (auto _ : state) {
    const size_t n = format == Format::kVectors
                         ? float_text::format_vectors_text(path, values.data(), count, out.data())
                         : float_text::format_values_lines(path, values.data(), count, out.data());
    benchmark::DoNotOptimize(n);
    benchmark::ClobberMemory();
  }
  const double per_run = static_cast<double>(format == Format::kVectors ? 3 * count : count);
  state.counters["values"] = benchmark::Counter(per_run * static_cast<double>(state.iterations()),
                                                benchmark::Counter::kIsRate);
}

#define FAMC_FLOAT_TEXT_BENCH(name, format, input)                                \
  BENCHMARK_CAPTURE(BM_FloatText, name##_generic, Path::kGeneric, format, input); \
  BENCHMARK_CAPTURE(BM_FloatText, name##_ssse3, Path::kSsse3, format, input);     \
  BENCHMARK_CAPTURE(BM_FloatText, name##_avx512, Path::kAvx512, format, input)

FAMC_FLOAT_TEXT_BENCH(vectors, Format::kVectors, coordinates);
FAMC_FLOAT_TEXT_BENCH(lines, Format::kLines, coordinates);
FAMC_FLOAT_TEXT_BENCH(mixed_lines, Format::kLines, mixed);

// After the run: each benchmark's rate relative to the SSSE3 path's on the same input.
class PathRatioReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    for (const Run& r : runs) {
      auto it = r.counters.find("values");
      if (it != r.counters.end() && !r.error_occurred)
        rates_[r.benchmark_name()] = it->second.value;
    }
  }
  void Finalize() override {
    ConsoleReporter::Finalize();
    std::printf("\nvalues/s relative to the SSSE3 path on the same input (same run):\n");
    for (const auto& [name, rate] : rates_) {
      const std::string group = name.substr(0, name.rfind('_'));
      auto base = rates_.find(group + "_ssse3");
      if (base != rates_.end())
        std::printf("  %-36s %6.2f x   (%.2f ns/value)\n", name.c_str(), rate / base->second,
                    1e9 / rate);
    }
  }

 private:
  std::map<std::string, double> rates_;
};

}  // namespace
}  // namespace famc

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  famc::PathRatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  return 0;
}
