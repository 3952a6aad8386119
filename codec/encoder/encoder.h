// The FAMC encoder: an animation in, a stream the decoder accepts out, in any of the five
// transform modes, with the motion model designed here (motion-based segmentation into
// clusters, per-cluster affine transforms, least-squares animation weights) and rate control
// (largest error allowed, or bits per vertex per frame). Deterministic: the same input and
// options give the same bytes.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "codec/mesh/animation.h"
#include "codec/status.h"

namespace famc::encoder {

struct EncodeOptions {
  // sizeAnimSeg: keys per segment; 0 = 64, and an animation of 65 to 128 keys also in one
  // segment, kept if smaller.
  int segment_size = 0;
  int transform = 1;  // 0 lifting, 1 DCT, 2 LD, 3 lifting+LD, 4 DCT+LD; -1 = the smallest
  // Motion model: clusters K (0 = chosen from the motion), or a given partition.
  int clusters = 0;
  std::vector<int32_t> partition;  // one cluster id per vertex; overrides `clusters`
  double ratio_weights = -1;       // fraction of vertices with explicit weights; < 0: chosen
  // Quantisation (the reference's parameters): bits of the affine control points, of the
  // residuals of coordinates (DCT/lifting: bits of the unit; LD: step = diagonal / 2^q),
  // normals and colours.
  // q_affine 0: 12, or finer with max_error (levels at most max_error / affine_fraction apart).
  int q_affine = 0, q_coord = 10, q_normal = 8, q_color = 8;
  double affine_fraction = 4;
  // Layered decomposition.
  bool ld_auto = false;      // transmit the decomposition (LD_auto)
  int ld_layers = 0;         // LD_L; 0 = the better of 1 and 3, chosen on the first segment
  int ld_coded_layers = -1;  // LD_l (-1 = all)
  int ld_p = -1;             // LD_P: an I frame every (LD_P+1)(LD_B+1) frames; -1 = only the first
  int ld_b = -1;             // LD_B; -1 = the better of 1 and 3, chosen on the first segment
  int ld_pred = -1;          // LD_Pred 0..4, -1 = chosen per frame
  // Quality layers of the DCT/lifting residuals: frequency bands, and how many are coded.
  // snr_layers 0: every band coded, in the count (1 to 16) that codes each unit smallest.
  int snr_layers = 0, snr_coded_layers = 1;
  int normal_pred = 1;  // 0 delta, 1 skinning, 2 tangent skinning, 3 chosen per normal
  // Rate control (0 = off): the largest coordinate error allowed over every frame, vertex and
  // axis; or the rate, in bits per vertex per frame.
  double max_error = 0;
  double target_bpvf = 0;
  int threads = 0;  // 0 = one per hardware thread; the output does not depend on it
  // Called after each segment with (segments done, segments in all).
  std::function<void(size_t, size_t)> progress;
};

// Sets the options from the reference encoder's 18 numbers, in its order: sizeAnimSeg
// transform globalRMSE ratioWeights qAT qCoord qNormal qColor qOther LD_auto LD_L LD_l LD_P
// LD_B LD_Pred SNR_L SNR_l Normal_Pred. globalRMSE -1 means "the partition given", which the
// caller supplies in options.partition; otherwise one cluster.
Status apply_reference_args(const std::string& numbers, EncodeOptions& options);

struct EncodeResult {
  std::vector<uint8_t> stream;
  // The encoder's reconstruction: what a decoder outputs, frame-major like Animation.
  std::vector<float> coords, normals, colors;
  double max_error = 0;  // largest |reconstruction - input| over every coordinate
  int transform = 0;     // the mode used
  int clusters = 0;      // of the first segment
  size_t segments = 0;
};

StatusOr<EncodeResult> encode_animation(const Animation& animation, const EncodeOptions& options);

inline constexpr int kDefaultSegmentSize = 64;  // the reference encoder's usual sizeAnimSeg

}  // namespace famc::encoder
