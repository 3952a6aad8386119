// The LD encoder (transformType 2, 3, 4; spec §2.6, §4.3-4.5): codes the signal the layered
// decomposition carries for each animated attribute (coords, normals, colours) as one
// syntax::LDSegment: the segment header, optionally the transmitted decomposition (LD_auto),
// and every frame in coding order (I, P and hierarchical B frames) with its Vx3 blocks. The
// prediction loop is closed: every residual is taken against the values the decoder will have
// reconstructed, computed by the decoder's own predictor (ld_predict), so the reconstruction
// returned here equals the decoder's bit for bit.
#pragma once

#include <vector>

#include "codec/encoder/ld_frame_prediction.h"
#include "codec/ld/ld_reconstruction.h"
#include "codec/ld/ld_segment_layers.h"
#include "codec/mesh/static_mesh.h"
#include "codec/status.h"
#include "codec/syntax/famc_syntax.h"

namespace famc::encoder {

struct LDEncodeOptions {
  int layers = 1;         // LD_L: decomposed layers, 1..16
  int coded_layers = -1;  // LD_l: spatial layers coded, 1..layers (-1: all)
  // LD_auto: transmit the vertex layers and simplification modes (only meaningful with
  // layers >= 2; with one layer the decoder derives the base layer anyway and nothing is sent).
  bool transmit = false;
  // With transmit: the patches chosen by this cost (choose_transmitted_decomposition, the
  // cheapest `patch_fraction` of the candidates of each pass eligible) instead of the
  // reference encoder's traversal; empty: the reference's.
  PatchCost patch_cost;
  double patch_fraction = 1;
  // LD_P: an I frame every (LD_P + 1) * (LD_B + 1) frames; -1: only the first frame is I.
  int periodic_i = -1;
  // LD_B: B frames between anchors, LD_B + 1 a power of 2. Fewer are used when the offsets
  // of the frame headers would not fit their fields (the I period stays the same).
  int b_frames = 3;
  // The frames after the last anchor: a P anchor on the last frame and B frames between
  // (true), or the reference encoder's chain of P frames (false).
  bool close_tail = false;
  // LD_Pred 0..4 for every frame and attribute; -1: chosen per frame and attribute for the
  // fewest coded bytes (and, in modes 3 and 4, per vertex for the smaller residual), unless
  // one fixed mode codes the whole segment in fewer bytes, which is then used.
  int pred = -1;
  // With pred -1: also code the segment with each fixed mode and keep the smallest; only the
  // choice per frame runs when false.
  bool fixed_mode_passes = true;
  // The fixed modes tried: all five, or (false) the mode chosen for most frames only. For the
  // motion residual's frames (transformType 2) that is the only one that won on the test
  // animations (delta, tried always before, only where most frames chose it; elsewhere it
  // coded 1.5 to 3.5 times the bytes); for the lifted or DCT signals of transformType 3 and 4
  // the others win too (horse, DCT+LD: 115,159 bytes with them, 132,891 without).
  bool every_fixed_mode = true;
  // transformType 3: the signal is integer-valued and coded without loss, x = round(pred) + r.
  bool lossless = false;
  // The frame buffers only sized, not coded (zeros of the right sizes): the segment's bytes
  // and reconstruction are exact, for comparing configurations, but it must not be written.
  bool sized_only = false;
  // Threads for the trial codings of each frame and for the fixed-mode passes; the result
  // does not depend on it.
  int threads = 1;
  // Write newLayeredDecompositionNeeded = 0: keep the previous segment's decomposition (its
  // layer count then replaces `layers`, and nothing is transmitted).
  bool reuse_previous = false;
};

// One attribute's signal: frames x vertices values in display order (LD frame j is segment
// frame j + 1), and its quantisation step, written to the header (and not used when
// lossless). null: not animated.
struct LDAttributeInput {
  const std::vector<Vec3d>* values = nullptr;
  double step = 0;
};

struct LDEncoded {
  // Complete but for the size fields of the enclosing segment (finalize_sizes sets them; the
  // LD's own buffer sizes are already set).
  syntax::LDSegment ld;
  // What the decoder reconstructs (reconstruct_ld_attribute), display order; empty when the
  // attribute is not animated. Vertices outside the coded layers are 0.
  LDSignal coord, normal, color;
  SharedDecomposition decomposition;  // the one the decoder will use (for the next segment)
};

// `in`: coord, normal, colour. `previous`: the decomposition of the last earlier LD segment
// (needed with reuse_previous).
StatusOr<LDEncoded> encode_ld_segment(const StaticMesh& mesh, int frames,
                                      const LDAttributeInput in[3], const LDEncodeOptions& o,
                                      const SharedDecomposition& previous = nullptr);

// What the LD of a segment will use before anything is coded: the segment header with the
// transmitted decomposition (LD_auto), the decomposition both sides predict from, the frame
// headers in coding order (modes and buffers empty) and the number of spatial layers coded.
// The encoder fits its motion model to these (ld_motion_fit.h).
struct LDPlan {
  syntax::LDSegment ld;
  SharedDecomposition decomposition;
  std::vector<syntax::LDFrame> headers;
  size_t coded_layers = 0;
};
// `known`: the decomposition these options give, when the caller has it already (from an
// earlier plan with other frame options).
StatusOr<LDPlan> plan_ld_segment(const StaticMesh& mesh, int frames, const LDEncodeOptions& o,
                                 const SharedDecomposition& previous = nullptr,
                                 const SharedDecomposition& known = nullptr);

// The same as the overload above with the plan given.
StatusOr<LDEncoded> encode_ld_segment(const StaticMesh& mesh, int frames,
                                      const LDAttributeInput in[3], const LDEncodeOptions& o,
                                      LDPlan plan);

// The frames of the coding order, with their types and references as display indices.
std::vector<LDFrameRef> ld_frame_refs(const std::vector<syntax::LDFrame>& headers);

// The frame order of spec §4.5 in coding order, as LDFrame headers (prediction modes and
// buffers left empty): I at display 0, an anchor every LD_B + 1 frames (P from the previous
// anchor, or I every (LD_P + 1) * (LD_B + 1) frames), dyadic B frames between anchors, P
// frames from the previous frame after the last anchor (or, `close_tail`, a P anchor on the
// last frame and B frames between, halving the interval). Falls back to fewer B frames when
// an offset would not fit its field.
StatusOr<std::vector<syntax::LDFrame>> ld_frame_order(int frames, int periodic_i, int b_frames,
                                                      bool close_tail = false);

}  // namespace famc::encoder
