// Unit tests of the syntax runtime and the generator's output: every descriptor against
// hand-computed bytes (reader, writer, sizer), trace lines, range and fixed-value rules,
// checks, counts, truncation, extents and size filling. The table under test is
// tests/syntax/bitlevel.xml (big-endian by default); a few tests use the real FAMC table.
//
// Every expected byte below is computed by hand from the descriptor's definition:
//   u(n)   n bits, most significant first, packed across byte boundaries;
//   ue(v)  k zeros, then v + 1 in k + 1 bits (0 -> 1, 1 -> 010, 2 -> 011, 3 -> 00100, ...);
//   se(v)  ue of 2v - 1 for v > 0, of -2v for v <= 0 (0, 1, -1, 2, -2 -> codes 0, 1, 2, 3, 4);
//   u16le 0x1234 -> 34 12, u16be -> 12 34; IEEE 754 for f32 / f64.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <new>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include "codec/famc_stream.h"
#include "codec/syntax/famc_syntax.h"
#include "codec/syntax/visitors.h"
#include "tests/syntax/bitlevel_syntax.h"

// ------------------------------------------------------------------ allocation probe
// The largest single allocation since the last reset: a count that the bytes present cannot
// hold must be rejected before the vector for it is allocated.
namespace {
std::atomic<size_t> g_largest_allocation{0};
}  // namespace

// malloc and free pair these replacements; GCC's -Wmismatched-new-delete does not see that
// operator new is replaced too when it inlines the delete into a caller.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#endif
void* operator new(std::size_t n) {
  size_t seen = g_largest_allocation.load(std::memory_order_relaxed);
  while (n > seen && !g_largest_allocation.compare_exchange_weak(seen, n)) {
  }
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif

namespace {

namespace rt = ::famc::syntax_rt;
namespace ts = ::famc::testsyntax;
using ::famc::Status;
using ::famc::StatusCode;
using ::testing::HasSubstr;
using ::testing::StartsWith;
using Bytes = std::vector<uint8_t>;

// ------------------------------------------------------------------ helpers

// "A6 41 14" -> {0xA6, 0x41, 0x14}
Bytes FromHex(std::string_view hex) {
  Bytes out;
  std::string digits;
  for (char c : hex) {
    if (c == ' ') continue;
    digits += c;
    if (digits.size() == 2) {
      out.push_back(static_cast<uint8_t>(std::stoul(digits, nullptr, 16)));
      digits.clear();
    }
  }
  EXPECT_TRUE(digits.empty()) << "odd number of hex digits in " << hex;
  return out;
}

std::string ToHex(const Bytes& b) {
  std::string s;
  char buf[4];
  for (size_t i = 0; i < b.size(); ++i) {
    std::snprintf(buf, sizeof buf, "%02X", b[i]);
    if (i) s += ' ';
    s += buf;
  }
  return s;
}

// One string per trace call: "OFFSET NAME = VALUE", " # COMMENT" when there is one;
// marks as "-- TEXT".
class RecordingSink : public rt::TraceSink {
 public:
  void element(size_t byte_offset, std::string_view name, std::string_view value,
               std::string_view comment) override {
    std::string line =
        std::to_string(byte_offset) + " " + std::string(name) + " = " + std::string(value);
    if (!comment.empty()) line += " # " + std::string(comment);
    lines.push_back(line);
  }
  void mark(std::string_view text) override { lines.push_back("-- " + std::string(text)); }
  std::vector<std::string> lines;
};

// Reads `s` from all of `b`; `bits` receives where the reader stopped.
template <class T, class... P>
Status ReadFrom(const Bytes& b, T& s, size_t* bits, rt::TraceSink* sink, P... params) {
  rt::SyntaxReader r(b.data(), b.size(), sink);
  Status st = ts::visit(r, s, static_cast<int64_t>(params)...);
  if (bits) *bits = r.bit_pos();
  return st;
}
template <class T, class... P>
Status Read(const Bytes& b, T& s, P... params) {
  return ReadFrom(b, s, nullptr, nullptr, params...);
}

// Writes through a temporary, so that a rule broken half-way leaves `out` as it was.
template <class T, class... P>
Status Write(T& s, Bytes& out, P... params) {
  Bytes tmp;
  rt::SyntaxWriter w(tmp);
  Status st = ts::visit(w, s, static_cast<int64_t>(params)...);
  if (st.ok()) out.insert(out.end(), tmp.begin(), tmp.end());
  return st;
}

template <class T, class... P>
size_t SizeInBits(T& s, P... params) {
  rt::SyntaxSizer sizer;
  Status st = ts::visit(sizer, s, static_cast<int64_t>(params)...);
  EXPECT_TRUE(st.ok()) << st.message();
  return sizer.bits();
}

// `b` with the bytes from `at` on replaced by `with`.
Bytes Patched(Bytes b, size_t at, const Bytes& with) {
  std::copy(with.begin(), with.end(), b.begin() + static_cast<ptrdiff_t>(at));
  return b;
}

uint32_t BitsOf(float f) {
  uint32_t u;
  std::memcpy(&u, &f, 4);
  return u;
}
uint64_t BitsOf(double d) {
  uint64_t u;
  std::memcpy(&u, &d, 8);
  return u;
}

// ------------------------------------------------------------------ test vectors

// Golomb(n = 5): ue 0 1 2 3 7, se 0 1 -1 2 -2.
//   ue: 1 010 011 00100 0001000   se: 1 010 011 00100 00101   (36 bits, 4 bits of padding)
//   10100110 01000001 00010100 11001000 0101(0000)
const char kGolombHex[] = "A6 41 14 C8 50";

// BitFields: a = 5 u(3), b = 677 = 0x2A5 u(10), c = 3 u(3), e = 6 ue(v) "00111",
// f = -3 se(v) (code 6) "00111", wide = 0x987654321 u(36). 62 bits:
//   101 1010100101 011 | 00111 00111 | 1001 1000 0111 0110 0101 0100 0011 0010 0001 | 00
//   10110101 00101011 00111001 11100110 00011101 10010101 00001100 10000100
const char kBitFieldsHex[] = "B5 2B 39 E6 1D 95 0C 84";

// Words: offsets 0 u8v, 1 i8v, 2 u16l, 4 u16b, 6 u16d, 8 i16l, 10 i16b, 12 u32l, 16 u32b,
// 20 i32l, 24 i32b, 28 f32l, 32 f32b, 36 f64l, 44 f64b; 52 bytes.
const char kWordsHex[] =
    "FE FE 34 12 12 34 AB CD FE FF 80 00 78 56 34 12 DE AD BE EF FF FF FF FF 80 00 00 01"
    " 00 00 C0 3F"               // f32le 1.5 = 0x3FC00000
    " BD CC CC CD"               // f32be -0.1f = 0xBDCCCCCD
    " 9A 99 99 99 99 99 B9 3F"   // f64le 0.1 = 0x3FB999999999999A
    " C0 04 00 00 00 00 00 00";  // f64be -2.5 = 0xC004000000000000

// Record(maxLevel >= 9): magic F00D; flags u16le = kind 2 | level 9 << 3 | hasExtra << 8 |
// hasList << 9 = 0x034A; extra 0x33; count 4; used 2; list (used * 2 = 4 x i16le) 1 -1 300 -300;
// triple (u16be) 1 999 1000; dataSize 3; data AA BB CC. Offsets: magic 0, flags 2, extra 4,
// count 5, used 6, list 7, triple 15, dataSize 21, data 23; 26 bytes.
const char kRecordHex[] =
    "F0 0D 4A 03 33 04 02 01 00 FF FF 2C 01 D4 FE 00 01 03 E7 03 E8 03 00 AA BB CC";

// Box: tag "BOX!", boxSize 54 (u32le), version 1 | level 9 (u(4) u(4)), outer (n 3, items
// (x, y) = (0, 5) (1, -1) (7, -100), last (3, 100), hidden (9, 0)), rec = kRecordHex,
// trailerSize 2, trailer 5A A5.
// Offsets: tag 0, boxSize 4, version/level 8, outer.n 9, item[0] 10, item[1] 13, item[2] 16,
// last 19, hidden 22, rec 25 (flags 27, list 32, triple 40, data 48), trailerSize 51,
// trailer 52; 54 bytes.
std::string BoxHex() {
  return std::string(
             "42 4F 58 21 36 00 00 00 19 03 00 00 05 01 FF FF 07 FF 9C 03 00 64 09 00 00 ") +
         kRecordHex + " 02 5A A5";
}

// Samples: numSamples 2 (u32le), samples 1.0f -2.0f (f32le), numChunks 2 (u32be),
// chunk (len 1, 7E) (len 0), numOpts 3 (u32be), three empty Opt; 23 bytes.
const char kSamplesHex[] = "02 00 00 00 00 00 80 3F 00 00 00 C0 00 00 00 02 01 7E 00 00 00 00 03";

// The value of every Record field in kRecordHex.
void ExpectKnownRecord(const ts::Record& r) {
  EXPECT_EQ(r.magic, 0xF00D);
  EXPECT_EQ(r.kind, 2);
  EXPECT_EQ(r.level, 9);
  EXPECT_EQ(r.hasExtra, 1);
  EXPECT_EQ(r.hasList, 1);
  EXPECT_EQ(r.spare, 0);
  EXPECT_EQ(r.extra, 0x33);
  EXPECT_EQ(r.count, 4);
  EXPECT_EQ(r.used, 2);
  EXPECT_EQ(r.list, (std::vector<int16_t>{1, -1, 300, -300}));
  EXPECT_EQ(r.triple[0], 1);
  EXPECT_EQ(r.triple[1], 999);
  EXPECT_EQ(r.triple[2], 1000);
  EXPECT_EQ(r.dataSize, 3);
  EXPECT_EQ(r.data, (Bytes{0xAA, 0xBB, 0xCC}));
}

// kRecordHex built field by field, without the reader.
ts::Record KnownRecord() {
  ts::Record r;
  r.kind = 2;
  r.level = 9;
  r.hasExtra = 1;
  r.hasList = 1;
  r.extra = 0x33;
  r.count = 4;
  r.used = 2;
  r.list = {1, -1, 300, -300};
  r.triple = {1, 999, 1000};
  r.dataSize = 3;
  r.data = {0xAA, 0xBB, 0xCC};
  return r;
}

ts::Item MakeItem(uint8_t x, int16_t y) {
  ts::Item it;
  it.x = x;
  it.y = y;
  return it;
}

// BoxHex() built field by field.
ts::Box KnownBox() {
  ts::Box b;
  b.boxSize = 54;
  b.version = 1;
  b.level = 9;
  b.outer.n = 3;
  b.outer.item = {MakeItem(0, 5), MakeItem(1, -1), MakeItem(7, -100)};
  b.outer.last = MakeItem(3, 100);
  b.outer.hidden = MakeItem(9, 0);
  b.rec = KnownRecord();
  b.trailerSize = 2;
  b.trailer = {0x5A, 0xA5};
  return b;
}

// ================================================================== descriptors: reading

TEST(SyntaxDescriptor, ExpGolombReadsKnownCodes) {
  ts::Golomb g;
  size_t bits = 0;
  Status st = ReadFrom(FromHex(kGolombHex), g, &bits, nullptr, 5);
  ASSERT_TRUE(st.ok()) << st.message();
  EXPECT_EQ(g.ue, (std::vector<uint32_t>{0, 1, 2, 3, 7}));
  EXPECT_EQ(g.se, (std::vector<int32_t>{0, 1, -1, 2, -2}));
  EXPECT_EQ(bits, 36u);
}

TEST(SyntaxDescriptor, ExpGolombLongerCodes) {
  // ue 14 15 254 255: 000 1111 | 0000 10000 | 0000000 11111111 | 00000000 100000000
  // se 3 -3 4 -4 (codes 5 6 7 8): 00110 | 00111 | 0001000 | 0001001      (72 bits)
  // 00011110 00010000 00000001 11111110 00000001 00000000 00110001 11000100 00001001
  const Bytes bytes = FromHex("1E 10 01 FE 01 00 31 C4 09");
  ts::Golomb g;
  size_t bits = 0;
  Status st = ReadFrom(bytes, g, &bits, nullptr, 4);
  ASSERT_TRUE(st.ok()) << st.message();
  EXPECT_EQ(g.ue, (std::vector<uint32_t>{14, 15, 254, 255}));
  EXPECT_EQ(g.se, (std::vector<int32_t>{3, -3, 4, -4}));
  EXPECT_EQ(bits, 72u);
  Bytes out;
  ASSERT_TRUE(Write(g, out, 4).ok());
  EXPECT_EQ(ToHex(out), ToHex(bytes));
  EXPECT_EQ(SizeInBits(g, 4), 72u);
}

TEST(SyntaxDescriptor, ExpGolombLargestValue) {
  // ue 4294967294 (code + 1 = 2^32 - 1: 31 zeros, 32 ones), then se 0 ("1"): 64 bits.
  const Bytes bytes = FromHex("00 00 00 01 FF FF FF FF");
  ts::Golomb g;
  ASSERT_TRUE(Read(bytes, g, 1).ok());
  EXPECT_EQ(g.ue, (std::vector<uint32_t>{4294967294u}));
  EXPECT_EQ(g.se, (std::vector<int32_t>{0}));
  Bytes out;
  ASSERT_TRUE(Write(g, out, 1).ok());
  EXPECT_EQ(ToHex(out), ToHex(bytes));
}

TEST(SyntaxDescriptor, SignedExpGolombExtremes) {
  // n = 1: ue 0 ("1"), se 2147483647: code 4294967293, code + 1 = 0xFFFFFFFE: 31 zeros then
  // 11111111 11111111 11111111 11111110. 1 + 63 = 64 bits:
  //   10000000 00000000 00000000 00000000 11111111 11111111 11111111 11111110
  {
    const Bytes bytes = FromHex("80 00 00 00 FF FF FF FE");
    ts::Golomb g;
    ASSERT_TRUE(Read(bytes, g, 1).ok());
    EXPECT_EQ(g.ue, (std::vector<uint32_t>{0}));
    EXPECT_EQ(g.se, (std::vector<int32_t>{2147483647}));
    Bytes out;
    ASSERT_TRUE(Write(g, out, 1).ok());
    EXPECT_EQ(ToHex(out), ToHex(bytes));
    EXPECT_EQ(SizeInBits(g, 1), 64u);
  }
  // se -2147483647: code 4294967294, code + 1 = 0xFFFFFFFF: 31 zeros then 32 ones.
  //   10000000 00000000 00000000 00000000 11111111 11111111 11111111 11111111
  {
    const Bytes bytes = FromHex("80 00 00 00 FF FF FF FF");
    ts::Golomb g;
    ASSERT_TRUE(Read(bytes, g, 1).ok());
    EXPECT_EQ(g.se, (std::vector<int32_t>{-2147483647}));
    Bytes out;
    ASSERT_TRUE(Write(g, out, 1).ok());
    EXPECT_EQ(ToHex(out), ToHex(bytes));
  }
}

TEST(SyntaxDescriptor, ExpGolombWithMoreThan31LeadingZerosIsRejected) {
  // 32 zeros, a 1, then 32 info bits would give values from 2^32 - 1 up, which no ue(v) of
  // this table can hold (and which the writer cannot produce).
  // 32 zeros, 1, 0...01 (value 2^32): 00 00 00 00 | 1000 0000 ... | 1(000 0000)
  for (const char* hex : {"00 00 00 00 80 00 00 00 80 80", "00 00 00 00 80 00 00 00 00 80"}) {
    ts::Golomb g;
    Status st = Read(FromHex(hex), g, 1);
    EXPECT_FALSE(st.ok()) << hex;
    EXPECT_THAT(st.message(), StartsWith("ue at byte 0: ")) << hex;
    EXPECT_THAT(st.message(), HasSubstr("leading zeros")) << hex;
  }
}

TEST(SyntaxDescriptor, BitsAreReadMsbFirstAcrossBytes) {
  ts::BitFields b;
  size_t bits = 0;
  Status st = ReadFrom(FromHex(kBitFieldsHex), b, &bits, nullptr);
  ASSERT_TRUE(st.ok()) << st.message();
  EXPECT_EQ(b.a, 5);
  EXPECT_EQ(b.b, 677);
  EXPECT_EQ(b.c, 3);
  EXPECT_EQ(b.e, 6u);
  EXPECT_EQ(b.f, -3);
  EXPECT_EQ(b.wide, 0x987654321u);
  EXPECT_EQ(bits, 62u);
}

TEST(SyntaxDescriptor, ByteAlignedTypesInBothByteOrders) {
  ts::Words w;
  size_t bits = 0;
  Status st = ReadFrom(FromHex(kWordsHex), w, &bits, nullptr);
  ASSERT_TRUE(st.ok()) << st.message();
  EXPECT_EQ(w.u8v, 0xFE);
  EXPECT_EQ(w.i8v, -2);
  EXPECT_EQ(w.u16l, 0x1234);
  EXPECT_EQ(w.u16b, 0x1234);
  EXPECT_EQ(w.u16d, 0xABCD);  // no suffix: the table's byte order, big
  EXPECT_EQ(w.i16l, -2);
  EXPECT_EQ(w.i16b, -32768);
  EXPECT_EQ(w.u32l, 0x12345678u);
  EXPECT_EQ(w.u32b, 0xDEADBEEFu);
  EXPECT_EQ(w.i32l, -1);
  EXPECT_EQ(w.i32b, -2147483647);
  EXPECT_EQ(BitsOf(w.f32l), 0x3FC00000u);
  EXPECT_EQ(w.f32l, 1.5f);
  EXPECT_EQ(BitsOf(w.f32b), 0xBDCCCCCDu);
  EXPECT_EQ(w.f32b, -0.1f);
  EXPECT_EQ(BitsOf(w.f64l), 0x3FB999999999999Au);
  EXPECT_EQ(w.f64l, 0.1);
  EXPECT_EQ(BitsOf(w.f64b), 0xC004000000000000u);
  EXPECT_EQ(w.f64b, -2.5);
  EXPECT_EQ(bits, 52u * 8);
}

TEST(SyntaxDescriptor, SignExtensionOnlyForSignedTypes) {
  Bytes bytes = FromHex(kWordsHex);
  bytes = Patched(bytes, 0, {0xFF, 0x80});               // u8v 255, i8v -128
  bytes = Patched(bytes, 4, {0xFF, 0xFF});               // u16b 65535
  bytes = Patched(bytes, 8, {0x00, 0x80, 0x7F, 0xFF});   // i16l 0x8000 = -32768, i16b 32767
  bytes = Patched(bytes, 16, {0xFF, 0xFF, 0xFF, 0xFF});  // u32b 4294967295
  bytes = Patched(bytes, 20, {0x00, 0x00, 0x00, 0x80, 0xFF, 0xFF, 0xFF, 0xFE});  // i32l, i32b
  ts::Words w;
  ASSERT_TRUE(Read(bytes, w).ok());
  EXPECT_EQ(w.u8v, 255);
  EXPECT_EQ(w.i8v, -128);
  EXPECT_EQ(w.u16b, 65535);
  EXPECT_EQ(w.i16l, -32768);
  EXPECT_EQ(w.i16b, 32767);
  EXPECT_EQ(w.u32b, 4294967295u);
  EXPECT_EQ(w.i32l, std::numeric_limits<int32_t>::min());
  EXPECT_EQ(w.i32b, -2);
  Bytes out;
  ASSERT_TRUE(Write(w, out).ok());
  EXPECT_EQ(ToHex(out), ToHex(bytes));
}

TEST(SyntaxDescriptor, FloatBitPatternsSurviveReadAndWrite) {
  Bytes bytes = FromHex(kWordsHex);
  bytes = Patched(bytes, 28, FromHex("01 00 C0 7F"));              // f32le 0x7FC00001, a quiet NaN
  bytes = Patched(bytes, 32, FromHex("80 00 00 00"));              // f32be -0.0
  bytes = Patched(bytes, 36, FromHex("00 00 00 00 00 00 F0 7F"));  // f64le +inf
  bytes = Patched(bytes, 44, FromHex("00 00 00 00 00 00 00 01"));  // f64be smallest denormal
  ts::Words w;
  RecordingSink sink;
  ASSERT_TRUE(ReadFrom(bytes, w, nullptr, &sink).ok());
  EXPECT_EQ(BitsOf(w.f32l), 0x7FC00001u);
  EXPECT_EQ(BitsOf(w.f32b), 0x80000000u);
  EXPECT_EQ(BitsOf(w.f64l), 0x7FF0000000000000u);
  EXPECT_EQ(BitsOf(w.f64b), 1u);
  ASSERT_EQ(sink.lines.size(), 15u);
  EXPECT_EQ(sink.lines[11], "28 f32l = nan");
  EXPECT_EQ(sink.lines[12], "32 f32b = -0");
  EXPECT_EQ(sink.lines[13], "36 f64l = inf");
  EXPECT_EQ(sink.lines[14], "44 f64b = 4.9406564584124654e-324");
  Bytes out;
  ASSERT_TRUE(Write(w, out).ok());
  EXPECT_EQ(ToHex(out), ToHex(bytes));
}

TEST(SyntaxDescriptor, PackedFixedConditionalAndCountedFields) {
  ts::Record r;
  size_t bits = 0;
  Status st = ReadFrom(FromHex(kRecordHex), r, &bits, nullptr, 9);
  ASSERT_TRUE(st.ok()) << st.message();
  ExpectKnownRecord(r);
  EXPECT_EQ(bits, 26u * 8);
}

TEST(SyntaxDescriptor, AbsentFieldsTakeTheirDefaults) {
  // flags = kind 2 | level 9 << 3 = 0x004A: no extra, no list. count 4, used 2, triple 1 999
  // 1000, dataSize 0.
  const Bytes bytes = FromHex("F0 0D 4A 00 04 02 00 01 03 E7 03 E8 00 00");
  ts::Record r;
  r.extra = 1;
  r.list = {5, 6};
  r.data = {1};
  size_t bits = 0;
  ASSERT_TRUE(ReadFrom(bytes, r, &bits, nullptr, 9).ok());
  EXPECT_EQ(r.hasExtra, 0);
  EXPECT_EQ(r.extra, 109);  // default = level + 100
  EXPECT_EQ(r.hasList, 0);
  EXPECT_TRUE(r.list.empty());
  EXPECT_TRUE(r.data.empty());
  EXPECT_EQ(bits, 14u * 8);
  Bytes out;
  ASSERT_TRUE(Write(r, out, 9).ok());
  EXPECT_EQ(ToHex(out), ToHex(bytes));
  EXPECT_EQ(SizeInBits(r, 9), 14u * 8);
}

TEST(SyntaxDescriptor, NestedMembersWithCounts) {
  ts::Box b;
  size_t bits = 0;
  Status st = ReadFrom(FromHex(BoxHex()), b, &bits, nullptr);
  ASSERT_TRUE(st.ok()) << st.message();
  EXPECT_EQ(b.tag, 0x424F5821u);
  EXPECT_EQ(b.boxSize, 54u);
  EXPECT_EQ(b.version, 1);
  EXPECT_EQ(b.level, 9);
  EXPECT_EQ(b.outer.n, 3);
  ASSERT_EQ(b.outer.item.size(), 3u);
  EXPECT_EQ(b.outer.item[0].x, 0);
  EXPECT_EQ(b.outer.item[0].y, 5);
  EXPECT_EQ(b.outer.item[1].x, 1);
  EXPECT_EQ(b.outer.item[1].y, -1);
  EXPECT_EQ(b.outer.item[2].x, 7);
  EXPECT_EQ(b.outer.item[2].y, -100);
  EXPECT_EQ(b.outer.last.x, 3);
  EXPECT_EQ(b.outer.last.y, 100);
  EXPECT_EQ(b.outer.hidden.x, 9);
  EXPECT_EQ(b.outer.hidden.y, 0);
  ExpectKnownRecord(b.rec);
  EXPECT_EQ(b.trailerSize, 2);
  EXPECT_EQ(b.trailer, (Bytes{0x5A, 0xA5}));
  EXPECT_EQ(bits, 54u * 8);
}

TEST(SyntaxDescriptor, AbsentMemberIsReset) {
  // version 0: no rec. boxSize = 4 + 4 + 1 + 16 + 1 + 0 = 26.
  const Bytes bytes =
      FromHex("42 4F 58 21 1A 00 00 00 09 03 00 00 05 01 FF FF 07 FF 9C 03 00 64 09 00 00 00");
  ts::Box b;
  b.rec.count = 7;
  b.rec.data = {1, 2};
  ASSERT_TRUE(Read(bytes, b).ok());
  EXPECT_EQ(b.version, 0);
  EXPECT_EQ(b.rec.count, 0);
  EXPECT_TRUE(b.rec.data.empty());
  EXPECT_EQ(b.rec.magic, 0xF00D);  // the fixed value is the reset value
  Bytes out;
  ASSERT_TRUE(Write(b, out).ok());
  EXPECT_EQ(ToHex(out), ToHex(bytes));
}

// ================================================================== descriptors: writing

TEST(SyntaxWriter, ExpGolombCodes) {
  ts::Golomb g;
  g.ue = {0, 1, 2, 3, 7};
  g.se = {0, 1, -1, 2, -2};
  Bytes out;
  ASSERT_TRUE(Write(g, out, 5).ok());
  EXPECT_EQ(ToHex(out), kGolombHex);
}

TEST(SyntaxWriter, BitsMsbFirst) {
  ts::BitFields b;
  b.a = 5;
  b.b = 677;
  b.c = 3;
  b.e = 6;
  b.f = -3;
  b.wide = 0x987654321u;
  Bytes out;
  ASSERT_TRUE(Write(b, out).ok());
  EXPECT_EQ(ToHex(out), kBitFieldsHex);
}

TEST(SyntaxWriter, ByteAlignedTypes) {
  ts::Words w;
  w.u8v = 0xFE;
  w.i8v = -2;
  w.u16l = 0x1234;
  w.u16b = 0x1234;
  w.u16d = 0xABCD;
  w.i16l = -2;
  w.i16b = -32768;
  w.u32l = 0x12345678u;
  w.u32b = 0xDEADBEEFu;
  w.i32l = -1;
  w.i32b = -2147483647;
  w.f32l = 1.5f;
  w.f32b = -0.1f;
  w.f64l = 0.1;
  w.f64b = -2.5;
  Bytes out;
  ASSERT_TRUE(Write(w, out).ok());
  EXPECT_EQ(ToHex(out), ToHex(FromHex(kWordsHex)));
}

TEST(SyntaxWriter, RecordAndBoxFromFields) {
  ts::Record r = KnownRecord();
  Bytes out;
  Status st = Write(r, out, 9);
  ASSERT_TRUE(st.ok()) << st.message();
  EXPECT_EQ(ToHex(out), ToHex(FromHex(kRecordHex)));

  ts::Box b = KnownBox();
  out.clear();
  st = Write(b, out);
  ASSERT_TRUE(st.ok()) << st.message();
  EXPECT_EQ(ToHex(out), ToHex(FromHex(BoxHex())));
}

TEST(SyntaxWriter, AppendsAfterExistingBytes) {
  // The writer continues an existing vector; the extent counts from the struct's own start.
  Bytes out = {0x01, 0x02, 0x03};
  ts::Box b = KnownBox();
  rt::SyntaxWriter w(out);
  Status st = ts::visit(w, b);
  ASSERT_TRUE(st.ok()) << st.message();
  EXPECT_EQ(ToHex(out), "01 02 03 " + ToHex(FromHex(BoxHex())));
}

// Reads `bytes` as a T, writes it back: the same bytes; the sizer counts `bits`.
template <class T, class... P>
void ExpectRoundTrip(const char* what, const Bytes& bytes, size_t bits, P... params) {
  SCOPED_TRACE(what);
  T s;
  Status st = Read(bytes, s, params...);
  ASSERT_TRUE(st.ok()) << st.message();
  Bytes out;
  st = Write(s, out, params...);
  ASSERT_TRUE(st.ok()) << st.message();
  EXPECT_EQ(ToHex(out), ToHex(bytes));
  EXPECT_EQ(SizeInBits(s, params...), bits);
}

TEST(SyntaxWriter, ReadWriteRoundTrip) {
  ExpectRoundTrip<ts::Golomb>("Golomb", FromHex(kGolombHex), 36, 5);
  ExpectRoundTrip<ts::BitFields>("BitFields", FromHex(kBitFieldsHex), 62);
  ExpectRoundTrip<ts::Words>("Words", FromHex(kWordsHex), 52 * 8);
  ExpectRoundTrip<ts::Record>("Record", FromHex(kRecordHex), 26 * 8, 9);
  ExpectRoundTrip<ts::Box>("Box", FromHex(BoxHex()), 54 * 8);
  ExpectRoundTrip<ts::Samples>("Samples", FromHex(kSamplesHex), 23 * 8);
  ts::Samples s;
  ASSERT_TRUE(Read(FromHex(kSamplesHex), s).ok());
  EXPECT_EQ(s.samples, (std::vector<float>{1.0f, -2.0f}));
  ASSERT_EQ(s.chunk.size(), 2u);
  EXPECT_EQ(s.chunk[0].bytes, (Bytes{0x7E}));
  EXPECT_TRUE(s.chunk[1].bytes.empty());
  EXPECT_EQ(s.opt.size(), 3u);
}

// ================================================================== sizer

TEST(SyntaxSizer, CountsExactBits) {
  ts::Golomb g;
  g.ue = {0, 1, 2, 3, 7};    // 1 + 3 + 3 + 5 + 7
  g.se = {0, 1, -1, 2, -2};  // 1 + 3 + 3 + 5 + 5
  EXPECT_EQ(SizeInBits(g, 5), 36u);
  g.ue = {4294967294u};  // 63
  g.se = {-2147483647};  // 63
  EXPECT_EQ(SizeInBits(g, 1), 126u);

  ts::BitFields b;
  b.e = 6;   // 5
  b.f = -3;  // 5
  EXPECT_EQ(SizeInBits(b), 3u + 10 + 3 + 5 + 5 + 36);
  b.e = 0;  // 1
  b.f = 0;  // 1
  EXPECT_EQ(SizeInBits(b), 54u);

  ts::Words w;
  EXPECT_EQ(SizeInBits(w), 416u);
  ts::Record r = KnownRecord();
  EXPECT_EQ(SizeInBits(r, 9), 26u * 8);
  ts::Box box = KnownBox();
  EXPECT_EQ(SizeInBits(box), 54u * 8);
  rt::SyntaxSizer sizer;
  ASSERT_TRUE(ts::visit(sizer, box).ok());
  EXPECT_EQ(sizer.bytes(), 54u);
}

TEST(SyntaxSizer, FixSizesFillsPayloadSizesAndTheExtent) {
  ts::Box b = KnownBox();
  b.boxSize = 0;
  b.rec.dataSize = 0;
  b.trailerSize = 0;
  {
    // Without fixing, the writer refuses the sizes as they are.
    rt::SyntaxSizer plain;
    ASSERT_TRUE(ts::visit(plain, b).ok());
    EXPECT_EQ(b.boxSize, 0u);
    EXPECT_EQ(b.rec.dataSize, 0);
    Bytes out;
    Status st = Write(b, out);
    EXPECT_EQ(st.message(), "rec.data at byte 48: holds 3 bytes, but its size element says 0");
    EXPECT_TRUE(out.empty());
  }
  rt::SyntaxSizer sizer(/*fix_sizes=*/true);
  ASSERT_TRUE(ts::visit(sizer, b).ok());
  EXPECT_EQ(sizer.bytes(), 54u);
  EXPECT_EQ(b.boxSize, 54u);
  EXPECT_EQ(b.rec.dataSize, 3);
  EXPECT_EQ(b.trailerSize, 2);
  Bytes out;
  Status st = Write(b, out);
  ASSERT_TRUE(st.ok()) << st.message();
  EXPECT_EQ(ToHex(out), ToHex(FromHex(BoxHex())));

  // A bigger payload: every size follows it.
  b.trailer.assign(10, 0x77);
  ASSERT_TRUE(ts::visit(sizer, b).ok());
  EXPECT_EQ(b.trailerSize, 10);
  EXPECT_EQ(b.boxSize, 62u);
  out.clear();
  ASSERT_TRUE(Write(b, out).ok());
  EXPECT_EQ(out.size(), 62u);
}

TEST(SyntaxSizer, ElementCountMustMatch) {
  ts::Box b = KnownBox();
  b.outer.item.pop_back();  // n says 3
  rt::SyntaxSizer sizer;
  Status st = ts::visit(sizer, b);
  EXPECT_FALSE(st.ok());
  EXPECT_THAT(st.message(), StartsWith("outer.item at byte 10: "));
}

// ================================================================== trace

TEST(SyntaxTrace, NamesValuesAndComments) {
  ts::Box b;
  RecordingSink sink;
  Status st = ReadFrom(FromHex(BoxHex()), b, nullptr, &sink);
  ASSERT_TRUE(st.ok()) << st.message();
  const std::vector<std::string> expected = {
      "0 tag = 0x424F5821",
      "4 boxSize = 54",
      "8 version = 1",
      "8 level = 9",
      "9 outer.n = 3",
      "-- item 0 of 3",
      "10 outer.item[0].x = 0",
      "11 outer.item[0].y = 5",
      "-- item 1 of 3",
      "13 outer.item[1].x = 1",
      "14 outer.item[1].y = -1",
      "-- item 2 of 3",
      "16 outer.item[2].x = 7",
      "17 outer.item[2].y = -100",
      "19 outer.tail[3].x = 3",
      "20 outer.tail[3].y = 100",
      "22 outer.x = 9",
      "23 outer.y = 0",
      "25 rec.magic = 0xF00D",
      "27 rec.flags = 0x034A # kind=2 lvl=9 extra=1 list=1",
      "29 rec.extra = 51",
      "30 rec.count = 4",
      "31 rec.used = 2",
      "32 rec.list = 1 -1 300 -300",
      "40 rec.triple = 1 999 1000",
      "46 rec.dataSize = 3",
      "51 trailerSize = 2",
  };
  EXPECT_EQ(sink.lines, expected);
}

TEST(SyntaxTrace, ByteAlignedFormats) {
  ts::Words w;
  RecordingSink sink;
  ASSERT_TRUE(ReadFrom(FromHex(kWordsHex), w, nullptr, &sink).ok());
  const std::vector<std::string> expected = {
      "0 u8v = 0xFE",
      "1 i8v = -2",
      "2 u16l = 0x1234",
      "4 u16b = 0x1234",
      "6 u16d = 43981",
      "8 i16l = -2",
      "10 i16b = -32768",
      "12 u32l = 0x12345678",
      "16 u32b = 3735928559",
      "20 i32l = -1",
      "24 i32b = -2147483647",
      "28 f32l = 1.5",
      "32 f32b = -0.100000001",         // %.9g
      "36 f64l = 0.10000000000000001",  // %.17g
      "44 f64b = -2.5",
  };
  EXPECT_EQ(sink.lines, expected);
}

TEST(SyntaxTrace, BitLevelOffsetsAndArrays) {
  {
    ts::BitFields b;
    RecordingSink sink;
    ASSERT_TRUE(ReadFrom(FromHex(kBitFieldsHex), b, nullptr, &sink).ok());
    // a at bit 0, b 3, c 13, e 16, f 21, wide 26: the byte holding each first bit.
    const std::vector<std::string> expected = {
        "0 a = 5", "0 b = 677", "1 c = 3", "2 e = 6", "2 f = -3", "3 wide = 0x987654321",
    };
    EXPECT_EQ(sink.lines, expected);
  }
  {
    ts::Golomb g;
    RecordingSink sink;
    ASSERT_TRUE(ReadFrom(FromHex(kGolombHex), g, nullptr, &sink, 5).ok());
    const std::vector<std::string> expected = {"0 ue = 0 1 2 3 7", "2 se = 0 1 -1 2 -2"};
    EXPECT_EQ(sink.lines, expected);
  }
  {
    ts::Samples s;
    RecordingSink sink;
    ASSERT_TRUE(ReadFrom(FromHex(kSamplesHex), s, nullptr, &sink).ok());
    const std::vector<std::string> expected = {
        "0 numSamples = 2",    "4 samples = 1 -2",    "12 numChunks = 2",
        "16 chunk[0].len = 1", "18 chunk[1].len = 0", "19 numOpts = 3",
    };
    EXPECT_EQ(sink.lines, expected);
  }
}

// ================================================================== ranges and rules

Status ReadBitFields(const Bytes& b) {
  ts::BitFields s;
  return Read(b, s);
}
Status ReadRecord(const Bytes& b) {
  ts::Record s;
  return Read(b, s, 9);
}
Status ReadBox(const Bytes& b) {
  ts::Box s;
  return Read(b, s);
}

TEST(SyntaxRange, ReaderNamesElementPositionValueAndRange) {
  struct Case {
    const char* what;
    Status (*read)(const Bytes&);
    Bytes bytes;
    const char* message;
  };
  const Bytes rec = FromHex(kRecordHex);
  const Bytes box = FromHex(BoxHex());
  const std::vector<Case> cases = {
      // u(3) c = 6: 101 1010100101 110 -> B5 2E; c starts at bit 13.
      {"u(n)", ReadBitFields, FromHex("B5 2E 39 E6 1D 95 0C 84"),
       "c at byte 1 bit 5: 6 is out of range [0, 5]"},
      // ue(v) e = 7 (0001000) at bit 16: 00010000 ...
      {"ue(v)", ReadBitFields, FromHex("B5 2B 10 00 00 00 00 00"),
       "e at byte 2: 7 is out of range [0, 6]"},
      // se(v) f = 4 (code 7, 0001000) after e = 6 (00111): 00111000 1000...
      {"se(v) high", ReadBitFields, FromHex("B5 2B 38 80 00 00 00 00"),
       "f at byte 2 bit 5: 4 is out of range [-3, 3]"},
      // se(v) f = -4 (code 8, 0001001): 00111000 1001...
      {"se(v) low", ReadBitFields, FromHex("B5 2B 38 90 00 00 00 00"),
       "f at byte 2 bit 5: -4 is out of range [-3, 3]"},
      {"min and max", ReadRecord, Patched(rec, 5, {9}),
       "count at byte 5: 9 is out of range [1, 8]"},
      {"min", ReadRecord, Patched(rec, 5, {0}), "count at byte 5: 0 is out of range [1, 8]"},
      {"expression max", ReadRecord, Patched(rec, 6, {5}),
       "used at byte 6: 5 is out of range [0, 4 (count)]"},
      // triple[2] = 1001 (03 E9): the array is named at its first byte.
      {"array element", ReadRecord, Patched(rec, 19, {0x03, 0xE9}),
       "triple at byte 15: 1001 is out of range [0, 1000]"},
      // outer.item[2].y = 101 (00 65)
      {"nested", ReadBox, Patched(box, 17, {0x00, 0x65}),
       "outer.item[2].y at byte 17: 101 is out of range [-100, 100]"},
      // rec.flags low byte 0x4E: kind 6
      {"packed", ReadBox, Patched(box, 27, {0x4E}),
       "rec.flags.kind at byte 27: 6 is out of range [0, 5]"},
      // rec.flags high byte 0x07: bit 10, spare = 1
      {"packed zero", ReadBox, Patched(box, 28, {0x07}),
       "rec.flags.spare at byte 27: 1 is out of range [0, 0]"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.what);
    Status st = c.read(c.bytes);
    EXPECT_EQ(st.code(), StatusCode::kInvalidStream);
    EXPECT_EQ(st.message(), c.message);
  }
}

TEST(SyntaxRange, WriterRejectsBeforeWriting) {
  {
    ts::BitFields b;
    b.c = 6;
    Bytes out = {0xEE};
    Status st = Write(b, out);
    EXPECT_EQ(st.message(), "c at byte 1 bit 5: 6 is out of range [0, 5]");
    EXPECT_EQ(out, (Bytes{0xEE}));
  }
  {
    ts::BitFields b;
    b.f = -4;
    Bytes out;
    EXPECT_EQ(Write(b, out).message(), "f at byte 2 bit 1: -4 is out of range [-3, 3]");
    EXPECT_TRUE(out.empty());
  }
  {
    ts::Record r = KnownRecord();
    r.used = 5;
    r.list.resize(10);
    Bytes out = {0xEE};
    EXPECT_EQ(Write(r, out, 9).message(), "used at byte 6: 5 is out of range [0, 4 (count)]");
    EXPECT_EQ(out, (Bytes{0xEE}));
  }
  {
    ts::Record r = KnownRecord();
    r.kind = 6;
    Bytes out;
    EXPECT_EQ(Write(r, out, 9).message(), "flags.kind at byte 2: 6 is out of range [0, 5]");
    EXPECT_TRUE(out.empty());
  }
  {
    ts::Box b = KnownBox();
    b.outer.item[1].y = -101;
    Bytes out;
    EXPECT_EQ(Write(b, out).message(),
              "outer.item[1].y at byte 14: -101 is out of range [-100, 100]");
    EXPECT_TRUE(out.empty());
  }
  {
    // The first element is wrong: nothing reaches the vector even without a temporary.
    ts::BitFields b;
    b.a = 8;  // u(3)
    Bytes out = {0xEE};
    rt::SyntaxWriter w(out);
    Status st = ts::visit(w, b);
    EXPECT_EQ(st.code(), StatusCode::kInvalidArgument);
    EXPECT_EQ(st.message(), "a at byte 1: 8 does not fit in 3 bits");
    EXPECT_EQ(out, (Bytes{0xEE}));
  }
}

TEST(SyntaxRange, WriterRejectsValuesTooWideForTheirBits) {
  {
    ts::BitFields b;
    b.b = 1024;  // u(10)
    Bytes out;
    Status st = Write(b, out);
    EXPECT_EQ(st.code(), StatusCode::kInvalidArgument);
    EXPECT_EQ(st.message(), "b at byte 0 bit 3: 1024 does not fit in 10 bits");
  }
  {
    ts::BitFields b;
    b.wide = uint64_t{1} << 36;  // u(36)
    Bytes out;
    EXPECT_THAT(Write(b, out).message(), StartsWith("wide at byte 2 bit 2: "));
  }
  {
    ts::Record r = KnownRecord();
    r.level = 32;  // 5 bits
    Bytes out;
    Status st = Write(r, out, 40);
    EXPECT_EQ(st.code(), StatusCode::kInvalidArgument);
    EXPECT_EQ(st.message(), "flags.level at byte 2: 32 does not fit in 5 bits");
  }
  {
    ts::Golomb g;
    g.ue = {4294967295u};  // needs 32 leading zeros
    g.se = {0};
    Bytes out;
    Status st = Write(g, out, 1);
    EXPECT_EQ(st.code(), StatusCode::kInvalidArgument);
    EXPECT_THAT(st.message(), StartsWith("ue at byte 0: "));
    g.ue = {0};
    g.se = {std::numeric_limits<int32_t>::min()};  // code 2^32
    st = Write(g, out, 1);
    EXPECT_EQ(st.code(), StatusCode::kInvalidArgument);
    EXPECT_THAT(st.message(), StartsWith("se at byte 0 bit 1: "));
    EXPECT_TRUE(out.empty());
  }
}

TEST(SyntaxRange, FixedValueMismatch) {
  {
    Bytes bytes = FromHex(kRecordHex);
    bytes[1] = 0x0E;
    ts::Record r;
    Status st = Read(bytes, r, 9);
    EXPECT_EQ(st.code(), StatusCode::kInvalidStream);
    EXPECT_EQ(st.message(), "magic at byte 0: 0xF00E is not 0xF00D");
  }
  {
    Bytes bytes = FromHex(BoxHex());
    bytes[3] = 0x22;
    ts::Box b;
    EXPECT_EQ(Read(bytes, b).message(), "tag at byte 0: 0x424F5822 is not 0x424F5821");
  }
  {
    ts::Record r = KnownRecord();
    r.magic = 0x1234;
    Bytes out;
    EXPECT_EQ(Write(r, out, 9).message(), "magic at byte 0: 0x1234 is not 0xF00D");
    EXPECT_TRUE(out.empty());
  }
}

TEST(SyntaxRange, CheckRulesNameTheirValues) {
  {
    // level 9 with maxLevel 8.
    ts::Record r;
    Status st = Read(FromHex(kRecordHex), r, 8);
    EXPECT_EQ(st.code(), StatusCode::kInvalidStream);
    EXPECT_THAT(st.message(), StartsWith("flags at byte 2: "));
    EXPECT_THAT(st.message(), HasSubstr("level must not exceed the caller's maxLevel"));
    EXPECT_THAT(st.message(), HasSubstr("level=9"));
    EXPECT_THAT(st.message(), HasSubstr("maxLevel=8"));
    EXPECT_THAT(st.message(), HasSubstr("Record.1"));  // the default id
    ts::Record w = KnownRecord();
    Bytes out;
    EXPECT_EQ(Write(w, out, 8).message(), st.message());
    EXPECT_TRUE(out.empty());
    EXPECT_TRUE(Write(w, out, 9).ok());
  }
  {
    // outer.item[2].x = 1 < its position 2; the rule names element x and has id ITEM-X.
    Bytes bytes = FromHex(BoxHex());
    bytes[16] = 1;
    ts::Box b;
    Status st = Read(bytes, b);
    EXPECT_EQ(st.code(), StatusCode::kInvalidStream);
    EXPECT_THAT(st.message(), StartsWith("outer.item[2].x at byte 17: "));
    EXPECT_THAT(st.message(), HasSubstr("an item's x must be at least its position"));
    EXPECT_THAT(st.message(), HasSubstr("x=1"));
    EXPECT_THAT(st.message(), HasSubstr("pos=2"));
    EXPECT_THAT(st.message(), HasSubstr("ITEM-X"));
    ts::Box w = KnownBox();
    w.outer.item[2].x = 1;
    Bytes out;
    EXPECT_EQ(Write(w, out).message(), st.message());
    // The sizer leaves rules to the writer, and still counts the whole struct.
    EXPECT_EQ(SizeInBits(w), 54u * 8);
  }
}

// ================================================================== counts and truncation

TEST(SyntaxLimits, CountTooLargeForTheBytesIsRejectedWithoutAllocating) {
  struct Case {
    const char* what;
    const char* hex;
    StatusCode code;
    const char* prefix;
  };
  const std::vector<Case> cases = {
      // numSamples 0xFFFFFFFF f32 values, 8 bytes present.
      {"array", "FF FF FF FF 00 00 80 3F 00 00 00 C0", StatusCode::kTruncated,
       "samples at byte 4: 4294967295 elements"},
      // numChunks 0xFFFFFFFF chunks of at least 1 byte, 3 bytes present.
      {"members", "00 00 00 00 FF FF FF FF 01 7E 00", StatusCode::kTruncated,
       "chunk at byte 8: 4294967295 elements"},
      // numOpts 0xFFFFFFFF Opt that take no bits at all.
      {"empty members", "00 00 00 00 00 00 00 00 FF FF FF FF", StatusCode::kInvalidStream,
       "opt at byte 12: 4294967295 elements"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.what);
    const Bytes bytes = FromHex(c.hex);
    ts::Samples s;
    g_largest_allocation = 0;
    Status st = Read(bytes, s);
    const size_t largest = g_largest_allocation;
    EXPECT_EQ(st.code(), c.code);
    EXPECT_THAT(st.message(), StartsWith(c.prefix));
    EXPECT_LT(largest, size_t{1} << 16);
  }
}

TEST(SyntaxLimits, CountInsideAnExtentIsBoundedByIt) {
  // outer.n = 16 items of 3 bytes: 48 bytes, but the box ends 44 bytes after them.
  Bytes bytes = FromHex(BoxHex());
  bytes[9] = 16;
  bytes.resize(200, 0);
  ts::Box b;
  Status st = Read(bytes, b);
  EXPECT_EQ(st.code(), StatusCode::kInvalidStream);
  EXPECT_THAT(st.message(), StartsWith("outer.item at byte 10: 16 elements"));
}

TEST(SyntaxLimits, NegativeCountIsRejected) {
  ts::Golomb g;
  Status st = Read(FromHex(kGolombHex), g, -1);
  EXPECT_FALSE(st.ok());
  EXPECT_THAT(st.message(), StartsWith("ue at byte 0: "));
  EXPECT_THAT(st.message(), HasSubstr("-1"));
}

TEST(SyntaxLimits, WriterRequiresTheCountTheSyntaxGives) {
  {
    ts::Record r = KnownRecord();
    r.list.pop_back();  // used * 2 = 4
    Bytes out;
    Status st = Write(r, out, 9);
    EXPECT_EQ(st.code(), StatusCode::kInvalidArgument);
    EXPECT_THAT(st.message(), StartsWith("list at byte 7: "));
  }
  {
    ts::Box b = KnownBox();
    b.outer.item.push_back(MakeItem(9, 9));  // n = 3
    Bytes out;
    Status st = Write(b, out);
    EXPECT_EQ(st.code(), StatusCode::kInvalidArgument);
    EXPECT_THAT(st.message(), StartsWith("outer.item at byte 10: "));
  }
}

TEST(SyntaxLimits, PayloadSizeBeyondAnyBufferIsRejected) {
  // size = 0x2000000000000001 (u64le): 8 * size wraps around 64 bits.
  for (const char* hex : {"01 00 00 00 00 00 00 20 AA", "00 00 00 00 00 00 00 80 AA",
                          "FF FF FF FF FF FF FF 7F AA", "02 00 00 00 00 00 00 00 AA"}) {
    SCOPED_TRACE(hex);
    ts::BigPayload p;
    Status st = Read(FromHex(hex), p);
    EXPECT_FALSE(st.ok());
    EXPECT_THAT(st.message(), StartsWith("data at byte 8: "));
    EXPECT_TRUE(p.data.empty());
  }
  ts::BigPayload p;
  ASSERT_TRUE(Read(FromHex("01 00 00 00 00 00 00 00 AA"), p).ok());
  EXPECT_EQ(p.data, (Bytes{0xAA}));
}

// Every proper prefix of `bytes` read as a T: a truncation error, never a crash.
template <class T, class... P>
void ExpectEveryTruncationFails(const char* what, const Bytes& bytes, P... params) {
  for (size_t n = 0; n < bytes.size(); ++n) {
    SCOPED_TRACE(std::string(what) + " cut to " + std::to_string(n) + " bytes");
    // A copy of exactly n bytes, so that a read past the end is visible to sanitizers.
    const Bytes cut(bytes.begin(), bytes.begin() + static_cast<ptrdiff_t>(n));
    T s;
    Status st = Read(cut, s, params...);
    EXPECT_EQ(st.code(), StatusCode::kTruncated) << st.message();
  }
}

TEST(SyntaxLimits, EveryTruncationIsAnError) {
  ExpectEveryTruncationFails<ts::Golomb>("Golomb", FromHex(kGolombHex), 5);
  ExpectEveryTruncationFails<ts::BitFields>("BitFields", FromHex(kBitFieldsHex));
  ExpectEveryTruncationFails<ts::Words>("Words", FromHex(kWordsHex));
  ExpectEveryTruncationFails<ts::Record>("Record", FromHex(kRecordHex), 9);
  ExpectEveryTruncationFails<ts::Box>("Box", FromHex(BoxHex()));
  ExpectEveryTruncationFails<ts::Samples>("Samples", FromHex(kSamplesHex));
}

TEST(SyntaxLimits, ReaderEnforcesTheExtent) {
  struct Case {
    const char* what;
    uint8_t size;
    size_t total;  // bytes of data given
    StatusCode code;
    const char* message;
  };
  const std::vector<Case> cases = {
      {"too small for the content", 53, 54, StatusCode::kInvalidStream,
       "trailer at byte 52: needs 2 bytes, but only 1 bytes are left before byte 53, the end "
       "that boxSize declares"},
      {"content ends early", 56, 56, StatusCode::kInvalidStream,
       "boxSize at byte 0: declares 56 bytes, but its elements end at byte 54, leaving 2 bytes "
       "unparsed before byte 56"},
      {"past the data", 100, 54, StatusCode::kTruncated,
       "boxSize at byte 4: 100 bytes from byte 0 run past byte 54, the end of the stream"},
      {"before its own end", 5, 54, StatusCode::kInvalidStream,
       "boxSize at byte 4: 5 bytes end before this element does"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.what);
    Bytes bytes = FromHex(BoxHex());
    bytes[4] = c.size;
    bytes.resize(c.total, 0);
    ts::Box b;
    Status st = Read(bytes, b);
    EXPECT_EQ(st.code(), c.code);
    EXPECT_EQ(st.message(), c.message);
  }
}

TEST(SyntaxLimits, WriterEnforcesTheExtent) {
  for (uint32_t size : {53u, 55u, 0u}) {
    SCOPED_TRACE(size);
    ts::Box b = KnownBox();
    b.boxSize = size;
    Bytes out = {0xEE};
    Status st = Write(b, out);
    EXPECT_EQ(st.code(), StatusCode::kInvalidArgument);
    EXPECT_EQ(st.message(),
              "boxSize at byte 0: says " + std::to_string(size) + " bytes, but 54 were written");
    EXPECT_EQ(out, (Bytes{0xEE}));
  }
}

// Byte-aligned types and payloads need a byte boundary; a table may put them after bit
// fields, and then the stream (reading) or the caller (writing) is at fault.
TEST(SyntaxLimits, ByteAlignedElementsMustStartOnAByte) {
  const struct {
    int which;
    const char* read_error;
    const char* write_error;
  } cases[] = {
      {0, "word at byte 0 bit 1: a byte-aligned element is not aligned",
       "word at byte 0 bit 1: a byte-aligned element is not aligned"},
      {1, "data at byte 0 bit 7: payload is not byte-aligned",
       "data at byte 0 bit 7: payload is not byte-aligned"},
      {2, "coded at byte 0 bit 1: payload is not byte-aligned",
       "coded at byte 0 bit 1: payload is not byte-aligned"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.which);
    ts::Unaligned u;
    const Status read = Read(Bytes{0x80, 0x12, 0x34}, u, c.which);
    EXPECT_EQ(read.code(), StatusCode::kInvalidStream);
    EXPECT_EQ(read.message(), c.read_error);
    ts::Unaligned w;
    w.size = 0;
    Bytes out;
    const Status write = Write(w, out, c.which);
    EXPECT_EQ(write.code(), StatusCode::kInvalidArgument);
    EXPECT_EQ(write.message(), c.write_error);
    EXPECT_TRUE(out.empty());
  }
}

// A CABAC stream without a length is as long as its decoder says: without a decoder the reader
// cannot go on, and a length beyond the bytes left is the stream's fault.
TEST(SyntaxLimits, UnsizedPayloadIsMeasuredByItsDecoder) {
  const Bytes bytes = {0x05, 0xA1, 0xA2, 0xA3};
  ts::Coded c;
  Status st = Read(bytes, c);
  EXPECT_EQ(st.code(), StatusCode::kUnsupported);
  EXPECT_EQ(st.message(),
            "coded at byte 1: this CABAC stream carries no length and no decoder was given to "
            "measure it");
  for (size_t length : {size_t{2}, size_t{4}}) {
    SCOPED_TRACE(length);
    rt::SyntaxReader r(bytes.data(), bytes.size());
    std::vector<int64_t> seen;
    r.set_measurer([&](const std::string& path, const rt::PayloadDesc&, const uint8_t* data,
                       size_t avail, const int64_t* args, size_t nargs) -> famc::StatusOr<size_t> {
      EXPECT_EQ(path, "coded");
      EXPECT_EQ(data[0], 0xA1);
      EXPECT_EQ(avail, 3u);
      seen.assign(args, args + nargs);
      return length;
    });
    ts::Coded m;
    st = ts::visit(r, m);
    EXPECT_EQ(seen, (std::vector<int64_t>{5, 7}));
    if (length == 2) {
      ASSERT_TRUE(st.ok()) << st.message();
      EXPECT_EQ(m.coded, (Bytes{0xA1, 0xA2}));
    } else {
      EXPECT_EQ(st.code(), StatusCode::kInvalidStream);
      EXPECT_EQ(st.message(), "coded at byte 1: the decoded stream needs 4 bytes, 3 are left");
    }
  }
}

TEST(SyntaxLimits, AnExtentEndsOnAByteAndInsideTheOneAroundIt) {
  ts::OddExtent odd;
  odd.size = 1;
  Bytes out;
  Status st = Write(odd, out);
  EXPECT_EQ(st.code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(st.message(), "size at byte 0: the struct it measures does not end on a byte boundary");
  // outerSize declares 3 bytes; the inner struct claims 5 from byte 1.
  ts::Nested n;
  st = Read(Bytes{0x03, 0x05, 0x07, 0x00, 0x00, 0x00}, n);
  EXPECT_EQ(st.code(), StatusCode::kInvalidStream);
  EXPECT_EQ(st.message(),
            "inner.innerSize at byte 1: 5 bytes from byte 1 run past byte 3, the end that "
            "outerSize declares");
  st = Read(Bytes{0x03, 0x02, 0x07}, n);
  ASSERT_TRUE(st.ok()) << st.message();
  EXPECT_EQ(n.inner.value, 7);
}

// ================================================================== the FAMC table

// A minimal segment: nothing animated, transform 0, numberOfFrames 2, timeFrame 40.
//   startCode F0 01 00 00, animationSegmentSize 19, staticMeshDecodingType 0, mask 0x00,
//   maskPred 0, numberOfFrames 02 00 00 00, timeFrame 28 00 00 00.
const char kSegmentHex[] = "F0 01 00 00 13 00 00 00 00 00 00 02 00 00 00 28 00 00 00";

TEST(SyntaxFamcTable, MinimalSegment) {
  const Bytes bytes = FromHex(kSegmentHex);
  RecordingSink sink;
  auto stream = famc::read_stream(bytes.data(), bytes.size(), &sink);
  ASSERT_TRUE(stream.ok()) << stream.status().message();
  ASSERT_EQ(stream->segments.size(), 1u);
  const famc::AnimationSegment& seg = stream->segments[0];
  EXPECT_EQ(seg.animationSegmentSize, 19u);
  EXPECT_EQ(seg.numberOfFrames, 2u);
  EXPECT_EQ(seg.timeFrame, (std::vector<uint32_t>{40}));
  ASSERT_EQ(sink.lines.size(), 10u);  // the segment mark, 7 elements, end of segment and stream
  EXPECT_EQ(sink.lines[0], "-- ---- animation segment 0 ----");
  const std::vector<std::string> lines(sink.lines.begin() + 1, sink.lines.begin() + 8);
  const std::vector<std::string> expected = {
      "0 startCode = 0x000001F0",
      "4 animationSegmentSize = 19",
      "8 staticMeshDecodingType = 0",
      "9 mask = 0x00 # coord=0 normal=0 color=0 other=0 transformType=0 interpolation=0",
      "10 maskPred = 0",
      "11 numberOfFrames = 2",
      "15 timeFrame = 40",
  };
  EXPECT_EQ(lines, expected);

  Bytes out;
  ASSERT_TRUE(famc::write_stream(*stream, out).ok());
  EXPECT_EQ(ToHex(out), ToHex(bytes));
}

TEST(SyntaxFamcTable, SegmentSizeOutOfRange) {
  Bytes bytes = FromHex(kSegmentHex);
  bytes[4] = 3;
  auto stream = famc::read_stream(bytes.data(), bytes.size());
  ASSERT_FALSE(stream.ok());
  EXPECT_EQ(stream.status().code(), StatusCode::kInvalidStream);
  EXPECT_EQ(stream.status().message(),
            "animationSegmentSize at byte 4: 3 is out of range [8, 4294967295]");
}

TEST(SyntaxFamcTable, WriterRejectsTransformType5) {
  const Bytes bytes = FromHex(kSegmentHex);
  auto stream = famc::read_stream(bytes.data(), bytes.size());
  ASSERT_TRUE(stream.ok());
  famc::AnimationSegment seg = stream->segments[0];
  seg.transformType = 5;
  Bytes out = {0x11, 0x22};
  Status st = famc::write_segment(seg, famc::StreamState{}, out);
  EXPECT_FALSE(st.ok());
  EXPECT_THAT(st.message(), HasSubstr("mask.transformType"));
  EXPECT_EQ(st.message(), "mask.transformType at byte 9: 5 is out of range [0, 4]");
  EXPECT_EQ(out, (Bytes{0x11, 0x22}));
}

TEST(SyntaxFamcTable, FinalizeSizesThenWrite) {
  famc::AnimationSegment seg;
  seg.numberOfFrames = 2;
  seg.timeFrame = {40};
  ASSERT_TRUE(famc::finalize_sizes(seg, famc::StreamState{}).ok());
  EXPECT_EQ(seg.animationSegmentSize, 19u);
  Bytes out;
  ASSERT_TRUE(famc::write_segment(seg, famc::StreamState{}, out).ok());
  EXPECT_EQ(ToHex(out), kSegmentHex);
}

TEST(SyntaxFamcTable, ReuseOfAnUndefinedDecompositionIsRejected) {
  // mask 0x20: transformType 2 (LD), nothing animated; LD.mask 0x00 at byte 19.
  const Bytes bytes = FromHex("F0 01 00 00 14 00 00 00 00 20 00 02 00 00 00 28 00 00 00 00");
  auto stream = famc::read_stream(bytes.data(), bytes.size());
  ASSERT_FALSE(stream.ok());
  EXPECT_EQ(stream.status().code(), StatusCode::kInvalidStream);
  EXPECT_THAT(stream.status().message(), StartsWith("LD.mask at byte 19: "));
  EXPECT_THAT(stream.status().message(),
              HasSubstr("the segment reuses the previous layered decomposition"));
  EXPECT_THAT(stream.status().message(), HasSubstr("newLayeredDecompositionNeeded=0"));
  EXPECT_THAT(stream.status().message(), HasSubstr("inheritedDecomposedLayers=0"));
}

TEST(SyntaxFamcTable, EveryTruncationIsAnError) {
  const Bytes bytes = FromHex(kSegmentHex);
  for (size_t n = 0; n < bytes.size(); ++n) {
    SCOPED_TRACE(n);
    const Bytes cut(bytes.begin(), bytes.begin() + static_cast<ptrdiff_t>(n));
    auto stream = famc::read_stream(cut.data(), cut.size());
    EXPECT_FALSE(stream.ok());
    EXPECT_EQ(stream.status().code(), StatusCode::kTruncated);
  }
}

}  // namespace

namespace {

namespace rt = ::famc::syntax_rt;
namespace ts = ::famc::testsyntax;

// The coverage points of a read Box, as SyntaxCoverage names them, kept when the generator
// lists them.
std::set<std::string> BoxPoints(const ts::Box& b) {
  std::set<std::string> listed, reached;
  for (size_t i = 0; i < ts::kSyntaxCoveragePointCount; ++i)
    listed.insert(ts::kSyntaxCoveragePoints[i].id);
  rt::SyntaxCoverage v(
      [&](const std::string& p) {
        if (listed.count(p)) reached.insert(p);
      },
      ts::kCoverageRoot_Box);
  EXPECT_TRUE(ts::visit(v, const_cast<ts::Box&>(b)).ok());
  return reached;
}

TEST(SyntaxCoverage, NamesThePointsAReadStructReaches) {
  ts::Box b;
  ASSERT_TRUE(Read(FromHex(BoxHex()), b).ok());
  const std::set<std::string> p = BoxPoints(b);
  // Several roots without a path: each is named after itself.
  EXPECT_STREQ(ts::kCoverageRoot_Box, "Box");
  for (const char* id : {"Box.version.between",       // u(4) max 2, read 1
                         "Box.rec.present",           // cond version >= 1
                         "Box.outer.n.between",       // max 16, read 3
                         "Box.outer.item.nonempty",   // count n
                         "Box.outer.item.y=min",      // -100
                         "Box.outer.item.y.between",  // 5, -1
                         "Box.outer.last.y=max",      // 100
                         "Box.rec.kind.between",      // bits max 5, read 2
                         "Box.rec.hasExtra=1",        // a 1-bit field: enumerated
                         "Box.rec.extra.present",     // cond hasExtra
                         "Box.rec.spare=max",         // max 0
                         "Box.rec.count.between",     // [1, 8], read 4
                         "Box.rec.used.between",      // max count (an expression): 2 of 4
                         "Box.rec.list.present", "Box.rec.list.nonempty"})
    EXPECT_TRUE(p.count(id)) << id;
  for (const char* id : {"Box.rec.absent", "Box.rec.hasExtra=0", "Box.rec.count=min",
                         "Box.outer.item.empty", "Box.rec.used=max"})
    EXPECT_FALSE(p.count(id)) << id;
  // The other way round.
  b.rec.used = b.rec.count;
  b.rec.hasExtra = 0;
  b.rec.list.resize(2u * b.rec.used);
  const std::set<std::string> q = BoxPoints(b);
  EXPECT_TRUE(q.count("Box.rec.used=max"));
  EXPECT_TRUE(q.count("Box.rec.hasExtra=0"));
  EXPECT_TRUE(q.count("Box.rec.extra.absent"));
}

TEST(SyntaxCoverage, ALiteralArgumentFoldsPointsAway) {
  std::set<std::string> listed;
  for (size_t i = 0; i < ts::kSyntaxCoveragePointCount; ++i)
    listed.insert(ts::kSyntaxCoveragePoints[i].id);
  // Samples passes Opt the literal 0: Opt.value is never present there.
  EXPECT_FALSE(listed.count("Samples.opt.value.present"));
  EXPECT_FALSE(listed.count("Samples.opt.value.absent"));
  EXPECT_TRUE(listed.count("Samples.opt.nonempty"));
}

}  // namespace
