#include "codec/ld/ld_reconstruction.h"

#include <algorithm>
#include <cmath>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <string>

#include "codec/coverage/coverage.h"
#include "codec/decoder/parallel.h"
#include "codec/ld/ld_nonlinear_batch.h"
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

using ld::kLocalTerm;
using ld::kMeanTerm;
using ld::kNoTerms;
using ld::kOffsetTerm;
using ld::ReferenceTerms;

// One frame's terms of every vertex, kept while later frames predict from it, filled by its
// own decoding or when first needed: a B frame's two references and the frames after it that
// predict from the same reference then cost one local basis per vertex, not one per use.
// `shared`: frames decoded side by side read these terms; then none of them fills in what
// is missing (it computes it for itself), and they stay as the frame's own decoding left them.
struct FrameTerms {
  ReferenceTerms* terms = nullptr;
  uint8_t* state = nullptr;  // TermState per vertex
  bool shared = false;
};

// A vertex's 'from' vertices, viewed where they are kept: the reconstruction reads them from
// one array per layer (FlatFrom), in decoding order, where each vertex's own heap list would
// be a cache miss a vertex and frame.
struct FromList {
  const int32_t* p;
  size_t n;
  const int32_t* begin() const { return p; }
  const int32_t* end() const { return p + n; }
  size_t size() const { return n; }
  bool empty() const { return n == 0; }
  int32_t operator[](size_t i) const { return p[i]; }
};

// A layer's 'from' lists end to end: vertex i's are at [begin[i], begin[i + 1]).
struct FlatFrom {
  std::vector<uint32_t> begin;
  std::vector<int32_t> from;
  explicit FlatFrom(const LDLayer& layer) : begin(layer.vertices.size() + 1, 0) {
    size_t n = 0;
    for (const std::vector<int32_t>& f : layer.from) n += f.size();
    from.reserve(n);
    for (size_t i = 0; i < layer.vertices.size(); ++i) {
      if (i < layer.from.size())
        from.insert(from.end(), layer.from[i].begin(), layer.from[i].end());
      begin[i + 1] = static_cast<uint32_t>(from.size());
    }
  }
  FromList operator[](size_t i) const { return {from.data() + begin[i], begin[i + 1] - begin[i]}; }
};

// A layer's vertices grouped for the vector kernel (ld_nonlinear_batch.h), in levels: a vertex
// predicted from others of its layer comes a level after theirs (the rest keep their order),
// and each level is cut into batches of up to kBatchLanes vertices. Empty where the layer
// cannot be taken out of order: a vertex twice, or predicted from one of its layer decoded
// after it (or from a vertex out of range).
struct LayerBatches {
  std::vector<ld::VertexBatch> batches;
  std::vector<int32_t> from;      // the batches' 'from' lists, slot-major
  std::vector<size_t> level_end;  // level k's batches end at batches[level_end[k]]
};

// `position`: scratch of one entry per vertex, all -1 (and left so).
LayerBatches batch_layer(const LDLayer& layer, const FlatFrom& from, size_t first_place,
                         std::vector<int32_t>& position) {
  const size_t n = layer.vertices.size();
  const size_t vertices = position.size();
  bool ok = true;
  for (size_t i = 0; i < n && ok; ++i) {
    int32_t& p = position[static_cast<size_t>(layer.vertices[i])];
    ok = p < 0;
    p = static_cast<int32_t>(i);
  }
  std::vector<uint32_t> level(n, 0);
  uint32_t levels = n > 0 ? 1 : 0;
  for (size_t i = 0; i < n && ok; ++i) {
    for (int32_t u : from[i]) {
      ok = u >= 0 && static_cast<size_t>(u) < vertices;
      if (!ok) break;
      const int32_t p = position[static_cast<size_t>(u)];
      if (p < 0) continue;
      ok = static_cast<size_t>(p) < i;
      if (!ok) break;
      level[i] = std::max(level[i], level[static_cast<size_t>(p)] + 1);
    }
    levels = std::max(levels, level[i] + 1);
  }
  for (int32_t v : layer.vertices) position[static_cast<size_t>(v)] = -1;
  if (!ok) return {};
  // The vertices by level, each level in layer order.
  std::vector<size_t> start(levels + 1, 0), order(n);
  for (size_t i = 0; i < n; ++i) ++start[level[i] + 1];
  for (uint32_t k = 0; k < levels; ++k) start[k + 1] += start[k];
  std::vector<size_t> next(start.begin(), start.end() - 1);
  for (size_t i = 0; i < n; ++i) order[next[level[i]]++] = i;
  LayerBatches out;
  out.batches.reserve((n + ld::kBatchLanes - 1) / ld::kBatchLanes + levels);
  for (uint32_t k = 0; k < levels; ++k) {
    for (size_t s = start[k]; s < start[k + 1]; s += ld::kBatchLanes) {
      ld::VertexBatch b;
      b.lanes = static_cast<int32_t>(std::min<size_t>(ld::kBatchLanes, start[k + 1] - s));
      for (int lane = 0; lane < ld::kBatchLanes; ++lane) {
        // Lanes past the last repeat the first vertex (never read or written: masked).
        const size_t i = order[s + static_cast<size_t>(lane < b.lanes ? lane : 0)];
        b.to[lane] = layer.vertices[i];
        b.index[lane] = static_cast<int32_t>(i);
        b.at[lane] = static_cast<int32_t>(first_place + i);
        b.count[lane] = lane < b.lanes ? static_cast<int32_t>(from[i].size()) : 0;
        b.slots = std::max(b.slots, b.count[lane]);
      }
      b.from_at = static_cast<uint32_t>(out.from.size());
      for (int32_t j = 0; j < b.slots; ++j)
        for (int lane = 0; lane < ld::kBatchLanes; ++lane)
          out.from.push_back(j < b.count[lane] ? from[static_cast<size_t>(b.index[lane])][j]
                                               : b.to[0]);
      out.batches.push_back(b);
    }
    out.level_end.push_back(out.batches.size());
  }
  return out;
}

// kNote: the ways the non-linear predictor goes are noted in `paths` (coverage); without it
// the predictor is as it was before coverage existed, instruction for instruction. `t0` and
// `t1`: the terms kept of the reference frames (null: computed here).
template <bool kNote>
class Predictors {
 public:
  // `at`: where the vertex's terms are kept (its place in the decoding order, so that the
  // frames' terms are read and written in sequence).
  // `frames[f]`: the values of display frame f (those this prediction reads are there).
  Predictors(const Vec3d* const* frames, FromList from, int32_t to, unsigned* paths,
             FrameTerms* t0 = nullptr, FrameTerms* t1 = nullptr, size_t at = 0)
      : frames_(frames), from_(from), to_(to), paths_(paths), t0_(t0), t1_(t1), at_(at) {}

  // Mean of the 'from' vertices at frame f (0 when there are none).
  Vec3d mean(int f) const {
    Vec3d m{0, 0, 0};
    if (from_.empty()) return m;
    for (int32_t u : from_) m = add(m, at(f, u));
    const double n = static_cast<double>(from_.size());
    return {m[0] / n, m[1] / n, m[2] / n};
  }
  Vec3d value(int f) const { return at(f, to_); }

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
          bf_ = local_basis(mf, at(f, from_[0]), at(f, from_[1]));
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

  // In its own frame f, once decoded: the vertex's terms as the frames predicting from f
  // would fill them in, the mean, and with `local` (where it has 3 'from' vertices) the
  // offset in f's local basis. For frames decoded side by side, which only read them.
  void complete(int f, FrameTerms& t, bool local) const {
    ReferenceTerms& e = t.terms[at_];
    uint8_t& state = t.state[at_];
    if (state == kNoTerms) {
      e.mean = mean(f);
      state = kMeanTerm;
    }
    if (local && from_.size() >= 3 && state < kLocalTerm)
      state = local_offset(f, e.mean, e.local) ? kLocalTerm : kOffsetTerm;
  }

 private:
  const Vec3d& at(int f, int32_t v) const { return frames_[f][v]; }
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
      if (t->shared) return mean(r);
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
    return to_local(sub(value(r), mr), local_basis(mr, at(r, from_[0]), at(r, from_[1])), out);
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
    if (t && t->shared && t->state[at_] < kLocalTerm) {
      const ReferenceTerms& e = t->terms[at_];
      rotate = local_offset(r, t->state[at_] == kMeanTerm ? e.mean : mean(r), local);
    } else if (t) {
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

  const Vec3d* const* frames_;
  FromList from_;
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

// Buffers of `size` elements, taken and given back, made when none is free: as many as are
// in use at once, each made once. Not thread-safe: the caller locks.
template <typename T>
class BufferPool {
 public:
  explicit BufferPool(size_t size) : size_(size) {}
  T* take() {
    if (free_.empty()) {
      all_.push_back(std::make_unique<T[]>(size_));
      return all_.back().get();
    }
    T* b = free_.back();
    free_.pop_back();
    return b;
  }
  void give_back(T* b) { free_.push_back(b); }

 private:
  size_t size_;
  std::vector<std::unique_ptr<T[]>> all_;
  std::vector<T*> free_;
};

// Whether decoding the frames side by side pays: the longest chain of references (frames
// that must be decoded one after the other) is at most 3/4 of the frames. A chain of P
// frames is not.
bool frames_overlap(const syntax::LDSegment& ld, const std::vector<size_t>& ref0,
                    const std::vector<size_t>& ref1, const std::function<bool(size_t)>& decoded) {
  const size_t J = ld.frame.size();
  std::vector<size_t> depth(J, 0);
  size_t longest = 0, frames = 0;
  for (size_t j = 0; j < J; ++j) {
    if (!decoded(j)) continue;
    const int type = ld.frame[j].frameType;
    size_t d = 0;
    if (type >= 1) d = depth[ref0[j]];
    if (type == 2) d = std::max(d, depth[ref1[j]]);
    depth[j] = d + 1;
    longest = std::max(longest, depth[j]);
    ++frames;
  }
  return frames >= 2 && 4 * longest <= 3 * frames;
}

// Vertices of a layer below which one thread decodes them all (a thread costs tens of us).
constexpr size_t kParallelVertices = 1024;

}  // namespace

Vec3d ld_predict(const LDSignal& rec, const std::vector<int32_t>& from, int32_t to, int predictor,
                 int type, int f, int r0, int r1) {
  std::vector<const Vec3d*> frames(static_cast<size_t>(rec.frames));
  for (size_t k = 0; k < frames.size(); ++k) frames[k] = &rec.values[k * rec.vertices];
  return Predictors<false>(frames.data(), FromList{from.data(), from.size()}, to, nullptr)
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
                                            const LDFrameFeed* feed, const LDFrameSink* sink) {
  FAMC_ASSIGN_OR_RETURN(std::vector<int> display, ld_display_order(ld));
  if (contents.size() != ld.frame.size())
    return Status(StatusCode::kInvalidArgument, "one parsed buffer per LD frame is needed");
  LDSignal rec;
  rec.frames = static_cast<int>(ld.frame.size());
  rec.vertices = vertices;
  for (const LDLayer& layer : decomposition.layers)
    for (int32_t v : layer.vertices)
      if (v < 0 || static_cast<size_t>(v) >= vertices)
        return Status(StatusCode::kInvalidArgument, "the decomposition names vertex " +
                                                        std::to_string(v) + " of " +
                                                        std::to_string(vertices));

  const std::vector<int> level = ld_temporal_levels(ld);
  auto decoded = [&](size_t j) { return temporal_layers < 0 || level[j] < temporal_layers; };
  // The references of every decoded frame (coding order), and how many decoded frames
  // predict from each (a B frame with one reference twice counts once).
  const size_t J = ld.frame.size();
  // `needs`: the terms those frames' modes may ask of it (1 the means: linear; 2 the local
  // offsets too: non-linear).
  std::vector<size_t> ref0(J, 0), ref1(J, 0);
  std::vector<int> uses(J, 0), needs(J, 0);
  for (size_t j = 0; j < J; ++j) {
    const syntax::LDFrame& fr = ld.frame[j];
    if (!decoded(j)) continue;
    const int mode = mode_of(fr, attribute);
    const int need = mode == 2 || mode == 3 ? 2 : mode == 0 ? 0 : 1;
    if (fr.frameType >= 1) ++uses[ref0[j] = j - fr.refFrameNumberOffsetDec0];
    if (fr.frameType == 2 && (ref1[j] = j - fr.refFrameNumberOffsetDec1) != ref0[j])
      ++uses[ref1[j]];
    if (fr.frameType >= 1) needs[ref0[j]] = std::max(needs[ref0[j]], need);
    if (fr.frameType == 2) needs[ref1[j]] = std::max(needs[ref1[j]], need);
  }
  const bool covering = coverage::enabled();
  // Two ways to use several threads: frames side by side where the references allow it
  // (each frame on one thread), else the vertices of a layer that do not depend on each other.
  const bool side_by_side = threads > 1 && !covering && frames_overlap(ld, ref0, ref1, decoded);
  const std::vector<bool> independent = threads > 1 && !side_by_side
                                            ? independent_layers(decomposition, vertices)
                                            : std::vector<bool>();
  // A vertex's terms at its place in the decoding order (layer by layer).
  std::vector<size_t> layer_start(decomposition.layers.size() + 1, 0);
  for (size_t l = 0; l < decomposition.layers.size(); ++l)
    layer_start[l + 1] = layer_start[l] + decomposition.layers[l].vertices.size();
  const size_t places = layer_start.back();
  std::vector<FlatFrom> flat_from;
  flat_from.reserve(decomposition.layers.size());
  for (const LDLayer& layer : decomposition.layers) flat_from.emplace_back(layer);
  // The vector kernel, for the frames whose every vertex is predicted non-linearly (mode 2);
  // its indices (3 a value, 6 a term) fit in 32 bits.
  bool batching = !covering && ld::nonlinear_batch_enabled() &&
                  vertices <= static_cast<size_t>(INT32_MAX / 3) &&
                  places <= static_cast<size_t>(INT32_MAX / 6);
  if (batching) {
    batching = false;
    for (size_t j = 0; j < J && !batching; ++j)
      batching = decoded(j) && mode_of(ld.frame[j], attribute) == 2;
  }
  std::vector<LayerBatches> batches(batching ? decomposition.layers.size() : 0);
  if (batching) {
    std::vector<int32_t> position(vertices, -1);
    for (size_t l = 0; l < batches.size(); ++l)
      batches[l] = batch_layer(decomposition.layers[l], flat_from[l], layer_start[l], position);
  }

  // What the frames being decoded share, under `mutex`: the buffers (the values of the frames
  // still predicted from, with a sink, and the terms kept of them: as many at once as are in
  // use), which frames are complete, the next frame to take, the first error.
  std::mutex mutex;
  std::condition_variable changed;
  BufferPool<Vec3d> frame_pool(vertices);
  BufferPool<ReferenceTerms> term_pool(places);
  BufferPool<uint8_t> state_pool(places);
  std::vector<Vec3d*> frame_at(J, nullptr);  // display index -> values
  std::vector<FrameTerms> terms(J);          // coding index -> terms kept
  std::vector<int> remaining = uses;
  std::vector<char> complete(J, 0);
  std::vector<int8_t> causal(decomposition.layers.size() + 1, -1);  // by coded layer count
  size_t next = 0, error_at = J;
  Status error;
  if (!sink) {
    rec.values.assign(J * vertices, Vec3d{0, 0, 0});
    for (size_t k = 0; k < J; ++k) frame_at[k] = &rec.values[k * vertices];
  }
  auto take_frame = [&](int f) {
    if (!sink) return;
    Vec3d* values;
    {
      std::lock_guard<std::mutex> lock(mutex);
      values = frame_pool.take();
      frame_at[static_cast<size_t>(f)] = values;
    }
    std::fill_n(values, vertices, Vec3d{0, 0, 0});  // as the whole signal starts
  };
  // Under `mutex`: frame j's values and terms go back once no frame to come predicts from it.
  auto give_back = [&](size_t j) {
    if (sink) frame_pool.give_back(frame_at[static_cast<size_t>(display[j])]);
    if (terms[j].terms) {
      term_pool.give_back(terms[j].terms);
      state_pool.give_back(terms[j].state);
      terms[j] = FrameTerms();
    }
  };

  auto decode_frame = [&](size_t j) -> Status {
    if (feed) FAMC_TRY(feed->ready(j));
    const syntax::LDFrame& fr = ld.frame[j];
    const int f = display[j];
    take_frame(f);
    Vec3d* const out = frame_at[static_cast<size_t>(f)];
    if (!decoded(j)) {
      if (sink) (*sink)(f, out);
      if (feed) feed->done(j);
      return Status();
    }
    const int type = fr.frameType;
    const int r0 = type >= 1 ? display[ref0[j]] : 0;
    const int r1 = type == 2 ? display[ref1[j]] : 0;
    FrameTerms* t0 = type >= 1 && terms[ref0[j]].terms ? &terms[ref0[j]] : nullptr;
    FrameTerms* t1 = type == 2 && terms[ref1[j]].terms ? &terms[ref1[j]] : nullptr;
    const int mode = mode_of(fr, attribute);
    const auto& layers = residuals_of(contents[j], attribute);
    FrameTerms* own = nullptr;
    if (uses[j] > 0) {
      const size_t coded = std::min(layers.size(), decomposition.layers.size());
      FrameTerms kept;
      {
        std::lock_guard<std::mutex> lock(mutex);
        kept = {term_pool.take(), state_pool.take(), side_by_side};
        if (causal[coded] < 0) causal[coded] = in_causal_order(decomposition, coded, vertices);
        terms[j] = kept;
        if (causal[coded]) own = &terms[j];
      }
      std::fill_n(kept.state, places, uint8_t{kNoTerms});
    }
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
        Predictors<true> predictors(frame_at.data(), flat_from[l][i], to, &paths, t0, t1,
                                    layer_start[l] + i);
        const Vec3d pred = predictors.predict(static_cast<Predictor>(p), type, f, r0, r1);
        cover_vertex(p, type, lossless, paths, layer.from[i].empty(), per_vertex,
                     per_vertex && res.pred_bits[i]);
        const Vec3d x = ld_reconstruct(pred, &res.r[3 * i], step, lossless);
        out[to] = x;
        if (own) predictors.keep(x, *own);
      }
      if (covering) continue;
      const bool threaded = !independent.empty() && independent[l];
      auto decode = [&](size_t begin, size_t end) {
        for (size_t i = begin; i < end; ++i) {
          const int p = ld_vertex_predictor(mode, per_vertex && res.pred_bits[i]);
          const int32_t to = layer.vertices[i];
          Predictors<false> predictors(frame_at.data(), flat_from[l][i], to, nullptr, t0, t1,
                                       layer_start[l] + i);
          const Vec3d pred = predictors.predict(static_cast<Predictor>(p), type, f, r0, r1);
          const Vec3d x = ld_reconstruct(pred, &res.r[3 * i], step, lossless);
          out[to] = x;
          if (own) predictors.keep(x, *own);
        }
      };
      if (batching && mode == 2 && !batches[l].batches.empty()) {
        const LayerBatches& lb = batches[l];
        ld::BatchFrame a;
        a.frames = frame_at.data();
        a.f = f;
        a.type = type;
        a.r0 = r0;
        a.r1 = r1;
        if (t0) {
          a.terms0 = t0->terms;
          a.state0 = t0->state;
        }
        if (t1) {
          a.terms1 = t1->terms;
          a.state1 = t1->state;
        }
        if (own) {
          a.own_terms = own->terms;
          a.own_state = own->state;
        }
        a.residuals = res.r.data();
        a.from = lb.from.data();
        a.step = step;
        a.lossless = lossless;
        a.out = out;
        // A batch the kernel declines (a reference's terms not kept) goes one vertex at a time.
        auto run = [&](size_t begin, size_t end) {
          for (size_t k = begin; k < end; ++k) {
            const ld::VertexBatch& b = lb.batches[k];
            const ld::VertexBatch* ahead = k + 2 < end ? &lb.batches[k + 2] : nullptr;
            if (ld::decode_nonlinear_batch(a, b, ahead)) continue;
            for (int32_t lane = 0; lane < b.lanes; ++lane)
              decode(static_cast<size_t>(b.index[lane]), static_cast<size_t>(b.index[lane]) + 1);
          }
        };
        size_t begin = 0;
        for (size_t end : lb.level_end) {
          if (threaded && (end - begin) * ld::kBatchLanes >= kParallelVertices)
            decoder::parallel_for(end - begin, threads, kParallelVertices / (2 * ld::kBatchLanes),
                                  [&](size_t s, size_t e) { run(begin + s, begin + e); });
          else
            run(begin, end);
          begin = end;
        }
        continue;
      }
      // Each vertex's value (and terms) the same whichever thread computes it.
      if (threaded && layer.vertices.size() >= kParallelVertices)
        decoder::parallel_for(layer.vertices.size(), threads, kParallelVertices / 2, decode);
      else
        decode(0, layer.vertices.size());
    }
    // Side by side, the frames predicting from this one only read its terms: all they may
    // need is filled in now (once, where they would each compute what is missing). The
    // vector kernel too reads them only (it declines where one is missing).
    if ((side_by_side || batching) && terms[j].terms && needs[j] > 0)
      for (size_t l = 0; l < decomposition.layers.size(); ++l) {
        const LDLayer& layer = decomposition.layers[l];
        for (size_t i = 0; i < layer.vertices.size(); ++i)
          Predictors<false>(frame_at.data(), flat_from[l][i], layer.vertices[i], nullptr, nullptr,
                            nullptr, layer_start[l] + i)
              .complete(f, terms[j], needs[j] == 2);
      }
    if (sink) (*sink)(f, out);
    if (feed) feed->done(j);
    return Status();
  };

  // Takes the frames in coding order, each once its references are complete, until none is
  // left or one failed (the first failure in coding order is the one returned).
  auto run = [&] {
    for (;;) {
      size_t j;
      {
        std::unique_lock<std::mutex> lock(mutex);
        if (next == J || error_at < J) return;
        j = next++;
        const int type = ld.frame[j].frameType;
        changed.wait(lock, [&] {
          return error_at < J || !decoded(j) ||
                 ((type < 1 || complete[ref0[j]]) && (type != 2 || complete[ref1[j]]));
        });
        if (error_at < J) return;
      }
      Status st = decode_frame(j);
      {
        std::lock_guard<std::mutex> lock(mutex);
        if (!st.ok()) {
          if (j < error_at) {
            error_at = j;
            error = std::move(st);
          }
        } else {
          complete[j] = 1;
          if (uses[j] == 0) give_back(j);
          const int type = ld.frame[j].frameType;
          if (decoded(j) && type >= 1 && --remaining[ref0[j]] == 0) give_back(ref0[j]);
          if (decoded(j) && type == 2 && ref1[j] != ref0[j] && --remaining[ref1[j]] == 0)
            give_back(ref1[j]);
        }
      }
      changed.notify_all();
    }
  };
  if (side_by_side)
    decoder::parallel_for(2, 2, 1, [&](size_t, size_t) { run(); });
  else
    run();
  if (error_at < J) return error;
  return rec;
}

}  // namespace famc
