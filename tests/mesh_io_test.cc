// Static mesh readers and writers: round trips through every format, the reference's VRML
// files, error messages, and hostile input.

#include "codec/mesh/mesh_io.h"

#include <dirent.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <random>
#include <string>

#include "codec/io/file_io.h"
#include "codec/mesh/formats/text_numbers.h"
#include "codec/mesh/formats/vrml_reader.h"
#include "tests/test_util.h"

namespace famc {
namespace {

using test::TempDir;

StatusOr<StaticMesh> parse(MeshFormat f, const std::string& text,
                           const std::string& name = "mesh") {
  return parse_static_mesh(f, reinterpret_cast<const uint8_t*>(text.data()), text.size(), name);
}

// Floats chosen to need all 9 digits, plus subnormal, huge, negative zero and exact values.
StaticMesh sample_mesh(bool normals, bool colors) {
  StaticMesh m;
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> coord(-1000.0f, 1000.0f), unit(0.0f, 1.0f);
  for (int i = 0; i < 40; ++i) m.coords.push_back({coord(rng), coord(rng), coord(rng)});
  m.coords[0] = {0.1f, 1.0f / 3.0f, -123456.789f};
  m.coords[1] = {1.0e-40f, 3.0e38f, -0.0f};
  m.coords[2] = {0.0f, 1.0f, 16777216.0f};
  for (int i = 0; i < 60; ++i) {
    const auto a = int32_t(rng() % 40), b = int32_t(rng() % 40), c = int32_t(rng() % 40);
    m.faces.push_back({a, b, c});
  }
  m.faces[0] = {0, 1, 2};
  if (normals)
    for (size_t i = 0; i < m.coords.size(); ++i) {
      const float x = unit(rng) - 0.5f, y = unit(rng) - 0.5f, z = unit(rng) - 0.5f;
      const float n = std::sqrt(x * x + y * y + z * z);
      m.normals.push_back({x / n, y / n, z / n});
    }
  if (colors) {
    for (size_t i = 0; i < m.coords.size(); ++i)
      m.colors.push_back({unit(rng), unit(rng), unit(rng)});
    m.colors[0] = {0.0f, 1.0f, 0.5f};  // would read as 0..255 integers if written "0 1 0.5"
    m.colors[1] = {1.0f, 0.0f, 1.0f};
  }
  return m;
}

// Bit-exact equality of values (so that -0.0 and 0.0 differ), with the first mismatch.
::testing::AssertionResult same_values(const std::vector<Vec3f>& a, const std::vector<Vec3f>& b,
                                       const char* what) {
  if (a.size() != b.size())
    return ::testing::AssertionFailure() << what << ": " << a.size() << " vs " << b.size();
  for (size_t i = 0; i < a.size(); ++i)
    if (std::memcmp(a[i].data(), b[i].data(), sizeof(Vec3f)) != 0)
      return ::testing::AssertionFailure()
             << what << " " << i << ": (" << a[i][0] << ", " << a[i][1] << ", " << a[i][2]
             << ") vs (" << b[i][0] << ", " << b[i][1] << ", " << b[i][2] << ")";
  return ::testing::AssertionSuccess();
}

::testing::AssertionResult same_mesh(const StaticMesh& a, const StaticMesh& b) {
  if (auto r = same_values(a.coords, b.coords, "vertex"); !r) return r;
  if (auto r = same_values(a.normals, b.normals, "normal"); !r) return r;
  if (auto r = same_values(a.colors, b.colors, "colour"); !r) return r;
  if (a.faces != b.faces)
    return ::testing::AssertionFailure()
           << "faces differ (" << a.faces.size() << " vs " << b.faces.size() << ")";
  return ::testing::AssertionSuccess();
}

// The names in `dir` ending with `suffix`, sorted.
std::vector<std::string> list_dir(const std::string& dir, const std::string& suffix = "") {
  std::vector<std::string> out;
  if (DIR* d = ::opendir(dir.c_str())) {
    while (const dirent* e = ::readdir(d)) {
      const std::string s = e->d_name;
      if (s == "." || s == "..") continue;
      if (s.size() >= suffix.size() &&
          s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0)
        out.push_back(s);
    }
    ::closedir(d);
  }
  std::sort(out.begin(), out.end());
  return out;
}

const char* extension(MeshFormat f) {
  switch (f) {
    case MeshFormat::kVrml: return "wrl";
    case MeshFormat::kOff: return "off";
    case MeshFormat::kObj: return "obj";
    case MeshFormat::kPly: return "ply";
    case MeshFormat::kDraco: return "drc";
  }
  return "";
}

class RoundTrip : public ::testing::TestWithParam<MeshFormat> {};

// Every format keeps every value exactly: %.9g in text, float32 in PLY, and Draco without
// quantisation.
TEST_P(RoundTrip, KeepsEveryValueAndTheConnectivity) {
  TempDir dir;
  ASSERT_FALSE(dir.path().empty());
  for (int variant = 0; variant < 4; ++variant) {
    const StaticMesh m = sample_mesh(variant & 1, variant & 2);
    const std::string path = dir.path() + "/mesh." + extension(GetParam());
    ASSERT_TRUE(write_static_mesh(path, m).ok());
    auto back = read_static_mesh(path);
    ASSERT_TRUE(back.ok()) << back.status().message();
    EXPECT_TRUE(same_mesh(m, *back)) << "variant " << variant;
  }
  EXPECT_EQ(dir.files(), std::vector<std::string>{std::string("mesh.") + extension(GetParam())});
}

TEST_P(RoundTrip, PointsWithoutFaces) {
  StaticMesh m = sample_mesh(true, false);
  m.faces.clear();
  auto bytes = encode_static_mesh(GetParam(), m);
  ASSERT_TRUE(bytes.ok()) << bytes.status().message();
  auto back = parse_static_mesh(GetParam(), bytes->data(), bytes->size(), "points");
  ASSERT_TRUE(back.ok()) << back.status().message();
  EXPECT_TRUE(same_mesh(m, *back));
}

// A cut file is an error, never a crash, whatever the cut.
TEST_P(RoundTrip, EveryTruncationIsAnErrorOrAPrefixMesh) {
  const StaticMesh m = sample_mesh(true, true);
  auto bytes = encode_static_mesh(GetParam(), m);
  ASSERT_TRUE(bytes.ok());
  int errors = 0;
  const size_t step = std::max<size_t>(1, bytes->size() / 300);
  for (size_t n = 0; n < bytes->size(); n += step) {
    auto back = parse_static_mesh(GetParam(), bytes->data(), n, "cut");
    if (!back.ok()) {
      ++errors;
      EXPECT_EQ(back.status().message().rfind("cut", 0), 0u) << back.status().message();
    }
  }
  EXPECT_GT(errors, 0);
}

// Random byte changes: errors or meshes, never a crash or a hang.
TEST_P(RoundTrip, MutatedFilesDoNotCrash) {
  const StaticMesh m = sample_mesh(true, true);
  auto bytes = encode_static_mesh(GetParam(), m);
  ASSERT_TRUE(bytes.ok());
  std::mt19937 rng(11);
  for (int trial = 0; trial < 300; ++trial) {
    std::vector<uint8_t> b = *bytes;
    for (int k = 0; k < 4; ++k) b[rng() % b.size()] = uint8_t(rng());
    auto back = parse_static_mesh(GetParam(), b.data(), b.size(), "mutated");
    if (back.ok()) {
      EXPECT_TRUE(validate_static_mesh(*back).ok());
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Formats, RoundTrip,
                         ::testing::Values(MeshFormat::kVrml, MeshFormat::kOff, MeshFormat::kObj,
                                           MeshFormat::kPly, MeshFormat::kDraco),
                         [](const ::testing::TestParamInfo<MeshFormat>& p) {
                           return std::string(extension(p.param));
                         });

// The reference's layout, with what the reader must skip around the IndexedFaceSet.
const char* const kVrml = R"(#VRML V2.0 utf8
# a comment with { braces [ and IndexedFaceSet
Group {
	children [
		Shape {
			appearance Appearance {
				material Material { diffuseColor 0.6 0.4 0.6 }
				texture ImageTexture { url "tex}ture.jpg" }
			}
			geometry DEF ifs IndexedFaceSet {
				ccw TRUE
				solid FALSE
				coord DEF co Coordinate {
					point [
						0 0 0, 1 0 0,
						1 1 0,
						0 1 0, # a comment inside a list
						2 0.5 0,
						-1.5e2 +3 .25,
					]
				}
				coordIndex [
					0, 1, 2, 3, -1,
					1, 4, 2, -1
					3 2 4 5
				]
				texCoord DEF tc TextureCoordinate { point [ 0 0, 1 0, 1 1 ] }
				texCoordIndex [ 0, 1, 2, -1 ]
				normal Normal {
					vector [ 0 0 1, 0 0 1, 0 0 1, 0 0 1, 0 0 1, 0 0 1 ]
				}
			}
		}
		DEF ci CoordinateInterpolator {
			key [ 0 1 ]
			keyValue [ 9 9 9, 9 9 9, 9 9 9, 9 9 9, 9 9 9, 9 9 9 ]
		}
	]
}
ROUTE ci.value_changed TO co.point
)";

TEST(VrmlReader, ReadsTheIndexedFaceSetOnly) {
  auto m = parse(MeshFormat::kVrml, kVrml, "ref.wrl");
  ASSERT_TRUE(m.ok()) << m.status().message();
  ASSERT_EQ(m->num_vertices(), 6u);
  EXPECT_EQ(m->coords[5], (Vec3f{-150.0f, 3.0f, 0.25f}));
  EXPECT_EQ(m->coords[4], (Vec3f{2.0f, 0.5f, 0.0f}));
  EXPECT_EQ(m->num_normals(), 6u);
  EXPECT_EQ(m->num_colors(), 0u);
  // Polygons fanned from their first vertex, in file order; the last one has no -1.
  const std::vector<Face> faces = {{0, 1, 2}, {0, 2, 3}, {1, 4, 2}, {3, 2, 4}, {3, 4, 5}};
  EXPECT_EQ(m->faces, faces);
}

TEST(VrmlReader, ReadsColors) {
  const std::string text =
      "#VRML V2.0 utf8\nShape { geometry IndexedFaceSet {\n"
      "color Color { color [ 1 0 0, 0 1 0, 0 0 1 ] }\n"
      "coord Coordinate { point [ 0 0 0, 1 0 0, 0 1 0 ] }\ncoordIndex [ 0 1 2 -1 ] } }\n";
  auto m = parse(MeshFormat::kVrml, text);
  ASSERT_TRUE(m.ok()) << m.status().message();
  ASSERT_EQ(m->num_colors(), 3u);
  EXPECT_EQ(m->colors[2], (Vec3f{0, 0, 1}));
  EXPECT_EQ(m->faces.size(), 1u);
}

std::string to_crlf(const std::string& lf) {
  std::string out;
  for (char c : lf) {
    if (c == '\n') out += '\r';
    out += c;
  }
  return out;
}

TEST(VrmlReader, CrlfReadsTheSameAsLf) {
  auto lf = parse(MeshFormat::kVrml, kVrml);
  auto crlf = parse(MeshFormat::kVrml, to_crlf(kVrml));
  ASSERT_TRUE(lf.ok() && crlf.ok()) << crlf.status().message();
  EXPECT_TRUE(same_mesh(*lf, *crlf));
  // Lines are still counted right.
  auto bad = parse(MeshFormat::kVrml,
                   to_crlf("#VRML V2.0 utf8\nIndexedFaceSet {\ncoord "
                           "Coordinate { point [ 1 2 3,\n4 5 x ] } }\n"),
                   "crlf.wrl");
  EXPECT_EQ(bad.status().message(), "crlf.wrl:4: bad number 'x'");
}

void expect_error(const StatusOr<StaticMesh>& m, const std::string& message) {
  ASSERT_FALSE(m.ok()) << "expected: " << message;
  EXPECT_EQ(m.status().message(), message);
}

TEST(VrmlReader, ErrorsNameTheFileLineAndCause) {
  const std::string head = "#VRML V2.0 utf8\nIndexedFaceSet {\ncoord Coordinate { point [\n";
  expect_error(
      parse(MeshFormat::kVrml, head + "0 0 0,\n1 0 0,\n0 1\n] }\ncoordIndex [ 0 1 2 ] }", "m.wrl"),
      "m.wrl:6: expected 3 coordinates, found 2");
  expect_error(parse(MeshFormat::kVrml,
                     head + "0 0 0,\n1 0 0,\n0 1 0\n] }\ncoordIndex [\n0 1 3 ] }", "m.wrl"),
               "m.wrl:9: coordIndex 3 is out of range: the Coordinate has 3 points");
  expect_error(parse(MeshFormat::kVrml,
                     head + "0 0 0,\n1 0 0,\n0 1 0\n] }\ncoordIndex [\n0 1 -2 ] }", "m.wrl"),
               "m.wrl:9: bad coordIndex -2: indices are >= 0, -1 ends a face");
  expect_error(parse(MeshFormat::kVrml,
                     head + "0 0 0,\n1 0 0,\n0 1 0\n] }\ncoordIndex [\n0 1 -1 ] }", "m.wrl"),
               "m.wrl:9: a face with 2 vertices (at least 3 needed)");
  expect_error(parse(MeshFormat::kVrml, head + "0 0 0,\n1 0 0,\n0 1 nan\n] }", "m.wrl"),
               "m.wrl:6: bad number 'nan'");
  expect_error(parse(MeshFormat::kVrml, head + "0 0 0,\n1 0 0,\n0 1 1e39\n] }", "m.wrl"),
               "m.wrl:6: bad number '1e39'");
  expect_error(parse(MeshFormat::kVrml, head + "0 0 0,\n1 0 0,\n", "m.wrl"),
               "m.wrl:5: expected a number or ']', found end of file");
  expect_error(parse(MeshFormat::kVrml, head + "0 0 0 ] }\ncoordIndex [ 0 0 1.5 ] }", "m.wrl"),
               "m.wrl:5: bad integer '1.5'");
  expect_error(parse(MeshFormat::kVrml, "#VRML V2.0 utf8\nShape { }\n", "m.wrl"),
               "m.wrl:2: no IndexedFaceSet node in the file");
  expect_error(parse(MeshFormat::kVrml, "#VRML V2.0 utf8\nShape { url \"abc\n\n", "m.wrl"),
               "m.wrl:2: unterminated string");
  // The truncated file's status says it is truncated.
  auto cut = parse(MeshFormat::kVrml, std::string(kVrml).substr(0, 400), "m.wrl");
  ASSERT_FALSE(cut.ok());
  EXPECT_EQ(cut.status().code(), StatusCode::kTruncated);
  EXPECT_EQ(cut.status().message().rfind("m.wrl:", 0), 0u) << cut.status().message();
}

TEST(VrmlReader, PerCornerAttributesAreUnsupported) {
  const std::string text =
      "#VRML V2.0 utf8\nIndexedFaceSet {\ncoord Coordinate { point [ 0 0 0, 1 0 0, 0 1 0 ] }\n"
      "normal Normal { vector [ 0 0 1 ] }\ncoordIndex [ 0 1 2 -1 ]\nnormalIndex [ 0 0 0 -1 ] }";
  auto m = parse(MeshFormat::kVrml, text, "m.wrl");
  ASSERT_FALSE(m.ok());
  EXPECT_EQ(m.status().code(), StatusCode::kUnsupported);
  EXPECT_EQ(m.status().message().rfind("m.wrl:6: ", 0), 0u) << m.status().message();
  // A normalIndex equal to coordIndex is the per-vertex case.
  const std::string same =
      "#VRML V2.0 utf8\nIndexedFaceSet {\ncoord Coordinate { point [ 0 0 0, 1 0 0, 0 1 0 ] }\n"
      "normal Normal { vector [ 0 0 1, 0 0 1, 0 0 1 ] }\ncoordIndex [ 0 1 2 -1 ]\n"
      "normalIndex [ 0 1 2 -1 ] }";
  EXPECT_TRUE(parse(MeshFormat::kVrml, same).ok());
}

TEST(OffReader, VariantsPolygonsAndColours) {
  auto m = parse(MeshFormat::kOff,
                 "# comment\nCOFF\n5 2 0\n0 0 0 255 0 0 255\n1 0 0 0 255 0 255\n"
                 "1 1 0 0 0 255 255\n0 1 0 0.5 0.5 0.5 1\n2 2 2 1 1 1 1\n"
                 "4 0 1 2 3\n3 1 4 2 0.2 0.3 0.4\n");
  ASSERT_TRUE(m.ok()) << m.status().message();
  EXPECT_EQ(m->colors[0], (Vec3f{1, 0, 0}));
  EXPECT_EQ(m->colors[3], (Vec3f{0.5f, 0.5f, 0.5f}));
  EXPECT_EQ(m->colors[4], (Vec3f{1.0f / 255, 1.0f / 255, 1.0f / 255}));  // integers are 0..255
  EXPECT_EQ(m->faces, (std::vector<Face>{{0, 1, 2}, {0, 2, 3}, {1, 4, 2}}));
  auto counts_on_header = parse(MeshFormat::kOff, "OFF 3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
  ASSERT_TRUE(counts_on_header.ok()) << counts_on_header.status().message();
  EXPECT_EQ(counts_on_header->faces.size(), 1u);
}

TEST(OffReader, ErrorsNameTheFileLineAndCause) {
  const std::string head = "OFF\n3 1 0\n0 0 0\n1 0 0\n";
  expect_error(parse(MeshFormat::kOff, head + "0 1\n3 0 1 2\n", "mesh.off"),
               "mesh.off:5: expected 3 coordinates, found 2");
  expect_error(parse(MeshFormat::kOff, head + "0 1 0\n3 0 1 3\n", "mesh.off"),
               "mesh.off:6: vertex index 3 is out of range: the file has 3 vertices");
  expect_error(parse(MeshFormat::kOff, head + "0 1 0x\n3 0 1 2\n", "mesh.off"),
               "mesh.off:5: bad number '0x'");
  expect_error(parse(MeshFormat::kOff, head + "0 1 0\n3 0 1\n", "mesh.off"),
               "mesh.off:6: expected 3 vertex indices, found 2");
  expect_error(parse(MeshFormat::kOff, head, "mesh.off"),
               "mesh.off:4: expected vertex 3 of 3, found end of file");
  expect_error(parse(MeshFormat::kOff, head + "0 1 0\n", "mesh.off"),
               "mesh.off:5: expected face 1 of 1, found end of file");
  expect_error(parse(MeshFormat::kOff, "PLY\n", "mesh.off"),
               "mesh.off:1: expected an OFF header, found 'PLY'");
}

TEST(OffReader, HugeCountsDoNotAllocate) {
  auto m = parse(MeshFormat::kOff, "OFF\n2000000000 2000000000 0\n0 0 0\n", "big.off");
  ASSERT_FALSE(m.ok());
  EXPECT_EQ(m.status().code(), StatusCode::kTruncated);
  EXPECT_EQ(m.status().message(), "big.off:3: expected vertex 2 of 2000000000, found end of file");
  EXPECT_FALSE(parse(MeshFormat::kOff, "OFF\n99999999999 1 0\n").ok());
}

TEST(ObjReader, FaceFormsNegativeIndicesAndNormals) {
  const std::string text =
      "# cube corner\nmtllib x.mtl\no thing\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"
      "vt 0 0\nvt 1 0\nvt 1 1\nvn 0 0 1\nvn 0 0 1\nvn 0 0 1\nvn 0 0 1\n"
      "usemtl m\ns off\nf 1/1/1 2/2/2 3/3/3 4/1/4\nf -4//1 -2//3 -1//4\nf 1/1 2/2 3/3\nf 4 3 2\n";
  auto m = parse(MeshFormat::kObj, text);
  ASSERT_TRUE(m.ok()) << m.status().message();
  EXPECT_EQ(m->num_vertices(), 4u);
  EXPECT_EQ(m->num_normals(), 4u);
  const std::vector<Face> faces = {{0, 1, 2}, {0, 2, 3}, {0, 2, 3}, {0, 1, 2}, {3, 2, 1}};
  EXPECT_EQ(m->faces, faces);
  // Fewer vn than v: not per-vertex normals, so none.
  auto fewer = parse(MeshFormat::kObj, "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nf 1//1 2//1 3//1\n");
  ASSERT_TRUE(fewer.ok()) << fewer.status().message();
  EXPECT_EQ(fewer->num_normals(), 0u);
}

TEST(ObjReader, ErrorsNameTheFileLineAndCause) {
  expect_error(parse(MeshFormat::kObj, "v 0 0 0\nv 1 0\nf 1 2 1\n", "m.obj"),
               "m.obj:2: expected 3 coordinates, found 2");
  expect_error(parse(MeshFormat::kObj, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n", "m.obj"),
               "m.obj:4: vertex index 4 is out of range: the file has 3 vertices");
  expect_error(parse(MeshFormat::kObj, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf -1 -2 -4\n", "m.obj"),
               "m.obj:4: vertex index '-4' is out of range: 3 vertices so far");
  expect_error(parse(MeshFormat::kObj, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n", "m.obj"),
               "m.obj:4: vertex index 0 (OBJ indices start at 1)");
  expect_error(parse(MeshFormat::kObj, "v 0 0 0\nv 1 0 0\nv 0 1 -\nf 1 2 3\n", "m.obj"),
               "m.obj:3: bad number '-'");
  expect_error(parse(MeshFormat::kObj, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2\n", "m.obj"),
               "m.obj:4: a face with 2 vertices (at least 3 needed)");
  expect_error(parse(MeshFormat::kObj, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 x/1\n", "m.obj"),
               "m.obj:4: bad vertex reference 'x/1'");
}

std::string ply_header(const char* format, const std::string& vertex_props, int nv, int nf,
                       const char* list = "uchar int") {
  return std::string("ply\nformat ") + format + " 1.0\ncomment test\nelement vertex " +
         std::to_string(nv) + "\n" + vertex_props + "element face " + std::to_string(nf) +
         "\nproperty list " + list + " vertex_indices\nend_header\n";
}

const std::string kXyz = "property float x\nproperty float y\nproperty float z\n";

TEST(PlyReader, AsciiWithUcharColoursAndPolygons) {
  const std::string text =
      ply_header("ascii",
                 kXyz +
                     "property uchar red\nproperty uchar green\nproperty uchar blue\n"
                     "property uchar alpha\n",
                 4, 1) +
      "0 0 0 255 0 0 255\n1 0 0 0 255 0 255\n1 1 0 0 0 255 255\n0 1 0 51 102 153 255\n"
      "4 0 1 2 3\n";
  auto m = parse(MeshFormat::kPly, text);
  ASSERT_TRUE(m.ok()) << m.status().message();
  EXPECT_EQ(m->colors[0], (Vec3f{1, 0, 0}));
  EXPECT_EQ(m->colors[3], (Vec3f{51.0f / 255, 102.0f / 255, 153.0f / 255}));
  EXPECT_EQ(m->faces, (std::vector<Face>{{0, 1, 2}, {0, 2, 3}}));
}

void put_be32(std::string& s, uint32_t v) {
  for (int k = 3; k >= 0; --k) s += char((v >> (8 * k)) & 0xFF);
}
void put_be_float(std::string& s, float f) {
  uint32_t v;
  std::memcpy(&v, &f, 4);
  put_be32(s, v);
}

TEST(PlyReader, BigEndianWithNormalsAndOtherElements) {
  std::string text =
      "ply\nformat binary_big_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
      "property float z\nproperty float nx\nproperty float ny\nproperty float nz\n"
      "property list uchar int extra\nelement face 1\nproperty uchar flags\n"
      "property list uchar uint vertex_index\nelement edge 1\nproperty int a\nproperty int b\n"
      "end_header\n";
  const float values[3][6] = {{0.1f, 0.2f, 0.3f, 0, 0, 1}, {1, 0, 0, 0, 1, 0}, {0, 1, 0, 1, 0, 0}};
  for (const auto& v : values) {
    for (float f : v) put_be_float(text, f);
    text += char(1);
    put_be32(text, 77);  // the "extra" list, skipped
  }
  text += char(9);  // flags
  text += char(3);
  put_be32(text, 2);
  put_be32(text, 1);
  put_be32(text, 0);
  put_be32(text, 5);  // the edge
  put_be32(text, 6);
  auto m = parse(MeshFormat::kPly, text);
  ASSERT_TRUE(m.ok()) << m.status().message();
  EXPECT_EQ(m->coords[0], (Vec3f{0.1f, 0.2f, 0.3f}));
  EXPECT_EQ(m->normals[2], (Vec3f{1, 0, 0}));
  EXPECT_EQ(m->faces, (std::vector<Face>{{2, 1, 0}}));
}

TEST(PlyReader, ErrorsNameTheFileLineOrByteAndCause) {
  const std::string head = ply_header("ascii", kXyz, 3, 1);  // 10 header lines
  expect_error(parse(MeshFormat::kPly, head + "0 0 0\n1 0\n0 1 0\n3 0 1 2\n", "m.ply"),
               "m.ply:12: expected a value for property 'z', found end of line");
  expect_error(parse(MeshFormat::kPly, head + "0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n", "m.ply"),
               "m.ply:14: vertex index 3 is out of range: the file has 3 vertices");
  expect_error(parse(MeshFormat::kPly, head + "0 0 0\n1 0 0\n0 1 z\n3 0 1 2\n", "m.ply"),
               "m.ply:13: bad number 'z' for property 'z'");
  expect_error(parse(MeshFormat::kPly, head + "0 0 0\n1 0 0\n", "m.ply"),
               "m.ply:12: expected vertex 3 of 3, found end of file");
  expect_error(parse(MeshFormat::kPly, head + "0 0 0\n1 0 0\n0 1 0\n3 0 1\n", "m.ply"),
               "m.ply:14: list 'vertex_indices' has 3 items, the line only 2 values");
  expect_error(parse(MeshFormat::kPly,
                     "ply\nformat ascii 1.0\nelement vertex 1\nproperty "
                     "float x\nend_header\n0\n",
                     "m.ply"),
               "m.ply:3: the vertex element needs properties x, y and z");

  // Binary: byte offsets.
  StaticMesh tri;
  tri.coords = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  tri.faces = {{0, 1, 2}};
  auto bytes = encode_static_mesh(MeshFormat::kPly, tri);
  ASSERT_TRUE(bytes.ok());
  std::string text(bytes->begin(), bytes->end());
  const size_t body = text.find("end_header\n") + 11;
  expect_error(parse(MeshFormat::kPly, text.substr(0, text.size() - 2), "b.ply"),
               "b.ply: byte " + std::to_string(body + 36) +
                   ": list 'vertex_indices' of 3 items runs past the end of the file");
  expect_error(parse(MeshFormat::kPly, text.substr(0, body + 30), "b.ply"),
               "b.ply: byte " + std::to_string(body) +
                   ": 3 vertex records of at least 12 bytes do not fit in the 30 bytes left");
  std::string bad = text;
  bad[body + 36 + 1 + 8] = 7;  // the third index
  expect_error(parse(MeshFormat::kPly, bad, "b.ply"),
               "b.ply: byte " + std::to_string(body + 36) +
                   ": vertex index 7 is out of range: the file has 3 vertices");
  std::string nan = text;
  const uint32_t nan_bits = 0x7FC00000u;
  std::memcpy(&nan[body + 4], &nan_bits, 4);
  expect_error(parse(MeshFormat::kPly, nan, "b.ply"),
               "b.ply: byte " + std::to_string(body + 4) + ": property 'y' is not finite");
}

TEST(PlyReader, HugeCountsDoNotAllocate) {
  auto m =
      parse(MeshFormat::kPly, ply_header("binary_little_endian", kXyz, 2000000000, 0), "big.ply");
  ASSERT_FALSE(m.ok());
  EXPECT_EQ(m.status().code(), StatusCode::kTruncated);
  EXPECT_NE(m.status().message().find("big.ply: byte "), std::string::npos) << m.status().message();
  std::string list = ply_header("binary_little_endian", kXyz, 0, 1, "uint int");
  list += "\xff\xff\xff\xff";
  auto l = parse(MeshFormat::kPly, list, "list.ply");
  ASSERT_FALSE(l.ok());
  EXPECT_EQ(l.status().code(), StatusCode::kTruncated);
  EXPECT_FALSE(
      parse(MeshFormat::kPly, "ply\nformat ascii 1.0\nelement vertex 1e9\nend_header\n").ok());
}

TEST(DracoReader, GarbageIsAnError) {
  auto m = parse(MeshFormat::kDraco, "DRACO\x02\x02\x01\x01\x00\x00\x00", "x.drc");
  ASSERT_FALSE(m.ok());
  EXPECT_EQ(m.status().message().rfind("x.drc: Draco: ", 0), 0u) << m.status().message();
  EXPECT_FALSE(parse(MeshFormat::kDraco, "", "x.drc").ok());
}

TEST(MeshIo, FormatFromPath) {
  EXPECT_EQ(*mesh_format_from_path("a/b.static.WRL"), MeshFormat::kVrml);
  EXPECT_EQ(*mesh_format_from_path("x.Ply"), MeshFormat::kPly);
  EXPECT_EQ(*mesh_format_from_path("x.drc"), MeshFormat::kDraco);
  EXPECT_FALSE(mesh_format_from_path("x.stl").ok());
  EXPECT_FALSE(mesh_format_from_path("dir.off/mesh").ok());
  auto r = read_static_mesh("nowhere.xyz");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kUnsupported);
  auto missing = read_static_mesh("/nonexistent/mesh.off");
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.status().code(), StatusCode::kIoError);
}

TEST(MeshIo, FailedWritesLeaveNoFileAndKeepTheOldOne) {
  TempDir dir;
  ASSERT_FALSE(dir.path().empty());
  const std::string path = dir.path() + "/mesh.ply";
  StaticMesh good = sample_mesh(false, false);
  ASSERT_TRUE(write_static_mesh(path, good).ok());
  const auto before = test::read_bytes(path);

  StaticMesh bad = good;
  bad.faces[3][1] = 40;  // one past the last vertex
  Status st = write_static_mesh(path, bad);
  EXPECT_EQ(st.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(st.message().find("face 3"), std::string::npos) << st.message();
  StaticMesh few_normals = good;
  few_normals.normals.resize(3);
  EXPECT_EQ(write_static_mesh(path, few_normals).code(), StatusCode::kInvalidArgument);
  StaticMesh nan = good;
  nan.coords[5][1] = std::nanf("");
  EXPECT_EQ(write_static_mesh(dir.path() + "/nan.off", nan).code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(write_static_mesh(dir.path() + "/no/such/dir.obj", good).code(), StatusCode::kIoError);
  EXPECT_EQ(write_static_mesh(dir.path() + "/mesh.stl", good).code(), StatusCode::kUnsupported);
  EXPECT_EQ(test::read_bytes(path), before);
  EXPECT_EQ(dir.files(), std::vector<std::string>{"mesh.ply"});

  // VRML keeps any number of normals (the reference's own layout has no such rule).
  EXPECT_TRUE(write_static_mesh(dir.path() + "/few.wrl", few_normals).ok());
  auto back = read_static_mesh(dir.path() + "/few.wrl");
  ASSERT_TRUE(back.ok());
  EXPECT_TRUE(same_mesh(few_normals, *back));
}

// Our VRML output is the reference layout: the same lines around the numbers.
TEST(MeshIo, VrmlOutputFollowsTheReferenceLayout) {
  StaticMesh m;
  m.coords = {{0.5f, 1, 2}, {3, 4, 5}, {6, 7, 8.25f}};
  m.faces = {{0, 1, 2}};
  auto bytes = encode_static_mesh(MeshFormat::kVrml, m);
  ASSERT_TRUE(bytes.ok());
  const std::string text(bytes->begin(), bytes->end());
  EXPECT_NE(
      text.find("\t\t\t\tcoord DEF co Coordinate {\n\t\t\t\t\tpoint [\n\t\t\t\t\t\t0.5 1 2,\n"),
      std::string::npos);
  EXPECT_NE(text.find("\t\t\t\tcoordIndex [ \n\t\t\t\t\t\t0, 1, 2, -1,\n\t\t\t\t]\n"),
            std::string::npos);
  EXPECT_EQ(text.rfind("#VRML V2.0 utf8\n", 0), 0u);
}

// ---------------------------------------------------------------------------------------------
// The reference material in ../shared.

TEST(ReferenceMeshes, StaticMeshesHaveTheListedVertexCounts) {
  const std::string shared = test::shared_dir();
  if (shared.empty()) GTEST_SKIP() << "no ../shared reference material";
  const auto cases = test::conformance_cases();
  const auto files = list_dir(shared + "/conformance/streams", ".static.wrl");
  ASSERT_FALSE(files.empty());
  for (const std::string& file : files) {
    const std::string path = shared + "/conformance/streams/" + file;
    const std::string name = test::stem(path);
    auto row = cases.find(name);
    ASSERT_NE(row, cases.end()) << name << " is not in cases.tsv";
    auto m = read_static_mesh(path);
    ASSERT_TRUE(m.ok()) << m.status().message();
    EXPECT_EQ(std::to_string(m->num_vertices()), row->second.at("vertices")) << name;
    EXPECT_GT(m->faces.size(), 0u) << name;
    EXPECT_TRUE(validate_static_mesh(*m).ok()) << name;
    const bool eagle = row->second.at("model") == "eagle";
    EXPECT_EQ(m->num_normals(), eagle ? 636u : 0u) << name;
    EXPECT_EQ(m->num_colors(), 0u) << name;
  }
}

TEST(ReferenceMeshes, AnimationInputsGiveTheirIndexedFaceSet) {
  const std::string shared = test::shared_dir();
  if (shared.empty()) GTEST_SKIP() << "no ../shared reference material";
  const std::string in = shared + "/conformance/inputs/";
  const std::pair<const char*, size_t> models[] = {
      {"dance", 1502}, {"dog", 2502}, {"handstand", 2501}, {"eagle", 636}};
  for (const auto& [model, vertices] : models) {
    auto m = read_static_mesh(in + model + ".wrl");
    ASSERT_TRUE(m.ok()) << m.status().message();
    EXPECT_EQ(m->num_vertices(), vertices) << model;
  }
  // eagle.wrl is CRLF; its IndexedFaceSet is the eagle static mesh (LF), value for value.
  auto crlf = read_static_mesh(in + "eagle.wrl");
  auto lf = read_static_mesh(shared + "/conformance/streams/eagle_t1_q10.static.wrl");
  ASSERT_TRUE(crlf.ok() && lf.ok());
  EXPECT_EQ(crlf->num_normals(), 636u);
  EXPECT_TRUE(same_mesh(*crlf, *lf));
}

TEST(ReferenceMeshes, BenchMeshParsesFast) {
  const std::string shared = test::shared_dir();
  if (shared.empty()) GTEST_SKIP() << "no ../shared reference material";
  const auto bytes = test::read_bytes(shared + "/bench/bigarm.static.wrl");
  ASSERT_FALSE(bytes.empty());
  double best_ms = 1e9;
  for (int run = 0; run < 5; ++run) {
    const auto t0 = std::chrono::steady_clock::now();
    auto m = parse_static_mesh(MeshFormat::kVrml, bytes.data(), bytes.size(), "bigarm");
    const auto t1 = std::chrono::steady_clock::now();
    ASSERT_TRUE(m.ok()) << m.status().message();
    EXPECT_EQ(m->num_vertices(), 12802u);
    EXPECT_EQ(m->faces.size(), 25600u);
    best_ms = std::min(best_ms, std::chrono::duration<double, std::milli>(t1 - t0).count());
  }
  RecordProperty("bigarm_parse_ms", std::to_string(best_ms));
  std::printf("bigarm.static.wrl (%zu bytes) parsed in %.2f ms\n", bytes.size(), best_ms);
}

}  // namespace
}  // namespace famc

namespace famc {
namespace {

// The plain-decimal fast path gives from_chars' float on every string it takes, and leaves
// the rest to it (exponents, more digits than 2^24 holds, more than 10 after the point).
TEST(TextNumbers, PlainDecimalsReadAsFromCharsReadsThem) {
  std::mt19937 rng(17);
  auto check = [](const std::string& s) {
    float fast = 0, exact = 0;
    const char* b = s.data() + (s[0] == '+');
    const auto r = std::from_chars(b, s.data() + s.size(), exact);
    ASSERT_TRUE(r.ec == std::errc() && r.ptr == s.data() + s.size()) << s;
    ASSERT_TRUE(formats::parse_float(s, fast)) << s;
    uint32_t a, c;
    std::memcpy(&a, &fast, 4);
    std::memcpy(&c, &exact, 4);
    EXPECT_EQ(a, c) << s;  // bit for bit, the sign of zero too
  };
  for (const char* s : {"0", "-0", "-0.000000", "16777216", "16777217", "1677721.6", "0.5", ".5",
                        "-.5", "5.", "0.0000000001", "0.00000000001", "1.0000000000", "12345678",
                        "0.701517", "-3.58229208", "+2.5", "1e3", "8388608.5"})
    check(s);
  for (int i = 0; i < 200000; ++i) {
    const uint32_t m = static_cast<uint32_t>(rng() % (i % 3 == 0 ? (1u << 24) + 2 : 100000000u));
    std::string digits = std::to_string(m);
    const int k = static_cast<int>(rng() % 12);
    while (static_cast<int>(digits.size()) <= k) digits.insert(digits.begin(), '0');
    std::string s = digits.substr(0, digits.size() - static_cast<size_t>(k));
    if (k > 0) s += "." + digits.substr(digits.size() - static_cast<size_t>(k));
    if (rng() % 2) s.insert(s.begin(), '-');
    check(s);
  }
}

}  // namespace
}  // namespace famc
