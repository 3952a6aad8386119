// Normal prediction (maskPred / normalPredictors): 0 the frame-0 normal, 1 the normal skinned
// with the linear parts of the affine transforms, 2 tangent skinning (two tangents skinned,
// normalised, crossed). The vector helpers keep the reference's float operation order
// (MathTools), including its norm: a double square root of a partly single-precision sum.
#pragma once

#include "codec/decoder/skinning_model.h"
#include "codec/mesh/static_mesh.h"

namespace famc::decoder {

// Divides by the norm when it exceeds 1e-8 (else leaves the vector as it is).
void normalise(Vec3f& v);
Vec3f cross(const Vec3f& a, const Vec3f& b);
// Normalises n in place and builds u, v orthogonal to it: u from the axis after the one n
// is closest to, made orthogonal to n and normalised; v = n x u.
void tangent_basis(Vec3f& n, Vec3f& u, Vec3f& v);

// The predicted normal before the final normalisation; `n0` is the normalised frame-0
// normal, `index` the normal's index (the reference weights normal i with vertex i's weights).
Vec3f predict_normal(int predictor, const Vec3f& n0, const SkinningModel* model, size_t index,
                     int frame);

}  // namespace famc::decoder
