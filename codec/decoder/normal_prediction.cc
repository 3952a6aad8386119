#include "codec/decoder/normal_prediction.h"

#include <cmath>

namespace famc::decoder {

namespace {
constexpr double kNormEpsilon = 0.00000001;

float dot(const Vec3f& a, const Vec3f& b) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}
}  // namespace

void normalise(Vec3f& v) {
  // x in double, y^2 and z^2 in float: the reference's precedence.
  const double sum = static_cast<double>(v[0]) * v[0] + v[1] * v[1] + v[2] * v[2];
  const float norm = static_cast<float>(std::pow(sum, 0.5));
  if (norm > kNormEpsilon)
    for (int c = 0; c < 3; ++c) v[c] /= norm;
}

Vec3f cross(const Vec3f& a, const Vec3f& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}

void tangent_basis(Vec3f& n, Vec3f& u, Vec3f& v) {
  normalise(n);
  static const Vec3f kAxes[3] = {{1.0f, 0.0f, 0.0f}, {0.0f, 1.0f, 0.0f}, {0.0f, 0.0f, 1.0f}};
  int best = 0;
  double best_dot = std::fabs(dot(n, kAxes[0]));
  for (int p = 1; p < 3; ++p) {
    const double d = std::fabs(dot(n, kAxes[p]));
    if (d > best_dot) {
      best = p;
      best_dot = d;
    }
  }
  const Vec3f& axis = kAxes[(best + 1) % 3];
  const float d = dot(n, axis);
  for (int c = 0; c < 3; ++c) u[c] = axis[c] - d * n[c];
  normalise(u);
  v = cross(n, u);
}

Vec3f predict_normal(int predictor, const Vec3f& n0, const SkinningModel* model, size_t index,
                     int frame) {
  if (predictor == 1) return model->predict(n0, index, frame, /*linear=*/true);
  if (predictor == 2) {
    Vec3f n = n0, u, v;
    tangent_basis(n, u, v);
    Vec3f us = model->predict(u, index, frame, true);
    Vec3f vs = model->predict(v, index, frame, true);
    normalise(us);
    normalise(vs);
    return cross(us, vs);
  }
  return n0;
}

}  // namespace famc::decoder
