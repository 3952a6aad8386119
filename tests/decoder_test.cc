// The decoder, every transform type: every conformance case decoded and
// compared with the reference decoder's output (tolerance of ../shared/conformance/README.md,
// bit-exact values counted), stage by stage against the reference symbol dumps; the pieces
// (lifting, DCT, traversal, float text, MD5) on their own; strict and lenient rules; outputs.

#include "codec/decoder/decoder.h"

#include <dirent.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <cstring>
#include <functional>
#include <map>
#include <mutex>
#include <random>
#include <sstream>
#include <thread>

#include "codec/decoder/decoded_output.h"
#include "codec/decoder/integer_lifting.h"
#include "codec/decoder/md5.h"
#include "codec/decoder/parallel.h"
#include "codec/decoder/temporal_dct.h"
#include "codec/decoder/vertex_traversal.h"
#include "codec/entropy/partition_coder.h"
#include "codec/entropy/residual_coder.h"
#include "codec/entropy/weights_coder.h"
#include "codec/famc_stream.h"
#include "codec/io/float_text.h"
#include "codec/io/float_text_paths.h"
#include "codec/mesh/mesh_io.h"
#include "tests/symbols_util.h"
#include "tests/test_util.h"

namespace famc {
namespace {

using decoder::AnimationCollector;
using decoder::DecodeOptions;

// ---------------------------------------------------------------- the pieces

TEST(FloatText, MatchesPrintfG9) {
  std::mt19937 rng(11);
  auto check = [](float f) {
    char ref[64], ours[kFloatTextMax];
    const int n = std::snprintf(ref, sizeof ref, "%.9g", static_cast<double>(f));
    const size_t m = format_float_g9(f, ours);
    ASSERT_EQ(std::string(ref, static_cast<size_t>(n)), std::string(ours, m)) << "bits of " << ref;
  };
  for (int i = 0; i < 2000000; ++i) {
    uint32_t u = static_cast<uint32_t>(rng());
    float f;
    std::memcpy(&f, &u, 4);
    check(f);
  }
  std::uniform_real_distribution<float> coord(-3000.0f, 3000.0f);
  for (int i = 0; i < 1000000; ++i) check(coord(rng));
  const float special[] = {0.0f,          -0.0f,         1.0f,   10.0f,           1e9f,
                           999999999.0f,  1e-5f,         1e-4f,  9.9999999e-5f,   123456789.0f,
                           1234567890.0f, 3.4028235e38f, 1e-45f, 1.17549435e-38f, 0.1f,
                           INFINITY,      -INFINITY,     NAN,    100000000.0f,    16777216.0f};
  for (float f : special) {
    check(f);
    check(-f);
  }
}

// The loops take a path of their own for the values of fixed notation (binades 2^-13 ..
// 2^22): every binade around it, densely, both signs, and the values that round up to the
// next power of ten, against printf, through the vector and the line formats.
TEST(FloatText, LoopsMatchPrintfG9) {
  std::mt19937 rng(17);
  std::vector<float> values;
  for (uint32_t biased = 100; biased <= 165; ++biased)
    for (int i = 0; i < 3000; ++i) {
      const uint32_t frac = i == 0   ? 0
                            : i == 1 ? 0x7FFFFF
                                     : static_cast<uint32_t>(rng()) & 0x7FFFFF;
      const uint32_t u = (i & 2 ? 0x80000000u : 0) | biased << 23 | frac;
      float f;
      std::memcpy(&f, &u, 4);
      values.push_back(f);
    }
  for (float f : {9.99999999e-5f, 1e-4f, 1.2207031e-4f, 0.999999999f, 9.9999999f, 99999.9999f,
                  999999.99f, 8388607.5f, 8388608.0f, 9999999.5f, 0.0f, -0.0f, 1e-30f, 3e38f})
    values.push_back(f);
  while (values.size() % 3) values.push_back(0.5f);
  std::string expected_vectors, expected_lines;
  for (size_t i = 0; i < values.size(); ++i) {
    char ref[64];
    const int n = std::snprintf(ref, sizeof ref, "%.9g", static_cast<double>(values[i]));
    expected_vectors.append(ref, static_cast<size_t>(n)).push_back(i % 3 == 2 ? '\n' : ' ');
    expected_lines.append(ref, static_cast<size_t>(n)).push_back('\n');
  }
  const size_t count = values.size() / 3;
  std::vector<char> text(std::max(vectors_text_capacity(count), values_lines_capacity(count * 3)));
  ASSERT_EQ(std::string(text.data(), format_vectors_text(values.data(), count, text.data())),
            expected_vectors);
  ASSERT_EQ(std::string(text.data(), format_values_lines(values.data(), count * 3, text.data())),
            expected_lines);
}

// Each implementation path of the loops on its own (skipped where the processor lacks it),
// against printf or, for whole binades, against the plain C++ path.
class FloatTextPaths : public ::testing::TestWithParam<float_text::Path> {
 protected:
  void SetUp() override {
    if (!float_text::path_supported(GetParam())) GTEST_SKIP() << "not on this processor";
  }
  // printf's text of values[begin, end) with the separators of the vector format (value i
  // ends a vector when i % 3 == 2) or the line format.
  static std::string expected(const std::vector<float>& values, size_t begin, size_t end,
                              bool vectors) {
    std::string text;
    for (size_t i = begin; i < end; ++i) {
      char ref[64];
      const int n = std::snprintf(ref, sizeof ref, "%.9g", static_cast<double>(values[i]));
      text.append(ref, static_cast<size_t>(n));
      text.push_back(vectors && (i - begin) % 3 != 2 ? ' ' : '\n');
    }
    return text;
  }
  std::string vectors(const float* values, size_t count) const {
    std::vector<char> text(vectors_text_capacity(count));
    return std::string(text.data(),
                       float_text::format_vectors_text(GetParam(), values, count, text.data()));
  }
  std::string lines(const float* values, size_t count) const {
    std::vector<char> text(values_lines_capacity(count));
    return std::string(text.data(),
                       float_text::format_values_lines(GetParam(), values, count, text.data()));
  }
};

float from_bits(uint32_t u) {
  float f;
  std::memcpy(&f, &u, 4);
  return f;
}

// Fast values (fixed notation, binades 2^-13 .. 2^22) with slow ones mixed in at every
// position of an 8-value step: zeros, subnormals, infinities, NaN, the binades just outside,
// exponent notation; every start alignment and every tail length.
TEST_P(FloatTextPaths, MixedStepsMatchPrintfG9) {
  std::mt19937 rng(23);
  const float slow[] = {0.0f,     -0.0f,     from_bits(1),  from_bits(0x807FFFFF),
                        INFINITY, -INFINITY, NAN,           -NAN,
                        1.1e-4f,  -9.9e-5f,  8388608.0f,    -16777215.0f,
                        1e9f,     1.5e-30f,  3.4028235e38f, 1.17549435e-38f};
  std::vector<float> values;
  for (int i = 0; i < 4000; ++i) {
    const uint32_t biased = 114 + static_cast<uint32_t>(rng() % 36);
    values.push_back(from_bits((rng() & 0x80000000u) | biased << 23 | (rng() & 0x7FFFFF)));
  }
  // Runs of fast values broken by one or more slow ones, at varying spacing.
  for (size_t i = 0, gap = 1; i < values.size(); i += gap, gap = 1 + rng() % 23) {
    values[i] = slow[rng() % 16];
    if (gap % 5 == 0 && i + 1 < values.size()) values[i + 1] = slow[rng() % 16];
  }
  ASSERT_EQ(lines(values.data(), values.size()), expected(values, 0, values.size(), false));
  ASSERT_EQ(vectors(values.data(), values.size() / 3),
            expected(values, 0, values.size() / 3 * 3, true));
  // Every alignment and tail: starts 0 .. 8, lengths 0 .. 40 values (0 .. 13 vectors), over
  // a stretch of fast values with one slow value at each position in turn.
  std::vector<float> fast(values.size());
  for (size_t i = 0; i < fast.size(); ++i)
    fast[i] = from_bits((rng() & 0x80000000u) | (114 + static_cast<uint32_t>(rng() % 36)) << 23 |
                        (rng() & 0x7FFFFF));
  for (size_t start = 0; start <= 8; ++start)
    for (size_t n = 0; n <= 40; ++n)
      for (size_t slow_at = 0; slow_at <= n; ++slow_at) {  // n: no slow value
        std::vector<float> v(fast.begin(), fast.begin() + static_cast<long>(start + n));
        if (slow_at < n) v[start + slow_at] = slow[(start + n + slow_at) % 16];
        ASSERT_EQ(lines(v.data() + start, n), expected(v, start, start + n, false))
            << "start " << start << " length " << n << " slow at " << slow_at;
        ASSERT_EQ(vectors(v.data() + start, n / 3), expected(v, start, start + n / 3 * 3, true))
            << "start " << start << " length " << n << " slow at " << slow_at;
      }
}

// Around every power of ten and binade edge from 1e-6 to 1e9, both signs: the neighbours
// that print with one more or one fewer digit before the point or round up to the power.
TEST_P(FloatTextPaths, PowersOfTenAndBinadeEdgesMatchPrintfG9) {
  std::vector<float> values;
  auto around = [&](float f) {
    float lo = f, hi = f;
    for (int i = 0; i < 6; ++i) {
      values.insert(values.end(), {lo, -lo, hi, -hi});
      lo = std::nextafter(lo, 0.0f);
      hi = std::nextafter(hi, INFINITY);
    }
  };
  for (int e = -6; e <= 9; ++e) around(static_cast<float>(std::pow(10.0, e)));
  for (int b = -16; b <= 25; ++b) around(std::ldexp(1.0f, b));
  for (float f : {9.99999999e-5f, 0.999999999f, 9.9999999f, 99999.9999f, 999999.99f, 8388607.5f,
                  9999999.5f, 0.5f, 0.25f, 0.125f, 1.5f, 123456.789f})
    around(f);
  ASSERT_EQ(lines(values.data(), values.size()), expected(values, 0, values.size(), false));
  ASSERT_EQ(vectors(values.data(), values.size() / 3),
            expected(values, 0, values.size() / 3 * 3, true));
}

// Random bit patterns (every kind of value, mostly slow) and random coordinates (mostly fast).
TEST_P(FloatTextPaths, RandomValuesMatchPrintfG9) {
  std::mt19937 rng(29);
  std::vector<float> values;
  for (int i = 0; i < 300000; ++i) values.push_back(from_bits(static_cast<uint32_t>(rng())));
  std::uniform_real_distribution<float> coord(-3000.0f, 3000.0f);
  for (int i = 0; i < 300000; ++i) values.push_back(coord(rng));
  ASSERT_EQ(lines(values.data(), values.size()), expected(values, 0, values.size(), false));
  ASSERT_EQ(vectors(values.data(), values.size() / 3),
            expected(values, 0, values.size() / 3 * 3, true));
}

// The first and last fast binades whole (every float in [2^-13, 2^-12) and [2^22, 2^23),
// both signs), against the plain C++ path (itself against printf above).
TEST_P(FloatTextPaths, EdgeBinadesMatchGenericPath) {
  if (GetParam() == float_text::Path::kGeneric) GTEST_SKIP() << "the reference itself";
  std::vector<float> values(1u << 23);
  for (uint32_t biased : {114u, 149u})
    for (uint32_t sign : {0u, 0x80000000u}) {
      for (uint32_t f = 0; f < values.size(); ++f) values[f] = from_bits(sign | biased << 23 | f);
      std::vector<char> ours(values_lines_capacity(values.size())), ref(ours.size());
      const size_t n =
          float_text::format_values_lines(GetParam(), values.data(), values.size(), ours.data());
      const size_t m = float_text::format_values_lines(float_text::Path::kGeneric, values.data(),
                                                       values.size(), ref.data());
      ASSERT_EQ(std::string(ours.data(), n), std::string(ref.data(), m))
          << "binade " << biased << " sign " << sign;
    }
}

INSTANTIATE_TEST_SUITE_P(, FloatTextPaths,
                         ::testing::Values(float_text::Path::kGeneric, float_text::Path::kSsse3,
                                           float_text::Path::kAvx512),
                         [](const ::testing::TestParamInfo<float_text::Path>& param) {
                           switch (param.param) {
                             case float_text::Path::kGeneric: return "generic";
                             case float_text::Path::kSsse3: return "ssse3";
                             case float_text::Path::kAvx512: return "avx512";
                           }
                           return "unknown";
                         });

TEST(Md5, KnownDigests) {
  EXPECT_EQ(decoder::md5_hex(""), "d41d8cd98f00b204e9800998ecf8427e");
  EXPECT_EQ(decoder::md5_hex("abc"), "900150983cd24fb0d6963f7d28e17f72");
  EXPECT_EQ(decoder::md5_hex(std::string(1000, 'a')), test::md5_hex(std::string(1000, 'a')));
  decoder::Md5 m;  // in pieces across block boundaries
  const std::string text =
      "The quick brown fox jumps over the lazy dog, again and again and again.";
  for (char c : text) m.update(&c, 1);
  EXPECT_EQ(m.hex(), test::md5_hex(text));
}

TEST(Md5, PiecesGiveEachTextsDigest) {
  std::mt19937 rng(9);
  // Four lanes, eight with AVX2 and the widest path (sixteen where AVX-512 is); counts of
  // texts that fill no group, one, and leave one short; lengths from nothing to several
  // pieces, so that lanes run out at different blocks.
  for (int lanes : {4, 8, 0})
    for (size_t texts : {size_t{1}, size_t{3}, size_t{8}, size_t{11}, size_t{16}, size_t{19}})
      for (size_t piece : {size_t{1}, size_t{64}, size_t{100}, size_t{4096}}) {
        std::vector<std::string> all(texts);
        for (std::string& t : all) {
          const size_t n = rng() % 3 == 0 ? rng() % 70 : rng() % 20000;
          for (size_t i = 0; i < n; ++i) t += static_cast<char>('0' + rng() % 75);
        }
        std::vector<size_t> given(texts, 0);
        const std::vector<std::string> digests = decoder::md5_hex_pieces(
            texts, piece,
            [&](size_t k, char* out) -> size_t {
              const size_t n = std::min<size_t>(piece, all[k].size() - given[k]);
              std::memcpy(out, all[k].data() + given[k], n);
              given[k] += n;
              return n;
            },
            lanes);
        ASSERT_EQ(digests.size(), texts);
        for (size_t k = 0; k < texts; ++k)
          EXPECT_EQ(digests[k], test::md5_hex(all[k]))
              << lanes << " lanes, " << texts << " texts, pieces of " << piece << ": " << k;
      }
}

TEST(IntegerLifting, InverseUndoesForward) {
  std::mt19937 rng(3);
  std::vector<int64_t> scratch;
  for (int n = 1; n <= 80; ++n) {
    for (int trial = 0; trial < 20; ++trial) {
      std::vector<int64_t> x(static_cast<size_t>(n));
      for (auto& v : x) v = static_cast<int64_t>(rng() % 4096);
      std::vector<int64_t> y = x;
      decoder::forward_integer_lifting(y.data(), n, scratch);
      if (n >= 7 && trial == 0) {
        EXPECT_NE(x, y) << n;
      }
      decoder::inverse_integer_lifting(y.data(), n, scratch);
      ASSERT_EQ(x, y) << "length " << n;
    }
  }
}

TEST(IntegerLifting, ConstantSignalHasZeroDetails) {
  // The 4-tap predictor is exact on constants and linear ramps, away from the far boundary.
  std::vector<int64_t> x(16, 100), scratch;
  decoder::forward_integer_lifting(x.data(), 16, scratch);
  for (int k = 8; k < 16; ++k) EXPECT_EQ(x[k], 0) << k;
}

TEST(TemporalDct, BasisIsOrthonormal) {
  for (int len : {1, 2, 10, 30, 60}) {
    decoder::DctBasis b(len);
    for (int n = 0; n < len; ++n)
      for (int m = 0; m < len; ++m) {
        double dot = 0;
        for (int k = 0; k < len; ++k) dot += double(b.at(n, k)) * b.at(m, k);
        EXPECT_NEAR(dot, n == m ? 1.0 : 0.0, 1e-5) << len << " " << n << " " << m;
      }
  }
}

TEST(TemporalDct, InverseOfOneCoefficientIsItsBasisRow) {
  decoder::DctBasis b(10);
  std::vector<float> spectrum(10 * 2, 0.0f), out(10 * 2);
  spectrum[3 * 2 + 1] = 2.0f;  // signal 1, coefficient 3
  decoder::inverse_dct(b, spectrum.data(), 2, out.data());
  for (int k = 0; k < 10; ++k) {
    EXPECT_EQ(out[k * 2], 0.0f);
    EXPECT_EQ(out[k * 2 + 1], 2.0f * b.at(3, k));
  }
}

TEST(VertexTraversal, DirectedBreadthFirstInsideClusters) {
  // Two triangles (0 1 2), (2 1 3); clusters {0, 1, 2} and {3}.
  const std::vector<Face> faces = {{0, 1, 2}, {2, 1, 3}};
  EXPECT_EQ(decoder::vertex_traversal(faces, {0, 0, 0, 0}), (std::vector<int32_t>{0, 1, 2, 3}));
  EXPECT_EQ(decoder::vertex_traversal(faces, {0, 0, 0, 1}), (std::vector<int32_t>{0, 1, 2, 3}));
  // Directed: 3 only reaches 2 (face 2 1 3 gives 3 -> 2), and 1 reaches 2 and 3.
  EXPECT_EQ(decoder::vertex_traversal(faces, {1, 0, 0, 0}), (std::vector<int32_t>{0, 1, 2, 3}));
  const std::vector<Face> chain = {{3, 2, 1}, {1, 0, 3}};
  // 0 -> 3 (face 1 0 3), 3 -> 2 and 1, 2 -> 1, 1 -> 3 and 0.
  EXPECT_EQ(decoder::vertex_traversal(chain, {0, 0, 0, 0}), (std::vector<int32_t>{0, 3, 2, 1}));
}

// ---------------------------------------------------------------- the conformance cases

struct Case {
  std::string name;
  double bbox_diag = 0;
  int transform = 0;
};

void PrintTo(const Case& c, std::ostream* os) {
  *os << c.name;
}

std::vector<Case> all_cases() {
  std::vector<Case> out;
  for (const auto& [name, row] : test::conformance_cases())
    out.push_back({name, std::stod(row.at("bbox_diag")), std::stoi(row.at("transform"))});
  return out;
}

std::string base_of(const std::string& name) {
  return test::shared_dir() + "/conformance/streams/" + name;
}

// The reference decoder's output: coordinates and (optional) normals, frame-major.
struct Reference {
  size_t frames = 0, vertices = 0, normals = 0;
  std::vector<float> coords, normal_values;
};

Reference read_reference(const std::string& path) {
  Reference r;
  const std::string text = test::read_text(path);
  const char* p = text.c_str();
  char* end = nullptr;
  auto skip_word = [&](const char* word) {
    while (*p == ' ' || *p == '\n') ++p;
    const size_t n = std::strlen(word);
    if (std::strncmp(p, word, n) == 0) {
      p += n;
      return true;
    }
    return false;
  };
  auto number = [&]() {
    const float v = std::strtof(p, &end);
    p = end;
    return v;
  };
  if (!skip_word("frames")) return r;
  r.frames = static_cast<size_t>(std::strtoul(p, &end, 10));
  p = end;
  skip_word("vertices");
  r.vertices = static_cast<size_t>(std::strtoul(p, &end, 10));
  p = end;
  r.coords.resize(r.frames * r.vertices * 3);
  for (float& v : r.coords) v = number();
  if (skip_word("normals")) {
    const size_t f = static_cast<size_t>(std::strtoul(p, &end, 10));
    p = end;
    skip_word("count");
    r.normals = static_cast<size_t>(std::strtoul(p, &end, 10));
    p = end;
    r.normal_values.resize(f * r.normals * 3);
    for (float& v : r.normal_values) v = number();
  }
  return r;
}

// Keeps every array the decoder reports, for comparison with the dump.
class SymbolRecorder : public decoder::SymbolSink {
 public:
  void ints(const std::string& name, const std::vector<int32_t>& v) override {
    order.push_back(name);
    ints_[name] = v;
  }
  void floats(const std::string& name, const std::vector<float>& v) override {
    order.push_back(name);
    floats_[name] = v;
  }
  std::string compare(const std::map<std::string, test::SymbolLine>& dump,
                      const std::string& name) const {
    if (auto it = ints_.find(name); it != ints_.end())
      return test::compare_symbols(dump, name, it->second);
    if (auto it = floats_.find(name); it != floats_.end())
      return test::compare_symbols(dump, name, it->second);
    return name + ": not produced by the decoder";
  }
  std::vector<std::string> order;

 private:
  std::map<std::string, std::vector<int32_t>> ints_;
  std::map<std::string, std::vector<float>> floats_;
};

struct Totals {
  int cases = 0, within = 0, exact_cases = 0;
  size_t values = 0, exact_values = 0;
};
Totals& totals() {
  static Totals t;
  return t;
}

class Conformance : public ::testing::TestWithParam<Case> {
 protected:
  static void TearDownTestSuite() {
    const Totals& t = totals();
    if (t.cases == 0) return;
    std::printf(
        "[ decoder ] %d cases: %d within tolerance, %d bit-exact; %zu of %zu "
        "decoded values bit-exact\n",
        t.cases, t.within, t.exact_cases, t.exact_values, t.values);
  }
};

TEST_P(Conformance, DecodesLikeTheReference) {
  if (test::shared_dir().empty()) GTEST_SKIP() << "../shared/conformance is not here";
  const Case& c = GetParam();
  const std::string base = base_of(c.name);
  auto mesh = read_static_mesh(base + ".static.wrl");
  ASSERT_TRUE(mesh.ok()) << mesh.status().message();
  const std::vector<uint8_t> bytes = test::read_bytes(base + ".famc");
  SymbolRecorder symbols;
  DecodeOptions opt;
  opt.symbols = &symbols;
  AnimationCollector frames;
  auto report = decoder::decode_stream(bytes.data(), bytes.size(), *mesh, opt, frames);
  ASSERT_TRUE(report.ok()) << report.status().message();
  EXPECT_TRUE(report->violations.empty());

  // Stage by stage, in the decoder's order: the first array that differs says where.
  const auto dump = test::read_symbols(base + ".symbols.tsv");
  std::string first_difference;
  size_t differing = 0;
  for (const std::string& name : symbols.order) {
    const std::string d = symbols.compare(dump, name);
    if (d.empty()) continue;
    ++differing;
    if (first_difference.empty()) first_difference = d;
  }
  for (const auto& [name, line] : dump)
    if (std::find(symbols.order.begin(), symbols.order.end(), name) == symbols.order.end())
      ADD_FAILURE() << name << ": in the reference dump, not produced by the decoder";

  const Reference ref = read_reference(base + ".decoded.txt");
  ASSERT_EQ(frames.layout.frames, ref.frames);
  ASSERT_EQ(frames.layout.vertices, ref.vertices);
  ASSERT_EQ(frames.coords.size(), ref.coords.size());
  ASSERT_EQ(frames.normals.size(), ref.normal_values.size());
  const double coord_tol = 1e-6 * c.bbox_diag;
  double worst_coord = 0, worst_normal = 0;
  size_t exact = 0;
  for (size_t i = 0; i < ref.coords.size(); ++i) {
    worst_coord = std::max(worst_coord, std::fabs(double(frames.coords[i]) - ref.coords[i]));
    exact += std::memcmp(&frames.coords[i], &ref.coords[i], 4) == 0;
  }
  for (size_t i = 0; i < ref.normal_values.size(); ++i) {
    worst_normal =
        std::max(worst_normal, std::fabs(double(frames.normals[i]) - ref.normal_values[i]));
    exact += std::memcmp(&frames.normals[i], &ref.normal_values[i], 4) == 0;
  }
  const size_t values = ref.coords.size() + ref.normal_values.size();
  const bool within = worst_coord <= coord_tol && worst_normal <= 1e-5;
  Totals& t = totals();
  ++t.cases;
  t.within += within;
  t.exact_cases += exact == values;
  t.values += values;
  t.exact_values += exact;
  std::printf(
      "[ decoder ] %s: %zu/%zu values bit-exact, worst |d| %.3g (coords, tolerance %.3g), "
      "%.3g (normals); %zu symbol arrays differ%s%s\n",
      c.name.c_str(), exact, values, worst_coord, coord_tol, worst_normal, differing,
      first_difference.empty() ? "" : ", first: ", first_difference.c_str());
  EXPECT_LE(worst_coord, coord_tol);
  EXPECT_LE(worst_normal, 1e-5);
}

GTEST_ALLOW_UNINSTANTIATED_PARAMETERIZED_TEST(Conformance);
INSTANTIATE_TEST_SUITE_P(Shared, Conformance, ::testing::ValuesIn(all_cases()),
                         [](const ::testing::TestParamInfo<Case>& i) { return i.param.name; });

// ---------------------------------------------------------------- rules, layers, outputs

class DecoderRules : public ::testing::Test {
 protected:
  void SetUp() override {
    if (test::shared_dir().empty()) GTEST_SKIP() << "../shared/conformance is not here";
  }
  static StaticMesh mesh_of(const std::string& name) {
    auto m = read_static_mesh(base_of(name) + ".static.wrl");
    EXPECT_TRUE(m.ok()) << m.status().message();
    return m.ok() ? std::move(*m) : StaticMesh();
  }
  static std::vector<uint8_t> stream_of(const std::string& name) {
    return test::read_bytes(base_of(name) + ".famc");
  }
  // Parses, lets `edit` change the segments, fixes every size and writes the stream again.
  static std::vector<uint8_t> edited(const std::string& name,
                                     const std::function<void(Stream&)>& edit) {
    const std::vector<uint8_t> bytes = stream_of(name);
    auto s = read_stream(bytes.data(), bytes.size());
    EXPECT_TRUE(s.ok()) << s.status().message();
    edit(*s);
    StreamState state;
    for (auto& seg : s->segments) {
      EXPECT_TRUE(finalize_sizes(seg, state).ok());
      state.advance(seg);
    }
    std::vector<uint8_t> out;
    Status st = write_stream(*s, out);
    EXPECT_TRUE(st.ok()) << st.message();
    return out;
  }
  static StatusOr<decoder::DecodeReport> decode(const std::vector<uint8_t>& bytes,
                                                const StaticMesh& mesh, bool lenient,
                                                AnimationCollector* frames = nullptr,
                                                int snr_layers = -1) {
    DecodeOptions opt;
    opt.lenient = lenient;
    opt.snr_layers = snr_layers;
    AnimationCollector local;
    return decoder::decode_stream(bytes.data(), bytes.size(), mesh, opt, frames ? *frames : local);
  }
  static std::vector<std::string> files_in(const std::string& dir) {
    std::vector<std::string> out;
    if (DIR* d = ::opendir(dir.c_str())) {
      while (dirent* e = ::readdir(d))
        if (e->d_name[0] != '.') out.push_back(e->d_name);
      ::closedir(d);
    }
    std::sort(out.begin(), out.end());
    return out;
  }
  static std::string temp_dir() {
    std::string d = ::testing::TempDir() + "famc-decoder-XXXXXX";
    EXPECT_NE(::mkdtemp(d.data()), nullptr);
    return d;
  }
};

TEST_F(DecoderRules, BytesLeftInABlockAreRejectedOrListed) {
  const StaticMesh mesh = mesh_of("dance_t1_K4");
  const auto bytes = edited("dance_t1_K4", [](Stream& s) {
    auto& b = s.segments[0].weights.coded.bytes;
    b.insert(b.end(), {0, 0, 0});
  });
  auto strict = decode(bytes, mesh, false);
  ASSERT_FALSE(strict.ok());
  EXPECT_EQ(strict.status().code(), StatusCode::kInvalidStream);
  EXPECT_NE(strict.status().message().find("weights at byte "), std::string::npos)
      << strict.status().message();
  AnimationCollector frames, reference;
  auto lenient = decode(bytes, mesh, true, &frames);
  ASSERT_TRUE(lenient.ok()) << lenient.status().message();
  ASSERT_EQ(lenient->violations.size(), 1u);
  EXPECT_EQ(lenient->violations[0].element, "weights");
  EXPECT_NE(lenient->violations[0].rule.find("leaves 3 of its"), std::string::npos);
  ASSERT_TRUE(decode(stream_of("dance_t1_K4"), mesh, false, &reference).ok());
  EXPECT_EQ(frames.coords, reference.coords);
}

TEST_F(DecoderRules, WeightsAboveTheirRangeAreRejectedOrListed) {
  const StaticMesh mesh = mesh_of("dance_t0_K4");
  auto s0 = read_stream(stream_of("dance_t0_K4").data(), stream_of("dance_t0_K4").size());
  ASSERT_TRUE(s0.ok());
  const auto& seg0 = s0->segments[0];
  auto partition =
      cabac::decode_partition(seg0.partition.coded.bytes.data(), seg0.partition.coded.bytes.size(),
                              seg0.partition.numberOfClusters, mesh.num_vertices());
  ASSERT_TRUE(partition.ok());
  const auto bytes = edited("dance_t0_K4", [&](Stream& s) {
    auto& w = s.segments[0].weights;
    auto decoded =
        cabac::decode_weights(w.coded.bytes.data(), w.coded.bytes.size(), w.nbits,
                              partition->labels, s.segments[0].partition.numberOfClusters);
    ASSERT_TRUE(decoded.ok());
    ASSERT_FALSE(decoded->q.empty());
    decoded->q[0] = (1u << (w.nbits - 1)) + 7;
    w.coded.bytes = cabac::encode_weights(*decoded, w.nbits);
  });
  auto strict = decode(bytes, mesh, false);
  ASSERT_FALSE(strict.ok());
  EXPECT_NE(strict.status().message().find("is above 2^(nbits-1)"), std::string::npos)
      << strict.status().message();
  auto lenient = decode(bytes, mesh, true);
  ASSERT_TRUE(lenient.ok()) << lenient.status().message();
  EXPECT_EQ(lenient->violations.size(), 1u);
}

TEST_F(DecoderRules, ClusterIdAboveKIsRejectedEvenWhenLenient) {
  const StaticMesh mesh = mesh_of("dance_t1_q10");
  const auto bytes = edited("dance_t1_q10", [&](Stream& s) {
    std::vector<int32_t> labels(mesh.num_vertices(), 0);
    labels[5] = 1;  // K = 1: one bit per id, so 1 can be coded
    s.segments[0].partition.coded.bytes = cabac::encode_partition(labels, 1);
  });
  for (bool lenient : {false, true}) {
    auto r = decode(bytes, mesh, lenient);
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.status().message().find("partition at byte "), std::string::npos);
    EXPECT_NE(r.status().message().find("not below numberOfClusters"), std::string::npos)
        << r.status().message();
  }
}

TEST_F(DecoderRules, CountsMustAgreeWithTheStaticMesh) {
  auto r = decode(stream_of("dance_t1_q10"), mesh_of("dog_t1_q10"), false);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kInvalidStream) << r.status().message();
  StaticMesh no_normals = mesh_of("eagle_t1_np2");
  no_normals.normals.clear();
  r = decode(stream_of("eagle_t1_np2"), no_normals, true);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("the static mesh has none"), std::string::npos);
}

TEST_F(DecoderRules, MoreLayersThanAllowed) {
  const StaticMesh mesh = mesh_of("dance_t1_q10");
  // More bands than coded frames: some band would be empty.
  auto bytes =
      edited("dance_t1_q10", [](Stream& s) { s.segments[0].coordResiduals.NMaxLayers = 20; });
  auto r = decode(bytes, mesh, true);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("coordResiduals.NMaxLayers"), std::string::npos)
      << r.status().message();
  // Global motion announces two layers, but only layer 0 is ever in the stream.
  bytes = edited("dance_t1_q10", [](Stream& s) {
    s.segments[0].globalMotion.NMaxLayers = 2;
    s.segments[0].globalMotion.NLayers = 2;
  });
  r = decode(bytes, mesh, false);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("globalMotion.NLayers at byte "), std::string::npos)
      << r.status().message();
}

TEST_F(DecoderRules, SkinnedNormalsNeedTheSkinningModel) {
  const StaticMesh mesh = mesh_of("eagle_t1_np2");
  const auto bytes = edited("eagle_t1_np2", [](Stream& s) {
    auto& seg = s.segments[0];
    seg.isCoordAnimated = 0;
    seg.globalMotion = {};
    seg.partition = {};
    seg.affineTransforms = {};
    seg.weights = {};
    seg.coordResiduals = {};
    seg.normalResiduals = {};  // its layers would follow the coordinates' ones
    seg.residualLayer.clear();
  });
  auto strict = decode(bytes, mesh, false);
  ASSERT_FALSE(strict.ok());
  EXPECT_NE(strict.status().message().find("maskPred at byte "), std::string::npos)
      << strict.status().message();
  AnimationCollector frames;
  auto lenient = decode(bytes, mesh, true, &frames);
  ASSERT_TRUE(lenient.ok()) << lenient.status().message();
  EXPECT_EQ(lenient->violations.size(), 1u);
  // Static coordinates; normals predicted by the (normalised) frame-0 normals.
  EXPECT_EQ(frames.coords[3 * 5 + 1], mesh.coords[5][1]);
}

TEST_F(DecoderRules, ColoursAreFrameZeroPlusTheirResidual) {
  // No reference stream animates colours: add a colour unit to a DCT stream, with a known
  // residual, and check the decoded colours against frame-0 colour + inverse DCT.
  StaticMesh mesh = mesh_of("dance_t1_q10");
  mesh.colors.assign(mesh.num_vertices(), {0.25f, 0.5f, 0.75f});
  const int F = 11;  // numberOfFrames - 1
  const int C = static_cast<int>(mesh.num_colors());
  cabac::ResidualBlock block;
  block.nbr = C;
  block.len = F;
  block.residual.assign(static_cast<size_t>(C) * F * 3, 0);
  std::mt19937 rng(9);
  for (int v = 0; v < C; v += 7)
    for (int k = 0; k < 3; ++k)
      block.residual[block.index(v, k, static_cast<int>(rng() % 3))] =
          static_cast<int32_t>(rng() % 61) - 30;
  block.pred.assign(static_cast<size_t>(C) * 3, 0);
  block.dim.assign(static_cast<size_t>(C) * 3, 0);
  const float max[3] = {0.5f, 0.25f, 1.0f};
  const auto bytes = edited("dance_t1_q10", [&](Stream& s) {
    auto& seg = s.segments[0];
    seg.isColorAnimated = 1;
    seg.colorResiduals.nbits = 8;
    seg.colorResiduals.max = {max[0], max[1], max[2]};
    seg.colorResiduals.min = {0.0f, 0.0f, 0.0f};
    seg.colorResiduals.NMaxLayers = 1;
    seg.colorResiduals.NLayers = 1;
    seg.residualLayer[0].color.bytes = cabac::encode_residual_block(block);
  });
  AnimationCollector frames, plain;
  frames.mesh = &mesh;
  auto r = decode(bytes, mesh, false, &frames);
  ASSERT_TRUE(r.ok()) << r.status().message();
  ASSERT_TRUE(decode(stream_of("dance_t1_q10"), mesh, false, &plain).ok());
  EXPECT_EQ(frames.coords, plain.coords);  // the colour unit changes nothing else
  ASSERT_EQ(frames.colors.size(), static_cast<size_t>(F) * C * 3);
  decoder::DctBasis basis(F);
  for (int v = 0; v < C; ++v)
    for (int c = 0; c < 3; ++c) {
      const double step = decoder::dct_step(8, max[c]);
      for (int k = 0; k < F; ++k) {
        float x = 0.0f;
        for (int n = 0; n < F; ++n)
          x += decoder::dct_dequantise(block.residual[block.index(v, n, c)], step) * basis.at(n, k);
        EXPECT_EQ(frames.colors[(static_cast<size_t>(k) * C + v) * 3 + c], x + mesh.colors[v][c])
            << v << " " << c << " " << k;
      }
    }
}

TEST_F(DecoderRules, LdFrameBuffersMustMatchTheMesh) {
  // A static mesh with one vertex fewer than the stream's: the LD layer sizes disagree.
  StaticMesh mesh = mesh_of("dance_t2_L1_p1");
  mesh.coords.pop_back();
  std::vector<Face> kept;
  for (const Face& f : mesh.faces)
    if (f[0] < static_cast<int32_t>(mesh.coords.size()) &&
        f[1] < static_cast<int32_t>(mesh.coords.size()) &&
        f[2] < static_cast<int32_t>(mesh.coords.size()))
      kept.push_back(f);
  mesh.faces = kept;
  auto r = decode(stream_of("dance_t2_L1_p1"), mesh, true);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("at byte"), std::string::npos) << r.status().message();
}

TEST_F(DecoderRules, SnrLayerPrefixEqualsTheOneLayerStream) {
  // The encoder codes band 0 identically whether one or two bands are sent.
  const StaticMesh mesh = mesh_of("dance_t1_q12_snr2");
  AnimationCollector one_of_two, only_one;
  ASSERT_TRUE(decode(stream_of("dance_t1_q12_snr2"), mesh, false, &one_of_two, 1).ok());
  ASSERT_TRUE(decode(stream_of("dance_t1_snr2_l1"), mesh, false, &only_one).ok());
  EXPECT_EQ(one_of_two.coords, only_one.coords);
  AnimationCollector none;  // no residual at all: the skinning prediction alone
  ASSERT_TRUE(decode(stream_of("dance_t1_q12_snr2"), mesh, false, &none, 0).ok());
  EXPECT_NE(none.coords, only_one.coords);
}

TEST_F(DecoderRules, CanonicalTextIsTheReferenceFileAndNothingIsLeftOnFailure) {
  const std::string dir = temp_dir();
  const StaticMesh mesh = mesh_of("eagle_t1_np2");
  {
    decoder::CanonicalTextSink sink(dir + "/out.txt", mesh);
    const auto bytes = stream_of("eagle_t1_np2");
    ASSERT_TRUE(decoder::decode_stream(bytes.data(), bytes.size(), mesh, {}, sink).ok());
  }
  EXPECT_EQ(test::read_text(dir + "/out.txt"),
            test::read_text(base_of("eagle_t1_np2") + ".decoded.txt"));
  ::unlink((dir + "/out.txt").c_str());
  {
    decoder::CanonicalTextSink sink(dir + "/bad.txt", mesh);
    const auto bytes = stream_of("dance_t1_q10");  // another mesh's stream
    EXPECT_FALSE(decoder::decode_stream(bytes.data(), bytes.size(), mesh, {}, sink).ok());
  }
  EXPECT_TRUE(files_in(dir).empty());
  ::rmdir(dir.c_str());
}

// The text file's blocks are reserved from an estimate of its length (12 bytes a value) and
// the file cut to what was written: text longer and shorter than the estimate comes out whole.
TEST_F(DecoderRules, CanonicalTextIsWholeWhateverItsLengthAgainstTheEstimate) {
  const std::string dir = temp_dir();
  StaticMesh mesh;
  mesh.coords.assign(10, Vec3f{0, 0, 0});
  for (float value : {-1.23456789e-30f, 0.0f}) {
    decoder::StreamLayout layout;
    layout.segments = 1;
    layout.frames = 2;
    layout.vertices = 10;
    decoder::DecodedSegment seg;
    seg.frames = 2;
    seg.vertices = 10;
    seg.coords.assign(2 * 10 * 3, value);
    std::string expected = "frames 2 vertices 10\n";
    char line[64];
    std::snprintf(line, sizeof line, "%.9g %.9g %.9g\n", value, value, value);
    for (int i = 0; i < 20; ++i) expected += line;
    const std::string path = dir + "/out.txt";
    {
      decoder::CanonicalTextSink sink(path, mesh);
      ASSERT_TRUE(sink.begin(layout).ok());
      ASSERT_TRUE(sink.segment(seg).ok());
      ASSERT_TRUE(sink.finish().ok());
    }
    EXPECT_EQ(test::read_text(path), expected) << value;
    ::unlink(path.c_str());
  }
  EXPECT_TRUE(files_in(dir).empty());
  ::rmdir(dir.c_str());
}

TEST_F(DecoderRules, OneMeshPerFrameAllOrNothing) {
  const std::string dir = temp_dir();
  const StaticMesh mesh = mesh_of("dance_t1_seg4");
  const Reference ref = read_reference(base_of("dance_t1_seg4") + ".decoded.txt");
  {
    decoder::MeshFramesSink sink(dir + "/f%03d.ply", mesh);
    const auto bytes = stream_of("dance_t1_seg4");
    ASSERT_TRUE(decoder::decode_stream(bytes.data(), bytes.size(), mesh, {}, sink).ok());
  }
  ASSERT_EQ(files_in(dir).size(), ref.frames);
  auto frame7 = read_static_mesh(dir + "/f007.ply");
  ASSERT_TRUE(frame7.ok()) << frame7.status().message();
  ASSERT_EQ(frame7->coords.size(), ref.vertices);
  EXPECT_EQ(
      std::memcmp(frame7->coords.data(), &ref.coords[7 * ref.vertices * 3], ref.vertices * 12), 0);
  EXPECT_EQ(frame7->faces, mesh.faces);
  for (const std::string& f : files_in(dir)) ::unlink((dir + "/" + f).c_str());
  // The last of the three segments is broken: the frames of the first two go too.
  const auto broken = edited("dance_t1_seg4",
                             [](Stream& s) { s.segments.back().weights.coded.bytes.push_back(0); });
  {
    decoder::MeshFramesSink sink(dir + "/f%03d.obj", mesh);
    EXPECT_FALSE(decoder::decode_stream(broken.data(), broken.size(), mesh, {}, sink).ok());
  }
  EXPECT_TRUE(files_in(dir).empty());
  ::rmdir(dir.c_str());
}

TEST_F(DecoderRules, FrameHashesAreTheDumpsMd5s) {
  const StaticMesh mesh = mesh_of("eagle_t1_seg16");
  const auto bytes = stream_of("eagle_t1_seg16");
  char* text = nullptr;
  size_t size = 0;
  FILE* out = ::open_memstream(&text, &size);
  decoder::FrameHashSink sink(out);
  ASSERT_TRUE(decoder::decode_stream(bytes.data(), bytes.size(), mesh, {}, sink).ok());
  std::fclose(out);
  const std::string lines(text, size);
  std::free(text);
  const auto dump = test::read_symbols(base_of("eagle_t1_seg16") + ".symbols.tsv");
  std::istringstream in(lines);
  std::string word, coords, normals;
  size_t frame = 0, count = 0;
  while (in >> word >> frame >> word >> coords >> word >> normals) {
    const std::string seg =
        dump.count("seg[0].frame[" + std::to_string(frame) + "].coords") ? "seg[0]." : "seg[1].";
    EXPECT_EQ(coords, dump.at(seg + "frame[" + std::to_string(frame) + "].coords").md5) << frame;
    EXPECT_EQ(normals, dump.at(seg + "frame[" + std::to_string(frame) + "].normals").md5) << frame;
    ++count;
  }
  EXPECT_EQ(count, 31u);
}

}  // namespace
}  // namespace famc

namespace famc {
namespace {

TEST(BackgroundJob, RunsBesideItsCallerAndIsWaitedFor) {
  std::atomic<int> runs{0};
  {
    decoder::BackgroundJob job([&] { ++runs; }, 2);
    job.wait();
    EXPECT_EQ(runs, 1);
    job.wait();  // once only
  }
  EXPECT_EQ(runs, 1);
  {
    decoder::BackgroundJob job([&] { ++runs; }, 2);
  }  // the destructor waits
  EXPECT_EQ(runs, 2);
  // One thread: it has run when the constructor returns, on the calling thread.
  std::thread::id where;
  decoder::BackgroundJob inline_job([&] { where = std::this_thread::get_id(); }, 1);
  EXPECT_EQ(where, std::this_thread::get_id());
}

TEST(BackgroundJob, SeveralThreadsMayWaitForIt) {
  for (int round = 0; round < 200; ++round) {
    std::atomic<int> runs{0};
    decoder::BackgroundJob job([&] { ++runs; }, 2);
    std::thread other([&] { job.wait(); });
    job.wait();
    other.join();
    EXPECT_EQ(runs, 1);
  }
}

TEST(BackgroundJob, ItsWaiterRunsItWhenNoWorkerIsFree) {
  if (decoder::thread_count(0) != 2)
    GTEST_SKIP() << "the pool has one worker on 2 hardware threads";
  // The pool's one worker (two hardware threads) held by a first job: the second job's wait
  // runs it on the calling thread instead of waiting for the worker.
  std::mutex m;
  std::condition_variable cv;
  bool release = false, holding = false;
  decoder::BackgroundJob hold(
      [&] {
        std::unique_lock<std::mutex> lock(m);
        holding = true;
        cv.notify_all();
        cv.wait(lock, [&] { return release; });
      },
      2);
  {
    std::unique_lock<std::mutex> lock(m);
    cv.wait(lock, [&] { return holding; });
  }
  std::thread::id where;
  decoder::BackgroundJob second([&] { where = std::this_thread::get_id(); }, 2);
  second.wait();
  EXPECT_EQ(where, std::this_thread::get_id());
  {
    std::lock_guard<std::mutex> lock(m);
    release = true;
  }
  cv.notify_all();
  hold.wait();
}

TEST(DecoderThreads, ThreadCountDoesNotChangeTheResult) {
  if (test::shared_dir().empty()) GTEST_SKIP() << "../shared/conformance is not here";
  // The bench's LD stream has layers of thousands of vertices, decoded on several threads.
  const std::string bench = test::shared_dir() + "/bench/";
  const std::string data = test::shared_dir() + "/data/reference/";
  for (const auto& [stream, static_mesh] :
       {std::pair<std::string, std::string>{base_of("dog_t0_q12_snr2") + ".famc",
                                            base_of("dog_t0_q12_snr2") + ".static.wrl"},
        {base_of("eagle_t1_np2") + ".famc", base_of("eagle_t1_np2") + ".static.wrl"},
        {bench + "bigarm_t1.famc", bench + "bigarm.static.wrl"},
        {bench + "bigarm_t2_L3.famc", bench + "bigarm.static.wrl"},
        // LD frames decoded side by side: B frames (bigarm), a linear predictor in seven
        // segments, each decoded while the sink has the one before (chicken).
        {data + "chicken_t2_L1_p1.famc", data + "chicken.static.wrl"}}) {
    const std::string& name = stream;
    auto mesh = read_static_mesh(static_mesh);
    ASSERT_TRUE(mesh.ok());
    const auto bytes = test::read_bytes(stream);
    for (int temporal_layers : {-1, 2}) {
      AnimationCollector one, four;
      DecodeOptions opt;
      opt.temporal_layers = temporal_layers;
      opt.threads = 1;
      auto st = decoder::decode_stream(bytes.data(), bytes.size(), *mesh, opt, one);
      if (temporal_layers > 0 && !st.ok()) continue;  // not an LD stream of frames
      ASSERT_TRUE(st.ok()) << name << ": " << st.status().message();
      opt.threads = 4;
      opt.overlap_sink = true;
      ASSERT_TRUE(decoder::decode_stream(bytes.data(), bytes.size(), *mesh, opt, four).ok());
      EXPECT_EQ(one.coords, four.coords) << name << " temporal layers " << temporal_layers;
      EXPECT_EQ(one.normals, four.normals) << name;
      EXPECT_FALSE(one.coords.empty()) << name;
    }
  }
}

}  // namespace
}  // namespace famc

namespace famc {
namespace {

// A sink that fails at one segment, and notes what it saw.
class FailingSink : public decoder::FrameSink {
 public:
  explicit FailingSink(size_t fail_at) : fail_at_(fail_at) {}
  Status segment(const decoder::DecodedSegment& seg) override {
    seen.push_back(seg.index);
    if (seg.index == fail_at_) return Status(StatusCode::kIoError, "disk full");
    return Status();
  }
  void abort() override { aborted = true; }
  std::vector<size_t> seen;
  bool aborted = false;

 private:
  size_t fail_at_;
};

TEST(DecoderOverlapSink, SameFramesInOrderAndTheSinksErrorStops) {
  if (test::shared_dir().empty()) GTEST_SKIP() << "../shared/conformance is not here";
  for (const char* name : {"dance_t1_seg4", "dance_t2_L3_seg4"}) {
    auto mesh = read_static_mesh(base_of(name) + ".static.wrl");
    ASSERT_TRUE(mesh.ok());
    const auto bytes = test::read_bytes(base_of(name) + ".famc");
    AnimationCollector plain, overlapped;
    DecodeOptions opt;
    ASSERT_TRUE(decoder::decode_stream(bytes.data(), bytes.size(), *mesh, opt, plain).ok());
    opt.overlap_sink = true;
    auto report = decoder::decode_stream(bytes.data(), bytes.size(), *mesh, opt, overlapped);
    ASSERT_TRUE(report.ok()) << report.status().message();
    ASSERT_EQ(report->segments, 3u) << name;
    EXPECT_EQ(plain.coords, overlapped.coords) << name;
    // The sink's error at the second segment ends decoding there, with the sink aborted.
    FailingSink failing(1);
    auto failed = decoder::decode_stream(bytes.data(), bytes.size(), *mesh, opt, failing);
    ASSERT_FALSE(failed.ok()) << name;
    EXPECT_EQ(failed.status().message(), "disk full");
    EXPECT_EQ(failing.seen, (std::vector<size_t>{0, 1})) << name;
    EXPECT_TRUE(failing.aborted);
  }
}

}  // namespace
}  // namespace famc
