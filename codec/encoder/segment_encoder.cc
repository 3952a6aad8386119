#include "codec/encoder/segment_encoder.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <optional>

#include "codec/decoder/global_motion.h"
#include "codec/decoder/motion_compensation.h"
#include "codec/decoder/normal_prediction.h"
#include "codec/decoder/parallel.h"
#include "codec/decoder/scalable_residuals.h"
#include "codec/decoder/vertex_traversal.h"
#include "codec/encoder/animation_weights.h"
#include "codec/encoder/bounded_quantisation.h"
#include "codec/encoder/ld_encoder.h"
#include "codec/encoder/ld_motion_fit.h"
#include "codec/encoder/motion_segmentation.h"
#include "codec/encoder/residual_unit_encoder.h"
#include "codec/entropy/normal_predictor_coder.h"
#include "codec/entropy/partition_coder.h"
#include "codec/entropy/weights_coder.h"

namespace famc::encoder {

namespace {

syntax::CabacBlock cabac_block(std::vector<uint8_t> bytes) {
  syntax::CabacBlock b;
  b.cabac_size = static_cast<int32_t>(bytes.size());
  b.bytes = std::move(bytes);
  return b;
}

Vec3f normalised(const float* n) {
  Vec3f v = {n[0], n[1], n[2]};
  decoder::normalise(v);
  return v;
}

}  // namespace

double bounding_box_diagonal(const std::vector<Vec3f>& p) {
  if (p.empty()) return 0;
  Vec3f lo = p[0], hi = p[0];
  for (const Vec3f& x : p)
    for (int c = 0; c < 3; ++c) {
      lo[c] = std::min(lo[c], x[c]);
      hi[c] = std::max(hi[c], x[c]);
    }
  double d = 0;
  for (int c = 0; c < 3; ++c) d += double(hi[c] - lo[c]) * double(hi[c] - lo[c]);
  return std::sqrt(d);
}

SegmentEncoder::SegmentEncoder(const Animation& animation, const EncodeOptions& options,
                               size_t first, int frames)
    : anim_(animation), opt_(options), first_(first), frames_(frames) {
  basis_ = std::make_unique<decoder::DctBasis>(frames);
  diagonal_ = bounding_box_diagonal(anim_.mesh.coords);
}

Status SegmentEncoder::design_motion_model(std::vector<int32_t> labels, SegmentationMemo* memo) {
  const StaticMesh& mesh = anim_.mesh;
  const size_t V = mesh.num_vertices();
  const int F = frames_;
  syntax::AnimationSegment& s = header_;
  s.isCoordAnimated = 1;
  s.isNormalAnimated = anim_.normals.empty() ? 0 : 1;
  s.isColorAnimated = anim_.colors.empty() ? 0 : 1;
  s.maskPred = static_cast<uint8_t>(std::clamp(opt_.normal_pred, 0, 3));
  s.numberOfFrames = static_cast<uint32_t>(F + 1);
  s.timeFrame.resize(static_cast<size_t>(F));
  for (int f = 0; f < F; ++f) {
    const size_t key = first_ + static_cast<size_t>(f);
    const double t = key < anim_.keys.size() ? anim_.keys[key] : 0.0;
    s.timeFrame[static_cast<size_t>(f)] =
        static_cast<uint32_t>(std::max(0.0, anim_.duration * 1000 * t));
  }

  // Global motion: the barycentre of every frame, as a DCT unit of 16 bits.
  const Vec3f g0 = decoder::barycentre(mesh.coords);
  centred0_ = decoder::centred(mesh.coords, g0);
  std::vector<double> g(static_cast<size_t>(F) * 3, 0.0);
  for (int f = 0; f < F; ++f) {
    const float* x = anim_.frame_coords(first_ + static_cast<size_t>(f));
    double acc[3] = {0, 0, 0};
    for (size_t v = 0; v < V; ++v)
      for (int c = 0; c < 3; ++c) acc[c] += x[v * 3 + static_cast<size_t>(c)];
    for (int c = 0; c < 3; ++c)
      g[static_cast<size_t>(f) * 3 + static_cast<size_t>(c)] = acc[c] / double(V);
  }
  UnitQuantiser gq;
  gq.nbits = 16;
  QuantisedUnit gu = quantise_dct_unit(*basis_, g, 1, gq);
  s.globalMotion = gu.header;
  s.globalMotion.layer = encode_unit_layers(gu);
  motion_ = decoder::trajectory_from_samples(decoder::dct_samples(gu.q, gu.header, *basis_));

  // Targets of the skinning model: each frame less its decoded global motion.
  std::vector<float>& y = targets_;
  y.assign(static_cast<size_t>(F) * V * 3, 0.0f);
  for (int f = 0; f < F; ++f) {
    const float* x = anim_.frame_coords(first_ + static_cast<size_t>(f));
    for (size_t v = 0; v < V; ++v)
      for (int c = 0; c < 3; ++c)
        y[(static_cast<size_t>(f) * V + v) * 3 + static_cast<size_t>(c)] =
            x[v * 3 + static_cast<size_t>(c)] -
            motion_[static_cast<size_t>(f)][static_cast<size_t>(c)];
  }

  // Partition. The clusters are found on at most kSegmentationFrames evenly spaced frames:
  // rigid parts stay rigid between them, and the search costs in proportion.
  if (labels.empty()) {
    constexpr int kSegmentationFrames = 16;
    const int Fs = std::min(F, kSegmentationFrames);
    std::vector<float> ys(static_cast<size_t>(Fs) * V * 3);
    for (int j = 0; j < Fs; ++j) {
      const size_t f = Fs == 1 ? 0
                               : static_cast<size_t>(j) * static_cast<size_t>(F - 1) /
                                     static_cast<size_t>(Fs - 1);
      std::copy_n(&y[f * V * 3], V * 3, &ys[static_cast<size_t>(j) * V * 3]);
    }
    if (opt_.clusters == 1 || V < 8) {
      labels.assign(V, 0);
    } else if (opt_.clusters > 1) {
      const int K = std::min<int>(opt_.clusters, int(V));
      SegmentationOptions so;
      so.threads = decoder::thread_count(opt_.threads);
      FAMC_ASSIGN_OR_RETURN(labels,
                            memo ? memo->segment(centred0_, ys.data(), Fs, mesh.faces, K, so)
                                 : segment_by_motion(centred0_, ys.data(), Fs, mesh.faces, K, so));
    } else {
      ClusterCountOptions co;
      if (opt_.max_error > 0) co.residual_step = 2 * opt_.max_error;
      co.threads = decoder::thread_count(opt_.threads);
      co.segmentation.threads = co.threads;
      co.memo = memo;
      FAMC_ASSIGN_OR_RETURN(ClusterChoice choice,
                            choose_cluster_count(centred0_, ys.data(), Fs, mesh.faces, co));
      labels = std::move(choice.labels);
    }
  }
  if (labels.size() != V)
    return Status(StatusCode::kInvalidArgument, "the partition has " +
                                                    std::to_string(labels.size()) + " labels for " +
                                                    std::to_string(V) + " vertices");
  clusters_ = 1 + *std::max_element(labels.begin(), labels.end());
  labels_ = std::move(labels);
  const int K = clusters_;
  s.partition.numberOfClusters = K;
  s.partition.coded = cabac_block(cabac::encode_partition(labels_, K));
  FAMC_ASSIGN_OR_RETURN(std::vector<decoder::ClusterRest> rest,
                        decoder::cluster_rest(centred0_, labels_, K));

  // Affine transforms: the least-squares fit of each cluster and frame, sent as the
  // trajectories of its four control points.
  FAMC_ASSIGN_OR_RETURN(std::vector<AffineFit> fits,
                        fit_cluster_affines(centred0_, y.data(), F, labels_, K));
  rest_ = std::move(rest);
  model_ = decoder::SkinningModel(labels_, K, F);
  code_affine_transforms(set_affine_transforms(fits, model_), s.affineTransforms);

  // Animation weights, dequantised exactly as the decoder does.
  FAMC_ASSIGN_OR_RETURN(std::vector<std::vector<int32_t>> adjacency,
                        cluster_adjacency(mesh.faces, labels_, K));
  WeightOptions wo;
  // Weights blend neighbouring clusters: with one cluster there is nothing to blend (the
  // reference encoder sends none then either). By default none: they never paid in tests.
  wo.ratio = K > 1 && opt_.ratio_weights >= 0 ? opt_.ratio_weights : 0.0;
  explicit_weights_ = wo.ratio > 0;
  FAMC_ASSIGN_OR_RETURN(AnimationWeights w,
                        compute_animation_weights(model_, centred0_, y.data(), adjacency, wo));
  s.weights.nbits = static_cast<uint8_t>(w.nbits);
  s.weights.minw = w.minw;
  s.weights.maxw = w.maxw;
  s.weights.coded = cabac_block(cabac::encode_weights(w.coded, w.nbits));
  FAMC_TRY(apply_weights(w, model_));
  model_.finish();
  traversal_ = decoder::vertex_traversal(mesh.faces, labels_);

  residual_ = motion_residual(model_);
  if (opt_.transform <= 1) {  // DCT or lifting may be coded (-1: any mode)
    // The model's prediction of every vertex and frame, for the rate control's DCT trials.
    prediction_.resize(static_cast<size_t>(F) * V);
    for (int f = 1; f <= F; ++f)
      for (size_t v = 0; v < V; ++v)
        prediction_[static_cast<size_t>(f - 1) * V + v] = model_.predict(centred0_[v], v, f);

    // The coordinate unit's vectors follow the traversal; their spectrum serves every trial.
    coord_values_.resize(residual_.size());
    for (size_t k = 0; k < static_cast<size_t>(F); ++k)
      for (size_t pos = 0; pos < V; ++pos) {
        const size_t v = static_cast<size_t>(traversal_[pos]);
        for (size_t c = 0; c < 3; ++c)
          coord_values_[(k * V + pos) * 3 + c] = residual_[(k * V + v) * 3 + c];
      }
    coord_spectrum_ = forward_dct(*basis_, coord_values_, V * 3);
  }

  // Normal predictors: fixed, or per normal the one that predicts best.
  if (s.isNormalAnimated) {
    const size_t N = mesh.num_normals();
    std::vector<Vec3f> n0(mesh.normals);
    for (Vec3f& n : n0) decoder::normalise(n);
    normal_predictors_.assign(N, s.maskPred);
    for (size_t n = 0; n < N; ++n)
      if (n >= V) normal_predictors_[n] = 0;  // predictors 1 and 2 use vertex n's weights
    if (s.maskPred == 3) {
      for (size_t n = 0; n < N; ++n) {
        double best = std::numeric_limits<double>::infinity();
        for (int p = 0; p <= (n < V ? 2 : 0); ++p) {
          double e = 0;
          for (int f = 1; f <= F; ++f) {
            Vec3f q = decoder::predict_normal(p, n0[n], &model_, n, f);
            decoder::normalise(q);
            const Vec3f t = normalised(anim_.frame_normals(first_ + size_t(f - 1)) + n * 3);
            for (int c = 0; c < 3; ++c) e += double(t[c] - q[c]) * double(t[c] - q[c]);
          }
          if (e < best) {
            best = e;
            normal_predictors_[n] = p;
          }
        }
      }
      s.normalPredictors = cabac_block(cabac::encode_normal_predictors(normal_predictors_));
    }
  }
  return Status();
}

QuantisedUnit SegmentEncoder::set_affine_transforms(const std::vector<AffineFit>& fits,
                                                    decoder::SkinningModel& model,
                                                    double quantum) const {
  const int F = frames_, K = clusters_;
  const std::vector<decoder::ClusterRest>& rest = rest_;
  const size_t nbr = 4 * static_cast<size_t>(K);
  std::vector<double> cp(static_cast<size_t>(F) * nbr * 3);
  for (int f = 0; f < F; ++f)
    for (int k = 0; k < K; ++k) {
      const double* m = fits[static_cast<size_t>(f) * K + static_cast<size_t>(k)].m;
      const decoder::ClusterRest& r = rest[static_cast<size_t>(k)];
      const double offsets[4][3] = {{0, 0, 0}, {r.dx, 0, 0}, {0, r.dy, 0}, {0, 0, r.dz}};
      for (int p = 0; p < 4; ++p) {
        const double q[3] = {r.c0[0] + offsets[p][0], r.c0[1] + offsets[p][1],
                             r.c0[2] + offsets[p][2]};
        for (int row = 0; row < 3; ++row)
          cp[(static_cast<size_t>(f) * nbr + 4 * static_cast<size_t>(k) + static_cast<size_t>(p)) *
                 3 +
             static_cast<size_t>(row)] =
              m[4 * row] * q[0] + m[4 * row + 1] * q[1] + m[4 * row + 2] * q[2] + m[4 * row + 3];
      }
    }
  UnitQuantiser aq;
  // The control points' quantisation error reaches every vertex of the cluster in every
  // frame: with an error bound, their levels are at most a fraction of it apart (and never
  // coarser than 12 bits over the largest coefficient).
  aq.nbits = std::clamp(opt_.q_affine > 0 ? opt_.q_affine : 12, 1, 30);
  QuantisedUnit au = quantise_dct_unit(*basis_, cp, static_cast<int>(nbr), aq);
  if (opt_.q_affine <= 0 && quantum > 0) {
    UnitQuantiser given = aq;
    given.quantum[0] = given.quantum[1] = given.quantum[2] = quantum;
    au = quantise_dct_unit(*basis_, cp, static_cast<int>(nbr), given);
  } else if (opt_.q_affine <= 0 && opt_.max_error > 0 && opt_.affine_fraction > 0) {
    UnitQuantiser fine = aq;
    fine.quantum[0] = fine.quantum[1] = fine.quantum[2] = opt_.max_error / opt_.affine_fraction;
    QuantisedUnit u = quantise_dct_unit(*basis_, cp, static_cast<int>(nbr), fine);
    if (u.header.nbits > au.header.nbits) au = std::move(u);
  }
  const std::vector<float> points = decoder::dct_samples(au.q, au.header, *basis_);
  for (int f = 1; f <= F; ++f)
    model.set_transforms(
        f, decoder::transforms_from_points(
               points.data() + static_cast<size_t>(f - 1) * 12 * static_cast<size_t>(K), rest));
  return au;
}

void SegmentEncoder::code_affine_transforms(const QuantisedUnit& unit,
                                            syntax::ScalableResiduals& header) {
  header = unit.header;
  header.layer = encode_unit_layers(unit);
}

template <class Put>
void SegmentEncoder::for_motion_residual(const decoder::SkinningModel& model, int frames,
                                         Put put) const {
  const size_t V = anim_.mesh.num_vertices();
  const std::vector<float>& y = targets_;
  for (int f = 1; f <= frames; ++f) {
    const size_t k = static_cast<size_t>(f - 1);
    const float* yf = &y[k * V * 3];
    for (size_t v = 0; v < V; ++v) {
      const Vec3f p = model.predict(centred0_[v], v, f);
      for (size_t c = 0; c < 3; ++c) put(k * V + v, c, double(yf[v * 3 + c]) - double(p[c]));
    }
  }
}

std::vector<double> SegmentEncoder::motion_residual(const decoder::SkinningModel& model,
                                                    int frames) const {
  const int F = frames > 0 ? frames : frames_;
  std::vector<double> residual(static_cast<size_t>(F) * anim_.mesh.num_vertices() * 3, 0.0);
  for_motion_residual(model, F, [&](size_t i, size_t c, double r) { residual[i * 3 + c] = r; });
  return residual;
}

std::vector<Vec3d> SegmentEncoder::motion_residual3(const decoder::SkinningModel& model,
                                                    int frames) const {
  std::vector<Vec3d> residual(static_cast<size_t>(frames) * anim_.mesh.num_vertices());
  for_motion_residual(model, frames, [&](size_t i, size_t c, double r) { residual[i][c] = r; });
  return residual;
}

void SegmentEncoder::normal_residuals(std::vector<double>& out) const {
  const size_t N = anim_.mesh.num_normals();
  std::vector<Vec3f> n0(anim_.mesh.normals);
  for (Vec3f& n : n0) decoder::normalise(n);
  out.assign(static_cast<size_t>(frames_) * N * 3, 0.0);
  for (int f = 1; f <= frames_; ++f) {
    const size_t k = static_cast<size_t>(f - 1);
    const float* target = anim_.frame_normals(first_ + k);
    for (size_t n = 0; n < N; ++n) {
      Vec3f p = decoder::predict_normal(normal_predictors_[n], n0[n], &model_, n, f);
      decoder::normalise(p);
      const Vec3f t = normalised(target + n * 3);
      for (int c = 0; c < 3; ++c) out[(k * N + n) * 3 + size_t(c)] = double(t[c]) - double(p[c]);
    }
  }
}

void SegmentEncoder::color_residuals(std::vector<double>& out) const {
  const size_t C = anim_.mesh.num_colors();
  out.assign(static_cast<size_t>(frames_) * C * 3, 0.0);
  for (size_t k = 0; k < static_cast<size_t>(frames_); ++k) {
    const float* target = anim_.frame_colors(first_ + k);
    for (size_t i = 0; i < C; ++i)
      for (int c = 0; c < 3; ++c)
        out[(k * C + i) * 3 + size_t(c)] =
            double(target[i * 3 + size_t(c)]) - double(anim_.mesh.colors[i][size_t(c)]);
  }
}

double SegmentEncoder::largest_coordinate() const {
  const float* x = anim_.frame_coords(first_);
  double m = 0;
  for (size_t i = 0; i < size_t(frames_) * anim_.vertices() * 3; ++i)
    m = std::max(m, std::fabs(double(x[i])));
  return m;
}

double SegmentEncoder::coord_error(const std::vector<float>& coords) const {
  const float* x = anim_.frame_coords(first_);
  double e = 0;
  for (size_t i = 0; i < coords.size(); ++i)
    e = std::max(e, std::fabs(double(coords[i]) - double(x[i])));
  return e;
}

namespace {

UnitQuantiser coord_quantiser(const EncodeOptions& o, const CoordQuantisation& q) {
  UnitQuantiser u;
  u.nbits = std::clamp(q.nbits > 0 ? q.nbits : o.q_coord, 1, 30);
  if (q.quantum > 0) u.quantum[0] = u.quantum[1] = u.quantum[2] = q.quantum;
  u.deadzone = q.deadzone;
  u.bands = std::max(1, o.snr_layers);
  u.coded_bands = std::clamp(o.snr_coded_layers, 1, u.bands);
  u.bound = q.bound;
  u.rule_scale = q.rule_scale;
  return u;
}

}  // namespace

QuantisedUnit SegmentEncoder::coord_unit(int transform, const CoordQuantisation& q) const {
  const int V = static_cast<int>(anim_.vertices());
  const UnitQuantiser uq = coord_quantiser(opt_, q);
  if (transform != 1) return quantise_lifting_unit(coord_values_, V, frames_, uq);
  auto rounded = [&] { return quantise_dct_spectrum(coord_spectrum_, V, frames_, uq); };
  if (!(q.bound > 0) || prediction_.empty()) return rounded();
  // The moves run in double; the decoder's float arithmetic can add a few roundings at the
  // largest coordinate. Aim that much inside, check exactly, and where a sample still falls
  // outside, move again from the exact errors with a wider margin. Where a signal cannot be
  // brought within the bound, the rounding stands (the caller sees its error): made again
  // then, rather than copied on every call (the unit is tens of megabytes on large meshes).
  QuantisedUnit u = rounded();
  double margin = std::ldexp(largest_coordinate(), -22);
  std::vector<double> errors;
  dct_error(u, &errors);
  for (int pass = 0; pass < 4; ++pass) {
    if (!bound_dct_levels(*basis_, q.bound - margin, errors, u, !q.repair_only)) return rounded();
    if (dct_error(u, &errors) <= q.bound) return u;
    margin *= 4;
  }
  return rounded();
}

double SegmentEncoder::residual_error(int transform, const CoordQuantisation& q) const {
  const QuantisedUnit u = coord_unit(transform, q);
  if (transform == 1 && !prediction_.empty()) return dct_error(u);
  std::vector<float> coords;
  const decoder::MotionContext m{&model_, &centred0_, &motion_, &traversal_};
  decoder::compensate_coords(u.q, u.header, transform == 1, *basis_, m,
                             decoder::thread_count(opt_.threads), coords);
  return coord_error(coords);
}

double SegmentEncoder::level_cost(int transform, const CoordQuantisation& q) const {
  return estimated_level_bits(coord_unit(transform, q));
}

double SegmentEncoder::largest_coefficient() const {
  double m = 0;
  for (double c : coord_spectrum_) m = std::max(m, std::fabs(c));
  return m;
}

double SegmentEncoder::dct_error(const QuantisedUnit& u, std::vector<double>* errors) const {
  // compensate_coords' arithmetic, with the model's predictions computed once.
  const decoder::DctSignal signal(u.q, u.header, *basis_);
  const size_t V = anim_.vertices(), F = static_cast<size_t>(frames_);
  const size_t blocks = (V + decoder::kSignalBlock - 1) / decoder::kSignalBlock;
  const float* input = anim_.frame_coords(first_);
  std::vector<double> worst(blocks, 0.0);
  if (errors) errors->resize(V * 3 * F);
  decoder::parallel_for(blocks, decoder::thread_count(opt_.threads), 1, [&](size_t b0, size_t b1) {
    std::vector<float> buf(decoder::kSignalBlock * 3 * F), scratch;
    for (size_t b = b0; b < b1; ++b) {
      const size_t p0 = b * decoder::kSignalBlock;
      const size_t n = std::min(decoder::kSignalBlock, V - p0), stride = n * 3;
      signal.block(p0, n, buf.data(), stride, scratch);
      double e = 0;
      for (size_t k = 0; k < F; ++k) {
        const Vec3f& g = motion_[k];
        const float* r = &buf[k * stride];
        const Vec3f* pred = &prediction_[k * V];
        const float* x = input + k * V * 3;
        for (size_t i = 0; i < n; ++i) {
          const size_t v = static_cast<size_t>(traversal_[p0 + i]);
          for (size_t c = 0; c < 3; ++c) {
            const float y = (r[i * 3 + c] + pred[v][c]) + g[c];
            const double d = double(y) - double(x[v * 3 + c]);
            e = std::max(e, std::fabs(d));
            if (errors) (*errors)[((p0 + i) * 3 + c) * F + k] = d;
          }
        }
      }
      worst[b] = e;
    }
  });
  return worst.empty() ? 0.0 : *std::max_element(worst.begin(), worst.end());
}

StatusOr<EncodedSegment> SegmentEncoder::encode(int transform, const CoordQuantisation& q,
                                                const StreamState& state,
                                                const SharedDecomposition& previous_ld) const {
  EncodedSegment out;
  out.seg = header_;
  out.seg.transformType = static_cast<uint8_t>(transform);
  StatusOr<EncodedSegment> done = transform <= 1
                                      ? encode_residual_units(transform, q, std::move(out))
                                      : encode_ld(transform, q, previous_ld, std::move(out));
  if (!done.ok()) return done.status();
  FAMC_TRY(finalize_sizes(done->seg, state));
  done->bytes = done->seg.animationSegmentSize;
  done->max_error = coord_error(done->coords);
  return done;
}

namespace {

// The residual layers of transforms 0 and 1: coordinate, normal and colour layer l side by
// side, for l below the coordinate unit's count.
void set_residual_layers(syntax::AnimationSegment& s, std::vector<syntax::CabacBlock> coord,
                         std::vector<syntax::CabacBlock> normal,
                         std::vector<syntax::CabacBlock> color) {
  s.residualLayer.clear();
  s.residualLayer.resize(coord.size());
  for (size_t l = 0; l < coord.size(); ++l) {
    s.residualLayer[l].coord = std::move(coord[l]);
    if (l < normal.size()) s.residualLayer[l].normal = std::move(normal[l]);
    if (l < color.size()) s.residualLayer[l].color = std::move(color[l]);
  }
}

}  // namespace

StatusOr<EncodedSegment> SegmentEncoder::encode_residual_units(int transform,
                                                               const CoordQuantisation& q,
                                                               EncodedSegment out) const {
  syntax::AnimationSegment& s = out.seg;
  const bool dct = transform == 1;
  const int threads = decoder::thread_count(opt_.threads);
  const UnitQuantiser cq = coord_quantiser(opt_, q);
  auto quantise = [&](const std::vector<double>& values, int nbr, const UnitQuantiser& uq) {
    return dct ? quantise_dct_unit(*basis_, values, nbr, uq)
               : quantise_lifting_unit(values, nbr, frames_, uq);
  };
  // With the band count left to the encoder, the units are kept for recode_bands.
  const bool keep_units = opt_.snr_layers == 0;
  std::vector<VectorPrediction> predictions;
  auto encode_layers = [&](const QuantisedUnit& u) {
    return encode_unit_layers(u, keep_units ? &predictions : nullptr);
  };
  auto keep = [&](QuantisedUnit& u) {
    if (keep_units) out.units.push_back({std::move(u), std::move(predictions)});
  };
  QuantisedUnit cu = coord_unit(transform, q);
  s.coordResiduals = cu.header;
  std::vector<syntax::CabacBlock> coord_layers = encode_layers(cu);
  const decoder::MotionContext m{&model_, &centred0_, &motion_, &traversal_};
  decoder::compensate_coords(cu.q, cu.header, dct, *basis_, m, threads, out.coords);
  keep(cu);

  std::vector<syntax::CabacBlock> normal_layers, color_layers;
  auto samples = [&](const QuantisedUnit& u) {
    std::vector<double> r;
    if (dct) {
      const std::vector<float> f = decoder::dct_samples(u.q, u.header, *basis_, threads);
      r.assign(f.begin(), f.end());  // the decoder adds the float samples in double
    } else {
      r = decoder::lifting_samples(u.q, u.header, threads);
    }
    return r;
  };
  // Normals and colours: units of q_normal / q_color bits over their largest value.
  auto attribute_unit = [&](const std::vector<double>& values, size_t count, int nbits) {
    UnitQuantiser aq = cq;
    aq.nbits = std::clamp(nbits, 1, 30);
    aq.quantum[0] = aq.quantum[1] = aq.quantum[2] = 0;
    aq.deadzone = 0;
    aq.bound = 0;
    aq.rule_scale = 1;
    return quantise(values, static_cast<int>(count), aq);
  };
  if (s.isNormalAnimated) {
    std::vector<double> values;
    normal_residuals(values);
    QuantisedUnit nu = attribute_unit(values, anim_.mesh.num_normals(), opt_.q_normal);
    s.normalResiduals = nu.header;
    normal_layers = encode_layers(nu);
    const std::vector<double> r = samples(nu);
    decoder::compensate_normals(
        anim_.mesh.normals, normal_predictors_, &model_, frames_,
        [&](size_t at, float p) { return static_cast<float>(r[at] + static_cast<double>(p)); },
        out.normals);
    keep(nu);
  }
  if (s.isColorAnimated) {
    std::vector<double> values;
    color_residuals(values);
    const size_t C = anim_.mesh.num_colors();
    QuantisedUnit ku = attribute_unit(values, C, opt_.q_color);
    s.colorResiduals = ku.header;
    color_layers = encode_layers(ku);
    const std::vector<double> r = samples(ku);
    out.colors.resize(r.size());
    for (size_t i = 0; i < r.size(); ++i)
      out.colors[i] =
          static_cast<float>(r[i] + static_cast<double>(anim_.mesh.colors[(i / 3) % C][i % 3]));
    keep(ku);
  }
  set_residual_layers(s, std::move(coord_layers), std::move(normal_layers),
                      std::move(color_layers));
  return out;
}

Status recode_bands(EncodedSegment& e, const StreamState& state) {
  syntax::AnimationSegment& s = e.seg;
  if (s.transformType > 1 || e.units.empty()) return Status();
  for (const CodedUnit& u : e.units) {
    const syntax::ScalableResiduals& h = u.unit.header;
    if (h.NLayers == 0 && &u != &e.units[0]) continue;  // an attribute unit without data
    if (h.NMaxLayers != 1 || h.NLayers != 1) return Status();
  }
  std::vector<syntax::CabacBlock> layers[3];  // coordinate, normal, colour: one each
  for (int i = 0; i < 3; ++i) layers[i].resize(1);
  layers[0][0] = std::move(s.residualLayer[0].coord);
  layers[1][0] = std::move(s.residualLayer[0].normal);
  layers[2][0] = std::move(s.residualLayer[0].color);
  size_t next = 0;
  CodedUnit& cu = e.units[next++];
  layers[0] = encode_unit_layers_best_bands(cu.unit, 255, std::move(layers[0]), cu.predictions);
  s.coordResiduals = cu.unit.header;
  // The other units' layers are read in the coordinate unit's loop: no more of them.
  const int most = cu.unit.header.NLayers;
  auto recode = [&](bool animated, syntax::ScalableResiduals& header,
                    std::vector<syntax::CabacBlock>& unit_layers) {
    if (!animated) return unit_layers.clear();
    CodedUnit& u = e.units[next++];
    if (u.unit.header.NLayers == 0) return unit_layers.clear();
    unit_layers =
        encode_unit_layers_best_bands(u.unit, most, std::move(unit_layers), u.predictions);
    header = u.unit.header;
  };
  recode(s.isNormalAnimated, s.normalResiduals, layers[1]);
  recode(s.isColorAnimated, s.colorResiduals, layers[2]);
  set_residual_layers(s, std::move(layers[0]), std::move(layers[1]), std::move(layers[2]));
  FAMC_TRY(finalize_sizes(s, state));
  e.bytes = s.animationSegmentSize;
  e.units.clear();
  return Status();
}

StatusOr<SegmentEncoder::LDFits> SegmentEncoder::ld_fits(const LDFitKey& key, const LDPlan& plan,
                                                         int threads) const {
  {
    const std::lock_guard<std::mutex> lock(ld_fits_mutex_);
    auto it = ld_fits_.find(key);
    if (it != ld_fits_.end()) return it->second;
  }
  // Computed outside the lock (two threads asking at once both compute the same fits).
  FAMC_ASSIGN_OR_RETURN(
      std::vector<AffineFit> fits,
      fit_affines_for_ld(centred0_, targets_.data(), frames_, labels_, clusters_,
                         *plan.decomposition, plan.coded_layers, ld_frame_refs(plan.headers),
                         key.step, threads, key.window));
  auto shared = std::make_shared<const std::vector<AffineFit>>(std::move(fits));
  const std::lock_guard<std::mutex> lock(ld_fits_mutex_);
  return ld_fits_.emplace(key, std::move(shared)).first->second;
}

double SegmentEncoder::ld_patch_cost(int32_t v, const std::vector<int32_t>& ring) const {
  // The linear predictor of a P or B frame takes the ring's mean motion since the reference:
  // what it leaves of the motion residual frame to frame (with the I frame's spatial
  // prediction at frame 0).
  const size_t V = anim_.mesh.num_vertices();
  const double* r = residual_.data();
  const double inv = 1.0 / static_cast<double>(ring.size());
  auto off_mean = [&](size_t k, size_t c) {
    double m = 0;
    for (int32_t w : ring) m += r[(k * V + static_cast<size_t>(w)) * 3 + c];
    return r[(k * V + static_cast<size_t>(v)) * 3 + c] - m * inv;
  };
  double cost = 0;
  for (size_t c = 0; c < 3; ++c) {
    double prev = off_mean(0, c);
    cost += prev * prev;
    for (size_t k = 1; k < static_cast<size_t>(frames_); ++k) {
      const double cur = off_mean(k, c);
      cost += (cur - prev) * (cur - prev);
      prev = cur;
    }
  }
  return std::isfinite(cost) ? cost : std::numeric_limits<double>::max();
}

namespace {

// How an LD segment's decomposition comes to the decoder, as the caches key it: 0 derived by
// the decoder, 1 the default patches transmitted, 2 the patches chosen for the motion.
int decomposition_kind(const LDEncodeOptions& lo) {
  return !lo.transmit ? 0 : lo.patch_cost ? 2 : 1;
}

}  // namespace

StatusOr<LDPlan> SegmentEncoder::ld_plan(const LDEncodeOptions& lo,
                                         const SharedDecomposition& previous) const {
  const int transmit = decomposition_kind(lo);
  const auto key = std::make_tuple(lo.layers, lo.coded_layers, transmit, lo.reuse_previous,
                                   lo.periodic_i, lo.b_frames, lo.close_tail);
  {
    const std::lock_guard<std::mutex> lock(ld_fits_mutex_);
    auto it = ld_plans_.find(key);
    if (it != ld_plans_.end()) return it->second;
  }
  // The decomposition, the costly part, is shared with the plans of other B frame counts.
  SharedDecomposition known;
  {
    const std::lock_guard<std::mutex> lock(ld_fits_mutex_);
    for (const auto& [k, p] : ld_plans_)
      if (std::get<0>(k) == lo.layers && std::get<2>(k) == transmit &&
          std::get<3>(k) == lo.reuse_previous)
        known = p.decomposition;
  }
  FAMC_ASSIGN_OR_RETURN(LDPlan plan, plan_ld_segment(anim_.mesh, frames_, lo, previous, known));
  const std::lock_guard<std::mutex> lock(ld_fits_mutex_);
  return ld_plans_.emplace(key, std::move(plan)).first->second;
}

StatusOr<EncodedSegment> SegmentEncoder::encode_ld(int transform, const CoordQuantisation& q,
                                                   const SharedDecomposition& previous_ld,
                                                   EncodedSegment out) const {
  syntax::AnimationSegment& s = out.seg;
  const StaticMesh& mesh = anim_.mesh;
  const size_t V = mesh.num_vertices(), F = static_cast<size_t>(frames_);
  const int threads = q.ld_threads > 0 ? q.ld_threads : decoder::thread_count(opt_.threads);
  if (s.isNormalAnimated && mesh.num_normals() != V)
    return Status(StatusCode::kInvalidArgument,
                  "the LD modes code one normal per vertex, and the mesh has " +
                      std::to_string(mesh.num_normals()) + " normals for " + std::to_string(V) +
                      " vertices: use --transform dct or lift");
  if (s.isColorAnimated && mesh.num_colors() != V)
    return Status(StatusCode::kInvalidArgument,
                  "the LD modes code one colour per vertex: use --transform dct or lift");

  // The signal each attribute's LD carries, sample-major [k][v * 3 + c] in vertex order.
  // In mode 2 the LD codes the motion residual itself: the affine transforms can be refitted
  // to what its predictors leave (ld_motion_fit.h), unless explicit weights blend the
  // clusters, which that fit does not model.
  LDEncodeOptions lo;
  lo.layers = std::clamp(q.ld_layers > 0 ? q.ld_layers : opt_.ld_layers, 1, 16);
  lo.coded_layers = opt_.ld_coded_layers;
  lo.transmit = opt_.ld_auto;
  if (q.ld_chosen_patches && lo.layers > 1) {
    lo.transmit = true;
    lo.patch_cost = [this](int32_t v, const std::vector<int32_t>& ring) {
      return ld_patch_cost(v, ring);
    };
    lo.patch_fraction = kChosenPatchFraction;
  }
  lo.periodic_i = opt_.ld_p;
  lo.b_frames = q.ld_b >= 0 ? q.ld_b : std::max(0, opt_.ld_b);
  lo.pred = opt_.ld_pred;
  lo.close_tail = true;
  lo.fixed_mode_passes = !q.ld_quick;
  lo.every_fixed_mode = transform != 2;
  lo.sized_only = q.ld_quick;
  lo.threads = threads;
  lo.lossless = transform == 3;
  lo.reuse_previous =
      previous_ld != nullptr && static_cast<int>(previous_ld->layers.size()) == lo.layers;
  FAMC_ASSIGN_OR_RETURN(LDPlan plan, ld_plan(lo, previous_ld));
  // A quick trial may code a window of the frames only (CoordQuantisation::ld_window).
  const bool window = q.ld_quick && transform == 2 && q.ld_window >= 2 && q.ld_window < frames_;
  const int coded = window ? q.ld_window : frames_;
  const size_t CF = static_cast<size_t>(coded);
  std::vector<syntax::LDFrame> all_headers;
  if (window) {
    all_headers = plan.headers;
    FAMC_ASSIGN_OR_RETURN(plan.headers,
                          ld_frame_order(coded, lo.periodic_i, lo.b_frames, lo.close_tail));
  }
  const double coord_step =
      q.quantum > 0 ? q.quantum : diagonal_ / std::ldexp(1.0, std::clamp(opt_.q_coord, 0, 40));
  const decoder::SkinningModel* model = &model_;
  decoder::SkinningModel refitted;
  // The coordinates' signal is the model's residual unless refitted or transformed.
  std::vector<double> signals[3];
  const std::vector<double>* signal[3] = {&residual_, nullptr, nullptr};
  std::vector<Vec3d> values[3];  // what the LD codes
  QuantisedUnit affine;
  // The refitted control points are coded beside the LD (which needs their decoded
  // transforms only); waited for before `s` is returned.
  std::optional<decoder::BackgroundJob> affine_coding;
  if (transform == 2 && !explicit_weights_ && q.ld_affine_step_fraction > 0) {
    const LDFitKey key{lo.layers,         static_cast<int>(plan.coded_layers),
                       lo.b_frames,       lo.periodic_i,
                       lo.reuse_previous, decomposition_kind(lo),
                       0.5 * coord_step,  window ? coded : 0};
    LDPlan whole = plan;
    if (window) whole.headers = all_headers;
    FAMC_ASSIGN_OR_RETURN(LDFits fits, ld_fits(key, whole, threads));
    refitted = decoder::SkinningModel(labels_, clusters_, frames_);
    affine = set_affine_transforms(*fits, refitted, q.ld_affine_step_fraction * coord_step);
    affine_coding.emplace(
        [this, &affine, &s] { code_affine_transforms(affine, s.affineTransforms); }, threads);
    refitted.finish();
    model = &refitted;
    // Straight into the LD's values (the signal is not transformed in mode 2).
    values[0] = motion_residual3(refitted, coded);
    signal[0] = nullptr;
  }
  if (s.isNormalAnimated) {
    normal_residuals(signals[1]);
    signal[1] = &signals[1];
  }
  if (s.isColorAnimated) {
    color_residuals(signals[2]);
    signal[2] = &signals[2];
  }
  const int nbits[3] = {opt_.q_coord, opt_.q_normal, opt_.q_color};
  syntax::LiftLDQuant* lift[3] = {&s.liftLD.coord, &s.liftLD.normal, &s.liftLD.color};
  for (int a = 0; a < 3; ++a) {
    if (!signal[a]) continue;
    if (transform == 4) {
      signals[a] = forward_dct(*basis_, *signal[a], V * 3);
      signal[a] = &signals[a];
    } else if (transform == 3) {
      // Quantised and lifted first; the LD codes the integers without loss.
      UnitQuantiser uq;
      uq.nbits = std::clamp(nbits[a], 1, 30);
      if (a == 0 && q.quantum > 0) uq.quantum[0] = uq.quantum[1] = uq.quantum[2] = q.quantum;
      const QuantisedUnit u = quantise_lifting_unit(*signal[a], int(V), frames_, uq);
      signals[a].resize(F * V * 3);
      signal[a] = &signals[a];
      lift[a]->nBits = u.header.nbits;
      lift[a]->max = u.header.max;
      lift[a]->min = u.header.min;
      for (size_t k = 0; k < F; ++k)
        for (size_t i = 0; i < V * 3; ++i)
          signals[a][k * V * 3 + i] = u.q.q[(i / 3 * F + k) * 3 + i % 3];
    }
  }
  LDAttributeInput in[3];
  const double steps[3] = {coord_step, 1.0 / std::ldexp(1.0, std::clamp(opt_.q_normal, 0, 40)),
                           1.0 / std::ldexp(1.0, std::clamp(opt_.q_color, 0, 40))};
  for (int a = 0; a < 3; ++a) {
    if (signal[a]) {
      const std::vector<double>& x = *signal[a];
      values[a].resize(CF * V);
      for (size_t i = 0; i < CF * V; ++i) values[a][i] = {x[3 * i], x[3 * i + 1], x[3 * i + 2]};
    } else if (values[a].empty()) {
      continue;
    }
    in[a].values = &values[a];
    in[a].step = steps[a] > 0 ? steps[a] : 1.0;
  }
  FAMC_ASSIGN_OR_RETURN(LDEncoded ld, encode_ld_segment(mesh, coded, in, lo, std::move(plan)));
  s.LD = std::move(ld.ld);
  out.ld = ld.decomposition;
  out.sized_only = lo.sized_only;
  if (window) {
    // The whole segment's frame headers; the window's buffers (the I frame's as it is, the
    // others' scaled to the frames not coded) stand in the first one's place.
    const size_t first = s.LD.frame[0].buffer.size();
    size_t others = 0;
    for (size_t j = 1; j < s.LD.frame.size(); ++j) others += s.LD.frame[j].buffer.size();
    const double scale = double(frames_ - 1) / double(coded - 1);
    s.LD.frame = std::move(all_headers);
    s.LD.frame[0].buffer.assign(first + static_cast<size_t>(std::llround(double(others) * scale)),
                                0);
    s.LD.frame[0].bufSize = static_cast<uint32_t>(s.LD.frame[0].buffer.size());
  }

  // The reconstruction, as the decoder's LD path computes it.
  const decoder::MotionContext m{model, &centred0_, &motion_, nullptr};
  FAMC_ASSIGN_OR_RETURN(
      std::vector<float> cs,
      decoder::ld_attribute_samples(ld.coord, transform, *basis_, s.liftLD.coord, threads));
  decoder::compensate_ld_coords(std::move(cs), m, coded, out.coords, threads);
  if (s.isNormalAnimated) {
    FAMC_ASSIGN_OR_RETURN(
        std::vector<float> ns,
        decoder::ld_attribute_samples(ld.normal, transform, *basis_, s.liftLD.normal, threads));
    decoder::compensate_normals(
        mesh.normals, normal_predictors_, model, coded,
        [&](size_t at, float p) { return ns[at] + p; }, out.normals);
  }
  if (s.isColorAnimated) {
    FAMC_ASSIGN_OR_RETURN(
        std::vector<float> ks,
        decoder::ld_attribute_samples(ld.color, transform, *basis_, s.liftLD.color, threads));
    out.colors.resize(ks.size());
    for (size_t i = 0; i < ks.size(); ++i) out.colors[i] = ks[i] + mesh.colors[(i / 3) % V][i % 3];
  }
  if (affine_coding) affine_coding->wait();
  return out;
}

}  // namespace famc::encoder
