// The vector arithmetic and the local frame of the LD non-linear predictor (spec §4.3), shared
// by the decoder (ld_reconstruction.cc) and the encoder's trial predictions
// (codec/encoder/ld_frame_prediction.cc), which must give the decoder's values bit for bit: one
// definition keeps the operations and their order the same in both.
#pragma once

#include <cmath>

#include "codec/ld/ld_reconstruction.h"

namespace famc::ld {

inline Vec3d add(const Vec3d& a, const Vec3d& b) {
  return {a[0] + b[0], a[1] + b[1], a[2] + b[2]};
}
inline Vec3d sub(const Vec3d& a, const Vec3d& b) {
  return {a[0] - b[0], a[1] - b[1], a[2] - b[2]};
}
inline Vec3d scale(const Vec3d& a, double s) {
  return {a[0] * s, a[1] * s, a[2] * s};
}
inline double dot(const Vec3d& a, const Vec3d& b) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}
inline Vec3d cross(const Vec3d& a, const Vec3d& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
// Leaves a zero vector as it is. Returns whether the result's norm is non-zero, without
// computing it where it is known: a finite non-zero norm leaves a component of magnitude
// 1/sqrt(3) or more (or infinities and NaNs, when 1/n overflows).
inline bool normalize(Vec3d& a) {
  const double n = std::sqrt(dot(a, a));
  if (n != 0) a = scale(a, 1.0 / n);
  if (std::isfinite(n)) return n != 0;
  return std::sqrt(dot(a, a)) != 0;
}

struct LocalBasis {
  Vec3d x{1, 0, 0}, y{0, 1, 0}, z{0, 0, 1};
  bool canonical = true;
};

// The local frame of a vertex's neighbourhood at one time: z the normal of the triangle
// (m, p0, p1), x the direction from m to p0, y = z x x, all normalised. Any degenerate axis
// gives the canonical basis. (Not the fan-normal basis of the reference's PointUtils: the
// streams are decoded with this one.)
inline LocalBasis local_basis(const Vec3d& m, const Vec3d& p0, const Vec3d& p1) {
  Vec3d z = cross(sub(p0, m), sub(p1, m));
  const bool z_ok = normalize(z);
  Vec3d x = sub(p0, m);
  const bool x_ok = normalize(x);
  Vec3d y = cross(z, x);
  const bool y_ok = normalize(y);
  LocalBasis b;
  if (!z_ok || !x_ok || !y_ok) return b;
  b.x = x;
  b.y = y;
  b.z = z;
  b.canonical = b.x == Vec3d{1, 0, 0} && b.y == Vec3d{0, 1, 0} && b.z == Vec3d{0, 0, 1};
  return b;
}

}  // namespace famc::ld
