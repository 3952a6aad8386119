// The non-linear LD predictor (spec §4.3) and the reconstruction after it, for up to eight
// vertices at once in vector lanes: the kernel the reconstruction takes for the frames whose
// every vertex is predicted non-linearly (prediction mode 2), where the scalar predictor's
// chain of divisions and square roots, one vertex after the other, is most of the decoding
// time. Each lane does the scalar code's operations in its order (no fused multiply-add, the
// same divisions), so the values are the same to the bit.
#pragma once

#include <cstdint>

#include "codec/ld/ld_reconstruction.h"

namespace famc::ld {

// A vertex's terms in a reference frame, as the predictions of later frames use them: the
// mean of its 'from' vertices there, and its offset from that mean in that frame's local
// basis (kLocalTerm), or the offset itself where that basis is canonical (kOffsetTerm).
struct ReferenceTerms {
  Vec3d mean, local;
};
enum TermState : uint8_t { kNoTerms, kMeanTerm, kLocalTerm, kOffsetTerm };

inline constexpr int kBatchLanes = 8;

// Up to kBatchLanes vertices of one layer that do not depend on each other (none is predicted
// from another): lane k is the vertex `to[k]`, the `index[k]`-th of its layer (its residuals
// are at 3 * index[k]), at place `at[k]` in the decoding order (its terms), predicted from
// `count[k]` vertices. Slot j of its 'from' list is at from[from_at + j * kBatchLanes + k];
// `slots` is the longest list (lanes with shorter ones repeat a valid vertex there).
struct VertexBatch {
  int32_t to[kBatchLanes];
  int32_t index[kBatchLanes];
  int32_t at[kBatchLanes];
  int32_t count[kBatchLanes];
  uint32_t from_at = 0;
  int32_t lanes = 0;
  int32_t slots = 0;
};

// What the vertices of one frame are decoded from and into. A reference's terms and states
// (`terms0`, `state0`; `terms1`, `state1`) are those kept of it: the kernel reads what is
// there and declines where something is missing. `own_*` is where this frame's terms are kept
// (null: not kept).
struct BatchFrame {
  const Vec3d* const* frames;  // by display index
  int f = 0, type = 0, r0 = 0, r1 = 0;
  const ReferenceTerms* terms0 = nullptr;
  const uint8_t* state0 = nullptr;
  const ReferenceTerms* terms1 = nullptr;
  const uint8_t* state1 = nullptr;
  ReferenceTerms* own_terms = nullptr;
  uint8_t* own_state = nullptr;
  const int32_t* residuals = nullptr;  // the layer's, 3 a vertex
  const int32_t* from = nullptr;       // the layer's batched 'from' lists
  double step = 0;
  bool lossless = false;
  Vec3d* out = nullptr;  // frames[f]
};

// Whether this processor runs the kernel (AVX-512 F), and whether the reconstruction takes it
// (on where supported; the tests and the bench turn it off to compare with the scalar code).
bool nonlinear_batch_supported();
bool nonlinear_batch_enabled();
void enable_nonlinear_batch(bool on);

// Predicts and reconstructs the batch's vertices in frame `a.f` as the scalar non-linear
// predictor would, writing their values (and terms, where kept). False, having written
// nothing, when a reference's terms the lanes need are not kept (the caller then decodes the
// vertices one by one), or when the kernel is not supported. `ahead`, if given, is a batch
// to come, whose reads are started.
bool decode_nonlinear_batch(const BatchFrame& a, const VertexBatch& b,
                            const VertexBatch* ahead = nullptr);

}  // namespace famc::ld
