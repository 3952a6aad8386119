// Encoding one animation segment: the motion model (global motion, partition, per-cluster
// affine control points, animation weights), designed once, then the residuals in the chosen
// transform mode at a given quantisation, with the reconstruction the decoder will output.
// The motion model is reconstructed with the decoder's own functions, so that the residuals
// are taken against exactly the prediction the decoder adds back.
#pragma once

#include <cstddef>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <tuple>
#include <vector>

#include "codec/decoder/skinning_model.h"
#include "codec/decoder/temporal_dct.h"
#include "codec/encoder/encoder.h"
#include "codec/encoder/ld_encoder.h"
#include "codec/encoder/motion_segmentation.h"
#include "codec/encoder/residual_unit_encoder.h"
#include "codec/famc_stream.h"
#include "codec/ld/ld_segment_layers.h"
#include "codec/mesh/animation.h"
#include "codec/status.h"
#include "codec/syntax/famc_syntax.h"

namespace famc::encoder {

// Of the box around the points (0 for none).
double bounding_box_diagonal(const std::vector<Vec3f>& points);

// How the coordinate residuals are quantised. quantum > 0: the level spacing (DCT: of the
// coefficients; lifting: of the samples; LD: its step); 0: the reference's rule from q_coord.
struct CoordQuantisation {
  double quantum = 0;     // the rate control's starting guess, when it searches
  int nbits = 0;          // with quantum 0: the reference's rule at these bits (0: q_coord)
  double rule_scale = 1;  // with quantum 0: each axis's spacing this times the rule's
  double deadzone = 0;    // DCT only
  // > 0: the levels of each coordinate signal chosen within this max error
  // (bounded_quantisation.h). DCT: from the rounding at `quantum`, which may then be coarser
  // than rounding alone allows, checked on the decoder's arithmetic; lifting: each sample's
  // level any within the bound (in double: the caller checks), which pays where `quantum`
  // is finer than twice the bound.
  double bound = 0;
  bool repair_only = false;  // DCT with a bound: the levels only repaired into it, not trimmed
  // LD modes: decomposition layers and B frames (0 and -1: the options' values).
  int ld_layers = 0;
  int ld_b = -1;
  // Mode 2: > 0 refits the affine transforms to the LD predictors (ld_motion_fit.h), their
  // control points' levels this fraction of the LD step apart (unless the options set
  // q_affine); 0 keeps the motion model's position fit.
  double ld_affine_step_fraction = 0;
  // LD: only the predictor choice per frame, not the fixed-mode passes (LDEncodeOptions), and
  // the frame buffers sized, not coded: for comparing configurations (the segment's bytes and
  // reconstruction are exact, its stream is not: EncodedSegment::sized_only).
  bool ld_quick = false;
  // Quick mode-2 trials of a longer segment: only the LD frames of the first `ld_window`
  // frames coded (an exact prefix of the whole coding when ld_window - 1 is a multiple of the
  // anchor spacing), the others' bytes extrapolated from them; the motion model and its side
  // information are the whole segment's. The reconstruction covers the window. 0: all frames.
  int ld_window = 0;
  // Threads of the LD coding (0: the options'); trials that run side by side take one each.
  int ld_threads = 0;
  // LD with 2 or more layers: the decomposition transmitted, its patches chosen for the
  // motion (SegmentEncoder::ld_patch_cost) instead of derived from the connectivity.
  bool ld_chosen_patches = false;
};

// A residual unit as coded in one band, with the prediction chosen for it (recode_bands).
struct CodedUnit {
  QuantisedUnit unit;
  std::vector<VectorPrediction> predictions;
};

struct EncodedSegment {
  syntax::AnimationSegment seg;                // sizes set
  std::vector<float> coords, normals, colors;  // the reconstruction, F x count x 3
  double max_error = 0;                        // largest |coords - input|
  double quantum = 0, deadzone = 0;            // the coordinate quantisation's
  int rule_nbits = 0;  // DCT: > 0 when the reference's rule at these bits gave it
  size_t bytes = 0;
  SharedDecomposition ld;   // LD modes: the decomposition the decoder will keep
  bool sized_only = false;  // the LD frame buffers are placeholders: never write the segment
  // DCT and lifting with the band count left to the encoder (snr_layers 0): the coordinate
  // unit, then the normal and colour units when animated, as quantised (for recode_bands).
  std::vector<CodedUnit> units;
};

// DCT and lifting with every band coded: the residual units recoded in the band counts that
// code them smallest (encode_unit_layers_best_bands), the segment's sizes set again. The
// levels stay, and with them the reconstruction and its error. Nothing without `units`.
Status recode_bands(EncodedSegment& e, const StreamState& state);

class SegmentEncoder {
 public:
  // Keys [first, first + frames) of the animation.
  SegmentEncoder(const Animation& animation, const EncodeOptions& options, size_t first,
                 int frames);

  // The clusters: `labels` (one per vertex, ids below K), or chosen from the motion when
  // empty (options.clusters, 0 = automatic). `memo`: shared with the other models of the same
  // segment (their segmentations computed once).
  Status design_motion_model(std::vector<int32_t> labels, SegmentationMemo* memo = nullptr);

  int clusters() const { return clusters_; }
  const std::vector<int32_t>& labels() const { return labels_; }

  // The largest coordinate error of DCT (1) or lifting (0) coding at `q`, without entropy
  // coding (it changes nothing in the reconstruction): for rate control.
  double residual_error(int transform, const CoordQuantisation& q) const;

  // The whole segment in `transform` mode. `state`: what the earlier segments hand on;
  // `previous_ld`: the last LD segment's decomposition (may be null).
  StatusOr<EncodedSegment> encode(int transform, const CoordQuantisation& q,
                                  const StreamState& state,
                                  const SharedDecomposition& previous_ld) const;

  double diagonal() const { return diagonal_; }
  // estimated_level_bits of the coordinate unit at `q` (cheap: no prediction search, no
  // entropy coding), for deciding which quantisations are worth coding.
  double level_cost(int transform, const CoordQuantisation& q) const;
  // The largest |coefficient| of the coordinate residual's temporal DCT.
  double largest_coefficient() const;
  // The largest |coordinate| of the segment's frames (for float rounding margins).
  double largest_coordinate() const;

 private:
  StatusOr<EncodedSegment> encode_residual_units(int transform, const CoordQuantisation& q,
                                                 EncodedSegment out) const;
  StatusOr<EncodedSegment> encode_ld(int transform, const CoordQuantisation& q,
                                     const SharedDecomposition& previous_ld,
                                     EncodedSegment out) const;
  // The control points of `fits` (frame-major, as fit_cluster_affines gives them), quantised
  // (level spacing `quantum`, or 0: the options' rule), and the transforms they decode to set
  // in `model`; returns the quantised unit, which code_affine_transforms codes (the model
  // does not depend on the coding, which may run beside what uses it).
  QuantisedUnit set_affine_transforms(const std::vector<AffineFit>& fits,
                                      decoder::SkinningModel& model, double quantum = 0) const;
  static void code_affine_transforms(const QuantisedUnit& unit, syntax::ScalableResiduals& header);
  // targets_ less the prediction of `model` (finished), F x V x 3 in vertex order: of the
  // first `frames` frames (0: all); or as one Vec3d per vertex and frame (what the LD codes).
  std::vector<double> motion_residual(const decoder::SkinningModel& model, int frames = 0) const;
  std::vector<Vec3d> motion_residual3(const decoder::SkinningModel& model, int frames) const;
  // put(vertex-frame index k V + v, axis, residual) for each sample of both.
  template <class Put>
  void for_motion_residual(const decoder::SkinningModel& model, int frames, Put put) const;
  void normal_residuals(std::vector<double>& out) const;  // natural order, sample-major
  void color_residuals(std::vector<double>& out) const;
  double coord_error(const std::vector<float>& coords) const;
  // The coordinate residual unit quantised at `q` (DCT: of the cached spectrum).
  QuantisedUnit coord_unit(int transform, const CoordQuantisation& q) const;
  // coord_error of the DCT unit `u`'s reconstruction, without building it; with `errors`,
  // also every sample's signed error (SignalErrors' layout, the unit's vector order).
  double dct_error(const QuantisedUnit& u, std::vector<double>* errors = nullptr) const;

  // fit_affines_for_ld of one LD configuration, for the trials and the coding that share it
  // (on `threads`: the same fits on any number).
  struct LDFitKey {
    int layers, coded_layers, b_frames, periodic_i;
    bool reuse;
    int transmit;  // 0 derived, 1 the reference's patches transmitted, 2 chosen ones
    double step;
    int window;  // fit_affines_for_ld's: a quick trial's, or 0
    bool operator<(const LDFitKey& o) const {
      return std::tie(layers, coded_layers, b_frames, periodic_i, reuse, transmit, step, window) <
             std::tie(o.layers, o.coded_layers, o.b_frames, o.periodic_i, o.reuse, o.transmit,
                      o.step, o.window);
    }
  };
  using LDFits = std::shared_ptr<const std::vector<AffineFit>>;
  StatusOr<LDFits> ld_fits(const LDFitKey& key, const LDPlan& plan, int threads) const;
  // The cost of removing v in a chosen decomposition (choose_transmitted_decomposition): how
  // far its motion residual strays from its ring's mean, frame to frame.
  double ld_patch_cost(int32_t v, const std::vector<int32_t>& ring) const;
  // The eligible fraction of each pass's patch centres (famc bench rd's dog at 3 chosen
  // layers: 0.4, 0.5, 0.6 give 29,711, 29,719, 29,726 bytes; all eligible, with the modes
  // choose_mode picks, 30,641 against 29,928 at 0.5).
  static constexpr double kChosenPatchFraction = 0.5;
  // plan_ld_segment, once per configuration (`previous` is the same for every call).
  StatusOr<LDPlan> ld_plan(const LDEncodeOptions& lo, const SharedDecomposition& previous) const;

  const Animation& anim_;
  const EncodeOptions& opt_;
  size_t first_;
  int frames_;
  double diagonal_ = 0;
  std::unique_ptr<decoder::DctBasis> basis_;
  syntax::AnimationSegment header_;  // everything up to the residuals
  std::vector<Vec3f> centred0_;
  std::vector<Vec3f> motion_;
  std::vector<int32_t> labels_;
  int clusters_ = 1;
  std::vector<decoder::ClusterRest> rest_;
  bool explicit_weights_ = false;
  std::vector<float> targets_;  // frames less the decoded global motion, F x V x 3
  decoder::SkinningModel model_;
  std::vector<int32_t> traversal_;
  std::vector<int32_t> normal_predictors_;
  std::vector<double> residual_;        // x - g - prediction, F x V x 3, natural order
  std::vector<Vec3f> prediction_;       // model_.predict of each frame and vertex, F x V
  std::vector<double> coord_values_;    // the same in traversal order (the unit's vectors)
  std::vector<double> coord_spectrum_;  // its temporal DCT, coefficient-major
  mutable std::mutex ld_fits_mutex_;    // trials run on several threads
  mutable std::map<LDFitKey, LDFits> ld_fits_;
  mutable std::map<std::tuple<int, int, int, bool, int, int, bool>, LDPlan> ld_plans_;
};

}  // namespace famc::encoder
