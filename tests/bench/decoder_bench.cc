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

// The bench streams, and where ../shared/bench/README.md gives the reference decoder's whole
// process time for each (the fallback figure is the README's, used when it cannot be read).
struct BenchStream {
  const char* name;
  const char* file;
  const char* figure;  // regex of the README's figure
  double fallback_seconds;
};
const BenchStream kStreams[] = {
    {"bigarm_t1 (DCT)", "bigarm_t1.famc", R"(([0-9]+(\.[0-9]+)?) s \(DCT\))", 1.04},
    {"bigarm_t2_L3 (LD)", "bigarm_t2_L3.famc", R"(and ([0-9]+(\.[0-9]+)?) s \(LD\))", 1.58},
};
constexpr int kNumStreams = 2;

std::string bench_dir() {
  const std::string shared = test::shared_dir();
  return shared.empty() ? "" : shared + "/bench/";
}

double reference_seconds(int s) {
  const std::string text = test::read_text(bench_dir() + "README.md");
  std::smatch m;
  const std::regex figure(kStreams[s].figure);
  if (std::regex_search(text, m, figure)) return std::stod(m[1]);
  return kStreams[s].fallback_seconds;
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

const Input& input(int s) {
  static const std::vector<Input> in = [] {
    std::vector<Input> all(kNumStreams);
    for (int k = 0; k < kNumStreams; ++k) {
      Input& i = all[static_cast<size_t>(k)];
      if (bench_dir().empty()) continue;
      auto bytes = read_file(bench_dir() + kStreams[k].file);
      auto mesh = read_static_mesh(bench_dir() + "bigarm.static.wrl");
      if (!bytes.ok() || !mesh.ok()) continue;
      i.stream = std::move(*bytes);
      i.mesh = std::move(*mesh);
      decoder::NullSink null;
      auto r = decoder::decode_stream(i.stream.data(), i.stream.size(), i.mesh, {}, null);
      if (!r.ok()) continue;
      i.vertex_frames = static_cast<double>(r->frames) * static_cast<double>(i.mesh.num_vertices());
      i.ok = true;
    }
    return all;
  }();
  return in[static_cast<size_t>(s)];
}

void per_vertex_frame(benchmark::State& state, int s) {
  state.counters["vertex_frames/s"] =
      benchmark::Counter(input(s).vertex_frames * static_cast<double>(state.iterations()),
                         benchmark::Counter::kIsRate);
}

void BM_ReadAndParse(benchmark::State& state) {
  const int s = static_cast<int>(state.range(0));
  if (!input(s).ok) return state.SkipWithError("../shared/bench is not here");
  for (auto _ : state) {
    auto bytes = read_file(bench_dir() + kStreams[s].file);
    auto st = read_stream(bytes->data(), bytes->size());
    benchmark::DoNotOptimize(st);
  }
}

void BM_DecodeInMemory(benchmark::State& state) {
  const int s = static_cast<int>(state.range(0));
  if (!input(s).ok) return state.SkipWithError("../shared/bench is not here");
  decoder::DecodeOptions opt;
  opt.threads = static_cast<int>(state.range(1));
  for (auto _ : state) {
    decoder::NullSink null;
    auto r = decoder::decode_stream(input(s).stream.data(), input(s).stream.size(), input(s).mesh,
                                    opt, null);
    benchmark::DoNotOptimize(r);
  }
  per_vertex_frame(state, s);
}

// The reference's measurement: read the static mesh and the stream, decode, write the
// decoded animation as text.
void BM_EndToEndText(benchmark::State& state) {
  const int s = static_cast<int>(state.range(0));
  if (!input(s).ok) return state.SkipWithError("../shared/bench is not here");
  const std::string out = tmp_dir() + "/decoded" + std::to_string(s) + ".txt";
  for (auto _ : state) {
    auto mesh = read_static_mesh(bench_dir() + "bigarm.static.wrl");
    auto bytes = read_file(bench_dir() + kStreams[s].file);
    decoder::CanonicalTextSink sink(out, *mesh);
    auto r = decoder::decode_stream(bytes->data(), bytes->size(), *mesh, {}, sink);
    if (!r.ok()) return state.SkipWithError(r.status().message().c_str());
  }
  per_vertex_frame(state, s);
}

// For scale: copying a file the size of the decoded text (read it, write it elsewhere).
void BM_CopyTextFile(benchmark::State& state) {
  const int s = static_cast<int>(state.range(0));
  if (!input(s).ok) return state.SkipWithError("../shared/bench is not here");
  const std::string src = tmp_dir() + "/decoded" + std::to_string(s) + ".txt",
                    dst = tmp_dir() + "/copy.txt";
  for (auto _ : state) {
    auto bytes = read_file(src);
    if (!bytes.ok()) return state.SkipWithError("run BM_EndToEndText first");
    Status st = write_file_atomic(dst, *bytes);
    benchmark::DoNotOptimize(st);
  }
}

BENCHMARK(BM_ReadAndParse)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_DecodeInMemory)
    ->Args({0, 1})
    ->Args({0, 0})
    ->Args({1, 1})
    ->Args({1, 0})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_EndToEndText)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_CopyTextFile)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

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
  auto has = [&](const std::string& n) { return t.count(n) && t[n] > 0; };
  for (int s = 0; s < famc::kNumStreams; ++s) {
    const std::string k = std::to_string(s);
    const double vf = famc::input(s).vertex_frames;
    std::printf("\n%s:\n", famc::kStreams[s].name);
    const std::string mem = "BM_DecodeInMemory/" + k + "/0/real_time",
                      parse = "BM_ReadAndParse/" + k;
    if (has(parse) && has(mem))
      std::printf(
          "  in memory: decode %.1f ms (%.3g vertex-frames/s) = %.1f x reading + parsing (%.2f "
          "ms)\n",
          t[mem] * 1e3, vf / t[mem], t[mem] / t[parse], t[parse] * 1e3);
    const std::string e2e_name = "BM_EndToEndText/" + k + "/real_time";
    if (has(e2e_name)) {
      const double e2e = t[e2e_name], ref = famc::reference_seconds(s);
      std::printf(
          "  end to end: %.1f ms (%.3g vertex-frames/s); the reference decoder's %.2f s "
          "(../shared/bench/README.md) / ours = %.1f x\n",
          e2e * 1e3, vf / e2e, ref, ref / e2e);
      const std::string copy = "BM_CopyTextFile/" + k + "/real_time";
      if (has(copy))
        std::printf("  end to end = %.1f x copying the decoded text file (%.1f ms)\n",
                    e2e / t[copy], t[copy] * 1e3);
    }
  }
  benchmark::Shutdown();
  return 0;
}
