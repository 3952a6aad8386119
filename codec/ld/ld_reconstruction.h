// The LD decoding process of one attribute (spec §2.6, §4.3): frames in coding order, each
// spatial layer's vertices in layer order, every value predicted from its already decoded
// neighbours ('from' vertices) in the same frame and in the reference frames, plus the
// dequantised residual. What comes out is the signal the LD carries: the motion-compensated
// residual (transform 2), the integer-lifted values (3, lossless) or the temporal DCT
// spectrum (4), one frame per LD frame in display order.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <vector>

#include "codec/ld/layered_decomposition.h"
#include "codec/ld/ld_frame_buffer.h"
#include "codec/status.h"
#include "codec/syntax/famc_syntax.h"

namespace famc {

using Vec3d = std::array<double, 3>;

enum class LDAttribute { kCoord, kNormal, kColor };

struct LDSignal {
  int frames = 0;
  size_t vertices = 0;
  std::vector<Vec3d> values;  // frames x vertices, display order
  Vec3d& at(int f, size_t v) { return values[static_cast<size_t>(f) * vertices + v]; }
  const Vec3d& at(int f, size_t v) const { return values[static_cast<size_t>(f) * vertices + v]; }
};

// `contents[j]`: the parsed buffer of frame j (coding order). `step`: the attribute's
// quantisation step (ignored when `lossless`). Vertices of layers that are not coded, or in
// no layer, stay 0. `threads` > 1: frames are decoded side by side where their references
// allow it (B frames), else the layers whose vertices do not depend on each other on that
// many threads (the same values either way).
// `feed`, when given, has the buffers parsed while the frames before them are reconstructed:
// frame j is reconstructed after feed->ready(j) returned OK (its error otherwise), and
// feed->done(j) is called after it, when its buffer is not needed any more.
struct LDFrameFeed {
  std::function<Status(size_t)> ready;
  std::function<void(size_t)> done;
};
// `sink`, when given, takes each frame as soon as it is reconstructed (the frames
// `temporal_layers` leaves out as zeros), from whichever thread decoded it, two at once when
// frames are decoded side by side: sink(f, values), f its display index, values its
// `vertices` values, valid during the call. The signal is then not kept (what is returned
// has no values): only the frames later ones predict from are held, a few frames' memory in
// place of the segment's.
using LDFrameSink = std::function<void(int, const Vec3d*)>;
StatusOr<LDSignal> reconstruct_ld_attribute(const syntax::LDSegment& ld,
                                            const std::vector<LDFrameContent>& contents,
                                            const LayeredDecomposition& decomposition,
                                            size_t vertices, LDAttribute attribute, double step,
                                            bool lossless, int temporal_layers = -1,
                                            int threads = 1, const LDFrameFeed* feed = nullptr,
                                            const LDFrameSink* sink = nullptr);

// The prediction of vertex `to` at display frame `f` from the values already in `rec`
// (spec §4.3): predictor 0 delta, 1 linear, 2 non-linear (local frame); frame type 0 I,
// 1 P (reference frame r0), 2 B (r0, r1). The encoder calls it too, so that its closed loop
// gives exactly the decoder's values.
Vec3d ld_predict(const LDSignal& rec, const std::vector<int32_t>& from, int32_t to, int predictor,
                 int type, int f, int r0, int r1);

// The predictor of a vertex under prediction mode 0..4, given its transmitted bit for modes
// 3 and 4 (1 = linear; 0 = non-linear for mode 3, delta for mode 4).
int ld_vertex_predictor(int mode, bool linear_bit);

// The lossless path's rounding of a prediction: floor(x + 0.5), as the reference.
double ld_round(double x);

// The value the decoder reconstructs: pred + q·step, or round(pred) + q when lossless.
Vec3d ld_reconstruct(const Vec3d& pred, const int32_t q[3], double step, bool lossless);

// Display index of every LD frame, checked: each within [0, frames) and each used once.
// `bad_frame`, if given, gets the frame (coding order) that breaks it.
StatusOr<std::vector<int>> ld_display_order(const syntax::LDSegment& ld, int* bad_frame = nullptr);

// Temporal level of every LD frame (coding order): 0 for I and P frames, and for a B frame
// one more than the finer of its two references, so that the frames below a level depend
// only on each other (hierarchical B frames).
std::vector<int> ld_temporal_levels(const syntax::LDSegment& ld);

}  // namespace famc
