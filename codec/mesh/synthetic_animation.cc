#include "codec/mesh/synthetic_animation.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <map>
#include <string>
#include <utility>

namespace famc {

namespace {

constexpr double kPi = 3.14159265358979323846;

using Vec3d = std::array<double, 3>;

Vec3d sub(const Vec3d& a, const Vec3d& b) {
  return {a[0] - b[0], a[1] - b[1], a[2] - b[2]};
}
Vec3d cross(const Vec3d& a, const Vec3d& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}

// Rotation by `angle` about the z axis through `centre`.
Vec3d rotate_z(const Vec3d& p, const Vec3d& centre, double angle) {
  const double c = std::cos(angle), s = std::sin(angle);
  const double x = p[0] - centre[0], y = p[1] - centre[1];
  return {centre[0] + c * x - s * y, centre[1] + s * x + c * y, p[2]};
}

// The rest shape and its motion: where the vertex at rest position `p` is at time t in [0, 1].
struct Shape {
  std::vector<Vec3d> rest;
  std::vector<Face> faces;
  std::function<Vec3d(const Vec3d& p, double t)> move;
};

// Two triangles of the quad a b c d (counter-clockwise seen from the outside).
void quad(std::vector<Face>& faces, int32_t a, int32_t b, int32_t c, int32_t d) {
  faces.push_back({a, b, c});
  faces.push_back({a, c, d});
}

// The quads between consecutive rings of `segs` vertices (ring i, segment j at
// first + i * segs + j, closed around); `flip` reverses the winding.
void ring_faces(std::vector<Face>& faces, int32_t first, int rings, int segs, bool flip) {
  for (int i = 0; i + 1 < rings; ++i) {
    for (int j = 0; j < segs; ++j) {
      const int32_t a = first + i * segs + j, b = first + i * segs + (j + 1) % segs;
      const int32_t c = b + segs, d = a + segs;
      if (flip)
        quad(faces, a, d, c, b);
      else
        quad(faces, a, b, c, d);
    }
  }
}

// A closed UV sphere of radius 1: poles and `rings` rings of `segs` vertices, no motion yet.
Shape uv_sphere(int rings, int segs) {
  Shape s;
  s.rest.push_back({0, 1, 0});
  for (int i = 1; i <= rings; ++i) {
    const double theta = kPi * i / (rings + 1);
    for (int j = 0; j < segs; ++j) {
      const double phi = 2 * kPi * j / segs;
      s.rest.push_back(
          {std::sin(theta) * std::cos(phi), std::cos(theta), std::sin(theta) * std::sin(phi)});
    }
  }
  const int32_t south = static_cast<int32_t>(s.rest.size());
  s.rest.push_back({0, -1, 0});
  for (int j = 0; j < segs; ++j) {
    const int32_t a = 1 + j, b = 1 + (j + 1) % segs;
    s.faces.push_back({0, b, a});
    const int32_t c = south - segs + j, d = south - segs + (j + 1) % segs;
    s.faces.push_back({south, c, d});
  }
  ring_faces(s.faces, 1, rings, segs, false);
  return s;
}

// An open sheet of nx x ny vertices over [0, w] x [0, h] in the z = 0 plane, faces up (+z).
Shape sheet(int nx, int ny, double w, double h) {
  Shape s;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) s.rest.push_back({w * i / (nx - 1), h * j / (ny - 1), 0});
  for (int j = 0; j + 1 < ny; ++j)
    for (int i = 0; i + 1 < nx; ++i) {
      const int32_t a = j * nx + i;
      quad(s.faces, a, a + 1, a + 1 + nx, a + nx);
    }
  return s;
}

// The UV sphere (6 rings of 10 by default) wobbling, squashing, turning and drifting.
Shape blob(int rings, int segs) {
  Shape s = uv_sphere(rings, segs);
  s.move = [](const Vec3d& d, double t) {
    const double w = 2 * kPi * t;
    const double r =
        1 + 0.15 * std::sin(w + 3 * d[0]) * std::cos(2 * d[1]) + 0.08 * std::sin(2 * w + 2 * d[2]);
    const double squash = 1 + 0.1 * std::sin(w);
    Vec3d p = {r * d[0] / std::sqrt(squash), r * d[1] * squash, r * d[2] / std::sqrt(squash)};
    const double turn = 0.5 * t, c = std::cos(turn), sn = std::sin(turn);
    p = {c * p[0] + sn * p[2], p[1], -sn * p[0] + c * p[2]};
    return Vec3d{p[0] + 0.4 * t, p[1] + 0.1 * std::sin(w), p[2]};
  };
  return s;
}

// An open 9 x 6 sheet (by default) held along x = 0, a travelling wave growing towards its
// free edge.
Shape flag(int nx, int ny) {
  Shape s = sheet(nx, ny, 2.0, 1.2);
  s.move = [](const Vec3d& p, double t) {
    const double phase = 2.5 * p[0] - 3 * kPi * t;
    const double a = 0.3 * p[0] / 2;
    return Vec3d{p[0] * (1 - 0.03 * (1 - std::cos(phase))),
                 p[1] - 0.05 * p[0] * p[0] * (1 + std::sin(2 * kPi * t)) / 2,
                 a * std::sin(phase) + 0.04 * p[1] * std::sin(2 * kPi * t)};
  };
  return s;
}

// A closed (capped) tube along x over three bones (10 rings of 6 by default), bending at
// x = 1 and x = 2 with smooth skinning weights: the case the motion model's clusters and
// animation weights are for.
Shape tube(int rings, int segs) {
  Shape s;
  const double length = 3, radius = 0.25;
  for (int i = 0; i < rings; ++i) {
    const double x = length * i / (rings - 1);
    for (int j = 0; j < segs; ++j) {
      const double phi = 2 * kPi * j / segs;
      s.rest.push_back({x, radius * std::cos(phi), radius * std::sin(phi)});
    }
  }
  ring_faces(s.faces, 0, rings, segs, false);
  const int32_t start = static_cast<int32_t>(s.rest.size());
  s.rest.push_back({0, 0, 0});
  s.rest.push_back({length, 0, 0});
  const int32_t last = (rings - 1) * segs;
  for (int j = 0; j < segs; ++j) {
    const int32_t jn = (j + 1) % segs;
    s.faces.push_back({start, jn, j});
    s.faces.push_back({start + 1, last + j, last + jn});
  }
  s.move = [](const Vec3d& p, double t) {
    const double w = 2 * kPi * t;
    const double a0 = 0.2 * std::sin(w), a1 = 0.5 * std::sin(w), a2 = 0.7 * std::sin(w + 1);
    // Bone k's transform applied to p: the bones chain from the origin.
    auto bone = [&](int k) {
      Vec3d q = p;
      if (k >= 2) q = rotate_z(q, {2, 0, 0}, a2);
      if (k >= 1) q = rotate_z(q, {1, 0, 0}, a1);
      return rotate_z(q, {0, 0, 0}, a0);
    };
    // Smoothstep weights over 0.6 around each joint.
    auto step = [](double x) {
      const double u = std::clamp((x + 0.3) / 0.6, 0.0, 1.0);
      return u * u * (3 - 2 * u);
    };
    const double s1 = step(p[0] - 1), s2 = step(p[0] - 2);
    const double weights[3] = {1 - s1, s1 - s2, s2};
    Vec3d out = {0, 0, 0};
    for (int k = 0; k < 3; ++k) {
      const Vec3d q = bone(k);
      for (int c = 0; c < 3; ++c)
        out[static_cast<size_t>(c)] += weights[k] * q[static_cast<size_t>(c)];
    }
    return out;
  };
  return s;
}

// An open cylinder (8 rings of 8 around y by default) twisting about its axis and bulging,
// rising.
Shape twist(int rings, int segs) {
  Shape s;
  for (int i = 0; i < rings; ++i) {
    const double y = -1 + 2.0 * i / (rings - 1);
    for (int j = 0; j < segs; ++j) {
      const double phi = 2 * kPi * j / segs;
      s.rest.push_back({0.5 * std::cos(phi), y, 0.5 * std::sin(phi)});
    }
  }
  ring_faces(s.faces, 0, rings, segs, true);
  s.move = [](const Vec3d& p, double t) {
    const double w = 2 * kPi * t;
    const double angle = std::sin(w) * (p[1] + 1) / 2;
    const double bulge = 1 + 0.15 * std::sin(w) * std::cos(kPi * p[1] / 2);
    const double c = std::cos(angle), sn = std::sin(angle);
    return Vec3d{bulge * (c * p[0] + sn * p[2]), p[1] + 0.2 * t, bulge * (-sn * p[0] + c * p[2])};
  };
  return s;
}

// The shapes below move without a skeleton: no part of them keeps its shape, so the motion
// model's affine clusters explain little and the residual coding carries the animation.

// A sheet of 10 x 9 (by default) hanging from its top edge, pinned at the two top corners,
// billowing in gusts: waves of three incommensurate frequencies run down and across it,
// growing away from the pins, with wrinkles over them and the free edge flapping.
Shape cloth(int nx, int ny) {
  Shape s = sheet(nx, ny, 2.0, 1.5);
  s.move = [](const Vec3d& p, double t) {
    const double u = p[0] / 2, v = 1 - p[1] / 1.5;  // across, and down from the top edge
    const double free = 1 - (1 - v) * (1 - std::sin(kPi * u));  // 0 at the pins, 1 below
    const double w = 2 * kPi * t;
    const double z = 0.22 * std::sin(3.0 * v + 1.7 * u - 5.1 * w / 2) +
                     0.12 * std::sin(5.3 * u - 2.2 * v + 3.9 * w + 1) +
                     0.06 * std::sin(9.7 * v + 4.1 * u - 6.3 * w + 2) +
                     // Wrinkles, and the free edge flapping.
                     0.025 * std::sin(17.3 * u + 11.1 * v - 9.4 * w) * std::sin(2.9 * w + 3 * u) +
                     0.05 * v * v * v * std::sin(13.7 * u - 8.2 * w + 1.1);
    const double billow = 0.15 * (1 + std::sin(1.3 * w)) * free * free;
    return Vec3d{p[0] + 0.08 * free * std::sin(2.7 * v - 1.6 * w + 0.5),
                 p[1] - 0.1 * free * (1 - std::cos(0.7 * z * kPi)) - 0.05 * billow,
                 free * z + billow};
  };
  return s;
}

// A 3 x 3 patch of water (9 x 9 vertices by default): four Gerstner waves of different
// directions, lengths and speeds (deep-water dispersion), the surface moving sideways as
// well as up.
Shape waves(int nx, int ny) {
  Shape s = sheet(nx, ny, 3.0, 3.0);
  s.move = [](const Vec3d& p, double t) {
    struct Wave {
      double angle, k, amplitude, phase;
    };
    static const Wave kWaves[] = {{0.3, 2.0, 0.12, 0.0},
                                  {1.4, 3.1, 0.07, 1.3},
                                  {-0.8, 4.7, 0.05, 2.1},
                                  {2.6, 7.3, 0.03, 0.4}};
    const double w = 2 * kPi * t;
    Vec3d out = p;
    for (const Wave& g : kWaves) {
      const double dx = std::cos(g.angle), dy = std::sin(g.angle);
      const double omega = 1.4 * std::sqrt(g.k);
      const double phase = g.k * (dx * p[0] + dy * p[1]) - omega * w + g.phase;
      const double side = 0.6 * g.amplitude * std::cos(phase);
      out[0] -= side * dx;
      out[1] -= side * dy;
      out[2] += g.amplitude * std::sin(phase);
    }
    return out;
  };
  return s;
}

// A ball of jelly (7 rings of 12 by default) bouncing: at each impact (t = 0, 0.5) it starts
// to ring in four shape modes that die away, squashing, stretching and shearing, while it
// hops and drifts.
Shape jelly(int rings, int segs) {
  Shape s = uv_sphere(rings, segs);
  s.move = [](const Vec3d& d, double t) {
    const double u = std::fmod(2 * t, 1.0);  // time since the last impact, in half periods
    // Each mode is sin(n pi u) e^(-damping u): zero at every impact, so the shape is continuous.
    auto mode = [&](int n, double damping) {
      return std::sin(n * kPi * u) * std::exp(-damping * u);
    };
    const double x = d[0], y = d[1], z = d[2];
    const double r = 1 + 0.22 * mode(3, 2.5) * (1.5 * y * y - 0.5) +
                     0.12 * mode(5, 3.5) * 3 * x * z +
                     0.08 * mode(7, 4.0) * (2.5 * y * y * y - 1.5 * y) +
                     0.1 * mode(4, 3.0) * (x * x - z * z) + 0.04 * std::sin(2 * kPi * t);
    const double shear = 0.12 * mode(2, 2.0) * y;
    return Vec3d{0.6 * (r * x + shear) + 0.5 * t,
                 0.6 * r * y + 0.5 * std::fabs(std::sin(2 * kPi * t)), 0.6 * (r * z + 0.5 * shear)};
  };
  return s;
}

// 3D gradient noise in about [-1, 1]: a fixed pseudo-random gradient at every integer point
// (from an integer hash, the same on every platform), blended with the quintic fade.
double gradient_noise(double x, double y, double z) {
  auto hash = [](int64_t i, int64_t j, int64_t k) {
    uint64_t h = static_cast<uint64_t>(i) * 0x9E3779B97F4A7C15ull ^
                 static_cast<uint64_t>(j) * 0xC2B2AE3D27D4EB4Full ^
                 static_cast<uint64_t>(k) * 0x165667B19E3779F9ull;
    h ^= h >> 29;
    h *= 0xBF58476D1CE4E5B9ull;
    h ^= h >> 32;
    return h;
  };
  // The 12 edge directions of a cube.
  static const int kGradients[12][3] = {{1, 1, 0}, {-1, 1, 0}, {1, -1, 0}, {-1, -1, 0},
                                        {1, 0, 1}, {-1, 0, 1}, {1, 0, -1}, {-1, 0, -1},
                                        {0, 1, 1}, {0, -1, 1}, {0, 1, -1}, {0, -1, -1}};
  const double fx = std::floor(x), fy = std::floor(y), fz = std::floor(z);
  const auto ix = static_cast<int64_t>(fx), iy = static_cast<int64_t>(fy),
             iz = static_cast<int64_t>(fz);
  const double rx = x - fx, ry = y - fy, rz = z - fz;
  auto fade = [](double a) { return a * a * a * (a * (a * 6 - 15) + 10); };
  double corner[8];
  for (int c = 0; c < 8; ++c) {
    const int cx = c & 1, cy = (c >> 1) & 1, cz = c >> 2;
    const int* g = kGradients[hash(ix + cx, iy + cy, iz + cz) % 12];
    corner[c] = g[0] * (rx - cx) + g[1] * (ry - cy) + g[2] * (rz - cz);
  }
  const double ux = fade(rx), uy = fade(ry), uz = fade(rz);
  auto lerp = [](double a, double b, double f) { return a + f * (b - a); };
  const double x00 = lerp(corner[0], corner[1], ux), x10 = lerp(corner[2], corner[3], ux);
  const double x01 = lerp(corner[4], corner[5], ux), x11 = lerp(corner[6], corner[7], ux);
  return lerp(lerp(x00, x10, uy), lerp(x01, x11, uy), uz);
}

// A sphere (8 rings of 10 by default) whose surface boils: each point pushed along its
// radius by three octaves of gradient noise drifting through space, and sideways by another.
Shape noise(int rings, int segs) {
  Shape s = uv_sphere(rings, segs);
  s.move = [](const Vec3d& d, double t) {
    const double w = 1.5 * t;
    auto fbm = [&](double x, double y, double z) {
      double sum = 0, scale = 1, weight = 1;
      for (int octave = 0; octave < 3; ++octave) {
        sum += weight * gradient_noise(scale * x, scale * y, scale * z);
        scale *= 2.03;
        weight *= 0.5;
      }
      return sum;
    };
    const double q[3] = {1.6 * d[0] + 0.7 * w, 1.6 * d[1] + 0.3 * w, 1.6 * d[2] - 0.5 * w};
    const double r = 1 + 0.3 * fbm(q[0], q[1], q[2]);
    const double side = 0.15 * fbm(q[2] + 5.2, q[0] + 1.3, q[1] - 3.7);
    // Sideways: along the parallel (about y), fading out at the poles.
    return Vec3d{r * d[0] - side * d[2] + 0.2 * t, r * d[1], r * d[2] + side * d[0]};
  };
  return s;
}

// Area-weighted vertex normals, unit length ((0, 0, 1) where they vanish).
void vertex_normals(const std::vector<Vec3d>& p, const std::vector<Face>& faces,
                    std::vector<Vec3d>& out) {
  out.assign(p.size(), {0, 0, 0});
  for (const Face& f : faces) {
    const Vec3d& a = p[static_cast<size_t>(f[0])];
    const Vec3d n =
        cross(sub(p[static_cast<size_t>(f[1])], a), sub(p[static_cast<size_t>(f[2])], a));
    for (int32_t v : f)
      for (size_t c = 0; c < 3; ++c) out[static_cast<size_t>(v)][c] += n[c];
  }
  for (Vec3d& n : out) {
    const double len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    n = len > 1e-12 ? Vec3d{n[0] / len, n[1] / len, n[2] / len} : Vec3d{0, 0, 1};
  }
}

// A colour per vertex, cycling with a phase from its rest position.
Vec3d vertex_color(const Vec3d& rest, double t) {
  const double w = 2 * kPi * t;
  return {0.5 + 0.45 * std::sin(w + 2 * rest[0]), 0.5 + 0.45 * std::sin(w + 2 * rest[1] + 2),
          0.5 + 0.45 * std::sin(2 * w + 2 * rest[2] + 4)};
}

void append(std::vector<float>& out, const Vec3d& v) {
  for (double x : v) out.push_back(static_cast<float>(x));
}
Vec3f to_float(const Vec3d& v) {
  return {static_cast<float>(v[0]), static_cast<float>(v[1]), static_cast<float>(v[2])};
}

}  // namespace

const std::vector<SyntheticShape>& synthetic_shapes() {
  static const std::vector<SyntheticShape> shapes = {
      {"blob", "a closed UV sphere (62 vertices) that wobbles, squashes, turns and drifts", true},
      {"flag", "an open 9 x 6 sheet (54 vertices) waving from a held edge", false},
      {"tube", "a closed capped tube (62 vertices) bending over three skinned bones", true},
      {"twist", "an open cylinder (64 vertices) twisting, bulging and rising", false},
      {"cloth", "an open 10 x 9 sheet (90 vertices) hanging from two pins, billowing", false},
      {"waves", "an open 9 x 9 patch of water (81 vertices) under four Gerstner waves", false},
      {"jelly", "a closed ball of jelly (86 vertices) bouncing and ringing in four modes", true},
      {"noise", "a closed sphere (82 vertices) boiling under drifting gradient noise", true},
  };
  return shapes;
}

namespace {

// "blob, flag, ...": for the error naming the shapes there are.
std::string shape_names() {
  std::string names;
  for (const SyntheticShape& s : synthetic_shapes())
    names += (names.empty() ? "" : ", ") + std::string(s.name);
  return names;
}

}  // namespace

StatusOr<Animation> synthetic_animation(const std::string& name, const SyntheticOptions& options) {
  // Each shape is a grid of a x b vertices (plus `extra`), scaled up alike in both directions
  // to come near options.vertices.
  struct Grid {
    const char* name;
    int a, b, extra;
    Shape (*make)(int, int);
  };
  static const Grid kGrids[] = {{"blob", 6, 10, 2, blob},   {"flag", 9, 6, 0, flag},
                                {"tube", 10, 6, 2, tube},   {"twist", 8, 8, 0, twist},
                                {"cloth", 10, 9, 0, cloth}, {"waves", 9, 9, 0, waves},
                                {"jelly", 7, 12, 2, jelly}, {"noise", 8, 10, 2, noise}};
  const Grid* grid = nullptr;
  for (const Grid& g : kGrids)
    if (name == g.name) grid = &g;
  if (!grid)
    return Status(StatusCode::kInvalidArgument,
                  "'" + name + "' is not a synthetic shape (" + shape_names() + ")");
  if (options.frames < 2)
    return Status(StatusCode::kInvalidArgument, "a synthetic animation has 2 frames or more");
  int rows = grid->a, cols = grid->b;
  const size_t smallest = static_cast<size_t>(rows * cols + grid->extra);
  if (options.vertices > 0) {
    if (options.vertices < smallest || options.vertices > kMaxSyntheticVertices)
      return Status(StatusCode::kInvalidArgument,
                    name + " has " + std::to_string(smallest) + " to " +
                        std::to_string(kMaxSyntheticVertices) + " vertices, not " +
                        std::to_string(options.vertices));
    const double scale = std::sqrt(double(options.vertices - static_cast<size_t>(grid->extra)) /
                                   double(rows * cols));
    rows = std::max(rows, static_cast<int>(std::lround(rows * scale)));
    cols = std::max(cols, static_cast<int>(std::lround(cols * scale)));
  }
  const double values = double(rows * cols + grid->extra) * double(options.frames) * 3;
  if (values > double(kMaxSyntheticValues))
    return Status(StatusCode::kInvalidArgument, "a synthetic animation holds at most " +
                                                    std::to_string(kMaxSyntheticValues / 3) +
                                                    " vertex-frames");
  const Shape shape = grid->make(rows, cols);
  const size_t F = options.frames, V = shape.rest.size();
  Animation a;
  a.frames = F;
  a.mesh.faces = shape.faces;
  a.keys = uniform_keys(F);
  a.duration = static_cast<double>(F);
  std::vector<Vec3d> p(V), n;
  for (size_t f = 0; f < F; ++f) {
    // t from the frame index: the same numbers whatever F's keys are rounded to.
    const double t = static_cast<double>(f) / static_cast<double>(F - 1);
    for (size_t v = 0; v < V; ++v) p[v] = shape.move(shape.rest[v], t);
    for (const Vec3d& q : p) append(a.coords, q);
    if (options.normals) {
      vertex_normals(p, shape.faces, n);
      for (const Vec3d& q : n) append(a.normals, q);
      if (f == 0)
        for (const Vec3d& q : n) a.mesh.normals.push_back(to_float(q));
    }
    if (options.colors) {
      for (size_t v = 0; v < V; ++v) {
        const Vec3d c = vertex_color(shape.rest[v], t);
        append(a.colors, c);
        if (f == 0) a.mesh.colors.push_back(to_float(c));
      }
    }
    if (f == 0)
      for (const Vec3d& q : p) a.mesh.coords.push_back(to_float(q));
  }
  return a;
}

size_t boundary_edge_count(const std::vector<Face>& faces) {
  std::map<std::pair<int32_t, int32_t>, int> uses;
  for (const Face& f : faces)
    for (int k = 0; k < 3; ++k) {
      const int32_t a = f[static_cast<size_t>(k)], b = f[static_cast<size_t>((k + 1) % 3)];
      ++uses[{std::min(a, b), std::max(a, b)}];
    }
  return static_cast<size_t>(
      std::count_if(uses.begin(), uses.end(), [](const auto& e) { return e.second == 1; }));
}

}  // namespace famc
