// Animation readers and writers: round trips through every format, the reference inputs and
// point caches, error messages, and truncated or garbled files.

#include "codec/mesh/animation_io.h"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <stdlib.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "codec/io/file_io.h"
#include "codec/mesh/mesh_io.h"
#include "tests/test_util.h"

namespace famc {
namespace {

using test::TempDir;

namespace fs = std::filesystem;

// A few vertices and frames, with floats that need all 9 digits, a subnormal, a huge value and
// negative zero. Frame 0 is the static mesh (as for mesh frames, where the first file is both);
// normals and colours change from frame 1 on.
Animation sample_animation(bool normals, bool colors, size_t frames = 4) {
  Animation a;
  a.mesh.coords = {{0.1f, 1.0f / 3.0f, -123456.789f},  {1.0e-40f, 3.0e38f, -0.0f},
                   {0.0f, 1.0f, 16777216.0f},          {-2.5f, 7.125f, 1.0e-7f},
                   {3.14159274f, -2.71828175f, 42.0f}, {1.5f, -1.5f, 0.75f}};
  a.mesh.faces = {{0, 1, 2}, {0, 2, 3}, {3, 4, 5}, {5, 1, 0}};
  if (normals)
    a.mesh.normals = {{0.0f, 0.0f, 1.0f},   {0.6f, 0.8f, 0.0f},
                      {-0.0f, -1.0f, 0.0f}, {0.267261237f, 0.534522474f, 0.801783681f},
                      {1.0f, 0.0f, 0.0f},   {0.0f, 0.707106769f, -0.707106769f}};
  if (colors)
    a.mesh.colors = {{0.0f, 1.0f, 0.5f}, {1.0f, 0.0f, 1.0f},          {0.2f, 0.4f, 0.6f},
                     {0.1f, 0.3f, 0.9f}, {0.333333343f, 0.25f, 1.0f}, {0.5f, 0.5f, 0.5f}};
  a.frames = frames;
  for (size_t f = 0; f < frames; ++f) {
    const float s = static_cast<float>(f);
    for (const Vec3f& v : a.mesh.coords)
      for (int k = 0; k < 3; ++k)
        a.coords.push_back(f == 0 ? v[k] : v[k] * (1.0f + 0.01f * s) + 0.37f * s * float(k + 1));
    if (normals)
      for (const Vec3f& n : a.mesh.normals)
        for (int k = 0; k < 3; ++k) a.normals.push_back(f == 0 ? n[k] : n[k] * 0.9f + 0.01f * s);
    if (colors)
      for (const Vec3f& c : a.mesh.colors)
        for (int k = 0; k < 3; ++k) a.colors.push_back(f == 0 ? c[k] : c[k] * 0.5f + 0.1f * s);
  }
  a.keys = uniform_keys(frames);
  a.duration = static_cast<double>(frames);
  return a;
}

::testing::AssertionResult same_floats(const std::vector<float>& a, const std::vector<float>& b,
                                       const char* what) {
  if (a.size() != b.size())
    return ::testing::AssertionFailure() << what << ": " << a.size() << " vs " << b.size();
  for (size_t i = 0; i < a.size(); ++i)
    if (std::memcmp(&a[i], &b[i], sizeof(float)) != 0)
      return ::testing::AssertionFailure() << what << " [" << i << "]: " << a[i] << " vs " << b[i];
  return ::testing::AssertionSuccess();
}

std::vector<float> flat(const std::vector<Vec3f>& v) {
  std::vector<float> out;
  for (const Vec3f& x : v) out.insert(out.end(), x.begin(), x.end());
  return out;
}

// Frames, values and connectivity bit for bit; keys and duration are checked by the callers.
::testing::AssertionResult same_animation(const Animation& a, const Animation& b) {
  if (a.frames != b.frames)
    return ::testing::AssertionFailure() << "frames " << a.frames << " vs " << b.frames;
  if (auto r = same_floats(a.coords, b.coords, "coords"); !r) return r;
  if (auto r = same_floats(a.normals, b.normals, "normals"); !r) return r;
  if (auto r = same_floats(a.colors, b.colors, "colors"); !r) return r;
  if (auto r = same_floats(flat(a.mesh.coords), flat(b.mesh.coords), "mesh coords"); !r) return r;
  if (auto r = same_floats(flat(a.mesh.normals), flat(b.mesh.normals), "mesh normals"); !r)
    return r;
  if (auto r = same_floats(flat(a.mesh.colors), flat(b.mesh.colors), "mesh colors"); !r) return r;
  if (a.mesh.faces != b.mesh.faces) return ::testing::AssertionFailure() << "faces differ";
  return ::testing::AssertionSuccess();
}

// The first `size` bytes, in a buffer of their own (so that the sanitizers see any overread).
StatusOr<Animation> parse(AnimationFormat f, const std::vector<uint8_t>& bytes,
                          const StaticMesh* mesh, size_t size) {
  const std::vector<uint8_t> head(bytes.begin(), bytes.begin() + static_cast<long>(size));
  return parse_animation(f, head.data(), head.size(), "cut", mesh);
}

std::vector<uint8_t> bytes_of(const std::string& s) {
  return {s.begin(), s.end()};
}

// ---------------------------------------------------------------------------------------------
// Round trips

struct Case {
  const char* name;  // file name or pattern
  bool attributes;   // holds animated normals and colours
  bool keys;         // holds the keys and the duration exactly
};

class RoundTrip : public ::testing::TestWithParam<Case> {};

TEST_P(RoundTrip, KeepsEveryValueAndTheConnectivity) {
  const Case c = GetParam();
  for (int variant = 0; variant < 4; ++variant) {
    const bool normals = variant & 1, colors = variant & 2;
    SCOPED_TRACE(testing::Message() << c.name << " normals " << normals << " colours " << colors);
    TempDir dir;
    ASSERT_FALSE(dir.path().empty());
    const Animation a = sample_animation(normals, colors);
    const std::string path = dir / c.name;
    // Point caches and text hold no connectivity: the static mesh beside them is found.
    ASSERT_TRUE(write_static_mesh(dir / "anim.static.wrl", a.mesh).ok());
    const Status written = write_animation(path, a);
    if ((normals || colors) && !c.attributes) {
      EXPECT_EQ(written.code(), StatusCode::kInvalidArgument) << written.message();
      EXPECT_NE(written.message().find("lost"), std::string::npos) << written.message();
      EXPECT_EQ(dir.files(), std::vector<std::string>{"anim.static.wrl"});
      continue;
    }
    ASSERT_TRUE(written.ok()) << written.message();
    auto b = read_animation(path);
    ASSERT_TRUE(b.ok()) << b.status().message();
    EXPECT_TRUE(same_animation(a, *b));
    EXPECT_EQ(b->keys, a.keys);
    EXPECT_NEAR(b->duration, a.duration, 1e-6 * a.duration);
    // No temporary file left behind.
    for (const std::string& f : dir.files()) EXPECT_EQ(f.find("famc-tmp"), std::string::npos) << f;
    // The static mesh given explicitly reads the same.
    auto d = read_animation(path, dir / "anim.static.wrl");
    ASSERT_TRUE(d.ok()) << d.status().message();
    EXPECT_TRUE(same_animation(a, *d));
  }
}

INSTANTIATE_TEST_SUITE_P(
    AnimationIo, RoundTrip,
    ::testing::Values(Case{"anim.wrl", true, true}, Case{"anim.txt", true, false},
                      Case{"anim.pc2", false, false}, Case{"anim.mdd", false, false},
                      Case{"f%03d.off", true, false}, Case{"f%03d.obj", true, false},
                      Case{"f%03d.ply", true, false}, Case{"f%03d.drc", true, false},
                      Case{"f%03d.wrl", true, false}),
    [](const ::testing::TestParamInfo<Case>& param) {
      std::string n = param.param.name;
      for (char& ch : n)
        if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
      return n;
    });

// VRML keeps keys that are not evenly spaced and any duration, and a mesh whose points are not
// the first key's.
TEST(AnimationIo, VrmlKeepsKeysDurationAndStaticMesh) {
  TempDir dir;
  Animation a = sample_animation(true, true);
  a.keys = {0.0f, 0.1f, 0.333333343f, 1.0f};
  a.duration = 2.5e-3 + 1.0 / 3.0;
  a.mesh.coords[0] = {9.0f, 8.0f, 7.0f};
  ASSERT_TRUE(write_animation(dir / "a.wrl", a).ok());
  auto b = read_animation(dir / "a.wrl");
  ASSERT_TRUE(b.ok()) << b.status().message();
  EXPECT_TRUE(same_animation(a, *b));
  EXPECT_EQ(b->keys, a.keys);
  EXPECT_EQ(b->duration, a.duration);

  // CRLF line ends read the same.
  std::string text = test::read_text(dir / "a.wrl"), crlf;
  for (char ch : text) {
    if (ch == '\n') crlf += '\r';
    crlf += ch;
  }
  ASSERT_TRUE(write_file_atomic(dir / "crlf.wrl", crlf).ok());
  auto c = read_animation(dir / "crlf.wrl");
  ASSERT_TRUE(c.ok()) << c.status().message();
  EXPECT_TRUE(same_animation(a, *c));
  EXPECT_EQ(c->keys, a.keys);
}

// MDD keeps keys that are not evenly spaced, to float precision.
TEST(AnimationIo, MddTimesGiveTheKeys) {
  TempDir dir;
  Animation a = sample_animation(false, false);
  a.keys = {0.0f, 0.25f, 0.375f, 1.0f};
  a.duration = 8;
  ASSERT_TRUE(write_static_mesh(dir / "a.static.obj", a.mesh).ok());
  ASSERT_TRUE(write_animation(dir / "a.mdd", a).ok());
  auto b = read_animation(dir / "a.mdd");
  ASSERT_TRUE(b.ok()) << b.status().message();
  EXPECT_TRUE(same_animation(a, *b));
  for (size_t f = 0; f < 4; ++f) EXPECT_NEAR(b->keys[f], a.keys[f], 1e-6);
  EXPECT_NEAR(b->duration, 8.0, 1e-5);
}

// A point cache keeps the static mesh's own points, whatever the first sample holds.
TEST(AnimationIo, PointCacheKeepsTheStaticMeshPoints) {
  TempDir dir;
  Animation a = sample_animation(false, false);
  StaticMesh mesh = a.mesh;
  mesh.coords[2] = {5.0f, 6.0f, 7.0f};
  a.mesh = mesh;
  ASSERT_TRUE(write_static_mesh(dir / "m.off", mesh).ok());
  ASSERT_TRUE(write_animation(dir / "a.pc2", a).ok());
  auto b = read_animation(dir / "a.pc2", dir / "m.off");
  ASSERT_TRUE(b.ok()) << b.status().message();
  EXPECT_TRUE(same_animation(a, *b));
  EXPECT_EQ(b->mesh.coords[2], (Vec3f{5.0f, 6.0f, 7.0f}));
}

// A folder reads like the pattern, sorted by name; constant normals are not animated; a frame
// file can be given as the static mesh.
TEST(AnimationIo, MeshFolders) {
  TempDir dir;
  ASSERT_TRUE(fs::create_directory(dir / "frames"));
  Animation a = sample_animation(true, false, 5);
  for (size_t f = 0; f < a.frames; ++f)
    std::copy(a.normals.begin(), a.normals.begin() + 18, a.normals.begin() + 18 * long(f));
  ASSERT_TRUE(write_animation(dir / "frames/f%d.ply", a).ok());
  ASSERT_TRUE(write_file_atomic(dir / "frames/notes.txt", "not a mesh").ok());
  auto b = read_animation(dir / "frames");
  ASSERT_TRUE(b.ok()) << b.status().message();
  EXPECT_TRUE(b->normals.empty());  // identical in every frame
  a.normals.clear();
  EXPECT_TRUE(same_animation(a, *b));
  EXPECT_EQ(b->keys, uniform_keys(5));
  EXPECT_EQ(b->duration, 5.0);

  // A pattern starts at 1 when there is no frame 0.
  ASSERT_TRUE(fs::create_directory(dir / "one"));
  for (int f = 1; f <= 3; ++f)
    fs::copy_file(dir / ("frames/f" + std::to_string(f - 1) + ".ply"),
                  dir / ("one/g" + std::to_string(f) + ".ply"));
  auto c = read_animation(dir / "one/g%d.ply");
  ASSERT_TRUE(c.ok()) << c.status().message();
  EXPECT_EQ(c->frames, 3u);

  // Frames of differing connectivity or size are named.
  StaticMesh other = a.mesh;
  other.faces[1] = {0, 3, 2};
  const Status w = write_static_mesh(dir / "frames/f5.ply", other);
  ASSERT_TRUE(w.ok()) << w.message();
  auto d = read_animation(dir / "frames/f%d.ply");
  ASSERT_FALSE(d.ok());
  EXPECT_NE(d.status().message().find("f5.ply: the faces differ"), std::string::npos)
      << d.status().message();
  other = a.mesh;
  other.coords.pop_back();
  other.normals.pop_back();
  other.faces.pop_back();
  other.faces.pop_back();
  ASSERT_TRUE(write_static_mesh(dir / "frames/f5.ply", other).ok());
  d = read_animation(dir / "frames");
  ASSERT_FALSE(d.ok());
  EXPECT_NE(d.status().message().find("f5.ply: 5 vertices"), std::string::npos)
      << d.status().message();

  // Mixed kinds of mesh files in a folder.
  ASSERT_TRUE(write_static_mesh(dir / "frames/z.off", a.mesh).ok());
  d = read_animation(dir / "frames");
  ASSERT_FALSE(d.ok());
  EXPECT_NE(d.status().message().find("both .ply and .off"), std::string::npos)
      << d.status().message();
}

// Patterns are written completely or not at all.
TEST(AnimationIo, PatternsAreAllOrNothing) {
  TempDir dir;
  const Animation a = sample_animation(false, false);
  // Frames 0 and 1 have a folder, frame 2 none: nothing is left behind.
  ASSERT_TRUE(fs::create_directory(dir / "d0"));
  ASSERT_TRUE(fs::create_directory(dir / "d1"));
  const Status st = write_animation(dir / "d%d/f.off", a);
  EXPECT_EQ(st.code(), StatusCode::kIoError);
  EXPECT_NE(st.message().find("d2/f.off"), std::string::npos) << st.message();
  EXPECT_TRUE(dir.files().empty());

  EXPECT_EQ(write_animation(dir / "f%d_%d.off", a).code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(write_animation(dir / "f%s.off", a).code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(write_animation(dir / "f%04d.stl", a).code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(write_animation(dir / "f%999d.off", a).code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(write_animation(dir / "a.xyz", a).code(), StatusCode::kUnsupported);
  EXPECT_EQ(write_animation(dir.path(), a).code(), StatusCode::kInvalidArgument);
  // A literal '%' is fine.
  ASSERT_TRUE(write_animation(dir / "100%%_f%02d.obj", a).ok());
  EXPECT_TRUE(fs::exists(dir / "100%_f03.obj"));
  EXPECT_TRUE(dir.files().size() == 4u);
}

TEST(AnimationIo, ValidateRejectsInconsistentAnimations) {
  EXPECT_TRUE(validate_animation(sample_animation(true, true)).ok());
  auto broken = [](auto change) {
    Animation a = sample_animation(true, true);
    change(a);
    return validate_animation(a).code();
  };
  EXPECT_EQ(broken([](Animation& a) { a.coords.pop_back(); }), StatusCode::kInvalidArgument);
  EXPECT_EQ(broken([](Animation& a) { a.frames = 0; }), StatusCode::kInvalidArgument);
  EXPECT_EQ(broken([](Animation& a) { a.keys.pop_back(); }), StatusCode::kInvalidArgument);
  EXPECT_EQ(broken([](Animation& a) { a.keys[1] = 2; }), StatusCode::kInvalidArgument);
  EXPECT_EQ(broken([](Animation& a) { a.keys[2] = 0; }), StatusCode::kInvalidArgument);
  EXPECT_EQ(broken([](Animation& a) { a.duration = 0; }), StatusCode::kInvalidArgument);
  EXPECT_EQ(broken([](Animation& a) { a.normals.resize(3); }), StatusCode::kInvalidArgument);
  EXPECT_EQ(broken([](Animation& a) { a.colors[5] = NAN; }), StatusCode::kInvalidArgument);
  EXPECT_EQ(broken([](Animation& a) { a.mesh.faces[0][0] = 9; }), StatusCode::kInvalidArgument);
  EXPECT_EQ(uniform_keys(1), std::vector<float>{0.0f});
  EXPECT_EQ(uniform_keys(3), (std::vector<float>{0.0f, 0.5f, 1.0f}));
}

TEST(AnimationIo, FormatFromPath) {
  EXPECT_EQ(*animation_format_from_path("a.WRL"), AnimationFormat::kVrml);
  EXPECT_EQ(*animation_format_from_path("a.pc2"), AnimationFormat::kPointCache2);
  EXPECT_EQ(*animation_format_from_path("a.Mdd"), AnimationFormat::kMdd);
  EXPECT_EQ(*animation_format_from_path("x/a.decoded.txt"), AnimationFormat::kCanonicalText);
  EXPECT_EQ(*animation_format_from_path("out/f%04d.ply"), AnimationFormat::kMeshPattern);
  EXPECT_EQ(*animation_format_from_path("out/"), AnimationFormat::kMeshFolder);
  EXPECT_EQ(*animation_format_from_path(::testing::TempDir()), AnimationFormat::kMeshFolder);
  EXPECT_FALSE(animation_format_from_path("a.off").ok());
  EXPECT_FALSE(animation_format_from_path("f%d%d.off").ok());
}

// ---------------------------------------------------------------------------------------------
// Errors

// A small cache, the static mesh it needs, and every cut of it.
TEST(AnimationIo, EveryTruncationOfAPointCacheIsACleanError) {
  const Animation a = sample_animation(false, false, 3);
  for (AnimationFormat f : {AnimationFormat::kPointCache2, AnimationFormat::kMdd}) {
    SCOPED_TRACE(animation_format_name(f));
    auto bytes = encode_animation(f, a);
    ASSERT_TRUE(bytes.ok()) << bytes.status().message();
    auto whole = parse(f, *bytes, &a.mesh, bytes->size());
    ASSERT_TRUE(whole.ok()) << whole.status().message();
    EXPECT_TRUE(same_animation(a, *whole));
    for (size_t n = 0; n < bytes->size(); ++n) {
      auto cut = parse(f, *bytes, &a.mesh, n);
      ASSERT_FALSE(cut.ok()) << n;
      EXPECT_EQ(cut.status().code(), StatusCode::kTruncated) << cut.status().message();
      EXPECT_EQ(cut.status().message().rfind("cut: byte ", 0), 0u) << cut.status().message();
    }
    // One byte too many.
    std::vector<uint8_t> longer = *bytes;
    longer.push_back(0);
    auto extra = parse(f, longer, &a.mesh, longer.size());
    ASSERT_FALSE(extra.ok());
    EXPECT_EQ(extra.status().message(), "cut: byte " + std::to_string(bytes->size()) +
                                            ": 1 bytes after the last " +
                                            (f == AnimationFormat::kMdd ? "frame" : "sample"))
        << extra.status().message();
    // Without the static mesh.
    EXPECT_EQ(parse(f, *bytes, nullptr, bytes->size()).status().code(),
              StatusCode::kInvalidArgument);
  }
}

TEST(AnimationIo, GarbledPointCaches) {
  const Animation a = sample_animation(false, false, 3);
  auto pc2 = *encode_animation(AnimationFormat::kPointCache2, a);
  auto mdd = *encode_animation(AnimationFormat::kMdd, a);
  auto message = [&](AnimationFormat f, std::vector<uint8_t> bytes) {
    auto r = parse(f, bytes, &a.mesh, bytes.size());
    return r.ok() ? std::string("ok") : r.status().message();
  };
  auto with = [](std::vector<uint8_t> b, size_t at, std::vector<uint8_t> v) {
    std::copy(v.begin(), v.end(), b.begin() + long(at));
    return b;
  };
  const auto pc2f = AnimationFormat::kPointCache2;
  EXPECT_EQ(message(pc2f, with(pc2, 0, {'P', 'O', 'I', 'N', 'T', 'C', 'A', 'C', 'H', 'E', '3'})),
            "cut: byte 0: not a PC2 point cache: the file does not start with "
            "\"POINTCACHE2\\0\"");
  EXPECT_EQ(message(pc2f, with(pc2, 12, {2, 0, 0, 0})),
            "cut: byte 12: PC2 version 2 is not supported (1 is)");
  EXPECT_EQ(message(pc2f, with(pc2, 16, {7, 0, 0, 0})),
            "cut: byte 16: numPoints 7, but the static mesh has 6 vertices");
  EXPECT_EQ(message(pc2f, with(pc2, 16, {0, 0, 0, 0x80})),
            "cut: byte 16: numPoints -2147483648 must be > 0");
  // Huge counts are checked against the file size before anything is allocated.
  EXPECT_EQ(message(pc2f, with(pc2, 28, {0xff, 0xff, 0xff, 0x7f})),
            "cut: byte 248: the file ends before sample 4 of 2147483647 (6 points, 72 bytes a "
            "sample from byte 32)");
  // A NaN in sample 1, point 2, y.
  const size_t nan_at = 32 + (1 * 6 + 2) * 12 + 4;
  EXPECT_EQ(
      message(pc2f, with(pc2, nan_at, {0, 0, 0xc0, 0x7f})),
      "cut: byte " + std::to_string(nan_at) + ": sample 1 point 2: nan is not a finite coordinate");
  const auto mddf = AnimationFormat::kMdd;
  EXPECT_EQ(message(mddf, with(mdd, 0, {0x7f, 0xff, 0xff, 0xff})),
            "cut: byte 236: the file ends inside the 2147483647 frame times (from byte 8)");
  EXPECT_EQ(message(mddf, with(mdd, 0, {0, 0, 0, 0})), "cut: byte 0: numFrames 0 must be > 0");
  EXPECT_EQ(message(mddf, with(mdd, 4, {0, 0, 0, 5})),
            "cut: byte 4: numPoints 5, but the static mesh has 6 vertices");
  EXPECT_EQ(message(mddf, with(mdd, 0, {0, 0, 0, 4})),
            "cut: byte 236: the file ends inside frame 3 of 4 (6 points, 72 bytes a frame from "
            "byte 24)");
}

// A VRML animation as the reference writes it, small.
std::string small_vrml(const std::string& key, const std::string& key_value) {
  return "#VRML V2.0 utf8\n"
         "Group {\n"
         "  children [\n"
         "    Shape {\n"
         "      geometry IndexedFaceSet {\n"
         "        coord DEF co Coordinate { point [ 0 0 0, 1 0 0, 0 1 0 ] }\n"
         "        coordIndex [ 0, 1, 2, -1 ]\n"
         "      }\n"
         "    }\n"
         "    DEF ci CoordinateInterpolator {\n"
         "      key [ " +
         key +
         " ]\n"
         "      keyValue [\n" +
         key_value +
         "      ]\n"
         "    }\n"
         "    DEF ts TimeSensor { cycleInterval 2 loop TRUE }\n"
         "  ]\n"
         "}\n"
         "ROUTE ts.fraction_changed TO ci.set_fraction\n"
         "ROUTE ci.value_changed TO co.point\n";
}

TEST(AnimationIo, VrmlErrorsNameTheLine) {
  const std::string frames2 = "0 0 0, 1 0 0, 0 1 0,\n0 0 1, 1 0 1, 0 1 1,\n";
  auto parse_text = [](const std::string& text) {
    const auto bytes = bytes_of(text);
    return parse_animation(AnimationFormat::kVrml, bytes.data(), bytes.size(), "a.wrl", nullptr);
  };
  auto ok = parse_text(small_vrml("0 1", frames2));
  ASSERT_TRUE(ok.ok()) << ok.status().message();
  EXPECT_EQ(ok->frames, 2u);
  EXPECT_EQ(ok->duration, 2.0);
  EXPECT_EQ(ok->coords[11], 1.0f);  // frame 1, vertex 0, z
  EXPECT_EQ(ok->coords[15], 0.0f);

  auto r = parse_text(small_vrml("0 1", "0 0 0, 1 0 0, 0 1 0,\n0 0 1, 1 0 1,\n"));
  EXPECT_EQ(r.status().message(),
            "a.wrl:12: the CoordinateInterpolator keyValue holds 5 points, expected 2 keys x 3 "
            "vertices of the IndexedFaceSet = 6");
  r = parse_text(small_vrml("0 1", "0 0 0, 1 0 0, 0 1 0,\n0 0 1, 1 0 1, 0 1,\n"));
  EXPECT_EQ(r.status().message(), "a.wrl:14: expected 3 coordinates, found 8");
  r = parse_text(small_vrml("0 0.5 1", frames2));
  EXPECT_NE(r.status().message().find("holds 6 points, expected 3 keys"), std::string::npos)
      << r.status().message();
  r = parse_text(small_vrml("1 0", frames2));
  EXPECT_EQ(r.status().message(), "a.wrl:11: key 1 (0) is below key 0 (1): keys never decrease");
  r = parse_text(small_vrml("0 x", frames2));
  EXPECT_EQ(r.status().message(), "a.wrl:11: bad number 'x'");
  std::string text = small_vrml("0 1", frames2);
  r = parse_text(text.substr(0, text.find("0 1 1,")));
  EXPECT_EQ(r.status().code(), StatusCode::kTruncated);
  EXPECT_EQ(r.status().message(), "a.wrl:14: expected a number or ']', found end of file");
  text.replace(text.find("cycleInterval 2"), 15, "cycleInterval -2");
  EXPECT_EQ(parse_text(text).status().message(),
            "a.wrl:17: bad cycleInterval '-2': a time in seconds > 0 is needed");
  // No interpolator; a normal interpolator without normals; keys that differ.
  r = parse_text(
      "#VRML V2.0 utf8\nShape { geometry IndexedFaceSet { coord Coordinate { point [ 0 0 0, 1 0 "
      "0, 0 1 0 ] } coordIndex [ 0 1 2 ] } }\n");
  EXPECT_EQ(r.status().message(),
            "a.wrl: no CoordinateInterpolator: a static mesh, not an "
            "animation");
  text = small_vrml("0 1", frames2);
  text.insert(text.find("    DEF ts"),
              "    DEF ni NormalInterpolator { key [ 0 1 ] keyValue "
              "[ 0 0 1 ] }\n");
  EXPECT_EQ(parse_text(text).status().message(),
            "a.wrl:17: a NormalInterpolator, but the IndexedFaceSet has no normals to animate");
  text = small_vrml("0 1", frames2);
  text.insert(text.find("    DEF ts"),
              "    DEF c2 CoordinateInterpolator { key 0 keyValue "
              "0 0 1 }\n");
  EXPECT_EQ(parse_text(text).status().message(),
            "a.wrl:17: a second CoordinateInterpolator (the first is at line 10): one animated "
            "mesh a file is supported");
}

TEST(AnimationIo, TextErrorsNameTheLine) {
  const Animation a = sample_animation(true, false, 2);
  auto text_of = [](const Animation& x) {
    auto b = encode_animation(AnimationFormat::kCanonicalText, x);
    return std::string(b->begin(), b->end());
  };
  const std::string text = text_of(a);
  auto parse_text = [&](const std::string& t) {
    const auto bytes = bytes_of(t);
    auto r = parse_animation(AnimationFormat::kCanonicalText, bytes.data(), bytes.size(), "d.txt",
                             &a.mesh);
    return r.ok() ? std::string("ok") : r.status().message();
  };
  EXPECT_EQ(parse_text(text), "ok");
  EXPECT_EQ(text.substr(0, 21), "frames 2 vertices 6\n0");
  EXPECT_NE(text.find("\nnormals 2 count 6\n"), std::string::npos);
  // The form "normals F N" reads too.
  std::string short_form = text;
  short_form.replace(short_form.find("normals 2 count 6"), 17, "normals 2 6");
  EXPECT_EQ(parse_text(short_form), "ok");
  EXPECT_EQ(parse_text(""), "d.txt:1: empty file: expected 'frames F vertices V'");
  EXPECT_EQ(parse_text("frames 2 vertices 7\n"), "d.txt:1: 7 vertices, but the static mesh has 6");
  EXPECT_EQ(parse_text("frames 2 vertices 6\n1 2 3\n"),
            "d.txt:2: expected vertex 1 of frame 0 (2 frames x 6), found end of file");
  EXPECT_EQ(parse_text("frames 2 vertices 6\n1 2 3\n1 2\n"),
            "d.txt:3: expected 3 numbers (vertex 1 of frame 0), found 2");
  EXPECT_EQ(parse_text("frames 2 vertices 6\n1 2 3\r\n1 2 nan\r\n"),
            "d.txt:3: bad number 'nan' (vertex 1 of frame 0)");
  const size_t normals_at = text.find("normals");
  EXPECT_EQ(parse_text(text.substr(0, normals_at) + "1 2 3\n"),
            "d.txt:14: more coordinate lines than the 2 frames x 6 vertices of line 1");
  EXPECT_EQ(parse_text(text.substr(0, normals_at) + "normals 3 count 6\n"),
            "d.txt:14: 3 frames of normals, but line 1 has 2 frames");
  EXPECT_EQ(parse_text(text.substr(0, normals_at) + "normals 2 count 5\n"),
            "d.txt:14: 5 normals a frame, but the static mesh has 6");
  // A huge count in the header allocates nothing before failing.
  EXPECT_EQ(parse_text("frames 2000000000 vertices 6\n1 2 3\n"),
            "d.txt:2: expected vertex 1 of frame 0 (2000000000 frames x 6), found end of file");
}

TEST(AnimationIo, MissingStaticMeshIsNamed) {
  TempDir dir;
  const Animation a = sample_animation(false, false);
  ASSERT_TRUE(write_animation(dir / "a.pc2", a).ok());
  auto r = read_animation(dir / "a.pc2");
  EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(r.status().message().find("holds no connectivity"), std::string::npos);
  r = read_animation(dir / "none.wrl");
  EXPECT_EQ(r.status().code(), StatusCode::kIoError);
  EXPECT_NE(r.status().message().find("none.wrl"), std::string::npos);
  r = read_animation(dir / "f%03d.off");
  EXPECT_EQ(r.status().code(), StatusCode::kIoError);
  EXPECT_NE(r.status().message().find("neither"), std::string::npos) << r.status().message();
}

// ---------------------------------------------------------------------------------------------
// The reference material

TEST(AnimationIo, ReferenceVrmlInputs) {
  const std::string shared = test::shared_dir();
  if (shared.empty()) GTEST_SKIP() << "no ../shared";
  auto dance = read_animation(shared + "/conformance/inputs/dance.wrl");
  ASSERT_TRUE(dance.ok()) << dance.status().message();
  EXPECT_EQ(dance->vertices(), 1502u);
  EXPECT_EQ(dance->frames, 11u);
  EXPECT_EQ(dance->duration, 11.0);
  EXPECT_EQ(dance->keys, uniform_keys(11));
  EXPECT_EQ(dance->coords.size(), 11u * 1502 * 3);
  EXPECT_TRUE(dance->normals.empty());
  EXPECT_EQ(dance->coords[0], 463.612529f);  // the first keyValue point
  EXPECT_EQ(dance->coords.back(), 407.426501f);

  auto eagle = read_animation(shared + "/conformance/inputs/eagle.wrl");
  ASSERT_TRUE(eagle.ok()) << eagle.status().message();
  EXPECT_EQ(eagle->frames, 31u);
  EXPECT_EQ(eagle->vertices(), 636u);
  EXPECT_EQ(eagle->mesh.normals.size(), 636u);
  EXPECT_EQ(eagle->normals.size(), 31u * 636 * 3);
  EXPECT_EQ(eagle->keys[1], 0.033333f);
  EXPECT_EQ(eagle->normals.back(), -0.585297f);

  // Written and read back, exactly.
  TempDir dir;
  ASSERT_TRUE(write_animation(dir / "eagle.wrl", *eagle).ok());
  auto back = read_animation(dir / "eagle.wrl");
  ASSERT_TRUE(back.ok()) << back.status().message();
  EXPECT_TRUE(same_animation(*eagle, *back));
  EXPECT_EQ(back->keys, eagle->keys);
  EXPECT_EQ(back->duration, eagle->duration);
  // The canonical text is the decoder's format: the first line and the normals header.
  ASSERT_TRUE(write_animation(dir / "eagle.txt", *eagle).ok());
  const std::string text = test::read_text(dir / "eagle.txt");
  EXPECT_EQ(text.substr(0, text.find('\n')), "frames 31 vertices 636");
  EXPECT_NE(text.find("\nnormals 31 count 636\n"), std::string::npos);
}

TEST(AnimationIo, ReferenceDecodedTextReads) {
  const std::string shared = test::shared_dir();
  if (shared.empty()) GTEST_SKIP() << "no ../shared";
  const std::string base = shared + "/conformance/streams/eagle_t0_q10";
  auto a = read_animation(base + ".decoded.txt", base + ".static.wrl");
  ASSERT_TRUE(a.ok()) << a.status().message();
  EXPECT_EQ(a->frames, 31u);
  EXPECT_EQ(a->normals.size(), 31u * 636 * 3);
  EXPECT_EQ(a->coords[0], 11.7158852f);
}

TEST(AnimationIo, ChickenPointCache) {
  const std::string shared = test::shared_dir();
  if (shared.empty()) GTEST_SKIP() << "no ../shared";
  const std::string pc2 = shared + "/data/chicken.pc2", obj = shared + "/data/chicken.static.obj";
  auto a = read_animation(pc2, obj);
  ASSERT_TRUE(a.ok()) << a.status().message();
  EXPECT_EQ(a->vertices(), 3030u);
  EXPECT_EQ(a->frames, 400u);
  EXPECT_EQ(a->mesh.faces.size(), 5664u);
  EXPECT_EQ(a->duration, 400.0);  // the reference streams' timeFrame: 1002.5 ms a frame
  EXPECT_TRUE(same_floats(std::vector<float>(a->coords.begin(), a->coords.begin() + 3030 * 3),
                          flat(a->mesh.coords), "sample 0 vs OBJ"));
  // The static mesh beside it is found (chicken.static.obj).
  auto b = read_animation(pc2);
  ASSERT_TRUE(b.ok()) << b.status().message();
  EXPECT_TRUE(same_animation(*a, *b));
  // Through MDD and the canonical text, exactly.
  TempDir dir;
  for (const char* name : {"c.mdd", "c.txt", "c.pc2"}) {
    ASSERT_TRUE(write_animation(dir / name, *a).ok()) << name;
    auto c = read_animation(dir / name, obj);
    ASSERT_TRUE(c.ok()) << c.status().message();
    EXPECT_TRUE(same_animation(*a, *c)) << name;
    EXPECT_NEAR(c->duration, 400.0, 1e-3) << name;
  }
}

}  // namespace
}  // namespace famc

namespace famc {
namespace {

// A device or pipe given as the output is written in place: a temporary file renamed onto
// /dev/null would replace the device with a regular file.
TEST(FileIo, WritesAPipeInPlace) {
  TempDir dir;
  const std::string fifo = dir / "out.fifo";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const int reader = ::open(fifo.c_str(), O_RDONLY | O_NONBLOCK);
  ASSERT_GE(reader, 0);
  ASSERT_TRUE(write_file_atomic(fifo, "through the pipe").ok());
  char got[64] = {};
  const ssize_t n = ::read(reader, got, sizeof got);
  ::close(reader);
  EXPECT_EQ(std::string(got, n > 0 ? size_t(n) : 0), "through the pipe");
  struct stat st {};
  ASSERT_EQ(::stat(fifo.c_str(), &st), 0);
  EXPECT_TRUE(S_ISFIFO(st.st_mode));
  EXPECT_EQ(std::distance(fs::directory_iterator(dir.path()), fs::directory_iterator()), 1);
}

}  // namespace
}  // namespace famc
