#include "codec/decoder/segment_decoder.h"

#include <algorithm>
#include <cmath>
#include <condition_variable>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>
#include <type_traits>

#include "codec/coverage/coverage.h"
#include "codec/coverage/syntax_coverage.h"
#include "codec/decoder/global_motion.h"
#include "codec/decoder/motion_compensation.h"
#include "codec/decoder/normal_prediction.h"
#include "codec/decoder/parallel.h"
#include "codec/decoder/scalable_residuals.h"
#include "codec/decoder/skinning_model.h"
#include "codec/decoder/temporal_dct.h"
#include "codec/decoder/vertex_traversal.h"
#include "codec/entropy/normal_predictor_coder.h"
#include "codec/entropy/partition_coder.h"
#include "codec/entropy/weights_coder.h"
#include "codec/ld/ld_frame_buffer.h"
#include "codec/ld/ld_reconstruction.h"
#include "codec/validate/rules.h"

namespace famc::decoder {

namespace {

using syntax::AnimationSegment;
using syntax::CabacBlock;
using syntax::ScalableResiduals;

// The thread LD frame buffers are parsed on, kept for the process (one thread start, not
// one per LD segment). Parsers on several decoding threads take turns on it.
SerialWorker& parsing_thread() {
  static SerialWorker worker;
  return worker;
}

// Parses LD frame buffers in order, on the parsing thread (`threaded`) at most `ahead` frames
// past the last one done with, or else when a frame is asked for.
class FrameParser {
 public:
  FrameParser(size_t frames, size_t ahead, bool threaded, std::function<Status(size_t)> parse)
      : frames_(frames), ahead_(ahead), threaded_(threaded), parse_(std::move(parse)) {
    if (threaded_)
      parsing_thread().submit([this] {
        run();
        std::lock_guard<std::mutex> lock(mutex_);
        finished_ = true;
        changed_.notify_all();
        return true;
      });
  }
  ~FrameParser() {
    if (!threaded_) return;
    std::unique_lock<std::mutex> lock(mutex_);
    stop_ = true;
    changed_.notify_all();
    changed_.wait(lock, [this] { return finished_; });  // run() is done with this object
  }
  // OK when frame j is parsed; the first error otherwise, if it was at frame j or before.
  Status ready(size_t j) {
    if (!threaded_) {
      while (parsed_ <= j && error_.ok()) {
        error_ = parse_(parsed_);
        if (error_.ok()) ++parsed_;
      }
      return parsed_ > j ? Status() : error_;
    }
    std::unique_lock<std::mutex> lock(mutex_);
    changed_.wait(lock, [&] { return parsed_ > j || failed_; });
    return parsed_ > j ? Status() : error_;
  }
  void done(size_t j) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      released_ = std::max(released_, j + 1);
    }
    changed_.notify_all();
  }

 private:
  void run() {
    for (size_t j = 0; j < frames_; ++j) {
      {
        std::unique_lock<std::mutex> lock(mutex_);
        changed_.wait(lock, [&] { return stop_ || j < released_ + ahead_; });
        if (stop_) return;
      }
      Status st = parse_(j);
      std::lock_guard<std::mutex> lock(mutex_);
      if (!st.ok()) {
        error_ = std::move(st);
        failed_ = true;
      } else {
        parsed_ = j + 1;
      }
      changed_.notify_all();
      if (failed_) return;
    }
  }

  const size_t frames_, ahead_;
  const bool threaded_;
  std::function<Status(size_t)> parse_;
  std::mutex mutex_;
  std::condition_variable changed_;
  size_t parsed_ = 0, released_ = 0;
  bool failed_ = false, stop_ = false, finished_ = false;
  Status error_;
};

// Frames the parser may run ahead of the reconstruction: enough to keep it busy.
constexpr size_t kFramesAhead = 4;

class SegmentDecoder {
 public:
  SegmentDecoder(const SegmentInput& in, const StaticMesh& mesh, const DecodeOptions& opt,
                 Diagnostics& diag)
      : in_(in), seg_(*in.segment), mesh_(mesh), opt_(opt), diag_(diag) {}

  StatusOr<DecodedSegment> run();

 private:
  size_t offset_of(const std::string& element) const {
    if (in_.offsets) {
      auto it = in_.offsets->find(element);
      if (it != in_.offsets->end()) return it->second;
    }
    return in_.byte_offset;
  }
  std::string sym(const std::string& name) const {
    return "seg[" + std::to_string(in_.index) + "]." + name;
  }
  BlockRef block(const CabacBlock& b, const std::string& element) const {
    return {&b, element, offset_of(element + ".cabac_size") + 4};  // the payload's first byte
  }
  UnitRef unit(const ScalableResiduals& h, const std::string& element,
               std::vector<const CabacBlock*> layers) const {
    UnitRef u{&h, element, offset_of(element + ".nbits"), {}};
    for (size_t l = 0; l < layers.size(); ++l)
      u.layers.push_back(block(*layers[l], element + ".layer[" + std::to_string(l) + "]"));
    return u;
  }
  Status check_floats(const ScalableResiduals& h, const std::string& element);

  Status decode_skinning();
  Status decode_normal_predictors();
  // Transform types 2, 3, 4: the LD signal of every attribute, then its temporal inverse.
  Status decode_ld();
  // The LD signal of one attribute as floats, sample-major [k][i * 3 + c], in the domain the
  // motion compensation adds to (after the inverse lifting or DCT of types 3 and 4).
  // `predicted`, given for the coordinates of transformType 2, holds predict_coords' values:
  // the result is then the compensated coordinates, made in place.
  StatusOr<std::vector<float>> ld_samples(LDAttribute a, size_t count, double step,
                                          const syntax::LiftLDQuant& lift,
                                          std::vector<LDFrameContent>& contents, bool last,
                                          const LDFrameFeed* feed,
                                          BackgroundJob* predicting = nullptr,
                                          std::vector<float>* predicted = nullptr);
  void compensate_ld(std::vector<float> coords, bool coords_compensated,
                     const std::vector<float>& normals, std::vector<float> colors);
  Status keep_temporal_layers();
  // Normal n at frame f: residual + normalised prediction, normalised; `add(at, p)` sums one
  // component as the mode does.
  template <class Add>
  void compensate_normals(Add add);
  Status reconstruct_coords();
  Status reconstruct_normals();
  Status reconstruct_colors();

  // Residual samples of a unit, sample-major [k][v * 3 + c]: float for DCT, double for lifting.
  struct Samples {
    std::vector<float> dct;
    std::vector<double> lift;
    double at(size_t i) const { return dct.empty() ? lift[i] : dct[i]; }
  };
  // `coord_zeros`: the zeros of the coordinates' first block (decode_residual_block).
  Status decode_residuals(const std::function<std::vector<int32_t>(size_t)>& coord_zeros);
  Samples residual_samples(int which);  // 0 coordinates, 1 normals, 2 colours
  static constexpr const char* kUnitNames[3] = {"coordResiduals", "normalResiduals",
                                                "colorResiduals"};
  UnitRef units_[3];
  UnitCoefficients coefficients_[3];

  const SegmentInput& in_;
  const AnimationSegment& seg_;
  const StaticMesh& mesh_;
  const DecodeOptions& opt_;
  Diagnostics& diag_;
  SymbolSink* symbols() const { return opt_.symbols; }

  int frames_ = 0;  // F
  int threads_ = 1;
  bool dct_ = true;
  std::unique_ptr<DctBasis> basis_;
  std::vector<Vec3f> centred0_;
  std::vector<Vec3f> motion_;  // g[f - 1], f = 1..F
  SkinningModel model_;
  bool has_model_ = false;
  std::vector<int32_t> labels_;     // the partition: each vertex's cluster
  std::vector<int32_t> traversal_;  // the vertex of each residual vector
  std::vector<int32_t> predictors_;
  SharedDecomposition ld_;
  DecodedSegment out_;
};

Status SegmentDecoder::check_floats(const ScalableResiduals& h, const std::string& element) {
  if (h.nbits == 0) return Status();
  for (int c = 0; c < 3; ++c)
    if (!std::isfinite(h.max[c]) || !std::isfinite(h.min[c]))
      return diag_.violation(rule::kResidualsQuantisationRange, element + ".max",
                             offset_of(element + ".max"), "the quantisation range must be finite");
  return Status();
}

StatusOr<DecodedSegment> SegmentDecoder::run() {
  // For callers of decode_segment without decode_stream: nothing is allocated before this.
  FAMC_TRY(check_segment_limits(seg_, mesh_, in_.first_frame, opt_.limits,
                                [this](const std::string& element) { return offset_of(element); }));
  frames_ = static_cast<int>(seg_.numberOfFrames) - 1;
  threads_ = thread_count(opt_.threads);
  dct_ = seg_.transformType == 1;
  basis_ = std::make_unique<DctBasis>(frames_);
  const size_t V = mesh_.num_vertices();
  out_.index = in_.index;
  out_.byte_offset = in_.byte_offset;
  out_.first_frame = in_.first_frame;
  out_.frames = frames_;
  out_.vertices = V;
  out_.normals = mesh_.num_normals();
  out_.colors = mesh_.num_colors();
  out_.coords_animated = seg_.isCoordAnimated;
  out_.normals_animated = seg_.isNormalAnimated;
  out_.colors_animated = seg_.isColorAnimated;
  if (V == 0)
    return Status(StatusCode::kInvalidArgument, "the static mesh has no vertex to animate");
  if (seg_.isNormalAnimated && mesh_.num_normals() == 0)
    return rule_error(rule::kMeshConsistency,
                      "mask at byte " + std::to_string(offset_of("mask")) +
                          ": the segment animates normals, but the static mesh has none");
  if (seg_.isColorAnimated && mesh_.num_colors() == 0)
    return rule_error(rule::kMeshConsistency,
                      "mask at byte " + std::to_string(offset_of("mask")) +
                          ": the segment animates colours, but the static mesh has none");

  if (seg_.isCoordAnimated)
    FAMC_TRY(decode_skinning());
  else if (seg_.transformType >= 2)
    FAMC_COVER(kModelAbsentLd);
  else
    FAMC_COVER(kModelAbsentDctLift);
  if (seg_.isNormalAnimated) FAMC_TRY(decode_normal_predictors());
  if (seg_.transformType >= 2) {
    FAMC_TRY(decode_ld());
  } else {
    // The residual vectors' order and the skinning prediction need the mesh and the model
    // alone: they are made (and the output's pages faulted in) on a second thread while this
    // one decodes the residuals, whose entropy decoding cannot be split.
    const MotionContext m{&model_, &centred0_, &motion_, &traversal_};
    // First the zeros the coordinates' residual levels go into (one band: one block of
    // V x F x 3 values), wanted once the block's significance map is decoded.
    std::vector<int32_t> zeros;
    std::optional<BackgroundJob> zeroing;
    const size_t coord_values = mesh_.num_vertices() * static_cast<size_t>(frames_) * 3;
    if (seg_.isCoordAnimated && seg_.coordResiduals.NMaxLayers == 1)
      zeroing.emplace([&zeros, coord_values] { zeros.assign(coord_values, 0); }, threads_);
    // Then the traversal and the output buffer, and the prediction in two halves of the
    // frames: this thread takes what no worker has taken yet once it is done with the
    // residuals (the second half first).
    const size_t half = static_cast<size_t>(frames_) / 2;
    std::optional<BackgroundJob> prepared, predicted[2];
    if (seg_.isCoordAnimated) {
      prepared.emplace(
          [this, coord_values] {
            if (traversal_.empty()) traversal_ = vertex_traversal(mesh_.faces, labels_);
            out_.coords.resize(coord_values);
          },
          threads_);
      const size_t ends[3] = {0, half, static_cast<size_t>(frames_)};
      for (size_t h = 0; h < 2; ++h)
        predicted[h].emplace(
            [this, m, &prepared, begin = ends[h], end = ends[h + 1]] {
              prepared->wait();
              predict_frames(m, begin, end, out_.coords.data());
            },
            threads_);
    }
    FAMC_TRY(decode_residuals([&](size_t) {  // decode_residual_block checks the size
      if (zeroing) zeroing->wait();
      return std::move(zeros);
    }));
    for (size_t h = 2; h-- > 0;)
      if (predicted[h]) predicted[h]->wait();
    FAMC_TRY(reconstruct_coords());
    if (seg_.isNormalAnimated) FAMC_TRY(reconstruct_normals());
    if (seg_.isColorAnimated) FAMC_TRY(reconstruct_colors());
  }
  if (symbols()) {
    const size_t nv = V * 3, nn = out_.normals * 3;
    for (int f = 0; f < frames_; ++f) {
      const std::string frame = "frame[" + std::to_string(in_.first_frame + f) + "]";
      symbols()->floats(sym(frame + ".coords"),
                        std::vector<float>(out_.frame_coords(f), out_.frame_coords(f) + nv));
      if (seg_.isNormalAnimated)
        symbols()->floats(sym(frame + ".normals"),
                          std::vector<float>(out_.frame_normals(f), out_.frame_normals(f) + nn));
    }
  }
  return std::move(out_);
}

Status SegmentDecoder::decode_skinning() {
  const size_t V = mesh_.num_vertices();
  const int F = frames_;
  // Global motion: barycentre of frame 0 out, trajectory of frames 1..F decoded.
  const Vec3f g0 = barycentre(mesh_.coords);
  centred0_ = centred(mesh_.coords, g0);
  FAMC_TRY(check_floats(seg_.globalMotion, "globalMotion"));
  if (seg_.globalMotion.NLayers > 1)
    FAMC_TRY(diag_.violation(rule::kGlobalMotionLayers, "globalMotion.NLayers",
                             offset_of("globalMotion.NLayers"),
                             "only layer 0 of the global motion is in the stream, but NLayers is " +
                                 std::to_string(seg_.globalMotion.NLayers)));
  {
    std::vector<const CabacBlock*> layers;
    for (const CabacBlock& b : seg_.globalMotion.layer) layers.push_back(&b);
    FAMC_ASSIGN_OR_RETURN(UnitCoefficients q,
                          decode_unit(unit(seg_.globalMotion, "globalMotion", layers), 1, F, -1,
                                      diag_, symbols(), sym("globalMotion")));
    if (layers.empty()) FAMC_COVER(kGlobalMotionNoLayer);
    motion_ = trajectory_from_samples(dct_samples(q, seg_.globalMotion, *basis_, threads_));
    if (symbols()) {
      std::vector<float> g;
      for (const Vec3f& p : motion_) g.insert(g.end(), p.begin(), p.end());
      symbols()->floats(sym("globalMotion.g"), g);
    }
  }

  // Partition.
  const int K = seg_.partition.numberOfClusters;
  if (coverage::enabled()) {
    using coverage::DecodingPoint;
    static constexpr DecodingPoint kOne[] = {
        DecodingPoint::kModelLiftOne, DecodingPoint::kModelDctOne, DecodingPoint::kModelLdOne,
        DecodingPoint::kModelLiftLdOne, DecodingPoint::kModelDctLdOne};
    static constexpr DecodingPoint kSeveral[] = {
        DecodingPoint::kModelLiftSeveral, DecodingPoint::kModelDctSeveral,
        DecodingPoint::kModelLdSeveral, DecodingPoint::kModelLiftLdSeveral,
        DecodingPoint::kModelDctLdSeveral};
    coverage::cover((K == 1 ? kOne : kSeveral)[seg_.transformType]);
  }
  const BlockRef pref = block(seg_.partition.coded, "partition");
  std::function<StatusOr<cabac::DecodedPartition>(const uint8_t*, size_t)> pfn =
      [&](const uint8_t* d, size_t n) { return cabac::decode_partition(d, n, K, V); };
  auto decoded_partition = diag_.decode_block(pref, pfn);
  if (!decoded_partition.ok())  // the usual cause: a static mesh that is not the stream's
    return Status(decoded_partition.status().code(),
                  decoded_partition.status().message() + " (the static mesh has " +
                      std::to_string(V) + " vertices: is it this stream's?)");
  cabac::DecodedPartition partition = std::move(*decoded_partition);
  if (partition.runs.size() == 1)
    FAMC_COVER(kPartitionOneRun);
  else
    FAMC_COVER(kPartitionRuns);
  if (symbols()) symbols()->ints(sym("partition.labels"), partition.labels);

  // Affine transforms from the control-point trajectories.
  FAMC_TRY(check_floats(seg_.affineTransforms, "affineTransforms"));
  if (seg_.affineTransforms.NLayers > 1)
    FAMC_TRY(
        diag_.violation(rule::kAffineTransformsLayers, "affineTransforms.NLayers",
                        offset_of("affineTransforms.NLayers"),
                        "only layer 0 of the affine transforms is in the stream, but NLayers is " +
                            std::to_string(seg_.affineTransforms.NLayers)));
  std::vector<float> points;
  {
    std::vector<const CabacBlock*> layers;
    for (const CabacBlock& b : seg_.affineTransforms.layer) layers.push_back(&b);
    FAMC_ASSIGN_OR_RETURN(UnitCoefficients q,
                          decode_unit(unit(seg_.affineTransforms, "affineTransforms", layers),
                                      4 * K, F, -1, diag_, symbols(), sym("affineTransforms")));
    if (layers.empty()) FAMC_COVER(kAffineNoLayer);
    points = dct_samples(q, seg_.affineTransforms, *basis_, threads_);
  }
  auto rest = cluster_rest(centred0_, partition.labels, K);
  if (!rest.ok())
    return Status(rest.status().code(), "partition at byte " + std::to_string(pref.byte_offset) +
                                            ": " + rest.status().message());
  model_ = SkinningModel(partition.labels, K, F);
  has_model_ = true;
  std::vector<float> matrices;
  for (int f = 1; f <= F; ++f) {
    std::vector<Affine> t =
        transforms_from_points(points.data() + static_cast<size_t>(f - 1) * 12 * K, *rest);
    if (symbols())
      for (const Affine& a : t) matrices.insert(matrices.end(), a.m, a.m + 12);
    model_.set_transforms(f, std::move(t));
  }
  if (symbols()) {
    symbols()->floats(sym("affineTransforms.points"), points);
    symbols()->floats(sym("affineTransforms.A"), matrices);
  }

  // Animation weights.
  const int nbits = seg_.weights.nbits;
  const BlockRef wref = block(seg_.weights.coded, "weights");
  std::function<StatusOr<cabac::DecodedWeights>(const uint8_t*, size_t)> wfn = [&](const uint8_t* d,
                                                                                   size_t n) {
    return cabac::decode_weights(d, n, nbits, partition.labels, K);
  };
  FAMC_ASSIGN_OR_RETURN(cabac::DecodedWeights w, diag_.decode_block(wref, wfn));
  const float minw = seg_.weights.minw, maxw = seg_.weights.maxw;
  if (!std::isfinite(minw) || !std::isfinite(maxw))
    FAMC_TRY(diag_.violation(rule::kWeightsRangeFinite, "weights.minw", offset_of("weights.minw"),
                             "minw and maxw must be finite"));
  const float range = maxw - minw;
  const float step = range != 0.0f ? static_cast<float>(1u << (nbits - 1)) / range : 1.0f;
  if (coverage::enabled()) {
    const size_t explicit_count =
        static_cast<size_t>(std::count(w.filter.begin(), w.filter.end(), 1));
    if (explicit_count == 0)
      FAMC_COVER(kWeightsNone);
    else if (explicit_count == V)
      FAMC_COVER(kWeightsAll);
    else
      FAMC_COVER(kWeightsSome);
    if (explicit_count && range == 0.0f) FAMC_COVER(kWeightsFlatRange);
    for (const auto& list : w.adjacency) {
      if (list.size() > 1)
        FAMC_COVER(kWeightsNeighbours);
      else
        FAMC_COVER(kWeightsNoNeighbour);
    }
  }
  const uint32_t qmax = 1u << (nbits - 1);
  size_t pos = 0;
  bool reported = false;
  for (size_t v = 0; v < V; ++v) {
    if (!w.filter[v]) continue;
    for (int32_t k : w.adjacency[static_cast<size_t>(partition.labels[v])]) {
      const uint32_t q = w.q[pos++];
      if (q > qmax && !reported) {
        // The encoder quantises weights in [minw, maxw] to [0, 2^(nbits-1)].
        FAMC_TRY(diag_.violation(
            rule::kWeightsAboveMax, "weights", wref.byte_offset,
            "vertex " + std::to_string(v) + ": quantised weight " + std::to_string(q) +
                " is above 2^(nbits-1) = " + std::to_string(qmax) + " (weight above maxw)"));
        reported = true;
      }
      model_.set_weight(v, k, static_cast<float>(q) / step + minw);
    }
  }
  model_.finish();
  if (symbols()) {
    std::vector<int32_t> filter(w.filter.begin(), w.filter.end()), adjacency, q;
    for (const auto& list : w.adjacency)
      adjacency.insert(adjacency.end(), list.begin(), list.end());
    for (uint32_t x : w.q) q.push_back(static_cast<int32_t>(x));
    symbols()->ints(sym("weights.filter"), filter);
    symbols()->ints(sym("weights.adjacency"), adjacency);
    symbols()->ints(sym("weights.q"), q);
    symbols()->floats(sym("weights.w"), model_.weights());
  }

  // The order of the residual vectors (DCT and lifting): needed from the motion compensation
  // on, so made beside the residuals' decoding (run()), here only for the symbol dump's order.
  labels_ = std::move(partition.labels);
  if (symbols()) {
    traversal_ = vertex_traversal(mesh_.faces, labels_);
    symbols()->ints(sym("coordTraversal"), traversal_);
  }
  return Status();
}

Status SegmentDecoder::decode_normal_predictors() {
  const size_t N = mesh_.num_normals();
  if (seg_.maskPred == 3) {
    const BlockRef ref = block(seg_.normalPredictors, "normalPredictors");
    std::function<StatusOr<std::vector<int32_t>>(const uint8_t*, size_t)> fn =
        [&](const uint8_t* d, size_t n) { return cabac::decode_normal_predictors(d, n, N); };
    FAMC_ASSIGN_OR_RETURN(predictors_, diag_.decode_block(ref, fn));
  } else {
    predictors_.assign(N, seg_.maskPred);
  }
  if (symbols()) symbols()->ints(sym("normalPredictors"), predictors_);
  // Predictors 1 and 2 need the skinning model, and use the weights of the vertex with the
  // normal's index: without them the reference decoder has no defined prediction.
  bool reported = false;
  for (size_t n = 0; n < N; ++n) {
    int32_t& p = predictors_[n];
    if (p == 0) continue;
    const char* why = nullptr;
    const char* id = nullptr;
    if (!has_model_) {
      why = "needs the skinning model, but the coordinates are not animated";
      id = rule::kNormalsPredictorWithoutModel;
    } else if (n >= mesh_.num_vertices()) {
      why = "uses the weights of vertex n, which does not exist";
      id = rule::kNormalsPredictorVertex;
    }
    if (!why) continue;
    if (!reported) {
      FAMC_TRY(diag_.violation(
          id, seg_.maskPred == 3 ? "normalPredictors" : "maskPred",
          offset_of(seg_.maskPred == 3 ? "normalPredictors.cabac_size" : "maskPred"),
          "normal " + std::to_string(n) + ": predictor " + std::to_string(p) + " " + why +
              " (delta prediction used)"));
      reported = true;
    }
    p = 0;
  }
  if (coverage::enabled()) {
    using coverage::DecodingPoint;
    static constexpr DecodingPoint kApplied[5][3] = {
        {DecodingPoint::kNormalsLiftDelta, DecodingPoint::kNormalsLiftSkin,
         DecodingPoint::kNormalsLiftTangent},
        {DecodingPoint::kNormalsDctDelta, DecodingPoint::kNormalsDctSkin,
         DecodingPoint::kNormalsDctTangent},
        {DecodingPoint::kNormalsLdDelta, DecodingPoint::kNormalsLdSkin,
         DecodingPoint::kNormalsLdTangent},
        {DecodingPoint::kNormalsLiftLdDelta, DecodingPoint::kNormalsLiftLdSkin,
         DecodingPoint::kNormalsLiftLdTangent},
        {DecodingPoint::kNormalsDctLdDelta, DecodingPoint::kNormalsDctLdSkin,
         DecodingPoint::kNormalsDctLdTangent}};
    bool used[3] = {false, false, false};
    for (int32_t p : predictors_) used[p] = true;
    for (int p = 0; p < 3; ++p)
      if (used[p]) coverage::cover(kApplied[seg_.transformType][p]);
    if (used[0] + used[1] + used[2] > 1) FAMC_COVER(kNormalsMixed);
    if (seg_.transformType <= 1 && N != mesh_.num_vertices()) FAMC_COVER(kNormalsFewerThanVertices);
  }
  return Status();
}

Status SegmentDecoder::decode_residuals(
    const std::function<std::vector<int32_t>(size_t)>& coord_zeros) {
  // The layers come interleaved (coord l, normal l, colour l), in the coordinate unit's loop.
  const bool animated[3] = {seg_.isCoordAnimated != 0, seg_.isNormalAnimated != 0,
                            seg_.isColorAnimated != 0};
  const ScalableResiduals* headers[3] = {&seg_.coordResiduals, &seg_.normalResiduals,
                                         &seg_.colorResiduals};
  const int counts[3] = {static_cast<int>(mesh_.num_vertices()),
                         static_cast<int>(mesh_.num_normals()),
                         static_cast<int>(mesh_.num_colors())};
  for (int u = 0; u < 3; ++u) {
    if (!animated[u]) continue;
    FAMC_TRY(check_floats(*headers[u], kUnitNames[u]));
    std::vector<const CabacBlock*> layers;
    for (int l = 0; l < headers[u]->NLayers && l < static_cast<int>(seg_.residualLayer.size());
         ++l) {
      const syntax::ResidualLayer& rl = seg_.residualLayer[static_cast<size_t>(l)];
      layers.push_back(u == 0 ? &rl.coord : u == 1 ? &rl.normal : &rl.color);
    }
    units_[u] = unit(*headers[u], kUnitNames[u], layers);
    coefficients_[u] = empty_unit(counts[u], frames_);
    if (headers[u]->nbits == 0) FAMC_COVER(kResidualsUnitEmpty);
  }
  int layers = static_cast<int>(seg_.residualLayer.size());
  if (opt_.snr_layers >= 0) layers = std::min(layers, opt_.snr_layers);
  for (int l = 0; l < layers; ++l)
    for (int u = 0; u < 3; ++u)
      if (animated[u] && headers[u]->nbits > 0 && l < static_cast<int>(units_[u].layers.size()))
        FAMC_TRY(decode_unit_layer(units_[u], l, coefficients_[u], diag_, symbols(),
                                   sym(kUnitNames[u]), u == 0 && l == 0 ? coord_zeros : nullptr));
  return Status();
}

SegmentDecoder::Samples SegmentDecoder::residual_samples(int which) {
  Samples s;
  const UnitCoefficients& q = coefficients_[which];
  const ScalableResiduals& h = *units_[which].header;
  if (dct_) {
    s.dct = dct_samples(q, h, *basis_, threads_);
  } else {
    for (int c = 0; c < 3; ++c)
      if (h.nbits > 0 && h.max[c] == h.min[c]) FAMC_COVER(kLiftingConstant);
    s.lift = lifting_samples(q, h, threads_);
  }
  coefficients_[which] = UnitCoefficients();  // not needed any more
  return s;
}

Status SegmentDecoder::reconstruct_coords() {
  const size_t V = mesh_.num_vertices();
  const size_t frame_size = V * 3;
  out_.coords.resize(frame_size * static_cast<size_t>(frames_));
  if (!seg_.isCoordAnimated) {
    for (int f = 0; f < frames_; ++f)
      for (size_t v = 0; v < V; ++v)
        for (int c = 0; c < 3; ++c) out_.coords[f * frame_size + v * 3 + c] = mesh_.coords[v][c];
    return Status();
  }
  const MotionContext m{&model_, &centred0_, &motion_, &traversal_};
  add_coord_residuals(coefficients_[0], *units_[0].header, dct_, *basis_, m, threads_, out_.coords);
  coefficients_[0] = UnitCoefficients();
  return Status();
}

template <class Add>
void SegmentDecoder::compensate_normals(Add add) {
  decoder::compensate_normals(mesh_.normals, predictors_, has_model_ ? &model_ : nullptr, frames_,
                              add, out_.normal_values);
}

Status SegmentDecoder::reconstruct_normals() {
  const Samples r = residual_samples(1);
  // The residual samples are double (lifting) or float (DCT), added in double.
  compensate_normals(
      [&](size_t at, float p) { return static_cast<float>(r.at(at) + static_cast<double>(p)); });
  return Status();
}

Status SegmentDecoder::reconstruct_colors() {
  // The reference computes frame-0 colour + residual here and then drops it (it never stores
  // the result, leaving the frames uninitialised); we output what it computes.
  const size_t C = mesh_.num_colors();
  const size_t frame_size = C * 3;
  const Samples r = residual_samples(2);
  if (dct_)
    FAMC_COVER(kColorsDct);
  else
    FAMC_COVER(kColorsLift);
  out_.color_values.resize(frame_size * static_cast<size_t>(frames_));
  for (int f = 0; f < frames_; ++f)
    for (size_t i = 0; i < C; ++i)
      for (int c = 0; c < 3; ++c) {
        const size_t at = static_cast<size_t>(f) * frame_size + i * 3 + c;
        out_.color_values[at] =
            static_cast<float>(r.at(at) + static_cast<double>(mesh_.colors[i][c]));
      }
  return Status();
}

Status SegmentDecoder::decode_ld() {
  const syntax::LDSegment& ld = seg_.LD;
  const size_t V = mesh_.num_vertices();
  // The LD codes every attribute over the decomposition's vertices (the reference asserts it).
  if (seg_.isNormalAnimated && mesh_.num_normals() != V)
    return rule_error(rule::kMeshLdOnePerVertex,
                      "mask at byte " + std::to_string(offset_of("mask")) +
                          ": an LD segment animates " + std::to_string(mesh_.num_normals()) +
                          " normals over " + std::to_string(V) +
                          " vertices; the layered decomposition needs one normal per vertex");
  if (seg_.isColorAnimated && mesh_.num_colors() != V)
    return rule_error(rule::kMeshLdOnePerVertex, "mask at byte " +
                                                     std::to_string(offset_of("mask")) +
                                                     ": an LD segment needs one colour per vertex");
  // transformType 2: the skinning prediction needs the model alone. It is computed on a
  // second thread while this one derives the decomposition and reconstructs the LD signal,
  // which then goes into it in place.
  const bool predict_ahead = seg_.isCoordAnimated && seg_.transformType == 2;
  std::vector<float> predicted;
  std::optional<BackgroundJob> predicting;
  if (predict_ahead) {
    const MotionContext m{&model_, &centred0_, &motion_, nullptr};
    predicting.emplace([this, m, &predicted] { predict_coords(m, frames_, predicted); }, threads_);
  }
  SharedDecomposition previous =
      in_.ld_decomposition ? *in_.ld_decomposition : SharedDecomposition();
  auto decomposition = ld_segment_decomposition(
      ld, mesh_, previous, [this](const std::string& element) { return offset_of(element); });
  if (!decomposition.ok()) return decomposition.status();
  if (in_.ld_decomposition) *in_.ld_decomposition = *decomposition;
  ld_ = *decomposition;
  if (coverage::enabled()) {
    if (!ld.newLayeredDecompositionNeeded)
      FAMC_COVER(kLdReused);
    else if (ld.layeredDecompositionIsEncoded)
      FAMC_COVER(kLdTransmitted);
    else
      FAMC_COVER(kLdComputed);
    if (ld_->layers.size() == 1) FAMC_COVER(kLdOneLayer);
    for (const LDLayer& layer : ld_->layers)
      if (layer.vertices.empty()) FAMC_COVER(kLdEmptyLayer);
  }
  if (symbols()) {
    symbols()->ints(sym("LD.vertexLayer"), ld_->vertexLayer);
    for (size_t l = 0; l < ld_->layers.size(); ++l) {
      const LDLayer& layer = ld_->layers[l];
      std::vector<int32_t> counts;
      for (const auto& from : layer.from) counts.push_back(static_cast<int32_t>(from.size()));
      symbols()->ints(sym("LD.layer[" + std::to_string(l) + "].vertices"), layer.vertices);
      symbols()->ints(sym("LD.layer[" + std::to_string(l) + "].fromCounts"), counts);
    }
  }
  const std::vector<size_t> sizes = ld_layer_sizes(*ld_);
  uint32_t layers = ld.numberOfEncodedLayers;
  if (opt_.spatial_layers >= 0)
    layers = std::min<uint32_t>(layers, static_cast<uint32_t>(opt_.spatial_layers));
  if (!in_.ld_buffer_offsets || in_.ld_buffer_offsets->size() != ld.frame.size())
    return Status(StatusCode::kInvalidArgument, "the LD frame buffers' offsets are needed");
  int bad_frame = 0;
  auto display = ld_display_order(ld, &bad_frame);
  if (!display.ok()) {
    // Frame j's fields come before its buffer: as many bytes as the table gives LDFrame.
    syntax_rt::SyntaxSizer header;
    syntax::LDFrame empty;
    FAMC_TRY(syntax::visit(header, empty, 0));
    const size_t at = (*in_.ld_buffer_offsets)[static_cast<size_t>(bad_frame)] - header.bytes();
    return Status(display.status().code(), "LD.frame.frameNumberOffsetDis at byte " +
                                               std::to_string(at) + ": " +
                                               display.status().message());
  }
  // One frame's buffer, parsed and cut to the spatial layers asked for (those above are left
  // out).
  const size_t J = ld.frame.size();
  std::vector<LDFrameContent> contents(J);
  auto parse = [&](size_t j) -> Status {
    auto c = parse_ld_frame_buffer(
        ld.frame[j], (*in_.ld_buffer_offsets)[j], sizes, ld.numberOfEncodedLayers,
        {seg_.isCoordAnimated != 0, seg_.isNormalAnimated != 0, seg_.isColorAnimated != 0},
        nullptr);
    if (!c.ok()) return c.status();
    contents[j] = std::move(*c);
    for (auto* list : {&contents[j].coord, &contents[j].normal, &contents[j].color})
      if (list->size() > layers) list->resize(layers);
    return Status();
  };
  const int attributes =
      (seg_.isCoordAnimated != 0) + (seg_.isNormalAnimated != 0) + (seg_.isColorAnimated != 0);
  std::unique_ptr<FrameParser> parser;
  LDFrameFeed feed;
  if (coverage::enabled() || symbols()) {
    // In order, every buffer before the reconstruction, recording as it goes.
    for (size_t j = 0; j < J; ++j) {
      FAMC_TRY(parse(j));
      const LDFrameContent* c = &contents[j];
      if (coverage::enabled()) {
        const syntax::LDFrame& f = ld.frame[j];
        for (size_t l = 0; l < c->layers.size(); ++l)
          coverage::cover_ld_layer(c->layers[l], static_cast<int64_t>(sizes[l]),
                                   seg_.isCoordAnimated, seg_.isNormalAnimated,
                                   seg_.isColorAnimated, f.coordPredMode >= 3,
                                   f.normalPredMode >= 3, f.colorPredMode >= 3);
      }
      if (symbols())
        for (size_t l = 0; l < c->layers.size(); ++l) {
          const std::string prefix =
              "LD.frame[" + std::to_string(j) + "].layer[" + std::to_string(l) + "].";
          const int modes[3] = {ld.frame[j].coordPredMode, ld.frame[j].normalPredMode,
                                ld.frame[j].colorPredMode};
          const std::vector<LDAttributeResiduals>* lists[3] = {&c->coord, &c->normal, &c->color};
          const char* names[3] = {"coord", "normal", "color"};
          for (int a = 0; a < 3; ++a) {
            if (l >= lists[a]->size()) continue;
            const LDAttributeResiduals& r = (*lists[a])[l];
            symbols()->ints(sym(prefix + names[a] + ".r"), r.r);
            if (modes[a] == 3 || modes[a] == 4)
              symbols()->ints(sym(prefix + names[a] + ".predBits"),
                              std::vector<int32_t>(r.pred_bits.begin(), r.pred_bits.end()));
          }
        }
    }
  } else {
    // The buffers parsed as the reconstruction comes to them (on a thread of their own, a few
    // frames ahead, when there are two), the first error in frame order reported as a
    // sequential parse would; with one attribute each buffer is dropped once its frame is
    // reconstructed (the peak memory, and the fresh pages the next buffers would fault in).
    const bool drop = attributes == 1;
    parser = std::make_unique<FrameParser>(J, drop ? kFramesAhead : J, threads_ > 1, parse);
    feed.ready = [&parser = *parser](size_t j) { return parser.ready(j); };
    feed.done = [&parser = *parser, &contents, drop](size_t j) {
      if (drop) contents[j] = LDFrameContent();
      parser.done(j);
    };
  }
  const LDFrameFeed* f = parser ? &feed : nullptr;
  std::vector<float> coords, normals, colors;
  if (seg_.isCoordAnimated) {
    FAMC_ASSIGN_OR_RETURN(
        coords, ld_samples(LDAttribute::kCoord, V, ld.coordsQuantizationStep, seg_.liftLD.coord,
                           contents, !seg_.isNormalAnimated && !seg_.isColorAnimated, f,
                           predicting ? &*predicting : nullptr, &predicted));
  }
  if (seg_.isNormalAnimated) {
    FAMC_ASSIGN_OR_RETURN(
        normals, ld_samples(LDAttribute::kNormal, V, ld.normalsQuantizationStep, seg_.liftLD.normal,
                            contents, !seg_.isColorAnimated, f));
  }
  if (seg_.isColorAnimated) {
    FAMC_ASSIGN_OR_RETURN(colors, ld_samples(LDAttribute::kColor, V, ld.colorsQuantizationStep,
                                             seg_.liftLD.color, contents, true, f));
  }
  compensate_ld(std::move(coords), predict_ahead, normals, std::move(colors));
  if (opt_.temporal_layers >= 0) FAMC_TRY(keep_temporal_layers());
  return Status();
}

Status SegmentDecoder::keep_temporal_layers() {
  if (seg_.transformType != 2)
    return Status(StatusCode::kInvalidArgument,
                  "temporal scalability needs LD frames that are frames (transformType 2); in "
                  "transformType " +
                      std::to_string(seg_.transformType) + " they are transform coefficients");
  FAMC_ASSIGN_OR_RETURN(std::vector<int> display, ld_display_order(seg_.LD));
  const std::vector<int> level = ld_temporal_levels(seg_.LD);
  std::vector<char> keep(static_cast<size_t>(frames_), 0);
  for (size_t j = 0; j < level.size(); ++j)
    if (level[j] < opt_.temporal_layers) keep[static_cast<size_t>(display[j])] = 1;
  auto compact = [&](std::vector<float>& values) {
    if (values.empty()) return;
    const size_t size = values.size() / static_cast<size_t>(frames_);
    size_t to = 0;
    for (size_t k = 0; k < keep.size(); ++k)
      if (keep[k])
        std::copy_n(values.begin() + static_cast<ptrdiff_t>(k * size), size,
                    values.begin() + static_cast<ptrdiff_t>(to++ * size));
    values.resize(to * size);
  };
  compact(out_.coords);
  compact(out_.normal_values);
  compact(out_.color_values);
  out_.frames = static_cast<int>(std::count(keep.begin(), keep.end(), 1));
  return Status();
}

StatusOr<std::vector<float>> SegmentDecoder::ld_samples(LDAttribute a, size_t count, double step,
                                                        const syntax::LiftLDQuant& lift,
                                                        std::vector<LDFrameContent>& contents,
                                                        bool last, const LDFrameFeed* feed,
                                                        BackgroundJob* predicting,
                                                        std::vector<float>* predicted) {
  const bool lossless = seg_.transformType == 3;
  // Each frame is taken as it is reconstructed: into the prediction, or as floats.
  const size_t width = count * 3;
  std::vector<float> signal;
  LDFrameSink sink;
  const MotionContext m{&model_, &centred0_, &motion_, nullptr};
  if (predicting) {
    sink = [&](int f, const Vec3d* x) {
      predicting->wait();  // from any thread, as often
      add_ld_coords(x, m, static_cast<size_t>(f),
                    predicted->data() + static_cast<size_t>(f) * width);
    };
  } else {
    signal.resize(width * static_cast<size_t>(frames_));
    sink = [&](int f, const Vec3d* x) {
      ld_values_as_floats(x, count, signal.data() + static_cast<size_t>(f) * width);
    };
  }
  FAMC_TRY(reconstruct_ld_attribute(seg_.LD, contents, *ld_, count, a, step, lossless,
                                    opt_.temporal_layers, threads_, feed, &sink)
               .status());
  // The residuals of the last attribute are not needed beside its samples (the peak memory).
  if (last) std::vector<LDFrameContent>().swap(contents);
  if (predicting) return std::move(*predicted);
  auto samples = ld_attribute_samples(std::move(signal), count, frames_, seg_.transformType,
                                      *basis_, lift, threads_);
  if (!samples.ok())  // the values of the whole LD segment
    return Status(samples.status().code(), "LD.mask at byte " +
                                               std::to_string(offset_of("LD.mask")) + ": " +
                                               samples.status().message());
  return samples;
}

void SegmentDecoder::compensate_ld(std::vector<float> coords, bool coords_compensated,
                                   const std::vector<float>& normals, std::vector<float> colors) {
  const size_t V = mesh_.num_vertices(), frame_size = V * 3;
  if (coords_compensated) {
    out_.coords = std::move(coords);
  } else if (seg_.isCoordAnimated) {
    const MotionContext m{&model_, &centred0_, &motion_, nullptr};
    compensate_ld_coords(std::move(coords), m, frames_, out_.coords, threads_);
  } else {
    out_.coords.resize(frame_size * static_cast<size_t>(frames_));
    for (int f = 0; f < frames_; ++f)
      for (size_t v = 0; v < V; ++v)
        for (int c = 0; c < 3; ++c) out_.coords[f * frame_size + v * 3 + c] = mesh_.coords[v][c];
  }
  // The LD residual is already float (the reference's animation), added in float.
  if (seg_.isNormalAnimated)
    compensate_normals([&](size_t at, float p) { return normals[at] + p; });
  if (seg_.isColorAnimated) {
    if (seg_.transformType == 2)
      FAMC_COVER(kColorsLd);
    else if (seg_.transformType == 3)
      FAMC_COVER(kColorsLiftLd);
    else
      FAMC_COVER(kColorsDctLd);
    const size_t C = mesh_.num_colors(), csize = C * 3;
    out_.color_values = std::move(colors);  // in place
    out_.color_values.resize(csize * static_cast<size_t>(frames_));
    for (size_t k = 0; k < static_cast<size_t>(frames_); ++k)
      for (size_t i = 0; i < C; ++i)
        for (int c = 0; c < 3; ++c) out_.color_values[k * csize + i * 3 + c] += mesh_.colors[i][c];
  }
}

}  // namespace

StatusOr<DecodedSegment> decode_segment(const SegmentInput& in, const StaticMesh& mesh,
                                        const DecodeOptions& options, Diagnostics& diag) {
  SegmentDecoder d(in, mesh, options, diag);
  return d.run();
}

}  // namespace famc::decoder
