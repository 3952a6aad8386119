// Inverse motion compensation (spec §2.7), shared by the decoder and by the encoder's
// reconstruction so that both compute every float the same way: coordinates are the residual
// plus the skinning prediction plus the global motion; normals are the residual plus the
// normalised predicted normal, normalised.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <vector>

#include "codec/decoder/scalable_residuals.h"
#include "codec/decoder/skinning_model.h"
#include "codec/decoder/temporal_dct.h"
#include "codec/ld/ld_reconstruction.h"
#include "codec/mesh/static_mesh.h"

namespace famc::decoder {

// What coordinate compensation needs from the skinning model of a segment.
struct MotionContext {
  const SkinningModel* model = nullptr;
  const std::vector<Vec3f>* centred0 = nullptr;     // frame 0 less its barycentre
  const std::vector<Vec3f>* motion = nullptr;       // g[f - 1], f = 1..F
  const std::vector<int32_t>* traversal = nullptr;  // vertex of each residual vector
};

// Frames 1..F of the coordinates from a residual unit, out[(f-1) * V * 3 + v * 3 + c]
// (resized): predict_coords, then add_coord_residuals.
void compensate_coords(const UnitCoefficients& q, const syntax::ScalableResiduals& h, bool dct,
                       const DctBasis& basis, const MotionContext& m, int threads,
                       std::vector<float>& out);

// The skinning prediction of frames 1..F, out[(f-1) * V * 3 + v * 3 + c] (resized). It needs
// the model alone: the decoder computes it while the residuals are decoded.
void predict_coords(const MotionContext& m, int frames, std::vector<float>& out, int threads = 1);
// Frames begin + 1 .. end of it into `out`, sized for them all.
void predict_frames(const MotionContext& m, size_t begin, size_t end, float* out);

// `out` holding predict_coords' values, adds the residual unit's samples and the global
// motion in place. DCT: a float sum; lifting: the double residual plus the prediction,
// rounded once (as the reference's LiftCodec); then + g in float. Each vertex is one vector,
// so threads write disjoint vertices.
void add_coord_residuals(const UnitCoefficients& q, const syntax::ScalableResiduals& h, bool dct,
                         const DctBasis& basis, const MotionContext& m, int threads,
                         std::vector<float>& out);

// Normal n at frame f (1..F): the residual added to the normalised prediction component by
// component through `add(index into out, predicted component)`, normalised. `model` may be
// null when the coordinates are not animated (then every predictor must be 0).
void compensate_normals(const std::vector<Vec3f>& normals0, const std::vector<int32_t>& predictors,
                        const SkinningModel* model, int frames,
                        const std::function<float(size_t, float)>& add, std::vector<float>& out);

// `count` LD values as floats, 3 a vertex: the reference keeps the LD result in its float
// animation before anything else.
inline void ld_values_as_floats(const Vec3d* x, size_t count, float* out) {
  for (size_t i = 0; i < count; ++i)
    for (size_t c = 0; c < 3; ++c) out[i * 3 + c] = static_cast<float>(x[i][c]);
}

// LD segments: the attribute's LD signal as floats (`signal`, display order, 3 values a
// vertex, as the reference keeps it in its float animation) turned into the samples motion
// compensation adds to: as it is (transformType 2), after the inverse DCT (4), or after the
// inverse integer lifting and dequantisation by `lift` (3).
StatusOr<std::vector<float>> ld_attribute_samples(std::vector<float> signal, size_t count,
                                                  int frames, int transform_type,
                                                  const DctBasis& basis,
                                                  const syntax::LiftLDQuant& lift, int threads);
// The same from a whole signal (the encoder's reconstruction).
StatusOr<std::vector<float>> ld_attribute_samples(const LDSignal& rec, int transform_type,
                                                  const DctBasis& basis,
                                                  const syntax::LiftLDQuant& lift, int threads);

// LD segments of transformType 2, `frame` holding predict_coords' values of display frame k
// (0-based): coordinates = the LD value `x[v]` as float + prediction, then + global motion,
// in float, in place (as ld_attribute_samples, then compensate_ld_coords).
void add_ld_coords(const Vec3d* x, const MotionContext& m, size_t k, float* frame);

// LD segments: coordinates = sample + prediction, then + global motion, in float
// (m.traversal unused: the LD signal is in vertex order). In place: `out` takes the samples'
// memory (no fresh pages to fault in).
void compensate_ld_coords(std::vector<float> samples, const MotionContext& m, int frames,
                          std::vector<float>& out, int threads = 1);

}  // namespace famc::decoder
