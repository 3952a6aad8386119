#include "codec/encoder/encoder.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <functional>
#include <future>
#include <map>
#include <memory>
#include <optional>
#include <sstream>
#include <system_error>
#include <thread>

#include "codec/decoder/parallel.h"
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

// The dead zone DCT quantisation also tries (in level spacings, around 0).
constexpr double kDeadzone = 0.18;

CoordQuantisation with_deadzone(CoordQuantisation q) {
  q.deadzone = std::max(0.0, q.deadzone);
  return q;
}

// DCT: the maximum error is far from monotone in the level spacing (on the bench animation
// 0.0186, 0.0025 and 0.0020 at the reference's 9, 10 and 11 bits), and the reference's rule
// (each axis's largest coefficient over 2^nbits - 1 levels) now and then lands on a point
// well below the bisection's. So the rule's coarsest point within `e` among the few coarser
// than `spacing` (the bisection's) is encoded too, and kept if smaller.
Status try_reference_rule(const SegmentEncoder& se, double e, CoordQuantisation q, double spacing,
                          const StreamState& state, const SharedDecomposition& ld,
                          StatusOr<EncodedSegment>& best) {
  const double largest = se.largest_coefficient();
  if (!(largest > 0) || !(spacing > 0)) return Status();
  // The rule's spacing at nbits is largest / (2^nbits - 1): at most this many bits are coarser.
  const int most = std::min(30, static_cast<int>(std::floor(std::log2(largest / spacing + 1))));
  q.quantum = 0;
  q.deadzone = 0;
  CoordQuantisation searched = q;
  searched.quantum = spacing;
  const double searched_cost = se.level_cost(1, searched);
  for (int nbits = std::max(1, most - 3); nbits <= most; ++nbits) {
    q.nbits = nbits;
    if (se.residual_error(1, q) > e) continue;
    // Coded only if its levels promise fewer bits (the rule's finer spacing on the smaller
    // axes can outweigh the coarser one on the largest).
    if (se.level_cost(1, q) >= searched_cost) break;
    StatusOr<EncodedSegment> s = se.encode(1, q, state, ld);
    if (!s.ok()) return s.status();
    s->quantum = spacing;  // where the next search starts
    s->rule_nbits = nbits;
    if (s->max_error <= e && (!best.ok() || s->bytes < best->bytes)) best = std::move(s);
    break;
  }
  return Status();
}

// DCT: the levels chosen within the bound (CoordQuantisation::bound) at spacings coarser
// than the one rounding alone allows (`spacing`, or the rule's at `rule_nbits`): coded at the
// coarsest the levels can be repaired at (the stream shrinks with the spacing: on famc
// synth's shapes, chicken and horse the coarsest always won over the one before it), kept if
// smaller.
Status try_bounded_levels(const SegmentEncoder& se, double e, CoordQuantisation q, double spacing,
                          int rule_nbits, const StreamState& state, const SharedDecomposition& ld,
                          StatusOr<EncodedSegment>& best) {
  q.deadzone = 0;
  q.bound = e;
  q.nbits = rule_nbits;
  auto set = [&](double f) {
    if (rule_nbits > 0)
      q.rule_scale = f;
    else
      q.quantum = spacing * f;
  };
  // Whether the bound can be held needs the repair only. Coarser than 2.25 it failed on every
  // input tried.
  double coarsest = 0;
  q.repair_only = true;
  for (double f : {1.25, 1.5, 1.75, 2.0, 2.25}) {
    set(f);
    if (se.residual_error(1, q) > e) break;
    coarsest = f;
  }
  if (coarsest == 0) return Status();
  q.repair_only = false;
  set(coarsest);
  StatusOr<EncodedSegment> s = se.encode(1, q, state, ld);
  if (!s.ok()) return s.status();
  if (s->max_error > e) return Status();
  s->quantum = spacing;  // where the next search starts
  s->deadzone = 0;
  s->rule_nbits = 0;
  if (!best.ok() || s->bytes < best->bytes) best = std::move(s);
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
    // DCT: without a dead zone and with one (base.deadzone < 0), or the one given.
    std::vector<double> deadzones{std::max(0.0, base.deadzone)};
    if (t == 1 && base.deadzone < 0) deadzones = {0.0, kDeadzone};
    for (double dz : deadzones) {
      // From the guess (the error is about the spacing), steps of 1.25 until the bound is
      // crossed: a bracket in few trials.
      double guess = base.quantum > 0 ? base.quantum : 0.9 * e;
      if (dz > 0) guess *= 0.75;  // a dead zone adds about a quarter of the spacing
      double lo = 0, hi = 0;
      constexpr double kStep = 1.25;
      FAMC_ASSIGN_OR_RETURN(double err, error(guess, dz));
      if (err <= e) {
        lo = guess;
        for (int i = 0; i < 60; ++i) {
          FAMC_ASSIGN_OR_RETURN(double eh, error(lo * kStep, dz));
          if (eh > e) {
            hi = lo * kStep;
            break;
          }
          lo *= kStep;
        }
        if (hi == 0) hi = lo;  // the error stays within the bound at any spacing tried
      } else {
        hi = guess;
        for (int i = 0; i < 120 && lo == 0; ++i) {
          const double q = hi / kStep;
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
      for (int i = 0; i < (t == 1 ? 10 : 6) && hi / lo > 1.02; ++i) {
        const double mid = std::sqrt(lo * hi);
        FAMC_ASSIGN_OR_RETURN(double em, error(mid, dz));
        if (em <= e)
          lo = mid;
        else
          hi = mid;
      }
      StatusOr<EncodedSegment> s = encode(lo, dz);
      if (!s.ok()) return s.status();
      s->quantum = lo;
      s->deadzone = dz;
      if (s->max_error > e) continue;  // cannot happen for DCT (same reconstruction)
      if (!best.ok() || s->bytes < best->bytes) best = std::move(s);
      if (t == 1 && dz == 0) FAMC_TRY(try_reference_rule(se, e, base, lo, state, ld, best));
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

// Lifting: the samples' levels chosen within the bound (CoordQuantisation::bound) at a
// spacing finer than twice it, which leaves each sample a choice: kept if smaller. At 1.5
// times finer, then 1.25 (famc synth's jelly and horse: 1 to 3 % smaller at 1.25, the other
// shapes at 1.5; 1.75 and 2 seldom won).
Status try_bounded_lifting(const SegmentEncoder& se, double e, const StreamState& state,
                           const SharedDecomposition& ld, StatusOr<EncodedSegment>& best) {
  const double margin = std::ldexp(se.largest_coordinate(), -23);
  for (double finer : {1.5, 1.25}) {
    for (int i = 0; i < 4; ++i) {
      CoordQuantisation q;
      q.bound = (e - margin) * (1 - 1e-6 * (std::pow(4.0, i) - 1));
      q.quantum = 2 * q.bound / finer;
      FAMC_ASSIGN_OR_RETURN(EncodedSegment s, se.encode(0, q, state, ld));
      if (s.max_error > e) continue;
      if (!best.ok() || s.bytes < best->bytes) best = std::move(s);
      break;
    }
  }
  return Status();
}

// One motion model's search in DCT or lifting mode (t 1 or 0). The first stage codes the
// segment without a dead zone; the rest (with_coarse) its clusters with 12-bit control
// points, then (within an error bound) the better of the two with its levels chosen under
// the bound, and in DCT where that does not pay, with a dead zone. Each
// search starts where the last one ended (the spacing it found). It depends on its inputs
// alone, so it runs on either thread with the same result.
struct ResidualSearchInput {
  const Animation& animation;
  const SegmentEncoder& model;
  const EncodeOptions& options;         // those `model` was designed with
  const EncodeOptions& coarse_options;  // 12-bit control points
  size_t first = 0;
  int frames = 0;
  int t = 1;
  bool with_coarse = false;
  double quantum = 0;  // the fixed quantisation, or 0 to search within options.max_error
  double hint = 0;     // where a search starts
  const StreamState& state;
  const SharedDecomposition& previous_ld;
};

class ResidualSearch {
 public:
  explicit ResidualSearch(const ResidualSearchInput& in) : in_(in), hint_(in.hint) {}

  void first_stage() { first_bytes_ = consider(in_.model, false, first_deadzone()); }

  void rest() {
    const bool split = searched() && in_.t == 1;
    if (in_.with_coarse) {
      auto coarse = std::make_unique<SegmentEncoder>(in_.animation, in_.coarse_options, in_.first,
                                                     in_.frames);
      if (coarse->design_motion_model(in_.model.labels()).ok()) {
        coarse_ = std::move(coarse);
        consider(*coarse_, true, first_deadzone());
      }
    }
    if (!searched() || !best_.ok()) return;
    // The best of them with its levels chosen within the bound (DCT: at coarser spacings,
    // and where that does not pay, with a dead zone).
    const SegmentEncoder& se = best_coarse_ ? *coarse_ : in_.model;
    const size_t bytes = best_->bytes;
    const Status st =
        in_.t == 1
            ? try_bounded_levels(se, in_.options.max_error, CoordQuantisation(), best_->quantum,
                                 best_->rule_nbits, in_.state, in_.previous_ld, best_)
            : try_bounded_lifting(se, in_.options.max_error, in_.state, in_.previous_ld, best_);
    if (!st.ok()) best_ = st;
    if (split && best_.ok() && best_->bytes == bytes) consider(se, best_coarse_, kDeadzone);
  }

  size_t first_bytes() const { return first_bytes_; }
  const StatusOr<EncodedSegment>& best() const { return best_; }
  StatusOr<EncodedSegment> take_best() { return std::move(best_); }
  bool best_coarse() const { return best_coarse_; }
  // The spacing the next search starts from (without a dead zone).
  double hint() const { return hint_; }

 private:
  bool searched() const { return in_.options.max_error > 0 && in_.quantum == 0; }
  // With several trials to compare, DCT first without a dead zone (rest() adds one).
  double first_deadzone() const { return searched() && in_.t == 1 ? 0.0 : -1.0; }

  size_t consider(const SegmentEncoder& se, bool coarse, double deadzone) {
    CoordQuantisation q;
    q.quantum = searched() ? hint_ : in_.quantum;
    q.deadzone = deadzone;
    StatusOr<EncodedSegment> s =
        searched() ? encode_within(se, in_.t, in_.options.max_error, q, in_.state, in_.previous_ld)
                   : se.encode(in_.t, with_deadzone(q), in_.state, in_.previous_ld);
    if (!s.ok()) {
      if (!best_.ok()) best_ = s.status();
      return SIZE_MAX;
    }
    if (searched() && s->quantum > 0) hint_ = s->deadzone > 0 ? s->quantum / 0.75 : s->quantum;
    const size_t bytes = s->bytes;
    if (!best_.ok() || bytes < best_->bytes) {
      best_ = std::move(s);
      best_coarse_ = coarse;
    }
    return bytes;
  }

  ResidualSearchInput in_;
  double hint_;
  std::unique_ptr<SegmentEncoder> coarse_;
  StatusOr<EncodedSegment> best_ = Status(StatusCode::kInvalidArgument, "not searched");
  bool best_coarse_ = false;
  size_t first_bytes_ = SIZE_MAX;
};

// An LD configuration the encoder chooses: decomposition layers, B frames, and in mode 2 the
// affine transforms: the position fit (0) or refitted to the LD predictors, the control
// points' levels this fraction of the LD step apart (CoordQuantisation). The refit pays on
// short segments with coarse control points, the position fit on long ones with many clusters
// (where coarse control points add noise at every cluster border); finer refitted points lie
// between (5/16 of the step: of 0.125 to 0.4375 in sixteenths the smallest streams of famc
// bench rd's LD rows on the whole).
constexpr double kCoarseRefit = 0.5, kFineRefit = 0.3125;
// Quick LD trials of segments of twice this many frames or more code the first ones only
// (CoordQuantisation::ld_window): 16 frames after the I frame, whole groups of up to 7 B
// frames, so that they code exactly what the whole segment's coding starts with.
constexpr int kTrialWindow = 17;
// LD_B's largest value: with the tail closed on a P frame (LDEncodeOptions::close_tail), a
// segment of up to 64 frames is one group of B frames.
constexpr int kWholeSegmentB = 63;
struct LDChoice {
  int layers = 0, b = -1;
  double affine_step_fraction = 0;
  bool chosen_patches = false;  // CoordQuantisation::ld_chosen_patches
  bool operator==(const LDChoice& c) const {
    return layers == c.layers && b == c.b && affine_step_fraction == c.affine_step_fraction &&
           chosen_patches == c.chosen_patches;
  }
};

// fn(0) .. fn(n - 1) on up to `threads` threads (the calling one included), each taking the
// next index as it becomes free; in sequence when no thread can be had.
void for_each_parallel(size_t n, int threads, const std::function<void(size_t)>& fn) {
  std::atomic<size_t> next{0};
  auto work = [&] {
    for (size_t i = next++; i < n; i = next++) fn(i);
  };
  std::vector<std::thread> pool;
  for (int k = 1; k < threads && static_cast<size_t>(k) < n; ++k) {
    try {
      pool.emplace_back(work);
    } catch (const std::system_error&) {
      break;
    }
  }
  work();
  for (std::thread& t : pool) t.join();
}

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
  r.coords.reserve(a.coords.size());
  r.normals.reserve(a.normals.size());
  r.colors.reserve(a.colors.size());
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
  // Per mode, the level spacing the last search ended on (without a dead zone): where the
  // next one starts.
  std::array<double, 5> hints{};
  // The next segment's main model is designed on a second thread while this one is coded. What
  // designs it (the first segment's picks: 12-bit control points, one cluster) is settled
  // from the second segment on; during the first it is foreseen where that is sure (in the LD
  // modes alone neither is ever picked) and otherwise not designed ahead. A model designed
  // ahead for other picks than those made is left unused: the same model wherever designed.
  struct Designed {
    std::unique_ptr<SegmentEncoder> enc;
    std::shared_ptr<SegmentationMemo> memo;
    Status status;
    bool coarse_points = false, one_cluster = false;
  };
  auto design_main = [&a, &o, &coarse, size, F](size_t segment, bool coarse_points,
                                                bool one_cluster) {
    const size_t first = segment * size;
    const int n = static_cast<int>(std::min(size, F - first));
    Designed d{std::make_unique<SegmentEncoder>(a, coarse_points ? coarse : o, first, n),
               std::make_shared<SegmentationMemo>(), Status(), coarse_points, one_cluster};
    d.status = d.enc->design_motion_model(
        one_cluster ? std::vector<int32_t>(a.vertices(), 0) : o.partition, d.memo.get());
    return d;
  };
  const bool ld_only = std::all_of(modes.begin(), modes.end(), [](int t) { return t >= 2; });
  std::future<Designed> next_main;
  for (size_t i = 0; i < segments; ++i) {
    const size_t first = i * size;
    const int n = static_cast<int>(std::min(size, F - first));
    const bool one_cluster_picked = one_cluster_pick == 1 && o.partition.empty() && o.clusters == 0;
    std::optional<Designed> prefetched;
    if (next_main.valid()) {
      prefetched = next_main.get();
      if (prefetched->coarse_points != (affine_pick == 1) ||
          prefetched->one_cluster != one_cluster_picked)
        prefetched.reset();
    }
    if ((i >= 1 || ld_only) && i + 1 < segments && decoder::thread_count(o.threads) > 1) {
      try {
        next_main = std::async(std::launch::async, design_main, i + 1, affine_pick == 1,
                               one_cluster_picked);
      } catch (const std::system_error&) {  // no thread to be had: designed in its turn
      }
    }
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
    // The segmentations, shared by the models of this segment (on either thread).
    const std::shared_ptr<SegmentationMemo> memo =
        prefetched ? prefetched->memo : std::make_shared<SegmentationMemo>();
    std::vector<Model> models;
    models.push_back(
        {prefetched ? std::move(prefetched->enc)
                    : std::make_unique<SegmentEncoder>(a, affine_pick == 1 ? coarse : o, first, n),
         false, affine_pick == 1, nullptr});
    const bool one_cluster_won = one_cluster_picked;
    const bool any_ld = std::any_of(modes.begin(), modes.end(), [](int t) { return t >= 2; });
    // One cluster as well: in the LD modes always (their spatial prediction already takes
    // much of the motion); in DCT and lifting on the first segment, in case the motion model
    // chosen does not pay. Kept only if the clusters chosen are more than one.
    std::vector<Model> side;
    if ((any_ld || one_cluster_pick < 0) && o.partition.empty() && o.clusters == 0 &&
        !one_cluster_won)
      side.push_back({std::make_unique<SegmentEncoder>(a, o, first, n), one_cluster_pick >= 0,
                      false, nullptr});
    // Mode 2 fits the transforms to what the LD predictors leave (ld_motion_fit.h), where more
    // clusters pay than the count chosen for the positions: on the first segment also 16,
    // and on the others if they won there; on a short animation also 8. Each kept unless it
    // is the count chosen.
    constexpr int kLDClusters = 16;
    const bool short_animation = segments == 1 && n < 2 * (kTrialWindow - 1) + 1;
    std::vector<int> ld_counts;
    if (std::find(modes.begin(), modes.end(), 2) != modes.end() && (i == 0 || many_won) &&
        o.partition.empty() && o.clusters == 0) {
      ld_counts.push_back(kLDClusters);
      // A short animation (one segment whose quick trials code all of it): the control
      // points of every cluster in every frame weigh more there, and half as many clusters
      // sometimes pay (famc bench rd's handstand: 14,639 -> 14,399 bytes).
      if (short_animation) ld_counts.push_back(kLDClusters / 2);
    }
    for (int count : ld_counts) {
      if (a.vertices() < 8 * static_cast<size_t>(count)) continue;
      auto many = std::make_unique<EncodeOptions>(o);
      many->clusters = count;
      auto enc = std::make_unique<SegmentEncoder>(a, *many, first, n);
      side.push_back({std::move(enc), true, false, std::move(many)});
    }
    // DCT and lifting: each model's ResidualSearch; the first time, also at 12-bit control
    // points.
    const bool with_coarse = affine_pick < 0 && o.max_error > 0 && o.q_affine <= 0;
    const bool searched = o.max_error > 0 && quantum == 0;  // rate control, not a fixed spacing
    std::vector<int> residual_modes;
    for (int t : modes)
      if (t <= 1) residual_modes.push_back(t);
    auto searches_of = [&](const SegmentEncoder& se, const EncodeOptions& designed) {
      std::vector<ResidualSearch> out;
      for (int t : residual_modes)
        out.emplace_back(ResidualSearchInput{a, se, designed, coarse, first, n, t, with_coarse,
                                             quantum, hints[static_cast<size_t>(t)], state, ld});
      return out;
    };
    // The side models are designed on a second thread while the clusters are chosen (the
    // longest step), and the one-cluster model's searches run there too. Which searches run
    // depends only on their results, so the stream does not depend on the threads.
    bool threaded = decoder::thread_count(o.threads) > 1;
    auto launch = [&](std::function<Status()> job) {
      try {
        return std::async(threaded ? std::launch::async : std::launch::deferred, std::move(job));
      } catch (const std::system_error&) {  // no thread to be had: the same work in sequence
        threaded = false;
        return std::async(std::launch::deferred, std::move(job));
      }
    };
    // A quick LD trial (the configurations compared): bytes only.
    auto quick_trial = [&](int t, const SegmentEncoder& se, const LDChoice& c,
                           int threads) -> StatusOr<size_t> {
      CoordQuantisation q;
      q.quantum = quantum;
      q.ld_quick = true;
      q.ld_window = n >= 2 * (kTrialWindow - 1) + 1 ? kTrialWindow : 0;
      q.ld_threads = threads;
      q.ld_layers = c.layers;
      q.ld_b = c.b;
      q.ld_affine_step_fraction = c.affine_step_fraction;
      q.ld_chosen_patches = c.chosen_patches;
      StatusOr<EncodedSegment> s =
          searched ? encode_within(se, t, o.max_error, q, state, ld) : se.encode(t, q, state, ld);
      if (!s.ok()) return s.status();
      return s->bytes;
    };
    // The first LD mode's first stage: every model at the middle configuration, in mode 2
    // with either fit. The side models' trials run on the side thread while the clusters are
    // chosen (the results are the same wherever they run).
    const auto ld_first = std::find_if(modes.begin(), modes.end(), [](int t) { return t >= 2; });
    const bool first_choice = ld_choices.size() > 1;
    const LDChoice middle = *std::find_if(ld_choices.begin(), ld_choices.end(), [&](auto& c) {
      return c == ld_choices.back() || (c.layers == 3 && c.b == 3);
    });
    auto stage_one_fits = [&](int t) {
      return t == 2 && first_choice ? std::vector<double>{0, kCoarseRefit}
                                    : std::vector<double>{middle.affine_step_fraction};
    };
    std::map<std::pair<const SegmentEncoder*, double>, StatusOr<size_t>> side_trials;
    std::vector<ResidualSearch> side_searches;
    // What the one cluster's first stages found (spacing, bytes), handed over before its
    // other stages run on.
    using Found = std::vector<std::pair<double, size_t>>;
    std::promise<Found> first_found;
    std::future<Found> side_found_future = first_found.get_future();
    std::future<Status> side_done;
    if (!side.empty()) {
      side_done = launch([&]() -> Status {
        struct Handover {  // the promise is kept whatever happens
          std::promise<Found>& p;
          bool kept = false;
          void keep(Found f) {
            p.set_value(std::move(f));
            kept = true;
          }
          ~Handover() {
            if (!kept) p.set_value({});
          }
        } handover{first_found};
        for (Model& m : side)
          FAMC_TRY(m.enc->design_motion_model(
              m.options ? std::vector<int32_t>() : std::vector<int32_t>(a.vertices(), 0),
              memo.get()));
        if (!side[0].options && !side[0].ld_only) {
          side_searches = searches_of(*side[0].enc, o);
          Found found;
          for (ResidualSearch& rs : side_searches) {
            rs.first_stage();
            found.emplace_back(rs.hint(), rs.first_bytes());
          }
          handover.keep(std::move(found));
          for (ResidualSearch& rs : side_searches) rs.rest();
        }
        if (ld_first != modes.end())
          for (const Model& m : side)
            for (double fit : stage_one_fits(*ld_first)) {
              LDChoice c = middle;
              c.affine_step_fraction = fit;
              side_trials.emplace(std::make_pair(m.enc.get(), fit),
                                  quick_trial(*ld_first, *m.enc, c, 1));
            }
        return Status();
      });
    } else {
      first_found.set_value({});
    }
    const Status main_designed =
        prefetched ? prefetched->status
                   : models.back().enc->design_motion_model(
                         one_cluster_won ? std::vector<int32_t>(a.vertices(), 0) : o.partition,
                         memo.get());
    // In sequence (one thread) the side's work runs here, all of it.
    Status side_status;
    if (side_done.valid() && !threaded) side_status = side_done.get();
    Found side_found = side_found_future.get();
    bool one_cluster_kept = false;
    if (main_designed.ok())
      for (const Model& m : side)
        if (!m.options && m.enc->clusters() != models[0].enc->clusters()) one_cluster_kept = true;
    if (!one_cluster_kept) side_found.clear();
    // The clusters chosen: searched in full unless they lose to one cluster at once. DCT
    // within a bound probes with one encode at the spacing one cluster's search ended on;
    // otherwise the first stages compare.
    std::vector<ResidualSearch> main_searches;
    if (main_designed.ok())
      main_searches = searches_of(*models[0].enc, affine_pick == 1 ? coarse : o);
    for (size_t j = 0; j < main_searches.size(); ++j) {
      ResidualSearch& rs = main_searches[j];
      if (j >= side_found.size()) {
        rs.first_stage();
        rs.rest();
        continue;
      }
      const int t = residual_modes[j];
      if (t == 1 && searched && side_found[j].first > 0) {
        CoordQuantisation q;
        q.quantum = side_found[j].first;
        StatusOr<EncodedSegment> probe = models[0].enc->encode(1, q, state, ld);
        if (probe.ok() && probe->bytes >= side_found[j].second) continue;
        rs.first_stage();
        rs.rest();
        continue;
      }
      rs.first_stage();
      if (rs.first_bytes() < side_found[j].second) rs.rest();
    }
    if (side_done.valid() && threaded) side_status = side_done.get();
    FAMC_TRY(side_status);
    FAMC_TRY(main_designed);
    // A side model with the count chosen is left out; when it also has the same clusters and
    // options it codes exactly as the main model, whose trials it has then run already.
    const SegmentEncoder* twin = nullptr;
    for (Model& m : side) {
      if (m.enc->clusters() == models[0].enc->clusters()) {  // the count chosen
        if (!models[0].coarse && m.enc->labels() == models[0].enc->labels()) twin = m.enc.get();
        continue;
      }
      models.push_back(std::move(m));
    }
    if (!one_cluster_kept) side_searches.clear();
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
      size_t quick = SIZE_MAX;  // search_ld: the quick trial's bytes of the configuration found
    };
    // The encode of an attempt (`threads` for its LD coding, 0: the options'), then what it
    // decides, taken in order.
    auto attempt_encode = [&](int t, size_t m, const LDChoice& choice, int threads) {
      CoordQuantisation q;
      q.quantum = quantum;
      q.ld_layers = choice.layers;
      q.ld_b = choice.b;
      q.ld_affine_step_fraction = choice.affine_step_fraction;
      q.ld_chosen_patches = choice.chosen_patches;
      q.ld_threads = threads;
      const SegmentEncoder& se = *models[m].enc;
      return searched ? encode_within(se, t, o.max_error, q, state, ld)
                      : se.encode(t, q, state, ld);
    };
    auto attempt_take = [&](int t, size_t m, const LDChoice& choice, StatusOr<EncodedSegment> s,
                            Trial& trial) -> Status {
      if (!s.ok()) return modes.size() == 1 ? s.status() : Status();
      if (s->bytes < trial.bytes) trial = {s->bytes, m, choice, trial.quick};
      if (!best.ok() || s->bytes < best->bytes) {
        best = std::move(s);
        best_clusters = models[m].enc->clusters();
        best_coarse = models[m].coarse;
        best_many = models[m].options != nullptr;
        if (t >= 2) best_ld = choice;
      }
      return Status();
    };
    auto attempt = [&](int t, size_t m, const LDChoice& choice, Trial& trial) -> Status {
      return attempt_take(t, m, choice, attempt_encode(t, m, choice, 0), trial);
    };
    // Quick trials (the LD configurations compared), side by side on the threads, each
    // splitting its frames over the pool as well: the one left when the other ends (their
    // lengths differ by up to half) takes the idle core. (None to compare: nothing runs.)
    struct Candidate {
      size_t model = 0;
      LDChoice choice;
    };
    auto compare = [&](int t, const std::vector<Candidate>& cands, Trial& trial) -> Status {
      std::vector<StatusOr<size_t>> bytes(cands.size(), Status());
      std::vector<size_t> run;  // those not run on the side thread already
      for (size_t k = 0; k < cands.size(); ++k) {
        const Candidate& c = cands[k];
        auto it = side_trials.end();
        if (c.choice.layers == middle.layers && c.choice.b == middle.b && t == *ld_first) {
          it = side_trials.find({models[c.model].enc.get(), c.choice.affine_step_fraction});
          if (it == side_trials.end() && c.model == 0 && twin)
            it = side_trials.find({twin, c.choice.affine_step_fraction});
        }
        if (it != side_trials.end())
          bytes[k] = it->second;
        else
          run.push_back(k);
      }
      for_each_parallel(run.size(), decoder::thread_count(o.threads), [&](size_t at) {
        const Candidate& c = cands[run[at]];
        bytes[run[at]] = quick_trial(t, *models[c.model].enc, c.choice, 0);
      });
      for (size_t k = 0; k < cands.size(); ++k) {
        if (!bytes[k].ok()) {
          if (modes.size() == 1) return bytes[k].status();
          continue;
        }
        if (*bytes[k] < trial.bytes) trial = {*bytes[k], cands[k].model, cands[k].choice};
      }
      return Status();
    };
    // The configuration search of mode t from the trials of `stage` (the models at the middle
    // configuration): the best of them, then the other configurations with it, then the
    // finals coded in full; `trial` gets the smallest.
    auto search_ld = [&](int t, const std::vector<Candidate>& stage_one, Trial& trial) -> Status {
      FAMC_TRY(compare(t, stage_one, trial));
      if (trial.model == SIZE_MAX) return Status();
      std::vector<Candidate> stage;
      // The layers first, then the B frames with them (on the test animations the best of
      // all six combinations every time, in three trials instead of five).
      const size_t m = trial.model;
      const double fit = trial.choice.affine_step_fraction;
      for (bool layers : {true, false}) {
        const LDChoice from = trial.choice;
        stage.clear();
        for (LDChoice c : ld_choices) {
          c.affine_step_fraction = fit;
          if (layers ? c.b == from.b && c.layers != from.layers
                     : c.layers == from.layers && c.b != from.b)
            stage.push_back({m, c});
        }
        FAMC_TRY(compare(t, stage, trial));
      }
      // The finer refit only where the refit beat the position fit (on the test animations
      // it never won elsewhere).
      if (t == 2 && first_choice && fit > 0) {
        LDChoice fine = trial.choice;
        fine.affine_step_fraction = kFineRefit;
        FAMC_TRY(compare(t, {{m, fine}}, trial));
      }
      // Mode 2, on the first segment: the whole segment as one group of B frames (an I
      // frame, a P frame on the last and B frames between) coded in full as well, kept if
      // smaller. Smooth motion gains from it (famc synth's jelly at 500 vertices: 11 %
      // smaller), articulated motion seldom; a quick trial cannot judge it, as its window
      // holds less than the group. The two encodes are independent: side by side, taken in
      // order, each on all the threads (the pool's pieces go to whichever is left: on horse
      // one takes 0.72 s of CPU, the other 0.43 s, and one core idled for the difference).
      int longest = 0;
      for (const LDChoice& c : ld_choices) longest = std::max(longest, c.b);
      const size_t chosen = trial.model;
      trial.quick = trial.bytes;
      std::vector<Candidate> finals{{chosen, trial.choice}};
      if (t == 2 && first_choice && n > longest + 2 && trial.choice.b != kWholeSegmentB) {
        finals.push_back(finals[0]);
        finals.back().choice.b = kWholeSegmentB;
      }
      std::vector<StatusOr<EncodedSegment>> encoded(finals.size(), Status());
      for_each_parallel(finals.size(), decoder::thread_count(o.threads), [&](size_t k) {
        encoded[k] = attempt_encode(t, finals[k].model, finals[k].choice, 0);
      });
      for (size_t k = 0; k < finals.size(); ++k)
        FAMC_TRY(attempt_take(t, finals[k].model, finals[k].choice, std::move(encoded[k]), trial));
      return Status();
    };
    for (int t : modes) {
      Trial trial;
      if (t <= 1) {
        const size_t j = static_cast<size_t>(
            std::find(residual_modes.begin(), residual_modes.end(), t) - residual_modes.begin());
        // The main model first: it wins ties.
        ResidualSearch* found[2] = {j < main_searches.size() ? &main_searches[j] : nullptr,
                                    j < side_searches.size() ? &side_searches[j] : nullptr};
        ResidualSearch* won = nullptr;
        for (ResidualSearch* rs : found)
          if (rs && rs->best().ok() && (!won || rs->best()->bytes < won->best()->bytes)) won = rs;
        if (!won) {
          if (modes.size() == 1 && found[0]) return found[0]->best().status();
          continue;
        }
        hints[static_cast<size_t>(t)] = won->hint();
        if (!best.ok() || won->best()->bytes < best->bytes) {
          best_clusters = won == found[0] ? models[0].enc->clusters() : 1;
          best_coarse = won->best_coarse() || (won == found[0] && models[0].coarse);
          best_many = false;
          best = won->take_best();
        }
        continue;
      }
      if (t >= 3 && ld_model != SIZE_MAX) {
        FAMC_TRY(attempt(t, ld_model, ld_choice, trial));
        continue;
      }
      // The models (in mode 2 with either fit) at the middle configuration first, then the
      // configurations with the best of them, then in mode 2 the finer refit (every
      // combination would cost their product in encodes).
      const std::vector<double> fits = stage_one_fits(t);
      // The trials compare without the fixed-mode passes, their frame buffers only sized; the
      // winner is coded with them at the end (never larger). Each stage's trials are
      // independent: they run side by side, their results taken in order.
      std::vector<Candidate> stage;
      for (size_t m = 0; m < models.size(); ++m)
        for (double fit : fits) {
          if (models[m].coarse && m > 0) continue;
          LDChoice c = middle;
          c.affine_step_fraction = fit;
          stage.push_back({m, c});
        }
      if (stage.size() == 1 && !first_choice) {
        // Nothing to compare: straight to the coding.
        FAMC_TRY(attempt(t, stage[0].model, stage[0].choice, trial));
      } else {
        // A short animation: each model's configuration searched on its own and coded in
        // full (its quick trials size the frames without the fixed-mode passes, and the
        // models' bytes are close: the one whose trials win is not always the smaller stream).
        std::vector<std::vector<Candidate>> groups;
        if (t == 2 && short_animation) {
          for (const Candidate& c : stage) {
            if (groups.empty() || groups.back().front().model != c.model) groups.emplace_back();
            groups.back().push_back(c);
          }
        } else {
          groups.push_back(stage);
        }
        Trial mode_best;
        for (const std::vector<Candidate>& group : groups) {
          Trial found;
          FAMC_TRY(search_ld(t, group, found));
          if (found.model != SIZE_MAX && found.bytes < mode_best.bytes) mode_best = found;
        }
        trial = mode_best;
        if (trial.model == SIZE_MAX) continue;
        // A short animation: the winner's model and B frames also tried with 3 layers whose
        // patches are chosen for the motion and transmitted (ld_chosen_patches), coded in
        // full only when its quick trial beats the one the search found, kept if smaller
        // (famc bench rd's dog: 30,306 -> 29,867 bytes; dance, handstand and eagle keep
        // theirs: the layer ids and modes cost more than the frames gain).
        if (t == 2 && short_animation && o.ld_layers == 0 && !o.ld_auto) {
          LDChoice chosen = trial.choice;
          chosen.layers = 3;
          chosen.chosen_patches = true;
          StatusOr<size_t> quick = quick_trial(t, *models[trial.model].enc, chosen, 0);
          if (quick.ok() && *quick < trial.quick) FAMC_TRY(attempt(t, trial.model, chosen, trial));
        }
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
    if (best->sized_only)
      return Status(StatusCode::kInvalidArgument,
                    "encoder: a segment sized for comparison only was chosen");
    FAMC_TRY(recode_bands(*best, state));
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
  if (o.target_bpvf <= 0) {
    if (o.segment_size > 0) return encode_pass(a, o, 0);
    // Left to the encoder: 64 keys, and an animation of 65 to 128 keys also in one segment,
    // kept if smaller (a longer transform, or LD group of frames, gathers more of a smooth
    // motion; articulated motion often does better in two).
    EncodeOptions p = o;
    p.segment_size = kDefaultSegmentSize;
    const size_t F = a.frames;
    if (F <= kDefaultSegmentSize || F > 2 * kDefaultSegmentSize) return encode_pass(a, p, 0);
    p.progress = nullptr;
    FAMC_ASSIGN_OR_RETURN(EncodeResult two, encode_pass(a, p, 0));
    p.segment_size = static_cast<int>(F);
    p.progress = o.progress;
    FAMC_ASSIGN_OR_RETURN(EncodeResult one, encode_pass(a, p, 0));
    return one.stream.size() < two.stream.size() ? std::move(one) : std::move(two);
  }

  // Rate target: the largest level spacing (relative to the diagonal) whose stream fits.
  const double budget = o.target_bpvf * double(a.vertices()) * double(a.frames) / 8.0;
  EncodeOptions fixed = o;
  fixed.max_error = 0;
  fixed.progress = nullptr;
  if (fixed.segment_size <= 0) fixed.segment_size = kDefaultSegmentSize;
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
