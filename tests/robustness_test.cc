// Hostile input at the syntax and entropy levels: single-bit flips in the headers and in the
// CABAC payloads of every reference stream, each run through the whole parse and the decode of
// every CABAC block (LD frame buffers and the layered decomposition included). Each must end
// in a clean status: no crash, no hang, no runaway allocation.

#include <gtest/gtest.h>

#include <chrono>
#include <random>

#include "codec/famc_stream.h"
#include "codec/famc_trace.h"
#include "codec/mesh/mesh_io.h"
#include "tests/test_util.h"

namespace famc {
namespace {

class FlippedStream : public ::testing::TestWithParam<std::string> {};

TEST_P(FlippedStream, EveryFlipEndsCleanly) {
  const std::string base = test::shared_dir() + "/conformance/streams/" + GetParam();
  const auto bytes = test::read_bytes(base + ".famc");
  auto mesh = read_static_mesh(base + ".static.wrl");
  ASSERT_TRUE(mesh.ok());
  {
    TraceResult clean = trace_stream(bytes.data(), bytes.size(), &*mesh, TraceLevel::kSymbols);
    ASSERT_TRUE(clean.status.ok()) << clean.status.message();
  }
  std::mt19937 rng(static_cast<uint32_t>(bytes.size()));
  std::vector<size_t> positions;
  for (size_t i = 0; i < std::min<size_t>(bytes.size(), 48); ++i) positions.push_back(i);  // header
  for (int i = 0; i < 24; ++i) positions.push_back(rng() % bytes.size());  // anywhere
  size_t rejected = 0;
  const auto start = std::chrono::steady_clock::now();
  for (size_t at : positions) {
    auto copy = bytes;
    copy[at] ^= static_cast<uint8_t>(1u << (rng() % 8));
    TraceResult t = trace_stream(copy.data(), copy.size(), &*mesh, TraceLevel::kSymbols);
    if (!t.status.ok()) {
      ++rejected;
      EXPECT_FALSE(t.status.message().empty());
    }
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_LT(seconds, 60.0) << "corrupted streams must not make decoding crawl";
  EXPECT_GT(rejected, positions.size() / 4) << "most flips in headers and payloads break a rule";
}

std::vector<std::string> cases() {
  std::vector<std::string> out;
  for (const auto& [name, row] : test::conformance_cases()) out.push_back(name);
  return out;
}

GTEST_ALLOW_UNINSTANTIATED_PARAMETERIZED_TEST(FlippedStream);
INSTANTIATE_TEST_SUITE_P(Shared, FlippedStream, ::testing::ValuesIn(cases()),
                         [](const ::testing::TestParamInfo<std::string>& i) { return i.param; });

}  // namespace
}  // namespace famc
