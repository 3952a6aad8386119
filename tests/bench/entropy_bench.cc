// Entropy decoding speed: the arithmetic decoding engine alone, and the HHI residual coder on
// the largest CABAC block of the bench stream (../shared/bench/bigarm_t1.famc: 12,802 vectors
// of 60 coefficients), against memcpy of the same bytes in the same run.
//
//   build/tests/bench/entropy_bench [--benchmark_min_time=1]

#include <benchmark/benchmark.h>

#include <cstring>
#include <random>

#include "codec/entropy/cabac_decoder.h"
#include "codec/entropy/cabac_encoder.h"
#include "codec/entropy/residual_coder.h"
#include "codec/famc_stream.h"
#include "codec/io/file_io.h"
#include "codec/mesh/mesh_io.h"
#include "tests/bench/bench_report.h"

namespace famc {
namespace {

struct Block {
  std::vector<uint8_t> bytes;
  int nbr = 0, len = 0;
  size_t bins = 0;
  std::string source;
};

class BinCounter : public cabac::BinObserver {
 public:
  void on_bin(cabac::BinKind, const cabac::Context*, cabac::Context, uint32_t, uint32_t, size_t,
              int) override {
    ++bins;
  }
  size_t bins = 0;
};

// The bench stream's coordinate residual layer, or a synthetic block of the same shape.
const Block& residual_block() {
  static const Block block = [] {
    Block b;
    const std::string dir = std::string(FAMC_SHARED_DIR) + "/bench/";
    auto bytes = read_file(dir + "bigarm_t1.famc");
    auto mesh = read_static_mesh(dir + "bigarm.static.wrl");
    if (bytes.ok() && mesh.ok()) {
      auto stream = read_stream(bytes->data(), bytes->size());
      if (stream.ok() && !stream->segments.empty() && !stream->segments[0].residualLayer.empty()) {
        const AnimationSegment& s = stream->segments[0];
        b.bytes = s.residualLayer[0].coord.bytes;
        b.nbr = static_cast<int>(mesh->num_vertices());
        b.len = static_cast<int>(s.numberOfFrames) - 1;
        b.source = "bigarm_t1 coordResiduals.layer[0]";
      }
    }
    if (b.bytes.empty()) {
      cabac::ResidualBlock r;
      r.nbr = 12802;
      r.len = 60;
      r.residual.resize(static_cast<size_t>(r.nbr) * static_cast<size_t>(r.len) * 3);
      std::mt19937 rng(1);
      std::geometric_distribution<int> g(0.6);
      for (auto& x : r.residual) x = (rng() % 3 == 0) ? 0 : (rng() & 1 ? 1 : -1) * (1 + g(rng));
      r.pred.assign(static_cast<size_t>(r.nbr) * 3, 0);
      r.dim = r.pred;
      b.bytes = cabac::encode_residual_block(r);
      b.nbr = r.nbr;
      b.len = r.len;
      b.source = "synthetic (no ../shared/bench)";
    }
    BinCounter counter;
    auto r = cabac::decode_residual_block(b.bytes.data(), b.bytes.size(), b.nbr, b.len, &counter);
    if (!r.ok())
      std::fprintf(stderr, "bench block does not decode: %s\n", r.status().message().c_str());
    b.bins = counter.bins;
    std::printf("residual block: %s, %zu bytes, %d x %d x 3 coefficients, %zu bins\n",
                b.source.c_str(), b.bytes.size(), b.nbr, b.len, b.bins);
    return b;
  }();
  return block;
}

void BM_Memcpy(benchmark::State& state) {
  const Block& b = residual_block();
  std::vector<uint8_t> out(b.bytes.size());
  for (auto _ : state) {
    std::memcpy(out.data(), b.bytes.data(), b.bytes.size());
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * b.bytes.size()));
}
BENCHMARK(BM_Memcpy);

void BM_ResidualDecode(benchmark::State& state) {
  const Block& b = residual_block();
  for (auto _ : state) {
    auto r = cabac::decode_residual_block(b.bytes.data(), b.bytes.size(), b.nbr, b.len);
    benchmark::DoNotOptimize(r);
  }
  const double n = static_cast<double>(state.iterations());
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * b.bytes.size()));
  state.counters["bins"] =
      benchmark::Counter(n * static_cast<double>(b.bins), benchmark::Counter::kIsRate);
  state.counters["coefficients"] =
      benchmark::Counter(n * b.nbr * b.len * 3.0, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_ResidualDecode)->Unit(benchmark::kMillisecond);

void BM_ResidualEncode(benchmark::State& state) {
  const Block& b = residual_block();
  auto r = cabac::decode_residual_block(b.bytes.data(), b.bytes.size(), b.nbr, b.len);
  for (auto _ : state) {
    auto bytes = cabac::encode_residual_block(*r);
    benchmark::DoNotOptimize(bytes.data());
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * b.bytes.size()));
  state.counters["bins"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * static_cast<double>(b.bins),
                         benchmark::Counter::kIsRate);
}
BENCHMARK(BM_ResidualEncode)->Unit(benchmark::kMillisecond);

// The engine alone: 4M decisions over 16 contexts with mixed probabilities.
void BM_EngineDecisions(benchmark::State& state) {
  static std::vector<uint8_t> which;  // context of each bin
  static const std::vector<uint8_t> bytes = [] {
    std::mt19937 rng(3);
    cabac::Encoder e;
    std::vector<cabac::Context> ctx(16);
    which.resize(1 << 22);
    for (auto& c : which) {
      c = static_cast<uint8_t>(rng() % 16);
      e.decision(ctx[c], (rng() % 16) < c);
    }
    e.terminate(1);
    return e.take();
  }();
  for (auto _ : state) {
    cabac::Decoder d(bytes.data(), bytes.size());
    std::vector<cabac::Context> ctx(16);
    int sum = 0;
    for (uint8_t c : which) sum += d.decision(ctx[c]);
    benchmark::DoNotOptimize(sum);
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * bytes.size()));
  state.counters["bins"] = benchmark::Counter(static_cast<double>(state.iterations()) * (1 << 22),
                                              benchmark::Counter::kIsRate);
}
BENCHMARK(BM_EngineDecisions)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace famc

int main(int argc, char** argv) {
  return famc::bench::run_with_ratios(argc, argv, "BM_Memcpy", "bytes_per_second");
}
