// Decoder speed on ../shared/bench/bigarm_t1.famc (DCT, 12,802 vertices, 60 frames), in vertex
// frames per second, with ratios against baselines measured in the same run:
//   in memory:   decode (bytes and mesh in memory) vs reading + parsing the stream alone;
//   end to end:  read the static mesh and the stream, decode, write the canonical text, vs
//                the reference decoder's wall time from ../shared/bench/README.md (1.04 s for
//                the DCT stream, reading the static mesh and writing the animation as text),
//                and vs this machine's `cp` of the same amount of text, for scale.
// Not run by ctest: `build/tests/decoder_bench` (FAMC_BUILD_BENCH).

#include <benchmark/benchmark.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <map>
#include <regex>
#include <string>

#include "codec/decoder/decoded_output.h"
#include "codec/decoder/decoder.h"
#include "codec/famc_stream.h"
#include "codec/io/file_io.h"
#include "codec/mesh/mesh_io.h"
#include "tests/test_util.h"

namespace famc {
namespace {

// Where ../shared/bench/README.md gives it; used when the README cannot be read.
constexpr double kReferenceDctSeconds = 1.04;

std::string bench_dir() {
  const std::string shared = test::shared_dir();
  return shared.empty() ? "" : shared + "/bench/";
}

double reference_seconds() {
  const std::string text = test::read_text(bench_dir() + "README.md");
  std::smatch m;
  static const std::regex kFigure(R"(([0-9]+(\.[0-9]+)?) s \(DCT\))");
  if (std::regex_search(text, m, kFigure)) return std::stod(m[1]);
  return kReferenceDctSeconds;
}

std::string tmp_dir() {
  static std::string dir = [] {
    std::string d = "/tmp/famc-bench-XXXXXX";
    if (!::mkdtemp(d.data())) std::abort();
    return d;
  }();
  return dir;
}

struct Input {
  std::vector<uint8_t> stream;
  StaticMesh mesh;
  double vertex_frames = 0;
  bool ok = false;
};

const Input& input() {
  static const Input in = [] {
    Input i;
    if (bench_dir().empty()) return i;
    auto bytes = read_file(bench_dir() + "bigarm_t1.famc");
    auto mesh = read_static_mesh(bench_dir() + "bigarm.static.wrl");
    if (!bytes.ok() || !mesh.ok()) return i;
    i.stream = std::move(*bytes);
    i.mesh = std::move(*mesh);
    decoder::NullSink null;
    auto r = decoder::decode_stream(i.stream.data(), i.stream.size(), i.mesh, {}, null);
    if (!r.ok()) return i;
    i.vertex_frames = static_cast<double>(r->frames) * static_cast<double>(i.mesh.num_vertices());
    i.ok = true;
    return i;
  }();
  return in;
}

void per_vertex_frame(benchmark::State& state) {
  state.counters["vertex_frames/s"] = benchmark::Counter(
      input().vertex_frames * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

void BM_ReadAndParse(benchmark::State& state) {
  if (!input().ok) return state.SkipWithError("../shared/bench/bigarm_t1.famc is not here");
  for (auto _ : state) {
    auto bytes = read_file(bench_dir() + "bigarm_t1.famc");
    auto s = read_stream(bytes->data(), bytes->size());
    benchmark::DoNotOptimize(s);
  }
}

void BM_DecodeInMemory(benchmark::State& state) {
  if (!input().ok) return state.SkipWithError("../shared/bench/bigarm_t1.famc is not here");
  decoder::DecodeOptions opt;
  opt.threads = static_cast<int>(state.range(0));
  for (auto _ : state) {
    decoder::NullSink null;
    auto r = decoder::decode_stream(input().stream.data(), input().stream.size(), input().mesh, opt,
                                    null);
    benchmark::DoNotOptimize(r);
  }
  per_vertex_frame(state);
}

void BM_EndToEndText(benchmark::State& state) {
  if (!input().ok) return state.SkipWithError("../shared/bench/bigarm_t1.famc is not here");
  const std::string out = tmp_dir() + "/bigarm_t1.txt";
  for (auto _ : state) {
    auto mesh = read_static_mesh(bench_dir() + "bigarm.static.wrl");
    auto bytes = read_file(bench_dir() + "bigarm_t1.famc");
    decoder::CanonicalTextSink sink(out, *mesh);
    auto r = decoder::decode_stream(bytes->data(), bytes->size(), *mesh, {}, sink);
    if (!r.ok()) return state.SkipWithError(r.status().message().c_str());
  }
  per_vertex_frame(state);
}

// For scale: copying a file the size of the decoded text (read it, write it elsewhere).
void BM_CopyTextFile(benchmark::State& state) {
  if (!input().ok) return state.SkipWithError("../shared/bench/bigarm_t1.famc is not here");
  const std::string src = tmp_dir() + "/bigarm_t1.txt", dst = tmp_dir() + "/copy.txt";
  for (auto _ : state) {
    auto bytes = read_file(src);
    if (!bytes.ok()) return state.SkipWithError("run BM_EndToEndText first");
    Status st = write_file_atomic(dst, *bytes);
    benchmark::DoNotOptimize(st);
  }
}

BENCHMARK(BM_ReadAndParse)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_DecodeInMemory)->Arg(1)->Arg(0)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_EndToEndText)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_CopyTextFile)->Unit(benchmark::kMillisecond)->UseRealTime();

// Keeps each benchmark's real time per iteration, for the ratios printed at the end.
class RatioReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& r : runs)
      if (r.run_type == Run::RT_Iteration && !r.error_occurred)
        seconds[r.benchmark_name()] = r.GetAdjustedRealTime() / 1e3;  // unit: ms
    ConsoleReporter::ReportRuns(runs);
  }
  std::map<std::string, double> seconds;
};

}  // namespace
}  // namespace famc

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  famc::RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  auto& t = reporter.seconds;
  auto has = [&](const char* n) { return t.count(n) && t[n] > 0; };
  const double vf = famc::input().vertex_frames;
  if (has("BM_ReadAndParse") && has("BM_DecodeInMemory/0/real_time"))
    std::printf(
        "in memory: decode %.1f ms (%.3g vertex-frames/s) = %.1f x reading + parsing (%.2f ms)\n",
        t["BM_DecodeInMemory/0/real_time"] * 1e3, vf / t["BM_DecodeInMemory/0/real_time"],
        t["BM_DecodeInMemory/0/real_time"] / t["BM_ReadAndParse"], t["BM_ReadAndParse"] * 1e3);
  if (has("BM_EndToEndText/real_time")) {
    const double e2e = t["BM_EndToEndText/real_time"], ref = famc::reference_seconds();
    std::printf(
        "end to end: %.1f ms (%.3g vertex-frames/s); the reference decoder's %.2f s "
        "(../shared/bench/README.md) / ours = %.1f x\n",
        e2e * 1e3, vf / e2e, ref, ref / e2e);
    if (has("BM_CopyTextFile/real_time"))
      std::printf("end to end = %.1f x copying the decoded text file (%.1f ms)\n",
                  e2e / t["BM_CopyTextFile/real_time"], t["BM_CopyTextFile/real_time"] * 1e3);
  }
  benchmark::Shutdown();
  return 0;
}
