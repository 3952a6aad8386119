// The LD predictions of one frame for the encoder's closed loop, for every prediction mode it
// tries: what a vertex's predictors take from the reference frames (their values, neighbour
// means and local frames) does not depend on the mode, so it is computed once a frame and
// shared by the five trial codings, which then add only what comes from the frame itself.
// Bit for bit what ld_predict (codec/ld/ld_reconstruction.h) gives: the same operations in
// the same order (tests/ld_encoder_test.cc holds the two together).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "codec/ld/layered_decomposition.h"
#include "codec/ld/ld_reconstruction.h"

namespace famc::encoder {

// A frame's place in the coding order: its display index, type (0 I, 1 P, 2 B) and
// references (display indices).
struct LDFrameRef {
  int display = 0, type = 0, r0 = 0, r1 = 0;
};

// The three predictors of spec §4.3.
enum LDPredictor : unsigned { kLDDelta = 1, kLDLinear = 2, kLDNonLinear = 4 };

class LDFramePredictor {
 public:
  // What a vertex's predictors take from a reference frame depends on that frame alone, and
  // a frame is the reference of several (an anchor of every B frame between it and the next):
  // kept, from the first frame of `order` that references it to the last, when prepare is
  // then called for the frames of `order` in turn (with the same `rec`, `d` and layers).
  void keep_references(const std::vector<LDFrameRef>& order);

  // The reference parts of every vertex of the first `coded_layers` layers of `d` for frame
  // `fr`, from `rec` (the reference frames as the decoder has reconstructed them), for the
  // predictors in `wanted` (LDPredictor bits; predict asks for no others).
  void prepare(const LDSignal& rec, const LayeredDecomposition& d, size_t coded_layers,
               const LDFrameRef& fr, unsigned wanted);

  // The predictors in `wanted` (LDPredictor bits) of the k-th vertex in coding order (layer
  // by layer), `cur` holding this frame's values as far as coded (0 elsewhere): out[0]
  // delta, out[1] linear, out[2] non-linear.
  void predict(size_t k, unsigned wanted, const Vec3d* cur, Vec3d out[3]) const;

 private:
  // What a predictor takes from one reference frame.
  struct Reference {
    Vec3d value, mean, offset;  // offset = value - mean
    Vec3d local;                // offset in the reference's local frame (when `rotated`)
    bool rotated = false;       // 3 or more neighbours and a local frame that is not canonical
  };
  // Every coded vertex's part of one reference frame, in coding order; `wanted`: for which
  // predictors.
  struct Table {
    unsigned wanted = 0;
    std::vector<Reference> refs;
  };
  struct Vertex {
    const std::vector<int32_t>* from = nullptr;
    const Reference* ref[2] = {nullptr, nullptr};
    Vec3d delta, linear_b;  // B frames: the delta prediction and the linear one's reference half
  };
  void fill(Table& t, const LDSignal& rec, const LayeredDecomposition& d, size_t coded_layers,
            int frame, unsigned wanted) const;
  int type_ = 0;
  std::vector<Vertex> vertices_;
  bool keep_ = false;
  std::vector<Table> kept_;     // by display frame (keep_references)
  std::vector<int> uses_left_;  // by display frame: the frames still to reference it
  std::vector<int> release_;    // kept tables no longer needed after the frame prepared last
  Table scratch_[2];            // the tables when not kept
};

}  // namespace famc::encoder
