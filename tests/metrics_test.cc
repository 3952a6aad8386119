// The error metrics (codec/metrics): hand-worked values on tiny meshes, the surface distance
// against brute force, the reference figures of ../shared/data/reference/cases.tsv, and the
// `famc metrics` / `famc bench` command lines.

#include "codec/metrics/metrics.h"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "codec/famc.h"
#include "codec/io/file_io.h"
#include "codec/mesh/animation_io.h"
#include "codec/mesh/mesh_io.h"
#include "codec/mesh/synthetic_animation.h"
#include "tests/test_util.h"

namespace famc {
namespace {

// The unit square in z = 0 with a centre vertex (4): four triangles around it.
StaticMesh square_with_centre() {
  StaticMesh m;
  m.coords = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0.5f, 0.5f, 0}};
  m.faces = {{0, 1, 4}, {1, 2, 4}, {2, 3, 4}, {3, 0, 4}};
  return m;
}

Animation still(const StaticMesh& m, size_t frames) {
  Animation a;
  a.mesh = m;
  a.frames = frames;
  for (size_t f = 0; f < frames; ++f)
    for (const Vec3f& p : m.coords) a.coords.insert(a.coords.end(), p.begin(), p.end());
  a.keys = uniform_keys(frames);
  a.duration = double(frames);
  return a;
}

void move(Animation& a, size_t frame, size_t vertex, float dx, float dy, float dz) {
  float* p = a.coords.data() + (frame * a.vertices() + vertex) * 3;
  p[0] += dx;
  p[1] += dy;
  p[2] += dz;
}

TEST(Metrics, PointTriangleDistanceInEveryRegion) {
  const double a[3] = {0, 0, 0}, b[3] = {1, 0, 0}, c[3] = {0, 1, 0};
  auto d = [&](double x, double y, double z) {
    const double p[3] = {x, y, z};
    return metrics::point_triangle_distance(p, a, b, c);
  };
  EXPECT_DOUBLE_EQ(d(0.25, 0.25, 0.5), 0.5);          // above the face
  EXPECT_DOUBLE_EQ(d(0.25, 0.25, -2), 2);             // below it
  EXPECT_DOUBLE_EQ(d(0.5, -1, 0), 1);                 // beyond edge ab
  EXPECT_DOUBLE_EQ(d(-3, 0.5, 4), 5);                 // beyond edge ca: (3, 4)
  EXPECT_NEAR(d(1, 1, 0), std::sqrt(0.5), 1e-15);     // beyond edge bc
  EXPECT_DOUBLE_EQ(d(-3, -4, 0), 5);                  // nearest a
  EXPECT_DOUBLE_EQ(d(4, -3, 0), 3 * std::sqrt(2.0));  // nearest b: (3, -3)
  EXPECT_NEAR(d(0, 2, 1), std::sqrt(2.0), 1e-15);     // nearest c
  EXPECT_NEAR(d(0.2, 0.3, 0), 0, 1e-15);              // on it
  // No area: a segment (collinear corners) and a point.
  const double s0[3] = {0, 0, 0}, s1[3] = {2, 0, 0}, s2[3] = {1, 0, 0};
  const double p[3] = {1.5, 3, 4};
  EXPECT_DOUBLE_EQ(metrics::point_triangle_distance(p, s0, s1, s2), 5);
  const double q[3] = {3, 4, 0};
  EXPECT_DOUBLE_EQ(metrics::point_triangle_distance(q, s0, s0, s0), 5);
}

// One triangle, one frame; vertex 0 lifted by 0.3 out of the plane:
//   max 0.3, RMSE sqrt(0.09 / 3), KG 100 * 0.3 / sqrt(4/3) (the spread about the centroid
//   (1/3, 1/3, 0) is 2/9 + 5/9 + 5/9), Hausdorff max(0.3, distance from the origin to the
//   tilted plane x + y + z / 0.3 = 1, 3 / sqrt(118)) = 0.3.
TEST(Metrics, SingleTriangleByHand) {
  StaticMesh m;
  m.coords = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  m.faces = {{0, 1, 2}};
  const Animation a = still(m, 1);
  Animation b = a;
  move(b, 0, 0, 0, 0, 0.3f);
  const double h = double(0.3f);
  auto e = metrics::coordinate_errors(a, b);
  ASSERT_TRUE(e.ok()) << e.status().message();
  EXPECT_DOUBLE_EQ(e->max_abs, h);
  EXPECT_EQ(e->max_frame, 0u);
  EXPECT_EQ(e->max_vertex, 0u);
  EXPECT_NEAR(e->rmse, h / std::sqrt(3.0), 1e-15);
  EXPECT_NEAR(e->kg, 100 * h / std::sqrt(4.0 / 3.0), 1e-12);
  EXPECT_NEAR(e->diagonal, std::sqrt(2.0), 1e-15);
  EXPECT_NEAR(e->max_abs_relative, h / std::sqrt(2.0), 1e-15);
  auto hd = metrics::hausdorff(a, b, 1);
  ASSERT_TRUE(hd.ok()) << hd.status().message();
  ASSERT_EQ(hd->per_frame.size(), 1u);
  EXPECT_NEAR(hd->per_frame[0], h, 1e-15);
  // The other direction alone: the origin to the tilted triangle.
  const double o[3] = {0, 0, 0}, t0[3] = {0, 0, h}, t1[3] = {1, 0, 0}, t2[3] = {0, 1, 0};
  EXPECT_NEAR(metrics::point_triangle_distance(o, t0, t1, t2), h / std::sqrt(2 * h * h + 1), 1e-15);
}

// The square, three frames: frame 0 exact; frame 1 all of it moved up by 0.5 (parallel planes:
// Hausdorff 0.5); frame 2 the centre slid 0.1 along x, inside the square (the surface does not
// change: Hausdorff 0, though the coordinates do).
TEST(Metrics, UnitSquareByHand) {
  const Animation a = still(square_with_centre(), 3);
  Animation b = a;
  for (size_t v = 0; v < 5; ++v) move(b, 1, v, 0, 0, 0.5f);
  move(b, 2, 4, 0.1f, 0, 0);
  const double dx = double(0.5f + 0.1f) - 0.5;  // the float step of 0.1 at 0.5
  auto e = metrics::coordinate_errors(a, b);
  ASSERT_TRUE(e.ok());
  EXPECT_DOUBLE_EQ(e->max_abs, 0.5);
  EXPECT_EQ(e->max_frame, 1u);
  EXPECT_EQ(e->max_vertex, 0u);
  // 5 vertex errors of 0.5 and one of dx over 15 vertex-frames.
  EXPECT_NEAR(e->rmse, std::sqrt((5 * 0.25 + dx * dx) / 15), 1e-15);
  ASSERT_EQ(e->frame_max_abs.size(), 3u);
  EXPECT_EQ(e->frame_max_abs[0], 0);
  EXPECT_DOUBLE_EQ(e->frame_max_abs[1], 0.5);
  EXPECT_DOUBLE_EQ(e->frame_max_abs[2], dx);
  EXPECT_DOUBLE_EQ(e->frame_rmse[1], 0.5);
  EXPECT_NEAR(e->frame_rmse[2], dx / std::sqrt(5.0), 1e-15);
  // The spread about the centre (0.5, 0.5, 0): four corners at 0.5 squared, every frame.
  EXPECT_NEAR(e->kg, 100 * std::sqrt(5 * 0.25 + dx * dx) / std::sqrt(3 * 4 * 0.5), 1e-12);
  EXPECT_NEAR(e->diagonal, std::sqrt(2.0), 1e-15);
  auto hd = metrics::hausdorff(a, b, 2);
  ASSERT_TRUE(hd.ok());
  ASSERT_EQ(hd->per_frame.size(), 3u);
  EXPECT_EQ(hd->per_frame[0], 0);
  EXPECT_NEAR(hd->per_frame[1], 0.5, 1e-15);
  EXPECT_NEAR(hd->per_frame[2], 0, 1e-15);
  EXPECT_NEAR(hd->max, 0.5, 1e-15);
  EXPECT_EQ(hd->max_frame, 1u);
  EXPECT_NEAR(hd->mean, 0.5 / 3, 1e-15);
}

// The centre lifted by 0.5 into a pyramid: its vertex is 0.5 from the flat square, and the flat
// centre is 0.25 / sqrt(0.5) from each side face (normal (0, -0.5, 0.5) through the x axis).
TEST(Metrics, PyramidBothDirections) {
  const Animation a = still(square_with_centre(), 1);
  Animation b = a;
  move(b, 0, 4, 0, 0, 0.5f);
  auto hd = metrics::hausdorff(a, b, 1);
  ASSERT_TRUE(hd.ok());
  EXPECT_NEAR(hd->per_frame[0], 0.5, 1e-15);
  const double p[3] = {0.5, 0.5, 0}, v0[3] = {0, 0, 0}, v1[3] = {1, 0, 0},
               apex[3] = {0.5, 0.5, 0.5};
  EXPECT_NEAR(metrics::point_triangle_distance(p, v0, v1, apex), 0.25 / std::sqrt(0.5), 1e-15);
}

TEST(Metrics, KgEdgeCasesAndErrors) {
  // A single vertex has no spread about its centroid.
  const float one[3] = {1, 2, 3}, moved[3] = {1, 2, 4};
  EXPECT_EQ(metrics::kg_error(one, one, 1, 1), 0);
  EXPECT_TRUE(std::isinf(metrics::kg_error(one, moved, 1, 1)));
  const float nan_value[3] = {1, std::numeric_limits<float>::quiet_NaN(), 3};
  EXPECT_EQ(metrics::coordinate_errors(one, nan_value, 1, 1).status().code(),
            StatusCode::kInvalidArgument);
  EXPECT_FALSE(metrics::coordinate_errors(one, one, 0, 1).ok());
  const Animation a = still(square_with_centre(), 2), b = still(square_with_centre(), 3);
  EXPECT_EQ(metrics::coordinate_errors(a, b).status().code(), StatusCode::kInvalidArgument);
  EXPECT_FALSE(metrics::hausdorff(a, b).ok());
  Animation no_faces = a;
  no_faces.mesh.faces.clear();
  EXPECT_FALSE(metrics::hausdorff(no_faces, no_faces).ok());
  EXPECT_NEAR(metrics::bits_per_vertex_frame(333867, 8431, 48), 6.600, 5e-4);
  const uint8_t junk[4] = {1, 2, 3, 4};
  EXPECT_FALSE(metrics::decode_animation(junk, sizeof junk, a.mesh).ok());
}

// A bumpy grid, moved far (several cells), so that the hierarchy search and not the
// neighbouring triangles decides: the same per frame as the distance to every triangle.
TEST(Metrics, HausdorffMatchesBruteForce) {
  constexpr int kN = 12;
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> bump(-0.2f, 0.2f), shift(-0.6f, 0.6f);
  StaticMesh m;
  for (int y = 0; y < kN; ++y)
    for (int x = 0; x < kN; ++x)
      m.coords.push_back({float(x) / float(kN - 1), float(y) / float(kN - 1), bump(rng)});
  for (int y = 0; y + 1 < kN; ++y)
    for (int x = 0; x + 1 < kN; ++x) {
      const int32_t i = y * kN + x;
      m.faces.push_back({i, i + 1, i + kN + 1});
      m.faces.push_back({i, i + kN + 1, i + kN});
    }
  Animation a = still(m, 4), b = a;
  for (size_t i = 0; i < a.coords.size(); ++i) {
    a.coords[i] += 0.3f * bump(rng);
    b.coords[i] = a.coords[i] + (i / (3 * m.coords.size()) == 0 ? 0.01f : 1.0f) * shift(rng);
  }
  auto one_sided = [&](const float* q, const float* s) {
    double worst = 0;
    for (size_t v = 0; v < m.coords.size(); ++v) {
      const double p[3] = {q[v * 3], q[v * 3 + 1], q[v * 3 + 2]};
      double best = std::numeric_limits<double>::infinity();
      for (const Face& f : m.faces) {
        double t[3][3];
        for (int j = 0; j < 3; ++j)
          for (int k = 0; k < 3; ++k) t[j][k] = s[size_t(f[j]) * 3 + k];
        best = std::min(best, metrics::point_triangle_distance(p, t[0], t[1], t[2]));
      }
      worst = std::max(worst, best);
    }
    return worst;
  };
  auto one_thread = metrics::hausdorff(a, b, 1);
  auto threads = metrics::hausdorff(a, b, 3);
  ASSERT_TRUE(one_thread.ok() && threads.ok());
  EXPECT_EQ(one_thread->per_frame, threads->per_frame);
  for (size_t f = 0; f < a.frames; ++f) {
    const float* fa = a.frame_coords(f);
    const float* fb = b.frame_coords(f);
    EXPECT_DOUBLE_EQ(one_thread->per_frame[f], std::max(one_sided(fb, fa), one_sided(fa, fb)))
        << "frame " << f;
  }
}

// ../shared/data/reference/cases.tsv: the reference decoder's figures for its streams against
// the input. The max error there was taken against the input before it became float32 (the
// .pc2): it may differ by a unit in the last place of the coordinates.
TEST(Metrics, ReferenceFiguresOfTheDataStreams) {
  const std::string shared = test::shared_dir();
  if (shared.empty()) GTEST_SKIP() << "../shared is not here";
  const std::string dir = shared + "/data/reference/";
  struct Case {
    const char* name;
    const char* model;
    double max_abs, rmse, kg;
  };
  const Case kCases[] = {
      {"horse_t1_q10", "horse", 0.00362514, 0.000799741, 0.117438},
      {"horse_t0_q10", "horse", 0.000682044, 0.000434698, 0.0638335},
      {"horse_t2_L1_p1", "horse", 0.00124276, 0.00116101, 0.17049},
      {"chicken_t1_q10", "chicken", 0.00715211, 0.00123937, 0.186889},
  };
  for (const Case& c : kCases) {
    SCOPED_TRACE(c.name);
    auto input = read_animation(shared + "/data/" + c.model + ".pc2");
    ASSERT_TRUE(input.ok()) << input.status().message();
    auto mesh = read_static_mesh(dir + c.model + ".static.wrl");
    ASSERT_TRUE(mesh.ok()) << mesh.status().message();
    const std::vector<uint8_t> bytes = test::read_bytes(dir + c.name + ".famc");
    auto decoded = metrics::decode_animation(bytes.data(), bytes.size(), *mesh);
    ASSERT_TRUE(decoded.ok()) << decoded.status().message();
    auto e = metrics::coordinate_errors(*input, *decoded);
    ASSERT_TRUE(e.ok());
    float largest = 0;
    for (float v : input->coords) largest = std::max(largest, std::fabs(v));
    const double ulp = double(largest) * std::numeric_limits<float>::epsilon();
    EXPECT_NEAR(e->max_abs, c.max_abs, ulp + 5e-6 * c.max_abs);
    EXPECT_NEAR(e->rmse, c.rmse, 5e-6 * c.rmse);  // six significant digits
    EXPECT_NEAR(e->kg, c.kg, 5e-6 * c.kg);
    // No vertex is farther from the other surface than from its own counterpart.
    auto h = metrics::hausdorff(*input, *decoded);
    ASSERT_TRUE(h.ok());
    EXPECT_GT(h->max, 0);
    EXPECT_LE(h->max, e->max_abs * std::sqrt(3.0) * (1 + 1e-12));
    EXPECT_NEAR(metrics::bits_per_vertex_frame(bytes.size(), e->vertices, e->frames),
                8.0 * double(bytes.size()) / double(e->vertices * e->frames), 1e-12);
  }
}

struct CliRun {
  int exit_code = -1;
  std::string out;
};

CliRun famc_cli(const std::string& args, const std::string& dir) {
  const std::string out = dir + "/stdout";
  const int status =
      std::system((std::string(FAMC_CLI) + " " + args + " >" + out + " 2>&1").c_str());
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, test::read_text(out)};
}

std::string temp_dir() {
  char pattern[] = "/tmp/famc-metrics-XXXXXX";
  const char* d = ::mkdtemp(pattern);
  return d ? d : "/tmp";
}

// A decoded point cache or text holds no connectivity: with no static mesh given or beside it,
// it takes the original's, with its normal and colour counts; a mesh beside it still wins.
TEST(Metrics, DecodedWithoutMeshTakesTheOriginals) {
  const std::string dir = temp_dir();
  StaticMesh m = square_with_centre();
  m.normals.assign(5, Vec3f{0, 0, 1});
  m.colors.assign(5, Vec3f{0.5f, 0.25f, 1});
  Animation a = still(m, 3);
  a.normals.assign(3 * 5 * 3, 0.0f);
  for (size_t i = 2; i < a.normals.size(); i += 3) a.normals[i] = 1;
  a.colors.assign(3 * 5 * 3, 0.5f);
  Animation b = a;
  move(b, 1, 4, 0, 0, 0.5f);
  b.colors[10] = 0.75f;
  const std::string original = dir + "/original.wrl";
  ASSERT_TRUE(write_animation(original, a).ok());
  ASSERT_TRUE(write_animation(dir + "/decoded.txt", b).ok());
  auto orig = read_animation(original);
  ASSERT_TRUE(orig.ok()) << orig.status().message();
  auto d = metrics::read_decoded_animation(dir + "/decoded.txt", "", *orig, original);
  ASSERT_TRUE(d.ok()) << d.status().message();
  EXPECT_EQ(d->mesh.faces, m.faces);
  EXPECT_EQ(d->colors, b.colors);
  EXPECT_EQ(d->normals, b.normals);
  auto e = metrics::coordinate_errors(*orig, *d);
  ASSERT_TRUE(e.ok());
  EXPECT_EQ(e->max_abs, 0.5);
  auto h = metrics::hausdorff(*orig, *d);
  ASSERT_TRUE(h.ok()) << h.status().message();
  EXPECT_EQ(h->max, 0.5);

  // A point cache, coordinates only.
  Animation coords_only = b;
  coords_only.normals.clear();
  coords_only.colors.clear();
  ASSERT_TRUE(write_animation(dir + "/decoded.pc2", coords_only).ok());
  d = metrics::read_decoded_animation(dir + "/decoded.pc2", "", *orig, original);
  ASSERT_TRUE(d.ok()) << d.status().message();
  EXPECT_EQ(d->coords, b.coords);

  // The wrong vertex count: the error names the decoded file once, and the original.
  StaticMesh square;
  square.coords = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  square.faces = {{0, 1, 2}, {0, 2, 3}};
  const Animation other = still(square, 3);
  ASSERT_TRUE(write_animation(dir + "/four.txt", other).ok());
  d = metrics::read_decoded_animation(dir + "/four.txt", "", *orig, original);
  ASSERT_FALSE(d.ok());
  EXPECT_EQ(d.status().message(), dir + "/four.txt:1: 4 vertices, but " + original + " has 5")
      << d.status().message();

  // A static mesh beside the decoded file is its own.
  ASSERT_TRUE(write_animation(dir + "/beside.txt", other).ok());
  ASSERT_TRUE(write_static_mesh(dir + "/beside.static.off", other.mesh).ok());
  d = metrics::read_decoded_animation(dir + "/beside.txt", "", *orig, original);
  ASSERT_TRUE(d.ok()) << d.status().message();
  EXPECT_EQ(d->vertices(), 4u);
  EXPECT_FALSE(metrics::coordinate_errors(*orig, *d).ok());

  // A stream, decoded against the original's mesh when none lies beside it.
  auto flag = synthetic_animation("flag", SyntheticOptions());
  ASSERT_TRUE(flag.ok());
  EncodeSettings settings;
  settings.max_error = 0.01;
  auto stream = encode(*flag, settings);
  ASSERT_TRUE(stream.ok()) << stream.status().message();
  ASSERT_TRUE(write_file_atomic(dir + "/flag.famc", *stream).ok());
  d = metrics::read_decoded_animation(dir + "/flag.famc", "", *flag, "flag");
  ASSERT_TRUE(d.ok()) << d.status().message();
  e = metrics::coordinate_errors(*flag, *d);
  ASSERT_TRUE(e.ok());
  EXPECT_LE(e->max_abs, 0.01 * (1 + 1e-6));
}

TEST(MetricsCli, SquareAsJsonAndText) {
  const std::string dir = temp_dir();
  const Animation a = still(square_with_centre(), 3);
  Animation b = a;
  for (size_t v = 0; v < 5; ++v) move(b, 1, v, 0, 0, 0.5f);
  ASSERT_TRUE(write_animation(dir + "/original.wrl", a).ok());
  ASSERT_TRUE(write_animation(dir + "/decoded.txt", b).ok());
  ASSERT_TRUE(write_static_mesh(dir + "/mesh.off", b.mesh).ok());
  ASSERT_TRUE(write_file_atomic(dir + "/s.famc", std::string(15, 'x')).ok());
  const CliRun json =
      famc_cli("metrics " + dir + "/original.wrl " + dir + "/decoded.txt --static-mesh " + dir +
                   "/mesh.off --stream " + dir + "/s.famc --json",
               dir);
  ASSERT_EQ(json.exit_code, 0) << json.out;
  EXPECT_NE(json.out.find("\"max_abs_err\": 0.5,"), std::string::npos) << json.out;
  EXPECT_NE(json.out.find("\"hausdorff\": 0.5,"), std::string::npos) << json.out;
  EXPECT_NE(json.out.find("\"bpvf\": 8,"), std::string::npos) << json.out;  // 8 * 15 / 15
  EXPECT_NE(json.out.find("\"hausdorff\": [0, 0.5, 0]"), std::string::npos) << json.out;
  const CliRun text = famc_cli("metrics " + dir + "/original.wrl " + dir +
                                   "/decoded.txt --static-mesh " + dir + "/mesh.off --no-hausdorff",
                               dir);
  ASSERT_EQ(text.exit_code, 0) << text.out;
  EXPECT_NE(text.out.find("kg "), std::string::npos);
  EXPECT_EQ(text.out.find("hausdorff"), std::string::npos);
  // Without the decoded text's mesh: the original lends its connectivity, for the same figures.
  const CliRun lent =
      famc_cli("metrics " + dir + "/original.wrl " + dir + "/decoded.txt --json", dir);
  ASSERT_EQ(lent.exit_code, 0) << lent.out;
  EXPECT_NE(lent.out.find("\"max_abs_err\": 0.5,"), std::string::npos) << lent.out;
  EXPECT_NE(lent.out.find("\"hausdorff\": 0.5,"), std::string::npos) << lent.out;
  EXPECT_NE(lent.out.find("\"kg\": "), std::string::npos) << lent.out;
  // A read error names the file once; too few arguments.
  const CliRun missing = famc_cli("metrics " + dir + "/original.wrl " + dir + "/none.txt", dir);
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_EQ(missing.out.rfind("famc: " + dir + "/none.txt: cannot open", 0), 0u) << missing.out;
  EXPECT_EQ(missing.out.find("none.txt"), missing.out.rfind("none.txt")) << missing.out;
  EXPECT_EQ(famc_cli("metrics " + dir + "/original.wrl", dir).exit_code, 2);
}

TEST(MetricsCli, BenchWithoutSharedMaterialIsSkipped) {
  const std::string dir = temp_dir();
  for (const char* sub : {"rd", "speed", "decode"}) {
    const CliRun r = famc_cli(std::string("bench ") + sub + " --shared " + dir + "/none", dir);
    EXPECT_EQ(r.exit_code, 0) << r.out;
    EXPECT_NE(r.out.find("skipped"), std::string::npos) << r.out;
  }
  EXPECT_EQ(famc_cli("bench", dir).exit_code, 2);
  EXPECT_EQ(famc_cli("bench fast", dir).exit_code, 2);
  EXPECT_EQ(famc_cli("bench rd --help", dir).exit_code, 0);
}

}  // namespace
}  // namespace famc
