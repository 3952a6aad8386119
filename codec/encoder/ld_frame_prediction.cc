#include "codec/encoder/ld_frame_prediction.h"

#include <cmath>

namespace famc::encoder {

namespace {

// The vector operations of ld_reconstruction.cc, in its order of evaluation.
Vec3d add(const Vec3d& a, const Vec3d& b) {
  return {a[0] + b[0], a[1] + b[1], a[2] + b[2]};
}
Vec3d sub(const Vec3d& a, const Vec3d& b) {
  return {a[0] - b[0], a[1] - b[1], a[2] - b[2]};
}
Vec3d scale(const Vec3d& a, double s) {
  return {a[0] * s, a[1] * s, a[2] * s};
}
double dot(const Vec3d& a, const Vec3d& b) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}
Vec3d cross(const Vec3d& a, const Vec3d& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
void normalize(Vec3d& a) {
  const double n = std::sqrt(dot(a, a));
  if (n != 0) a = scale(a, 1.0 / n);
}

struct Basis {
  Vec3d x{1, 0, 0}, y{0, 1, 0}, z{0, 0, 1};
  bool canonical = true;
};

// The local frame of the triangle (m, p0, p1): the decoder's.
Basis local_basis(const Vec3d& m, const Vec3d& p0, const Vec3d& p1) {
  Vec3d z = cross(sub(p0, m), sub(p1, m));
  normalize(z);
  Vec3d x = sub(p0, m);
  normalize(x);
  Vec3d y = cross(z, x);
  normalize(y);
  Basis b;
  // norm(a) == 0 exactly when dot(a, a) == 0 (sqrt maps only zero to zero, NaN to NaN):
  // the decoder's test without its square roots.
  if (dot(z, z) == 0 || dot(x, x) == 0 || dot(y, y) == 0) return b;
  b.x = x;
  b.y = y;
  b.z = z;
  b.canonical = b.x == Vec3d{1, 0, 0} && b.y == Vec3d{0, 1, 0} && b.z == Vec3d{0, 0, 1};
  return b;
}

// Mean of the `from` values of `values` (0 when there are none).
template <class At>
Vec3d mean_of(const std::vector<int32_t>& from, At at) {
  Vec3d m{0, 0, 0};
  if (from.empty()) return m;
  for (int32_t u : from) m = add(m, at(static_cast<size_t>(u)));
  const double n = static_cast<double>(from.size());
  return {m[0] / n, m[1] / n, m[2] / n};
}

}  // namespace

void LDFramePredictor::prepare(const LDSignal& rec, const LayeredDecomposition& d,
                               size_t coded_layers, const LDFrameRef& fr, unsigned wanted) {
  type_ = fr.type;
  size_t count = 0;
  for (size_t l = 0; l < coded_layers; ++l) count += d.layers[l].vertices.size();
  vertices_.resize(count);
  size_t k = 0;
  const int refs[2] = {fr.r0, fr.r1};
  const bool means = wanted & (kLDLinear | kLDNonLinear), bases = wanted & kLDNonLinear;
  for (size_t l = 0; l < coded_layers; ++l) {
    const LDLayer& layer = d.layers[l];
    for (size_t i = 0; i < layer.vertices.size(); ++i) {
      Vertex& v = vertices_[k++];
      v.from = &layer.from[i];
      const std::vector<int32_t>& from = *v.from;
      for (int j = 0; j < fr.type && j < 2; ++j) {
        const int r = refs[j];
        Reference& ref = v.ref[j];
        ref.rotated = false;
        ref.value = rec.at(r, static_cast<size_t>(layer.vertices[i]));
        if (!means) continue;
        ref.mean = mean_of(from, [&](size_t u) -> const Vec3d& { return rec.at(r, u); });
        ref.offset = sub(ref.value, ref.mean);
        if (bases && from.size() >= 3) {
          const Basis br = local_basis(ref.mean, rec.at(r, static_cast<size_t>(from[0])),
                                       rec.at(r, static_cast<size_t>(from[1])));
          ref.rotated = !br.canonical;
          if (ref.rotated)
            ref.local = {dot(ref.offset, br.x), dot(ref.offset, br.y), dot(ref.offset, br.z)};
        }
      }
      if (fr.type == 2) {
        v.delta = scale(add(v.ref[0].value, v.ref[1].value), 0.5);
        if (means)
          v.linear_b = scale(
              sub(add(sub(v.ref[0].value, v.ref[0].mean), v.ref[1].value), v.ref[1].mean), 0.5);
      } else if (fr.type == 1) {
        v.delta = v.ref[0].value;
      } else {
        v.delta = {0, 0, 0};
      }
    }
  }
}

void LDFramePredictor::predict(size_t k, unsigned wanted, const Vec3d* cur, Vec3d out[3]) const {
  const Vertex& v = vertices_[k];
  if (wanted & kLDDelta) out[0] = v.delta;
  if (!(wanted & (kLDLinear | kLDNonLinear))) return;
  const std::vector<int32_t>& from = *v.from;
  const Vec3d m = mean_of(from, [&](size_t u) -> const Vec3d& { return cur[u]; });
  if (type_ == 0) {
    out[1] = out[2] = m;
    return;
  }
  if (wanted & kLDLinear)
    out[1] = type_ == 1 ? sub(add(m, v.ref[0].value), v.ref[0].mean) : add(m, v.linear_b);
  if (!(wanted & kLDNonLinear)) return;
  Basis bf;
  if (from.size() >= 3)
    bf = local_basis(m, cur[static_cast<size_t>(from[0])], cur[static_cast<size_t>(from[1])]);
  auto rotated = [&](const Reference& ref) {
    if (bf.canonical || !ref.rotated) return add(m, ref.offset);
    return add(m, add(add(scale(bf.x, ref.local[0]), scale(bf.y, ref.local[1])),
                      scale(bf.z, ref.local[2])));
  };
  out[2] = type_ == 1 ? rotated(v.ref[0]) : scale(add(rotated(v.ref[0]), rotated(v.ref[1])), 0.5);
}

}  // namespace famc::encoder
