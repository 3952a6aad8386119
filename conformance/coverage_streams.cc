#include "conformance/coverage_streams.h"

#include <array>
#include <cmath>
#include <cstdlib>
#include <memory>
#include <utility>

#include "codec/decoder/global_motion.h"
#include "codec/decoder/scalable_residuals.h"
#include "codec/decoder/skinning_model.h"
#include "codec/decoder/temporal_dct.h"
#include "codec/demo_stream.h"
#include "codec/entropy/ld_side_info_coder.h"
#include "codec/entropy/normal_predictor_coder.h"
#include "codec/entropy/partition_coder.h"
#include "codec/entropy/residual_coder.h"
#include "codec/entropy/vx3_coder.h"
#include "codec/entropy/weights_coder.h"
#include "codec/famc_stream.h"
#include "codec/ld/layered_decomposition.h"
#include "codec/ld/ld_segment_layers.h"
#include "codec/syntax/visitors.h"
#include "codec/validate/validator.h"

namespace famc::conformance {

namespace {

using syntax::AnimationSegment;
using syntax::CabacBlock;
using syntax::ScalableResiduals;

// A deterministic pseudo-random sequence: the suite is the same on every machine.
class Lcg {
 public:
  explicit Lcg(uint32_t seed) : state_(seed) {}
  uint32_t next() {
    state_ = state_ * 1664525u + 1013904223u;
    return state_ >> 8;
  }
  int32_t small(int range) { return static_cast<int32_t>(next() % (2 * range + 1)) - range; }
  bool one_in(int n) { return n > 0 && next() % static_cast<uint32_t>(n) == 0; }

 private:
  uint32_t state_;
};

CabacBlock block(std::vector<uint8_t> bytes) {
  CabacBlock b;
  b.bytes = std::move(bytes);
  return b;
}

// What a residual block holds.
struct Values {
  int range = 12;                // |value| <= range
  int every = 3;                 // one value in `every` is not zero (1: every value)
  int gol_par = 0, cut_off = 0;  // 0: drawn per block
  bool predict = false;          // inter-vector prediction parameters, pseudo-random
  int escapes = 0;               // levels above 16, some long enough for an Exp-Golomb prefix
};

// Inter-vector prediction parameters the coder can code: a step of the dimension is a
// multiple of 4, the dimension stays in [0, len + 3], and a skip repeats the previous vector's.
void draw_prediction(Lcg& rng, cabac::ResidualBlock& r) {
  int prev_dim[3] = {1, 1, 1};
  for (int v = 1; v < r.nbr; ++v)
    for (int c = 0; c < 3; ++c) {
      const size_t at = static_cast<size_t>(v) * 3 + static_cast<size_t>(c);
      int pred = 0, dim = 0;
      if (rng.one_in(3)) {
        pred = r.pred[at - 3];
        dim = pred ? r.dim[at - 3] : 0;
      } else {
        pred = static_cast<int>(rng.next() % static_cast<uint32_t>(std::min(v, 3) + 1));
        if (pred) {
          dim = prev_dim[c] + 4 * rng.small(2);
          while (dim < 0) dim += 4;
          while (dim > r.len + 3) dim -= 4;
        }
      }
      r.pred[at] = pred;
      r.dim[at] = dim;
      const bool skip = pred == r.pred[at - 3] && dim == (pred ? r.dim[at - 3] : 0);
      if (!skip && pred) prev_dim[c] = dim;
    }
}

std::vector<uint8_t> residuals(Lcg& rng, int nbr, int len, const Values& v) {
  cabac::ResidualBlock r;
  r.nbr = nbr;
  r.len = len;
  r.residual.resize(static_cast<size_t>(nbr) * static_cast<size_t>(len) * 3);
  for (int32_t& x : r.residual) x = rng.one_in(v.every) ? rng.small(v.range) : 0;
  for (int e = 0; e < v.escapes && !r.residual.empty(); ++e) {
    const int32_t level = 17 + (e % 2 ? (8 << std::max(v.gol_par, 1)) + e : e);
    r.residual[rng.next() % r.residual.size()] = e % 3 ? level : -level;
  }
  r.gol_par = v.gol_par ? v.gol_par : 1 + static_cast<int>(rng.next() % 8);
  r.cut_off = v.cut_off ? v.cut_off : 1 + static_cast<int>(rng.next() % 2);
  r.pred.assign(static_cast<size_t>(nbr) * 3, 0);
  r.dim = r.pred;
  if (v.predict) draw_prediction(rng, r);
  return cabac::encode_residual_block(r);
}

ScalableResiduals header(uint8_t nbits, std::array<float, 3> max, std::array<float, 3> min,
                         uint8_t bands, uint8_t coded) {
  ScalableResiduals u;
  u.nbits = nbits;
  if (nbits == 0) return u;  // nothing else is coded
  u.max = max;
  u.min = min;
  u.NMaxLayers = bands;
  u.NLayers = coded;
  return u;
}

// The coded layers of a residual unit (bands of `len`), one CABAC block each.
std::vector<CabacBlock> unit_layers(Lcg& rng, const ScalableResiduals& h, int nbr, int len,
                                    const Values& v) {
  std::vector<CabacBlock> out;
  for (int l = 0; l < h.NLayers; ++l) {
    int first = 0, width = 0;
    decoder::band_of_layer(len, h.NMaxLayers, l, first, width);
    out.push_back(block(residuals(rng, nbr, width, v)));
  }
  return out;
}

// A unit whose single coded layer holds the trajectories `rest` (nbr points, constant over
// the frames: the DCT's first coefficient) plus small pseudo-random motion.
ScalableResiduals trajectory_unit(Lcg& rng, const std::vector<Vec3f>& rest, int len, uint8_t nbits,
                                  uint8_t bands, uint8_t coded, int wobble) {
  std::array<float, 3> max{};
  const double root = std::sqrt(static_cast<double>(len));
  for (const Vec3f& p : rest)
    for (int c = 0; c < 3; ++c)
      max[c] = std::max(max[c], static_cast<float>(std::fabs(p[c]) * root * 1.25 + 0.25));
  ScalableResiduals u = header(nbits, max, {0, 0, 0}, bands, coded);
  if (nbits == 0 || coded == 0) return u;
  int first = 0, width = 0;
  decoder::band_of_layer(len, bands, 0, first, width);
  cabac::ResidualBlock r;
  r.nbr = static_cast<int>(rest.size());
  r.len = width;
  r.residual.assign(rest.size() * static_cast<size_t>(width) * 3, 0);
  for (size_t i = 0; i < rest.size(); ++i)
    for (int c = 0; c < 3; ++c) {
      const double step = decoder::dct_step(nbits, max[c]);
      r.residual[r.index(static_cast<int>(i), 0, c)] =
          static_cast<int32_t>(std::lround(rest[i][c] * root * step));
      for (int k = 1; k < width; ++k)
        r.residual[r.index(static_cast<int>(i), k, c)] = rng.one_in(2) ? rng.small(wobble) : 0;
    }
  r.gol_par = 4;
  r.cut_off = 2;
  r.pred.assign(rest.size() * 3, 0);
  r.dim = r.pred;
  u.layer.push_back(block(cabac::encode_residual_block(r)));
  return u;
}

struct Motion {
  int clusters = 2;  // the last one holds vertex 0 alone (flat along every axis)
  uint8_t gm_nbits = 16, gm_bands = 1, gm_coded = 1;
  uint8_t at_nbits = 12, at_bands = 1, at_coded = 1;
  uint8_t w_nbits = 16;
  int explicit_every = 2;     // vertices with explicit weights: one in N (1: all, 0: none)
  bool flat_weights = false;  // maxw == minw
};

Status set_motion(AnimationSegment& s, Lcg& rng, const StaticMesh& mesh, int frames,
                  const Motion& m) {
  const int V = static_cast<int>(mesh.num_vertices());
  const int K = m.clusters;
  s.isCoordAnimated = 1;
  std::vector<int32_t> labels(static_cast<size_t>(V), 0);
  if (K > 1)
    for (int v = 0; v < V; ++v) labels[static_cast<size_t>(v)] = v == 0 ? K - 1 : v % (K - 1);
  const Vec3f g0 = decoder::barycentre(mesh.coords);
  s.globalMotion = trajectory_unit(rng, {g0}, frames, m.gm_nbits, m.gm_bands, m.gm_coded, 3);
  s.partition.numberOfClusters = K;
  s.partition.coded = block(cabac::encode_partition(labels, K));
  FAMC_ASSIGN_OR_RETURN(auto rest,
                        decoder::cluster_rest(decoder::centred(mesh.coords, g0), labels, K));
  std::vector<Vec3f> points;
  for (const decoder::ClusterRest& r : rest) {
    points.push_back(r.c0);
    points.push_back({r.c0[0] + r.dx, r.c0[1], r.c0[2]});
    points.push_back({r.c0[0], r.c0[1] + r.dy, r.c0[2]});
    points.push_back({r.c0[0], r.c0[1], r.c0[2] + r.dz});
  }
  s.affineTransforms = trajectory_unit(rng, points, frames, m.at_nbits, m.at_bands, m.at_coded, 4);
  cabac::DecodedWeights w;
  w.adjacency.resize(static_cast<size_t>(K));
  for (int k = 0; k < K; ++k) {
    w.adjacency[static_cast<size_t>(k)].push_back(k);
    if (k + 1 < K)  // the last cluster lists no neighbour
      for (int j = 0; j < K; ++j)
        if (j != k) w.adjacency[static_cast<size_t>(k)].push_back(j);
  }
  const uint32_t top = 1u << (m.w_nbits - 1);
  w.filter.resize(static_cast<size_t>(V));
  for (int v = 0; v < V; ++v) {
    const bool on = m.explicit_every > 0 && v % m.explicit_every == 0;
    w.filter[static_cast<size_t>(v)] = on;
    if (!on) continue;
    const auto& list = w.adjacency[static_cast<size_t>(labels[static_cast<size_t>(v)])];
    for (size_t i = 0; i < list.size(); ++i)  // mostly on the vertex's own cluster
      w.q.push_back(i == 0 ? top - top / 8
                           : (rng.next() % (top / 8 + 1)) / static_cast<uint32_t>(list.size() - 1));
  }
  s.weights.nbits = m.w_nbits;
  s.weights.minw = 0.0f;
  s.weights.maxw = m.flat_weights ? 0.0f : 1.0f;
  s.weights.coded = block(cabac::encode_weights(w, m.w_nbits));
  return Status();
}

void set_frames(AnimationSegment& s, int frames, uint32_t first_time) {
  s.numberOfFrames = static_cast<uint32_t>(frames + 1);
  s.timeFrame.clear();
  for (int f = 0; f < frames; ++f)
    s.timeFrame.push_back(first_time + 40u * static_cast<uint32_t>(f));
}

// Normal predictors: maskPred 3 cycles 2, 1, 0 over the normals (0 only without coordinates).
void set_normals(AnimationSegment& s, const StaticMesh& mesh, int mask_pred) {
  s.isNormalAnimated = 1;
  s.maskPred = static_cast<uint8_t>(mask_pred);
  if (mask_pred != 3) return;
  std::vector<int32_t> p(mesh.num_normals());
  for (size_t n = 0; n < p.size(); ++n) p[n] = static_cast<int32_t>((n + 2) % 3);
  s.normalPredictors = block(cabac::encode_normal_predictors(p));
}

// DCT or lifting residual units of the animated attributes, their layers interleaved.
struct UnitSpec {
  uint8_t nbits = 10, bands = 1, coded = 1;
  std::array<float, 3> max{0.05f, 0.1f, 0.025f}, min{0, 0, 0};
  Values values;
};
void set_residuals(AnimationSegment& s, Lcg& rng, const StaticMesh& mesh, int frames,
                   const UnitSpec* coord, const UnitSpec* normal, const UnitSpec* color) {
  const UnitSpec* specs[3] = {coord, normal, color};
  ScalableResiduals* headers[3] = {&s.coordResiduals, &s.normalResiduals, &s.colorResiduals};
  const int counts[3] = {static_cast<int>(mesh.num_vertices()),
                         static_cast<int>(mesh.num_normals()), static_cast<int>(mesh.num_colors())};
  std::vector<CabacBlock> layers[3];
  for (int u = 0; u < 3; ++u) {
    if (!specs[u]) continue;
    *headers[u] =
        header(specs[u]->nbits, specs[u]->max, specs[u]->min, specs[u]->bands, specs[u]->coded);
    layers[u] = unit_layers(rng, *headers[u], counts[u], frames, specs[u]->values);
  }
  s.isColorAnimated = color != nullptr;
  const size_t n = coord ? s.coordResiduals.NLayers : 3;
  s.residualLayer.assign(n, syntax::ResidualLayer());
  for (size_t l = 0; l < n; ++l) {
    if (l < layers[0].size()) s.residualLayer[l].coord = layers[0][l];
    if (l < layers[1].size()) s.residualLayer[l].normal = layers[1][l];
    if (l < layers[2].size()) s.residualLayer[l].color = layers[2][l];
  }
}

// An LD frame in coding order.
struct LDFrameSpec {
  int8_t offset;
  uint8_t type, ref0, ref1;
  std::array<uint8_t, 3> modes;  // coord, normal, colour
  int inits;                     // 0: every context init 0, 127: every one 127, -1: drawn
};

struct LDSpec {
  uint32_t layers = 2, encoded = 2;
  bool transmitted = false, reuse = false;
  bool coord = true, normal = true, color = true;
  double steps[3] = {1.0 / 1024, 1.0 / 256, 1.0 / 256};
  std::vector<LDFrameSpec> frames;
  int zero_frame = -1;  // its coordinate residuals are all 0
  int huge_frame = -1;  // each attribute codes one residual of 2^30 + 1 (31 bit-planes)
  int range = 3;
};

Status set_ld(AnimationSegment& s, Lcg& rng, const StaticMesh& mesh, const LDSpec& spec,
              SharedDecomposition& decomposition) {
  syntax::LDSegment& ld = s.LD;
  ld.newLayeredDecompositionNeeded = !spec.reuse;
  ld.layeredDecompositionIsEncoded = spec.transmitted;
  ld.numberOfDecomposedLayers = spec.layers;
  if (spec.transmitted) {
    FAMC_ASSIGN_OR_RETURN(auto t,
                          derive_transmitted_decomposition(mesh, static_cast<int>(spec.layers)));
    ld.compressedPartitionBuffer =
        cabac::encode_vertex_layers(t.vertexLayer, static_cast<int32_t>(spec.layers));
    ld.simplificationModeBuffer = cabac::encode_simplification_modes(t.modesPerLayer);
  }
  ld.numberOfEncodedLayers = spec.encoded;
  ld.coordsQuantizationStep = spec.coord ? spec.steps[0] : 0;
  ld.normalsQuantizationStep = spec.normal ? spec.steps[1] : 0;
  ld.colorsQuantizationStep = spec.color ? spec.steps[2] : 0;
  FAMC_ASSIGN_OR_RETURN(decomposition, ld_segment_decomposition(ld, mesh, decomposition));
  const std::vector<size_t> sizes = ld_layer_sizes(*decomposition);
  const bool animated[3] = {spec.coord, spec.normal, spec.color};
  for (size_t j = 0; j < spec.frames.size(); ++j) {
    const LDFrameSpec& f = spec.frames[j];
    syntax::LDFrame fr;
    fr.frameNumberOffsetDis = f.offset;
    fr.frameType = f.type;
    fr.refFrameNumberOffsetDec0 = f.ref0;
    fr.refFrameNumberOffsetDec1 = f.ref1;
    fr.coordPredMode = f.modes[0];
    fr.normalPredMode = f.modes[1];
    fr.colorPredMode = f.modes[2];
    syntax_rt::SyntaxWriter writer(fr.buffer);
    for (size_t l = 0; l < spec.encoded; ++l) {
      const size_t n = sizes[l];
      syntax::LDLayerBuffer layer;
      syntax::Vx3Block* blocks[3] = {&layer.coord, &layer.normal, &layer.color};
      for (int a = 0; a < 3; ++a) {
        if (!animated[a]) continue;
        std::vector<int32_t> r(3 * n, 0);
        if (!(a == 0 && static_cast<int>(j) == spec.zero_frame))
          for (int32_t& x : r)
            x = rng.one_in(2) ? rng.small(f.type == 0 ? 4 * spec.range : spec.range) : 0;
        if (static_cast<int>(j) == spec.huge_frame && !r.empty())
          r[static_cast<size_t>(a)] = a == 1 ? -((1 << 30) + 1) : (1 << 30) + 1;
        const bool bits = f.modes[static_cast<size_t>(a)] >= 3;
        std::vector<uint8_t> pred(n);
        for (uint8_t& b : pred) b = static_cast<uint8_t>(rng.next() & 1);
        auto init = [&] { return f.inits >= 0 ? f.inits : static_cast<int>(rng.next() % 128); };
        const int sig = init(), abs = init(), pb = init();
        const cabac::Vx3Streams v =
            cabac::encode_vx3(r, sig, abs, bits ? &pred : nullptr, pb, true);
        syntax::Vx3Block& b = *blocks[a];
        b.sigMapInitProb = static_cast<uint8_t>(sig);
        b.sigMapAndSigns = v.sig_map_and_signs;
        b.absInitProb = static_cast<uint8_t>(abs);
        b.numberOfAbsValuesBitPlanes = static_cast<uint8_t>(v.number_of_abs_values_bit_planes);
        b.absValuesMinusOne = v.abs_values;
        if (bits) {
          b.bitsInitProb = static_cast<uint8_t>(pb);
          b.predBits = v.pred_bits;
        }
      }
      FAMC_TRY(syntax::visit(writer, layer, static_cast<int64_t>(n), spec.coord, spec.normal,
                             spec.color, f.modes[0] >= 3, f.modes[1] >= 3, f.modes[2] >= 3));
    }
    ld.frame.push_back(std::move(fr));
  }
  return Status();
}

// Six frames: I, P, a B between them, a later I, a B with that I twice, a B from two Bs;
// every predictor of every attribute in I, P and B frames, and modes 3 and 4.
std::vector<LDFrameSpec> rich_frames() {
  return {
      {0, 0, 0, 0, {1, 2, 0}, 0},     // d0 I
      {2, 1, 1, 0, {2, 1, 0}, 127},   // d2 P from d0
      {-1, 2, 1, 2, {2, 0, 1}, -1},   // d1 B from d2, d0
      {3, 0, 0, 0, {3, 4, 2}, 0},     // d4 I
      {-1, 2, 1, 1, {4, 3, 3}, 127},  // d3 B from d4 twice
      {2, 2, 1, 3, {3, 4, 4}, 0},     // d5 B from d3 and d1 (both B)
  };
}

StaticMesh coloured(StaticMesh m) {
  m.colors.clear();
  for (const Vec3f& p : m.coords)
    m.colors.push_back({(p[0] + 1) / 2, (p[1] + 1) / 2, (p[2] + 1) / 2});
  return m;
}

// An open 4 x 4 grid with a fin on one interior edge (three faces share it: a 1-ring that
// is no fan), a vertex no face uses below the largest face index, and one past it.
StaticMesh patch_mesh() {
  StaticMesh m;
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 4; ++x)
      m.coords.push_back(
          {static_cast<float>(x), static_cast<float>(y), 0.1f * static_cast<float>(x * y)});
  for (int y = 0; y < 3; ++y)
    for (int x = 0; x < 3; ++x) {
      const int32_t a = y * 4 + x, b = a + 1, c = a + 4, d = a + 5;
      m.faces.push_back({a, b, d});
      m.faces.push_back({a, d, c});
    }
  m.coords.push_back({1.5f, 1.5f, 1.0f});  // 16: the fin, on edge 5-10
  m.faces.push_back({5, 10, 16});
  m.coords.push_back({-1, -1, 0});       // 17: used by no face
  m.coords.push_back({1.5f, -1.0f, 0});  // 18: a face on the boundary edge 0-1
  m.faces.push_back({1, 0, 18});
  m.coords.push_back({5, 5, 5});  // 19: past every face index
  for (const Vec3f& p : m.coords) {
    const float n = std::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]) + 1.0f;
    m.normals.push_back({p[0] / n, p[1] / n, 1.0f / n});
  }
  return coloured(m);
}

struct Builder {
  std::vector<MadeStream> out;

  Status add(const std::string& name, const std::string& purpose, Stream stream,
             const StaticMesh& mesh) {
    FAMC_TRY(finalize_sizes(stream));
    std::vector<uint8_t> bytes;
    FAMC_TRY(write_stream(stream, bytes));
    const ValidationReport r = validate_stream(bytes.data(), bytes.size(), &mesh);
    if (!r.conforms())
      return Status(StatusCode::kInvalidArgument,
                    "coverage stream " + name + " does not conform: " + r.violations[0].message);
    out.push_back({name, purpose, std::move(bytes), mesh});
    return Status();
  }
};

UnitSpec dense_unit(uint8_t nbits, float scale) {
  UnitSpec u;
  u.nbits = nbits;
  u.max = {scale, 2 * scale, scale / 2};
  u.values.every = 2;
  u.values.predict = true;
  return u;
}

}  // namespace

StatusOr<std::vector<MadeStream>> make_coverage_streams() {
  Builder b;
  const StaticMesh sphere = coloured(make_demo_mesh());
  Lcg rng(2026);

  {  // LD, lossy: every predictor, frame type and mode of every attribute.
    Stream s;
    AnimationSegment seg;
    seg.transformType = 2;
    set_frames(seg, 6, 0);
    Motion m;
    FAMC_TRY(set_motion(seg, rng, sphere, 6, m));
    set_normals(seg, sphere, 3);
    seg.isColorAnimated = 1;
    LDSpec ld;
    ld.frames = rich_frames();
    ld.zero_frame = 0;
    ld.huge_frame = 2;
    ld.steps[0] = 1.0 / (1u << 31);  // 2^30 + 1 steps stay inside the mesh
    ld.steps[1] = ld.steps[2] = 1.0 / (1u << 30);
    SharedDecomposition d;
    FAMC_TRY(set_ld(seg, rng, sphere, ld, d));
    s.segments.push_back(std::move(seg));
    FAMC_TRY(b.add("ld-frames",
                   "LD (2): every predictor in I, P and B frames for coordinates, normals and "
                   "colours, modes 3 and 4, a later I frame, a B frame with one reference twice, "
                   "B frames from B frames, backward display offsets, context inits 0 and 127, "
                   "31 magnitude bit-planes, the non-linear fallbacks",
                   std::move(s), sphere));
  }
  {  // The same frames in lifting + LD: the integer predictors; the liftLD bounds.
    Stream s;
    SharedDecomposition d;
    for (int part = 0; part < 2; ++part) {
      AnimationSegment seg;
      seg.transformType = 3;
      set_frames(seg, 6, 280u * static_cast<uint32_t>(part));
      Motion m;
      m.clusters = 3;
      FAMC_TRY(set_motion(seg, rng, sphere, 6, m));
      set_normals(seg, sphere, 3);
      seg.isColorAnimated = 1;
      const uint8_t lo = part == 0 ? 1 : 31, hi = part == 0 ? 31 : 1;
      seg.liftLD.coord = {lo, {0.25f, 0.5f, 0.125f}, {-0.25f, -0.5f, -0.125f}};
      seg.liftLD.normal = {hi, {1, 1, 1}, {-1, -1, -1}};
      seg.liftLD.color = {lo, {0.5f, 0.5f, 0.75f}, {0.5f, -0.5f, 0}};  // red constant
      LDSpec ld;
      ld.frames = rich_frames();
      ld.zero_frame = 0;
      ld.reuse = part == 1;
      FAMC_TRY(set_ld(seg, rng, sphere, ld, d));
      s.segments.push_back(std::move(seg));
    }
    FAMC_TRY(b.add("lift-ld-frames",
                   "lifting + LD (3): the integer predictors in I, P and B frames, modes 3 and 4 "
                   "of every attribute, nBits 1 and 31 of every attribute, a constant component, "
                   "three clusters",
                   std::move(s), sphere));
  }
  {  // DCT + LD with the most decomposition layers, then the decomposition reused.
    Stream s;
    SharedDecomposition d;
    for (int part = 0; part < 2; ++part) {
      AnimationSegment seg;
      seg.transformType = 4;
      set_frames(seg, 4, 400u * static_cast<uint32_t>(part));
      Motion m;
      FAMC_TRY(set_motion(seg, rng, sphere, 4, m));
      set_normals(seg, sphere, 3);
      seg.isColorAnimated = 1;
      LDSpec ld;
      ld.layers = 16;
      ld.encoded = part == 0 ? 16 : 8;
      ld.reuse = part == 1;
      ld.frames = {{0, 0, 0, 0, {1, 1, 1}, -1},
                   {2, 1, 1, 0, {2, 0, 1}, -1},
                   {-1, 2, 1, 2, {1, 2, 2}, -1},
                   {2, 1, 2, 0, {0, 1, 2}, -1}};
      FAMC_TRY(set_ld(seg, rng, sphere, ld, d));
      s.segments.push_back(std::move(seg));
    }
    FAMC_TRY(b.add("dct-ld-16-layers",
                   "DCT + LD (4): 16 decomposition layers, most of them empty, all coded, then "
                   "the decomposition reused with 8 coded",
                   std::move(s), sphere));
  }
  {  // DCT over 128 frames in one band: every significance and last context.
    Stream s;
    AnimationSegment seg;
    seg.transformType = 1;
    set_frames(seg, 128, 0);
    Motion m;
    m.clusters = 3;
    m.gm_bands = 2;
    FAMC_TRY(set_motion(seg, rng, sphere, 128, m));
    UnitSpec coord = dense_unit(12, 0.25f);
    coord.values.gol_par = 8;
    coord.values.cut_off = 1;
    coord.values.escapes = 12;
    set_residuals(seg, rng, sphere, 128, &coord, nullptr, nullptr);
    s.segments.push_back(std::move(seg));
    FAMC_TRY(b.add("dct-128-frames",
                   "DCT over 128 frames in one band: every significance and last context, "
                   "contexts shared by two coefficients, escape codes with iGolPar 8 and one "
                   "unary context, inter-vector prediction; global motion in 2 bands",
                   std::move(s), sphere));
  }
  {  // The largest quantisation bits of every unit, and uneven quality layers.
    Stream s;
    AnimationSegment seg;
    seg.transformType = 1;
    set_frames(seg, 10, 0);
    Motion m;
    m.gm_nbits = 31;
    m.at_nbits = 31;
    m.w_nbits = 31;
    m.explicit_every = 1;
    m.at_bands = 2;  // only the first band of the control points is coded
    m.at_coded = 1;
    FAMC_TRY(set_motion(seg, rng, sphere, 10, m));
    set_normals(seg, sphere, 3);
    UnitSpec coord = dense_unit(31, 4e6f), normal = dense_unit(31, 1e7f),
             color = dense_unit(31, 1e7f);
    coord.bands = coord.coded = 3;
    coord.values.gol_par = 1;
    coord.values.escapes = 4;
    normal.bands = 3;
    normal.coded = 1;
    color.bands = 2;
    color.coded = 0;
    set_residuals(seg, rng, sphere, 10, &coord, &normal, &color);
    s.segments.push_back(std::move(seg));
    FAMC_TRY(b.add("dct-31-bits",
                   "DCT: 31 quantisation bits in every unit and in the weights, every vertex "
                   "with explicit weights, 3 coordinate bands, normals with 1 of 3 bands coded, "
                   "colours with none of 2",
                   std::move(s), sphere));
  }
  {  // Units without data: nbits 0, NLayers 0, a flat weight range, 1-bit weights.
    Stream s;
    AnimationSegment dct;
    dct.transformType = 1;
    set_frames(dct, 6, 0);
    Motion m;
    m.gm_nbits = 0;
    m.at_nbits = 0;
    m.w_nbits = 1;
    m.explicit_every = 1;
    m.flat_weights = true;
    FAMC_TRY(set_motion(dct, rng, sphere, 6, m));
    set_normals(dct, sphere, 3);
    UnitSpec none;
    none.nbits = 0;
    set_residuals(dct, rng, sphere, 6, &none, &none, &none);
    s.segments.push_back(std::move(dct));

    AnimationSegment lift;
    lift.transformType = 0;
    set_frames(lift, 14, 240);
    Motion n;
    n.gm_coded = 0;
    n.at_coded = 0;
    FAMC_TRY(set_motion(lift, rng, sphere, 14, n));
    set_normals(lift, sphere, 3);
    UnitSpec zero;  // NLayers 0: every coefficient 0, dequantised to min
    zero.nbits = 8;
    zero.coded = 0;
    zero.max = {0.5f, 0.25f, 0.25f};
    zero.min = {0.5f, -0.25f, -0.25f};  // x constant
    set_residuals(lift, rng, sphere, 14, &zero, &zero, &zero);
    s.segments.push_back(std::move(lift));
    FAMC_TRY(b.add("empty-units",
                   "units without data: nbits 0 (global motion, affine transforms, every "
                   "residual) and 1-bit weights on a flat range in DCT; NLayers 0 everywhere and "
                   "a constant component in lifting over 14 frames (two levels)",
                   std::move(s), sphere));
  }
  {  // Coordinates not animated: no skinning model; normals by delta, colours.
    Stream s;
    for (int t = 0; t < 2; ++t) {
      AnimationSegment seg;
      seg.transformType = static_cast<uint8_t>(t);
      set_frames(seg, t == 0 ? 8 : 5, 400u * static_cast<uint32_t>(t));
      set_normals(seg, sphere, 0);
      UnitSpec normal, color;
      normal.bands = 2;
      normal.coded = 2;
      normal.nbits = 8;
      normal.max = {0.25f, 0.25f, 0.25f};
      normal.min = {-0.25f, -0.25f, -0.25f};
      color = normal;
      color.bands = color.coded = 3;
      set_residuals(seg, rng, sphere, t == 0 ? 8 : 5, nullptr, &normal, &color);
      s.segments.push_back(std::move(seg));
    }
    FAMC_TRY(b.add("static-coordinates",
                   "lifting (8 frames, one level) and DCT segments whose coordinates are not "
                   "animated: normals by delta and colours only, three residual layers read",
                   std::move(s), sphere));
  }
  {  // One coded frame in each transform type.
    Stream s;
    SharedDecomposition d;
    for (int t = 0; t <= 4; ++t) {
      AnimationSegment seg;
      seg.transformType = static_cast<uint8_t>(t);
      set_frames(seg, 1, 40u * static_cast<uint32_t>(t));
      Motion m;
      m.clusters = 1;
      m.explicit_every = 0;
      FAMC_TRY(set_motion(seg, rng, sphere, 1, m));
      if (t <= 1) {
        UnitSpec coord;
        set_residuals(seg, rng, sphere, 1, &coord, nullptr, nullptr);
      } else {
        if (t == 3) seg.liftLD.coord = {10, {0.1f, 0.1f, 0.1f}, {-0.1f, -0.1f, -0.1f}};
        LDSpec ld;
        ld.layers = ld.encoded = 1;
        ld.normal = ld.color = false;
        ld.frames = {{0, 0, 0, 0, {1, 0, 0}, -1}};
        FAMC_TRY(set_ld(seg, rng, sphere, ld, d));
      }
      s.segments.push_back(std::move(seg));
    }
    FAMC_TRY(b.add("one-frame",
                   "one coded frame (numberOfFrames 2) in each transform type, one cluster, "
                   "LD with one layer",
                   std::move(s), sphere));
  }
  {  // DCT, LD, DCT, then LD reusing the decomposition of the LD segment before.
    Stream s;
    SharedDecomposition d;
    for (int part = 0; part < 4; ++part) {
      AnimationSegment seg;
      seg.transformType = part % 2 ? 2 : 1;
      set_frames(seg, 4, 160u * static_cast<uint32_t>(part));
      Motion m;
      FAMC_TRY(set_motion(seg, rng, sphere, 4, m));
      if (part % 2 == 0) {
        UnitSpec coord;
        set_residuals(seg, rng, sphere, 4, &coord, nullptr, nullptr);
      } else {
        LDSpec ld;
        ld.reuse = part == 3;
        ld.transmitted = part == 1;
        ld.normal = ld.color = false;
        ld.frames = {{0, 0, 0, 0, {1, 0, 0}, -1},
                     {1, 1, 1, 0, {2, 0, 0}, -1},
                     {1, 1, 1, 0, {1, 0, 0}, -1},
                     {1, 1, 1, 0, {0, 0, 0}, -1}};
        FAMC_TRY(set_ld(seg, rng, sphere, ld, d));
      }
      s.segments.push_back(std::move(seg));
    }
    FAMC_TRY(b.add("reuse-across-dct",
                   "a DCT segment, an LD segment with a transmitted decomposition, a DCT segment, "
                   "then an LD segment reusing the decomposition across it",
                   std::move(s), sphere));
  }
  {  // A mesh with a boundary, a non-manifold edge, an unused vertex and one past the faces.
    const StaticMesh patch = patch_mesh();
    Stream s;
    SharedDecomposition d;
    AnimationSegment ld;
    ld.transformType = 2;
    set_frames(ld, 4, 0);
    Motion m;
    FAMC_TRY(set_motion(ld, rng, patch, 4, m));
    set_normals(ld, patch, 3);
    ld.isColorAnimated = 1;
    LDSpec spec;
    spec.layers = spec.encoded = 3;
    spec.frames = {{0, 0, 0, 0, {2, 2, 2}, -1},
                   {2, 1, 1, 0, {2, 1, 2}, -1},
                   {-1, 2, 1, 2, {2, 2, 1}, -1},
                   {2, 1, 2, 0, {2, 2, 2}, -1}};
    FAMC_TRY(set_ld(ld, rng, patch, spec, d));
    s.segments.push_back(std::move(ld));
    AnimationSegment dct;
    dct.transformType = 1;
    set_frames(dct, 4, 160);
    FAMC_TRY(set_motion(dct, rng, patch, 4, m));
    set_normals(dct, patch, 3);
    UnitSpec coord, normal, color;
    coord.bands = coord.coded = 2;
    color.bands = 3;
    color.coded = 1;
    set_residuals(dct, rng, patch, 4, &coord, &normal, &color);
    s.segments.push_back(std::move(dct));
    FAMC_TRY(b.add("open-mesh",
                   "LD and DCT on an open mesh with a non-manifold edge (a 1-ring that is no "
                   "fan), a vertex no face uses and one past the last face index",
                   std::move(s), patch));
  }
  {  // Fewer normals than vertices.
    StaticMesh fewer = sphere;
    fewer.normals.resize(fewer.normals.size() - 5);
    Stream s;
    AnimationSegment seg;
    seg.transformType = 1;
    set_frames(seg, 5, 0);
    Motion m;
    FAMC_TRY(set_motion(seg, rng, fewer, 5, m));
    set_normals(seg, fewer, 3);
    UnitSpec coord, normal;
    coord.bands = 3;
    coord.coded = 2;
    normal.bands = 2;
    normal.coded = 1;
    set_residuals(seg, rng, fewer, 5, &coord, &normal, nullptr);
    s.segments.push_back(std::move(seg));
    FAMC_TRY(b.add("fewer-normals", "DCT with 13 normals over 18 vertices, per-normal predictors",
                   std::move(s), fewer));
  }
  return std::move(b.out);
}

}  // namespace famc::conformance
