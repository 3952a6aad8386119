#include "codec/encoder/encoder.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <sstream>

#include "codec/encoder/segment_encoder.h"
#include "codec/famc_stream.h"
#include "codec/mesh/mesh_io.h"

namespace famc::encoder {

namespace {

Status check_animation(const Animation& a) {
  const size_t V = a.vertices(), F = a.frames;
  if (V == 0) return Status(StatusCode::kInvalidArgument, "the animation has no vertex");
  if (F == 0) return Status(StatusCode::kInvalidArgument, "the animation has no frame");
  FAMC_TRY(validate_static_mesh(a.mesh));
  auto sized = [&](const std::vector<float>& v, size_t count, const char* what) -> Status {
    if (v.empty() || v.size() == F * count * 3) {
      for (float x : v)
        if (!std::isfinite(x))
          return Status(StatusCode::kInvalidArgument, std::string("the animation's ") + what +
                                                          " hold a value that is not finite");
      return Status();
    }
    return Status(StatusCode::kInvalidArgument,
                  std::string("the animation's ") + what + " hold " + std::to_string(v.size()) +
                      " values, not frames x count x 3 = " + std::to_string(F * count * 3));
  };
  if (a.coords.empty())
    return Status(StatusCode::kInvalidArgument, "the animation has no coordinates");
  FAMC_TRY(sized(a.coords, V, "coordinates"));
  FAMC_TRY(sized(a.normals, a.mesh.num_normals(), "normals"));
  FAMC_TRY(sized(a.colors, a.mesh.num_colors(), "colours"));
  return Status();
}

// The smallest stream of one segment in mode `t` whose largest error stays within `e`.
StatusOr<EncodedSegment> encode_within(const SegmentEncoder& se, int t, double e,
                                       CoordQuantisation base, const StreamState& state,
                                       const SharedDecomposition& ld) {
  auto encode = [&](double quantum, double deadzone) {
    CoordQuantisation q = base;
    q.quantum = quantum;
    q.deadzone = deadzone;
    return se.encode(t, q, state, ld);
  };
  if (t == 1 || t == 4) {
    // The error grows with the spacing of the coefficient levels, but not in closed form:
    // bracket it, then bisect in log scale. DCT searches on the reconstruction alone.
    auto error = [&](double quantum, double deadzone) -> StatusOr<double> {
      if (t == 1) {
        CoordQuantisation q = base;
        q.quantum = quantum;
        q.deadzone = deadzone;
        return se.residual_error(1, q);
      }
      FAMC_ASSIGN_OR_RETURN(EncodedSegment s, encode(quantum, deadzone));
      return s.max_error;
    };
    StatusOr<EncodedSegment> best = Status(StatusCode::kInvalidArgument, "no quantisation");
    const double deadzones[2] = {0.0, 0.18};
    for (double dz :
         (t == 1 ? std::vector<double>{deadzones[0], deadzones[1]} : std::vector<double>{0.0})) {
      double lo = 0, hi = 2 * e;
      FAMC_ASSIGN_OR_RETURN(double err, error(hi, dz));
      if (err <= e) {
        lo = hi;
        for (int i = 0; i < 20; ++i) {
          hi = lo * 2;
          FAMC_ASSIGN_OR_RETURN(double eh, error(hi, dz));
          if (eh > e) break;
          lo = hi;
        }
      } else {
        for (int i = 0; i < 30 && lo == 0; ++i) {
          const double q = hi / 2;
          FAMC_ASSIGN_OR_RETURN(double eq, error(q, dz));
          if (eq <= e)
            lo = q;
          else
            hi = q;
        }
        if (lo == 0)
          return Status(StatusCode::kInvalidArgument, "the error cannot be brought under " +
                                                          std::to_string(e) +
                                                          " (float precision of the motion model)");
      }
      for (int i = 0; i < (t == 1 ? 10 : 6) && hi / lo > 1.01; ++i) {
        const double mid = std::sqrt(lo * hi);
        FAMC_ASSIGN_OR_RETURN(double em, error(mid, dz));
        if (em <= e)
          lo = mid;
        else
          hi = mid;
      }
      StatusOr<EncodedSegment> s = encode(lo, dz);
      if (!s.ok()) return s.status();
      if (s->max_error > e) continue;  // cannot happen for DCT (same reconstruction)
      if (!best.ok() || s->bytes < best->bytes) best = std::move(s);
    }
    return best;
  }
  // Lifting and LD: the error is about half the step; shrink it until it holds.
  // The float arithmetic of the reconstruction adds a little: shrink by growing amounts.
  // The first try leaves room for a few float roundings at the largest coordinate.
  const double margin = std::ldexp(se.largest_coordinate(), -23);
  for (int i = 0; i < 12; ++i) {
    const double quantum = 2 * (e - margin) * (1 - 1e-6 * (std::pow(4.0, i) - 1));
    FAMC_ASSIGN_OR_RETURN(EncodedSegment s, encode(quantum, 0));
    if (s.max_error <= e) return s;
  }
  return Status(StatusCode::kInvalidArgument,
                "the error cannot be brought under " + std::to_string(e));
}

// An LD configuration the encoder chooses: decomposition layers, B frames, and in mode 2 the
// affine transforms: the position fit (0) or refitted to the LD predictors, the control
// points' levels this fraction of the LD step apart (CoordQuantisation). The refit pays on
// short segments with coarse control points, the position fit on long ones with many clusters
// (where coarse control points add noise at every cluster border); finer refitted points lie
// between.
constexpr double kCoarseRefit = 0.5, kFineRefit = 0.125;
struct LDChoice {
  int layers = 0, b = -1;
  double affine_step_fraction = 0;
  bool operator==(const LDChoice& c) const {
    return layers == c.layers && b == c.b && affine_step_fraction == c.affine_step_fraction;
  }
};

// One whole encode at a fixed coordinate quantisation (quantum 0: the q_coord rule) or, with
// max_error, at the largest spacing that keeps each segment within it.
StatusOr<EncodeResult> encode_pass(const Animation& a, const EncodeOptions& o, double quantum) {
  const size_t F = a.frames;
  const size_t size = static_cast<size_t>(std::max(1, o.segment_size));
  const size_t segments = (F + size - 1) / size;
  std::vector<int> modes;
  if (o.transform >= 0)
    modes.push_back(o.transform);
  else
    modes = a.mesh.faces.empty() ? std::vector<int>{0, 1} : std::vector<int>{0, 1, 2, 3, 4};
  EncodeResult r;
  r.segments = segments;
  StreamState state;
  SharedDecomposition ld;
  // LD layers and B frames left to the encoder: tried on the first segment, the best kept for
  // the rest.
  std::vector<LDChoice> ld_choices;
  for (int layers : o.ld_layers > 0 ? std::vector<int>{o.ld_layers} : std::vector<int>{1, 3})
    for (int b : o.ld_b >= 0 ? std::vector<int>{o.ld_b} : std::vector<int>{1, 3, 7})
      ld_choices.push_back({layers, b, 0});
  EncodeOptions coarse = o;  // 12-bit control points whatever the error bound
  coarse.affine_fraction = 0;
  int affine_pick = -1;       // chosen on the first segment: 0 finer control points, 1 12 bits
  int one_cluster_pick = -1;  // DCT/lifting, on the first segment: 1 if one cluster won
  bool many_won = false;      // mode 2, on the first segment: the 16 clusters won
  for (size_t i = 0; i < segments; ++i) {
    const size_t first = i * size;
    const int n = static_cast<int>(std::min(size, F - first));
    // The motion model: the clusters given, or chosen from the motion; in the LD modes, where
    // the frames' spatial prediction already takes much of the motion, also one cluster.
    // With an error bound, the control points are quantised finer than 12 bits where the
    // bound asks for it; on short or small animations that costs more than it saves, so the
    // first segment tries both and the better serves the rest.
    struct Model {
      std::unique_ptr<SegmentEncoder> enc;
      bool ld_only = false, coarse = false;
      std::unique_ptr<EncodeOptions> options;  // when not o or coarse (enc refers to them)
    };
    std::vector<Model> models;
    models.push_back({std::make_unique<SegmentEncoder>(a, affine_pick == 1 ? coarse : o, first, n),
                      false, affine_pick == 1, nullptr});
    const bool one_cluster_won = one_cluster_pick == 1 && o.partition.empty() && o.clusters == 0;
    FAMC_TRY(models.back().enc->design_motion_model(
        one_cluster_won ? std::vector<int32_t>(a.vertices(), 0) : o.partition));
    const bool any_ld = std::any_of(modes.begin(), modes.end(), [](int t) { return t >= 2; });
    const bool any_residual_units =
        std::any_of(modes.begin(), modes.end(), [](int t) { return t <= 1; });
    if (affine_pick < 0 && any_residual_units && o.max_error > 0 && o.q_affine <= 0) {
      models.push_back(
          {std::make_unique<SegmentEncoder>(a, coarse, first, n), false, true, nullptr});
      FAMC_TRY(models.back().enc->design_motion_model(models[0].enc->labels()));
    }
    // One cluster as well: in the LD modes always (their spatial prediction already takes
    // much of the motion); in DCT and lifting on the first segment, in case the motion model
    // chosen does not pay.
    const bool one_cluster_too = (any_ld || one_cluster_pick < 0) && o.partition.empty() &&
                                 o.clusters == 0 && models[0].enc->clusters() > 1;
    if (one_cluster_too) {
      models.push_back({std::make_unique<SegmentEncoder>(a, o, first, n), one_cluster_pick >= 0,
                        false, nullptr});
      FAMC_TRY(models.back().enc->design_motion_model(std::vector<int32_t>(a.vertices(), 0)));
    }
    // Mode 2 fits the transforms to what the LD predictors leave (ld_motion_fit.h), where more
    // clusters pay than the count chosen for the positions: on the first segment also 16,
    // and on the others if they won there.
    constexpr int kLDClusters = 16;
    if (std::find(modes.begin(), modes.end(), 2) != modes.end() && (i == 0 || many_won) &&
        o.partition.empty() && o.clusters == 0 && a.vertices() >= 8 * kLDClusters &&
        models[0].enc->clusters() != kLDClusters) {
      auto many = std::make_unique<EncodeOptions>(o);
      many->clusters = kLDClusters;
      auto enc = std::make_unique<SegmentEncoder>(a, *many, first, n);
      models.push_back({std::move(enc), true, false, std::move(many)});
      FAMC_TRY(models.back().enc->design_motion_model({}));
    }
    StatusOr<EncodedSegment> best = Status(StatusCode::kInvalidArgument, "no mode");
    int best_clusters = 0;
    bool best_coarse = false, best_many = false;
    LDChoice best_ld = ld_choices[0];
    // The LD configuration that codes best in mode 2 serves modes 3 and 4 (whose rate control
    // costs several encodes each).
    size_t ld_model = SIZE_MAX;
    LDChoice ld_choice = ld_choices[0];
    // One encode; false when the mode cannot code this animation (and others remain).
    struct Trial {
      size_t bytes = SIZE_MAX;
      size_t model = SIZE_MAX;
      LDChoice choice;
    };
    auto attempt = [&](int t, size_t m, const LDChoice& choice, Trial& trial) -> Status {
      CoordQuantisation q;
      q.quantum = quantum;
      q.ld_layers = choice.layers;
      q.ld_b = choice.b;
      q.ld_affine_step_fraction = choice.affine_step_fraction;
      const SegmentEncoder& se = *models[m].enc;
      StatusOr<EncodedSegment> s = o.max_error > 0 && quantum == 0
                                       ? encode_within(se, t, o.max_error, q, state, ld)
                                       : se.encode(t, q, state, ld);
      if (!s.ok()) return modes.size() == 1 ? s.status() : Status();
      if (s->bytes < trial.bytes) trial = {s->bytes, m, choice};
      if (!best.ok() || s->bytes < best->bytes) {
        best = std::move(s);
        best_clusters = se.clusters();
        best_coarse = models[m].coarse;
        best_many = models[m].options != nullptr;
        if (t >= 2) best_ld = choice;
      }
      return Status();
    };
    for (int t : modes) {
      Trial trial;
      if (t <= 1) {
        for (size_t m = 0; m < models.size(); ++m)
          if (!models[m].ld_only) FAMC_TRY(attempt(t, m, ld_choices[0], trial));
        continue;
      }
      if (t >= 3 && ld_model != SIZE_MAX) {
        FAMC_TRY(attempt(t, ld_model, ld_choice, trial));
        continue;
      }
      // The models (in mode 2 with either fit) at the middle configuration first, then the
      // configurations with the best of them, then in mode 2 the finer refit (every
      // combination would cost their product in encodes).
      const bool first_choice = ld_choices.size() > 1;
      LDChoice middle = *std::find_if(ld_choices.begin(), ld_choices.end(), [&](auto& c) {
        return c == ld_choices.back() || (c.layers == 3 && c.b == 3);
      });
      std::vector<double> fits{middle.affine_step_fraction};
      if (t == 2 && first_choice) fits = {0, kCoarseRefit};
      for (size_t m = 0; m < models.size(); ++m)
        for (double fit : fits) {
          if (models[m].coarse && m > 0) continue;
          middle.affine_step_fraction = fit;
          FAMC_TRY(attempt(t, m, middle, trial));
        }
      if (trial.model == SIZE_MAX) continue;
      const size_t m = trial.model;
      const double fit = trial.choice.affine_step_fraction;
      for (LDChoice c : ld_choices) {
        c.affine_step_fraction = fit;
        if (!(c.layers == middle.layers && c.b == middle.b)) FAMC_TRY(attempt(t, m, c, trial));
      }
      if (t == 2 && first_choice) {
        LDChoice fine = trial.choice;
        fine.affine_step_fraction = kFineRefit;
        FAMC_TRY(attempt(t, m, fine, trial));
      }
      if (t == 2) {
        ld_model = trial.model;
        ld_choice = trial.choice;
      }
    }
    if (!best.ok()) return best.status();
    if (affine_pick < 0) affine_pick = best_coarse ? 1 : 0;
    if (i == 0) many_won = best_many;
    if (one_cluster_pick < 0 && best->seg.transformType <= 1)
      one_cluster_pick = best_clusters == 1 ? 1 : 0;
    if (best->seg.transformType >= 2 && ld_choices.size() > 1) ld_choices = {best_ld};
    // The mode that won on the first segment serves the rest (trying every mode on every
    // segment costs five encodes for little).
    modes = {best->seg.transformType};
    FAMC_TRY(write_segment(best->seg, state, r.stream));
    state.advance(best->seg);
    if (best->seg.transformType >= 2) ld = best->ld;
    if (i == 0) {
      r.transform = best->seg.transformType;
      r.clusters = best_clusters;
    }
    r.max_error = std::max(r.max_error, best->max_error);
    r.coords.insert(r.coords.end(), best->coords.begin(), best->coords.end());
    r.normals.insert(r.normals.end(), best->normals.begin(), best->normals.end());
    r.colors.insert(r.colors.end(), best->colors.begin(), best->colors.end());
    if (o.progress) o.progress(i + 1, segments);
  }
  return r;
}

}  // namespace

Status apply_reference_args(const std::string& numbers, EncodeOptions& o) {
  std::istringstream in(numbers);
  std::vector<double> n;
  std::string word;
  while (in >> word) {
    char* end = nullptr;
    const double x = std::strtod(word.c_str(), &end);
    if (end == word.c_str() || *end != '\0' || !std::isfinite(x))
      return Status(StatusCode::kInvalidArgument, "--ref-args: '" + word +
                                                      "' is not a number (argument " +
                                                      std::to_string(n.size() + 1) + ")");
    n.push_back(x);
  }
  if (n.size() != 18)
    return Status(StatusCode::kInvalidArgument,
                  "--ref-args takes the reference encoder's 18 numbers (sizeAnimSeg transform "
                  "globalRMSE ratioWeights qAT qCoord qNormal qColor qOther LD_auto LD_L LD_l "
                  "LD_P LD_B LD_Pred SNR_L SNR_l Normal_Pred), not " +
                      std::to_string(n.size()));
  auto integer = [&](size_t i, int lo, int hi, const char* name, int& out) -> Status {
    if (n[i] != std::floor(n[i]) || n[i] < lo || n[i] > hi)
      return Status(StatusCode::kInvalidArgument,
                    std::string("--ref-args: ") + name + " must be an integer in [" +
                        std::to_string(lo) + ", " + std::to_string(hi) + "]");
    out = static_cast<int>(n[i]);
    return Status();
  };
  int global_rmse = 0, ld_auto = 0, q_other = 0;
  FAMC_TRY(integer(0, 1, 1 << 20, "sizeAnimSeg", o.segment_size));
  FAMC_TRY(integer(1, 0, 4, "transform", o.transform));
  if (n[2] != -1 && n[2] < 0) return Status(StatusCode::kInvalidArgument, "--ref-args: globalRMSE");
  global_rmse = n[2] == -1 ? -1 : 0;
  if (!(n[3] >= 0 && n[3] <= 1))
    return Status(StatusCode::kInvalidArgument, "--ref-args: ratioWeights must be in [0, 1]");
  o.ratio_weights = n[3];
  FAMC_TRY(integer(4, 1, 30, "qAT", o.q_affine));
  FAMC_TRY(integer(5, 1, 30, "qCoord", o.q_coord));
  FAMC_TRY(integer(6, 1, 30, "qNormal", o.q_normal));
  FAMC_TRY(integer(7, 1, 30, "qColor", o.q_color));
  FAMC_TRY(integer(8, 0, 30, "qOther", q_other));
  FAMC_TRY(integer(9, 0, 1, "LD_auto", ld_auto));
  o.ld_auto = ld_auto == 1;
  FAMC_TRY(integer(10, 1, 16, "LD_L", o.ld_layers));
  FAMC_TRY(integer(11, 1, 16, "LD_l", o.ld_coded_layers));
  FAMC_TRY(integer(12, -1, 1 << 20, "LD_P", o.ld_p));
  FAMC_TRY(integer(13, 0, 63, "LD_B", o.ld_b));
  FAMC_TRY(integer(14, 0, 4, "LD_Pred", o.ld_pred));
  FAMC_TRY(integer(15, 1, 255, "SNR_L", o.snr_layers));
  FAMC_TRY(integer(16, 1, 255, "SNR_l", o.snr_coded_layers));
  FAMC_TRY(integer(17, 0, 3, "Normal_Pred", o.normal_pred));
  // The reference encoder segments nothing: one cluster unless a partition file is given.
  if (global_rmse != -1) {
    o.partition.clear();
    o.clusters = 1;
  }
  return Status();
}

StatusOr<EncodeResult> encode_animation(const Animation& a, const EncodeOptions& o) {
  FAMC_TRY(check_animation(a));
  if (!o.partition.empty()) {
    if (o.partition.size() != a.vertices())
      return Status(StatusCode::kInvalidArgument,
                    "the partition has " + std::to_string(o.partition.size()) +
                        " cluster ids for " + std::to_string(a.vertices()) + " vertices");
    std::vector<char> used;
    for (int32_t k : o.partition) {
      if (k < 0 || k > 1 << 20)
        return Status(StatusCode::kInvalidArgument,
                      "partition: cluster id " + std::to_string(k) + " is out of range");
      if (static_cast<size_t>(k) >= used.size()) used.resize(static_cast<size_t>(k) + 1, 0);
      used[static_cast<size_t>(k)] = 1;
    }
    for (size_t k = 0; k < used.size(); ++k)
      if (!used[k])
        return Status(StatusCode::kInvalidArgument,
                      "partition: cluster " + std::to_string(k) +
                          " has no vertex (ids must be 0..K-1, each used)");
  }
  if (o.target_bpvf <= 0) return encode_pass(a, o, 0);

  // Rate target: the largest level spacing (relative to the diagonal) whose stream fits.
  const double budget = o.target_bpvf * double(a.vertices()) * double(a.frames) / 8.0;
  EncodeOptions fixed = o;
  fixed.max_error = 0;
  fixed.progress = nullptr;
  const double diag = std::max(bounding_box_diagonal(a.mesh.coords), 1e-30);
  double lo = diag * 1e-7, hi = diag * 0.5;  // fine ... coarse
  StatusOr<EncodeResult> best = encode_pass(a, fixed, hi);
  if (!best.ok()) return best.status();
  if (double(best->stream.size()) > budget)
    return Status(StatusCode::kInvalidArgument,
                  "--target-bpvf " + std::to_string(o.target_bpvf) +
                      " is below what the motion model alone takes (" +
                      std::to_string(8.0 * double(best->stream.size()) /
                                     (double(a.vertices()) * double(a.frames))) +
                      " bpvf)");
  for (int i = 0; i < 14 && hi / lo > 1.02; ++i) {
    const double mid = std::sqrt(lo * hi);
    StatusOr<EncodeResult> r = encode_pass(a, fixed, mid);
    if (!r.ok()) return r.status();
    if (double(r->stream.size()) <= budget) {
      hi = mid;
      best = std::move(r);
    } else {
      lo = mid;
    }
    if (o.progress) o.progress(static_cast<size_t>(i + 1), 14);
  }
  return best;
}

}  // namespace famc::encoder
