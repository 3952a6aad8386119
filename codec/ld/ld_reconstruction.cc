#include "codec/ld/ld_reconstruction.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "codec/coverage/coverage.h"
#include "codec/decoder/parallel.h"
#include "codec/ld/local_frame.h"
#include "codec/validate/rules.h"

namespace famc {

namespace {

enum class Predictor { kDelta = 0, kLinear = 1, kNonLinear = 2 };

using ld::add;
using ld::dot;
using ld::scale;
using ld::sub;
using Basis = ld::LocalBasis;
using ld::local_basis;

// The ways the non-linear predictor can go, for coverage.
enum NonLinearPath : unsigned {
  kLDRotated = 1,         // through both local frames
  kLDFewNeighbours = 2,   // fewer than 3 'from' vertices: the linear offset
  kLDDegenerateFrame = 4  // a canonical (degenerate) local frame: the linear offset
};

// A vertex's terms in a reference frame, as the predictions of later frames use them: the
// mean of its 'from' vertices there, and its offset from that mean in that frame's local
// basis (kLocalTerm), or the offset itself where that basis is canonical (kOffsetTerm).
struct ReferenceTerms {
  Vec3d mean, local;
};
enum TermState : uint8_t { kNoTerms, kMeanTerm, kLocalTerm, kOffsetTerm };

// One frame's terms of every vertex, kept while later frames predict from it, filled by its
// own decoding or when first needed: a B frame's two references and the frames after it that
// predict from the same reference then cost one local basis per vertex, not one per use.
struct FrameTerms {
  ReferenceTerms* terms;
  uint8_t* state;  // TermState per vertex
};

// kNote: the ways the non-linear predictor goes are noted in `paths` (coverage); without it
// the predictor is as it was before coverage existed, instruction for instruction. `t0` and
// `t1`: the terms kept of the reference frames (null: computed here).
template <bool kNote>
class Predictors {
 public:
  // `at`: where the vertex's terms are kept (its place in the decoding order, so that the
  // frames' terms are read and written in sequence).
  Predictors(const LDSignal& rec, const std::vector<int32_t>& from, int32_t to, unsigned* paths,
             FrameTerms* t0 = nullptr, FrameTerms* t1 = nullptr, size_t at = 0)
      : rec_(rec), from_(from), to_(to), paths_(paths), t0_(t0), t1_(t1), at_(at) {}

  // Mean of the 'from' vertices at frame f (0 when there are none).
  Vec3d mean(int f) const {
    Vec3d m{0, 0, 0};
    if (from_.empty()) return m;
    for (int32_t u : from_) m = add(m, rec_.at(f, static_cast<size_t>(u)));
    const double n = static_cast<double>(from_.size());
    return {m[0] / n, m[1] / n, m[2] / n};
  }
  Vec3d value(int f) const { return rec_.at(f, static_cast<size_t>(to_)); }

  Vec3d predict(Predictor p, int type, int f, int r0, int r1) {
    switch (p) {
      case Predictor::kDelta:
        if (type == 0) return {0, 0, 0};
        if (type == 1) return value(r0);
        return scale(add(value(r0), value(r1)), 0.5);
      case Predictor::kLinear: {
        const Vec3d m = keep_mean(mean(f));
        if (type == 0) return m;
        // The order of the operations decides the ties of the lossless rounding; these are
        // the reference's, left to right: m + x0 - m0, and m + (x0 - m0 + x1 - m1) * 0.5.
        if (type == 1) return sub(add(m, value(r0)), ref_mean(r0, t0_));
        return add(
            m,
            scale(sub(add(sub(value(r0), ref_mean(r0, t0_)), value(r1)), ref_mean(r1, t1_)), 0.5));
      }
      case Predictor::kNonLinear: {
        const Vec3d mf = keep_mean(mean(f));
        if (type == 0) return mf;
        // This frame's basis serves both references of a B frame.
        if (from_.size() >= 3) {
          bf_ = local_basis(mf, rec_.at(f, static_cast<size_t>(from_[0])),
                            rec_.at(f, static_cast<size_t>(from_[1])));
          has_basis_ = true;
        }
        if (type == 1) return rotated(mf, bf_, r0, t0_);
        return scale(add(rotated(mf, bf_, r0, t0_), rotated(mf, bf_, r1, t1_)), 0.5);
      }
    }
    return {0, 0, 0};
  }

  // After `to` is reconstructed as x in this frame: the terms its prediction computed, for the
  // frames that predict from this one. Only where the 'from' vertices had their final values.
  // (x by value: in registers, not read back from the store just made to it.)
  void keep(const Vec3d x, FrameTerms& own) const {
    if (!has_mean_) return;
    ReferenceTerms& e = own.terms[at_];
    e.mean = mean_;
    uint8_t state = kMeanTerm;
    if (has_basis_) state = to_local(sub(x, mean_), bf_, e.local) ? kLocalTerm : kOffsetTerm;
    own.state[at_] = state;
  }

 private:
  Vec3d keep_mean(const Vec3d& m) {
    mean_ = m;
    has_mean_ = true;
    return m;
  }
  // The mean in reference frame r, from its terms where they are kept.
  Vec3d ref_mean(int r, FrameTerms* t) const {
    if (!t) return mean(r);
    ReferenceTerms& e = t->terms[at_];
    uint8_t& state = t->state[at_];
    if (state == kNoTerms) {
      e.mean = mean(r);
      state = kMeanTerm;
    }
    return e.mean;
  }
  // The offset in basis b (true), or as it is where b is canonical (false).
  static bool to_local(const Vec3d& offset, const Basis& b, Vec3d& out) {
    if (b.canonical) {
      out = offset;
      return false;
    }
    out = {dot(offset, b.x), dot(offset, b.y), dot(offset, b.z)};
    return true;
  }
  // The offset from mean mr in reference frame r, through r's local basis (see to_local).
  bool local_offset(int r, const Vec3d& mr, Vec3d& out) const {
    const size_t u0 = static_cast<size_t>(from_[0]), u1 = static_cast<size_t>(from_[1]);
    return to_local(sub(value(r), mr), local_basis(mr, rec_.at(r, u0), rec_.at(r, u1)), out);
  }

  // P prediction in the local frame: the reference frame's offset from its neighbourhood
  // mean, expressed in the reference's local basis, mapped back with this frame's basis.
  Vec3d rotated(const Vec3d& mf, const Basis& bf, int r, FrameTerms* t) const {
    if (from_.size() < 3 || bf.canonical) {
      note(from_.size() < 3 ? kLDFewNeighbours : kLDDegenerateFrame);
      return add(mf, sub(value(r), ref_mean(r, t)));
    }
    Vec3d local;
    bool rotate;
    if (t) {
      ReferenceTerms& e = t->terms[at_];
      uint8_t& state = t->state[at_];
      if (state == kNoTerms) e.mean = mean(r);
      if (state < kLocalTerm) state = local_offset(r, e.mean, e.local) ? kLocalTerm : kOffsetTerm;
      local = e.local;
      rotate = state == kLocalTerm;
    } else {
      rotate = local_offset(r, mean(r), local);
    }
    if (!rotate) {
      note(kLDDegenerateFrame);
      return add(mf, local);
    }
    note(kLDRotated);
    return add(mf, add(add(scale(bf.x, local[0]), scale(bf.y, local[1])), scale(bf.z, local[2])));
  }

  void note(unsigned path) const {
    if constexpr (kNote) *paths_ |= path;
  }

  const LDSignal& rec_;
  const std::vector<int32_t>& from_;
  int32_t to_;
  unsigned* paths_;
  FrameTerms *t0_, *t1_;
  size_t at_;
  Vec3d mean_{};  // this frame's, as predict computed them
  Basis bf_;
  bool has_mean_ = false, has_basis_ = false;
};

int mode_of(const syntax::LDFrame& f, LDAttribute a) {
  switch (a) {
    case LDAttribute::kCoord: return f.coordPredMode;
    case LDAttribute::kNormal: return f.normalPredMode;
    case LDAttribute::kColor: return f.colorPredMode;
  }
  return 0;
}

const std::vector<LDAttributeResiduals>& residuals_of(const LDFrameContent& c, LDAttribute a) {
  switch (a) {
    case LDAttribute::kCoord: return c.coord;
    case LDAttribute::kNormal: return c.normal;
    case LDAttribute::kColor: return c.color;
  }
  return c.coord;
}

using coverage::DecodingPoint;

// The frame structure and the attribute's mode (once per frame and attribute).
void cover_frame(const syntax::LDSegment& ld, size_t j, LDAttribute a, int mode, bool lossless) {
  const syntax::LDFrame& fr = ld.frame[j];
  if (fr.frameType == 0 && j > 0) FAMC_COVER(kLdIntraLater);
  if (fr.frameNumberOffsetDis < 0) FAMC_COVER(kLdDisplayBack);
  const int refs = fr.frameType;  // 0, 1 or 2 references
  const int offsets[2] = {fr.refFrameNumberOffsetDec0, fr.refFrameNumberOffsetDec1};
  for (int r = 0; r < refs; ++r) {
    if (offsets[r] == 1)
      FAMC_COVER(kLdPrevious);
    else
      FAMC_COVER(kLdDistant);
    if (fr.frameType == 2 && ld.frame[j - static_cast<size_t>(offsets[r])].frameType == 2)
      FAMC_COVER(kLdBFromB);
  }
  if (fr.frameType == 2 && offsets[0] == offsets[1]) FAMC_COVER(kLdBSameRefs);
  if (mode < 3) return;
  static constexpr DecodingPoint kModes[3][2][2] = {
      {{DecodingPoint::kLdCoordMode3Float, DecodingPoint::kLdCoordMode3Int},
       {DecodingPoint::kLdCoordMode4Float, DecodingPoint::kLdCoordMode4Int}},
      {{DecodingPoint::kLdNormalMode3Float, DecodingPoint::kLdNormalMode3Int},
       {DecodingPoint::kLdNormalMode4Float, DecodingPoint::kLdNormalMode4Int}},
      {{DecodingPoint::kLdColorMode3Float, DecodingPoint::kLdColorMode3Int},
       {DecodingPoint::kLdColorMode4Float, DecodingPoint::kLdColorMode4Int}}};
  coverage::cover(kModes[static_cast<int>(a)][mode - 3][lossless]);
}

// The predictor one vertex was decoded with, and how the non-linear one went.
void cover_vertex(int predictor, int type, bool lossless, unsigned paths, bool no_neighbour,
                  bool per_vertex, bool linear_bit) {
  static constexpr DecodingPoint kApplied[2][3][3] = {
      {{DecodingPoint::kLdFloatDeltaI, DecodingPoint::kLdFloatDeltaP,
        DecodingPoint::kLdFloatDeltaB},
       {DecodingPoint::kLdFloatLinearI, DecodingPoint::kLdFloatLinearP,
        DecodingPoint::kLdFloatLinearB},
       {DecodingPoint::kLdFloatNonLinearI, DecodingPoint::kLdFloatNonLinearP,
        DecodingPoint::kLdFloatNonLinearB}},
      {{DecodingPoint::kLdIntDeltaI, DecodingPoint::kLdIntDeltaP, DecodingPoint::kLdIntDeltaB},
       {DecodingPoint::kLdIntLinearI, DecodingPoint::kLdIntLinearP, DecodingPoint::kLdIntLinearB},
       {DecodingPoint::kLdIntNonLinearI, DecodingPoint::kLdIntNonLinearP,
        DecodingPoint::kLdIntNonLinearB}}};
  coverage::cover(kApplied[lossless][predictor][type]);
  static constexpr DecodingPoint kPaths[2][3] = {
      {DecodingPoint::kLdFloatRotated, DecodingPoint::kLdFloatFewNeighbours,
       DecodingPoint::kLdFloatDegenerate},
      {DecodingPoint::kLdIntRotated, DecodingPoint::kLdIntFewNeighbours,
       DecodingPoint::kLdIntDegenerate}};
  for (int b = 0; b < 3; ++b)
    if (paths & (1u << b)) coverage::cover(kPaths[lossless][b]);
  if (no_neighbour && predictor != 0) FAMC_COVER(kLdNoNeighbour);
  if (per_vertex) {
    if (linear_bit)
      FAMC_COVER(kLdBitLinear);
    else
      FAMC_COVER(kLdBitOther);
  }
}

// Per layer: whether its vertices can be decoded in any order, on several threads: each
// appears once, and none is predicted from another vertex of the same layer (the base layer's
// usually are, from those before them).
std::vector<bool> independent_layers(const LayeredDecomposition& d, size_t vertices) {
  std::vector<bool> out(d.layers.size(), false);
  std::vector<int32_t> layer_of(vertices, -1);  // as this decomposition's lists give it
  for (size_t l = 0; l < d.layers.size(); ++l) {
    bool ok = true;
    for (int32_t v : d.layers[l].vertices) {
      ok = ok && layer_of[static_cast<size_t>(v)] < 0;
      layer_of[static_cast<size_t>(v)] = static_cast<int32_t>(l);
    }
    out[l] = ok;
  }
  for (size_t l = 0; l < d.layers.size(); ++l)
    for (size_t i = 0; i < d.layers[l].from.size() && out[l]; ++i)
      for (int32_t u : d.layers[l].from[i])
        if (u < 0 || static_cast<size_t>(u) >= vertices ||
            layer_of[static_cast<size_t>(u)] == static_cast<int32_t>(l))
          out[l] = false;
  return out;
}

// Whether decoding the first `layers` layers in order gives each vertex its final value once,
// after its 'from' vertices have theirs (or after none, for those no coded layer holds): then
// the terms a frame's predictions compute are those later frames would compute again.
bool in_causal_order(const LayeredDecomposition& d, size_t layers, size_t vertices) {
  constexpr size_t kNone = ~size_t{0};
  std::vector<size_t> position(vertices, kNone);
  size_t next = 0;
  for (size_t l = 0; l < layers && l < d.layers.size(); ++l)
    for (int32_t v : d.layers[l].vertices) {
      if (position[static_cast<size_t>(v)] != kNone) return false;
      position[static_cast<size_t>(v)] = next++;
    }
  for (size_t l = 0; l < layers && l < d.layers.size(); ++l) {
    const LDLayer& layer = d.layers[l];
    for (size_t i = 0; i < layer.vertices.size() && i < layer.from.size(); ++i) {
      const size_t at = position[static_cast<size_t>(layer.vertices[i])];
      for (int32_t u : layer.from[i]) {
        if (u < 0 || static_cast<size_t>(u) >= vertices) return false;
        const size_t pu = position[static_cast<size_t>(u)];
        if (pu != kNone && pu >= at) return false;
      }
    }
  }
  return true;
}

// Vertices of a layer below which one thread decodes them all (a thread costs tens of us).
constexpr size_t kParallelVertices = 1024;

}  // namespace

Vec3d ld_predict(const LDSignal& rec, const std::vector<int32_t>& from, int32_t to, int predictor,
                 int type, int f, int r0, int r1) {
  return Predictors<false>(rec, from, to, nullptr)
      .predict(static_cast<Predictor>(predictor), type, f, r0, r1);
}

int ld_vertex_predictor(int mode, bool linear_bit) {
  if (mode <= 2) return mode;
  if (linear_bit) return 1;
  return mode == 3 ? 2 : 0;
}

double ld_round(double x) {
  return std::floor(x + 0.5);
}

Vec3d ld_reconstruct(const Vec3d& pred, const int32_t q[3], double step, bool lossless) {
  Vec3d x;
  for (size_t c = 0; c < 3; ++c) x[c] = lossless ? ld_round(pred[c]) + q[c] : pred[c] + q[c] * step;
  return x;
}

StatusOr<std::vector<int>> ld_display_order(const syntax::LDSegment& ld, int* bad_frame) {
  const int frames = static_cast<int>(ld.frame.size());
  std::vector<int> display(ld.frame.size());
  std::vector<bool> used(ld.frame.size(), false);
  int previous = 0;
  for (int j = 0; j < frames; ++j) {
    const int d = previous + ld.frame[static_cast<size_t>(j)].frameNumberOffsetDis;
    if (d < 0 || d >= frames || used[static_cast<size_t>(d)]) {
      if (bad_frame) *bad_frame = j;
      return rule_error(rule::kLdDisplayIndex, "LD.frame[" + std::to_string(j) +
                                                   "].frameNumberOffsetDis: display index " +
                                                   std::to_string(d) + " is outside [0, " +
                                                   std::to_string(frames) + ") or already decoded");
    }
    used[static_cast<size_t>(d)] = true;
    display[static_cast<size_t>(j)] = d;
    previous = d;
  }
  return display;
}

std::vector<int> ld_temporal_levels(const syntax::LDSegment& ld) {
  std::vector<int> level(ld.frame.size(), 0);
  for (size_t j = 0; j < ld.frame.size(); ++j) {
    const syntax::LDFrame& f = ld.frame[j];
    if (f.frameType != 2) continue;
    const size_t a = j - std::min<size_t>(j, f.refFrameNumberOffsetDec0);
    const size_t b = j - std::min<size_t>(j, f.refFrameNumberOffsetDec1);
    level[j] = 1 + std::max(level[a], level[b]);
  }
  return level;
}

StatusOr<LDSignal> reconstruct_ld_attribute(const syntax::LDSegment& ld,
                                            const std::vector<LDFrameContent>& contents,
                                            const LayeredDecomposition& decomposition,
                                            size_t vertices, LDAttribute attribute, double step,
                                            bool lossless, int temporal_layers, int threads,
                                            const LDFrameFeed* feed) {
  FAMC_ASSIGN_OR_RETURN(std::vector<int> display, ld_display_order(ld));
  if (contents.size() != ld.frame.size())
    return Status(StatusCode::kInvalidArgument, "one parsed buffer per LD frame is needed");
  LDSignal rec;
  rec.frames = static_cast<int>(ld.frame.size());
  rec.vertices = vertices;
  rec.values.assign(static_cast<size_t>(rec.frames) * vertices, Vec3d{0, 0, 0});
  for (const LDLayer& layer : decomposition.layers)
    for (int32_t v : layer.vertices)
      if (v < 0 || static_cast<size_t>(v) >= vertices)
        return Status(StatusCode::kInvalidArgument, "the decomposition names vertex " +
                                                        std::to_string(v) + " of " +
                                                        std::to_string(vertices));

  const std::vector<int> level = ld_temporal_levels(ld);
  const std::vector<bool> independent =
      threads > 1 ? independent_layers(decomposition, vertices) : std::vector<bool>();
  auto decoded = [&](size_t j) { return temporal_layers < 0 || level[j] < temporal_layers; };
  // The references of every decoded frame (coding order), and the last frame that uses each.
  const size_t J = ld.frame.size();
  std::vector<size_t> ref0(J, 0), ref1(J, 0), last_use(J, 0);
  for (size_t j = 0; j < J; ++j) {
    const syntax::LDFrame& fr = ld.frame[j];
    if (!decoded(j)) continue;
    if (fr.frameType >= 1) ref0[j] = j - fr.refFrameNumberOffsetDec0;
    if (fr.frameType == 2) ref1[j] = j - fr.refFrameNumberOffsetDec1;
    if (fr.frameType >= 1) last_use[ref0[j]] = j;
    if (fr.frameType == 2) last_use[ref1[j]] = j;
  }
  // The terms kept of the frames later ones predict from: a few at a time, in slots of one
  // block (a few large pages to fault in, not many small ones), reused.
  std::vector<size_t> free_slots;
  size_t slots = 0;
  for (size_t j = 0, live = 0; j < J; ++j) {
    if (!decoded(j)) continue;
    live += last_use[j] > j;
    slots = std::max(slots, live);
    const syntax::LDFrame& fr = ld.frame[j];
    live -= fr.frameType >= 1 && last_use[ref0[j]] == j && ref0[j] < j;
    live -= fr.frameType == 2 && last_use[ref1[j]] == j && ref1[j] != ref0[j];
  }
  // A vertex's terms at its place in the decoding order (layer by layer).
  std::vector<size_t> layer_start(decomposition.layers.size() + 1, 0);
  for (size_t l = 0; l < decomposition.layers.size(); ++l)
    layer_start[l + 1] = layer_start[l] + decomposition.layers[l].vertices.size();
  const size_t places = layer_start.back();
  std::vector<ReferenceTerms> term_block(slots * places);
  std::vector<uint8_t> state_block(slots * places);
  for (size_t s = slots; s-- > 0;) free_slots.push_back(s);
  std::vector<FrameTerms> term_views(J, FrameTerms{nullptr, nullptr});
  std::vector<size_t> slot_of(J, 0);
  size_t causal_layers = ~size_t{0};
  bool causal = false;
  for (size_t j = 0; j < J; ++j) {
    if (feed) FAMC_TRY(feed->ready(j));
    const syntax::LDFrame& fr = ld.frame[j];
    const int f = display[j];
    if (!decoded(j)) {
      if (feed) feed->done(j);
      continue;
    }
    const int type = fr.frameType;
    const int r0 = type >= 1 ? display[ref0[j]] : 0;
    const int r1 = type == 2 ? display[ref1[j]] : 0;
    FrameTerms* t0 = type >= 1 && term_views[ref0[j]].terms ? &term_views[ref0[j]] : nullptr;
    FrameTerms* t1 = type == 2 && term_views[ref1[j]].terms ? &term_views[ref1[j]] : nullptr;
    const int mode = mode_of(fr, attribute);
    const auto& layers = residuals_of(contents[j], attribute);
    FrameTerms* own = nullptr;
    if (last_use[j] > j && !free_slots.empty()) {
      const size_t slot = free_slots.back();
      free_slots.pop_back();
      slot_of[j] = slot;
      term_views[j] = {&term_block[slot * places], &state_block[slot * places]};
      std::fill_n(term_views[j].state, places, uint8_t{kNoTerms});
      if (causal_layers != layers.size()) {
        causal_layers = layers.size();
        causal = in_causal_order(decomposition, causal_layers, vertices);
      }
      if (causal) own = &term_views[j];
    }
    const bool covering = coverage::enabled();
    if (covering) cover_frame(ld, j, attribute, mode, lossless);
    for (size_t l = 0; l < layers.size() && l < decomposition.layers.size(); ++l) {
      const LDLayer& layer = decomposition.layers[l];
      const LDAttributeResiduals& res = layers[l];
      // Not checks a stream can fail: the buffers were parsed with these layer sizes and
      // with predictor bits where the mode has them.
      if (res.r.size() != 3 * layer.vertices.size())
        return Status(StatusCode::kInvalidStream,
                      "LD frame " + std::to_string(j) + ", layer " + std::to_string(l) + ": " +
                          std::to_string(res.r.size() / 3) + " residuals for " +
                          std::to_string(layer.vertices.size()) + " vertices");
      const bool per_vertex = mode == 3 || mode == 4;
      if (per_vertex && res.pred_bits.size() != layer.vertices.size())
        return Status(StatusCode::kInvalidStream, "LD frame " + std::to_string(j) +
                                                      ": predictor bits missing for mode " +
                                                      std::to_string(mode));
      // Recording coverage takes a loop of its own, so that the decoding loop stays as fast.
      for (size_t i = 0; i < layer.vertices.size() && covering; ++i) {
        const int p = ld_vertex_predictor(mode, per_vertex && res.pred_bits[i]);
        const int32_t to = layer.vertices[i];
        unsigned paths = 0;
        Predictors<true> predictors(rec, layer.from[i], to, &paths, t0, t1, layer_start[l] + i);
        const Vec3d pred = predictors.predict(static_cast<Predictor>(p), type, f, r0, r1);
        cover_vertex(p, type, lossless, paths, layer.from[i].empty(), per_vertex,
                     per_vertex && res.pred_bits[i]);
        const Vec3d x = ld_reconstruct(pred, &res.r[3 * i], step, lossless);
        rec.at(f, static_cast<size_t>(to)) = x;
        if (own) predictors.keep(x, *own);
      }
      if (covering) continue;
      auto decode = [&](size_t begin, size_t end) {
        for (size_t i = begin; i < end; ++i) {
          const int p = ld_vertex_predictor(mode, per_vertex && res.pred_bits[i]);
          const int32_t to = layer.vertices[i];
          Predictors<false> predictors(rec, layer.from[i], to, nullptr, t0, t1, layer_start[l] + i);
          const Vec3d pred = predictors.predict(static_cast<Predictor>(p), type, f, r0, r1);
          const Vec3d x = ld_reconstruct(pred, &res.r[3 * i], step, lossless);
          rec.at(f, static_cast<size_t>(to)) = x;
          if (own) predictors.keep(x, *own);
        }
      };
      // Each vertex's value (and terms) the same whichever thread computes it.
      if (!independent.empty() && independent[l] && layer.vertices.size() >= kParallelVertices)
        decoder::parallel_for(layer.vertices.size(), threads, kParallelVertices / 2, decode);
      else
        decode(0, layer.vertices.size());
    }
    // The terms no later frame needs go back for reuse.
    for (size_t r : {ref0[j], ref1[j]})
      if (type >= 1 && term_views[r].terms && last_use[r] == j) {
        free_slots.push_back(slot_of[r]);
        term_views[r] = {nullptr, nullptr};
      }
    if (feed) feed->done(j);
  }
  return rec;
}

}  // namespace famc
