#include "codec/demo_stream.h"

#include <cmath>
#include <map>

#include "codec/entropy/ld_side_info_coder.h"
#include "codec/entropy/normal_predictor_coder.h"
#include "codec/entropy/partition_coder.h"
#include "codec/entropy/residual_coder.h"
#include "codec/entropy/vx3_coder.h"
#include "codec/entropy/weights_coder.h"
#include "codec/ld/layered_decomposition.h"
#include "codec/syntax/visitors.h"

namespace famc {

namespace {

constexpr int kFrames = 4;  // coded frames per segment

// A deterministic pseudo-random sequence, so that the demo is the same on every machine.
class Lcg {
 public:
  uint32_t next() {
    state_ = state_ * 1664525u + 1013904223u;
    return state_ >> 8;
  }
  int32_t small(int range) { return static_cast<int32_t>(next() % (2 * range + 1)) - range; }

 private:
  uint32_t state_ = 12345;
};

// An octahedron with every edge split once: 18 vertices, 32 faces, closed and manifold.
StaticMesh demo_mesh() {
  StaticMesh m;
  m.coords = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  const Face octahedron[8] = {{0, 2, 4}, {2, 1, 4}, {1, 3, 4}, {3, 0, 4},
                              {2, 0, 5}, {1, 2, 5}, {3, 1, 5}, {0, 3, 5}};
  std::map<std::pair<int32_t, int32_t>, int32_t> mid;
  auto midpoint = [&](int32_t a, int32_t b) {
    const auto key = std::minmax(a, b);
    auto it = mid.find(key);
    if (it != mid.end()) return it->second;
    Vec3f p;
    float len = 0;
    for (int i = 0; i < 3; ++i) {
      p[static_cast<size_t>(i)] = m.coords[static_cast<size_t>(a)][static_cast<size_t>(i)] +
                                  m.coords[static_cast<size_t>(b)][static_cast<size_t>(i)];
      len += p[static_cast<size_t>(i)] * p[static_cast<size_t>(i)];
    }
    for (float& x : p) x /= std::sqrt(len);
    m.coords.push_back(p);
    return mid[key] = static_cast<int32_t>(m.coords.size() - 1);
  };
  for (const Face& f : octahedron) {
    const int32_t ab = midpoint(f[0], f[1]), bc = midpoint(f[1], f[2]), ca = midpoint(f[2], f[0]);
    m.faces.push_back({f[0], ab, ca});
    m.faces.push_back({ab, f[1], bc});
    m.faces.push_back({ca, bc, f[2]});
    m.faces.push_back({ab, bc, ca});
  }
  m.normals = m.coords;  // unit sphere: the normal is the position
  return m;
}

syntax::CabacBlock block(std::vector<uint8_t> bytes) {
  syntax::CabacBlock b;
  b.bytes = std::move(bytes);
  return b;
}

// A residual matrix of `nbr` vectors and `len` coefficients, small values, coded.
std::vector<uint8_t> residuals(Lcg& rng, int nbr, int len, int range) {
  cabac::ResidualBlock r;
  r.nbr = nbr;
  r.len = len;
  r.residual.resize(static_cast<size_t>(nbr) * static_cast<size_t>(len) * 3);
  for (int32_t& x : r.residual) x = rng.next() % 3 ? 0 : rng.small(range);
  r.gol_par = 2;
  r.cut_off = 2;
  r.pred.assign(static_cast<size_t>(nbr) * 3, 0);
  r.dim = r.pred;
  return cabac::encode_residual_block(r);
}

syntax::ScalableResiduals unit(uint8_t nbits, float scale, uint8_t layers) {
  syntax::ScalableResiduals u;
  u.nbits = nbits;
  u.max = {scale, 2 * scale, 0.5f * scale};
  u.min = {0, 0, 0};
  u.NMaxLayers = layers;
  u.NLayers = layers;
  return u;
}

void motion_model(syntax::AnimationSegment& s, Lcg& rng, const StaticMesh& mesh,
                  uint32_t first_time) {
  const int V = static_cast<int>(mesh.num_vertices());
  s.isCoordAnimated = 1;
  s.numberOfFrames = kFrames + 1;
  for (uint32_t f = 0; f < kFrames; ++f) s.timeFrame.push_back(first_time + 40 * f);
  s.globalMotion = unit(16, 0.5f, 1);
  s.globalMotion.layer.push_back(block(residuals(rng, 1, kFrames, 200)));
  // Two clusters: the upper and the lower half of the sphere.
  std::vector<int32_t> labels(static_cast<size_t>(V));
  for (int v = 0; v < V; ++v)
    labels[static_cast<size_t>(v)] = mesh.coords[static_cast<size_t>(v)][1] < 0;
  s.partition.numberOfClusters = 2;
  s.partition.coded = block(cabac::encode_partition(labels, 2));
  s.affineTransforms = unit(12, 1.25f, 1);
  s.affineTransforms.layer.push_back(block(residuals(rng, 8, kFrames, 40)));
  // Vertices on the equator get explicit weights on both clusters.
  cabac::DecodedWeights w;
  w.adjacency = {{0, 1}, {1, 0}};
  w.filter.resize(static_cast<size_t>(V));
  for (int v = 0; v < V; ++v) {
    w.filter[static_cast<size_t>(v)] = std::fabs(mesh.coords[static_cast<size_t>(v)][1]) < 0.5f;
    if (w.filter[static_cast<size_t>(v)]) {
      w.q.push_back(20000);
      w.q.push_back(12768);
    }
  }
  s.weights.nbits = 16;
  s.weights.minw = 0.0f;
  s.weights.maxw = 1.0f;
  s.weights.coded = block(cabac::encode_weights(w, 16));
}

}  // namespace

StaticMesh make_demo_mesh() {
  return demo_mesh();
}

StatusOr<Stream> make_demo_stream() {
  const StaticMesh mesh = demo_mesh();
  const int V = static_cast<int>(mesh.num_vertices());
  Lcg rng;
  Stream stream;

  // Segment 0: DCT, coordinates and normals, per-normal predictors, two quality layers.
  syntax::AnimationSegment dct;
  dct.transformType = 1;
  motion_model(dct, rng, mesh, 0);
  dct.isNormalAnimated = 1;
  dct.maskPred = 3;
  std::vector<int32_t> predictors(mesh.num_normals());
  for (size_t n = 0; n < predictors.size(); ++n) predictors[n] = static_cast<int32_t>(n % 3);
  dct.normalPredictors = block(cabac::encode_normal_predictors(predictors));
  dct.coordResiduals = unit(10, 0.05f, 2);
  dct.normalResiduals = unit(8, 0.125f, 2);
  for (int l = 0; l < 2; ++l) {  // bands of 2 coefficients each
    syntax::ResidualLayer layer;
    layer.coord = block(residuals(rng, V, kFrames / 2, 30));
    layer.normal = block(residuals(rng, V, kFrames / 2, 10));
    dct.residualLayer.push_back(layer);
  }
  stream.segments.push_back(dct);

  // Segment 1: LD with two spatial layers, the decomposition transmitted; I P B P frames.
  syntax::AnimationSegment ld;
  ld.transformType = 2;
  motion_model(ld, rng, mesh, 160);
  auto transmitted = derive_transmitted_decomposition(mesh, 2);
  if (!transmitted.ok()) return transmitted.status();
  auto decomposition =
      decompose_from_transmitted(mesh, 2, transmitted->vertexLayer, transmitted->modesPerLayer);
  if (!decomposition.ok()) return decomposition.status();
  ld.LD.newLayeredDecompositionNeeded = 1;
  ld.LD.layeredDecompositionIsEncoded = 1;
  ld.LD.numberOfDecomposedLayers = 2;
  ld.LD.compressedPartitionBuffer = cabac::encode_vertex_layers(transmitted->vertexLayer, 2);
  ld.LD.simplificationModeBuffer = cabac::encode_simplification_modes(transmitted->modesPerLayer);
  ld.LD.numberOfEncodedLayers = 2;
  ld.LD.coordsQuantizationStep = 0.001953125;
  struct FrameSpec {
    int8_t offset;
    uint8_t type, ref0, ref1;
  };
  const FrameSpec frames[kFrames] = {{0, 0, 0, 0}, {2, 1, 1, 0}, {-1, 2, 2, 1}, {2, 1, 2, 0}};
  int sig_init[2] = {61, 61}, abs_init[2] = {61, 61};  // each layer carries on from its last state
  for (const FrameSpec& f : frames) {
    syntax::LDFrame fr;
    fr.frameNumberOffsetDis = f.offset;
    fr.frameType = f.type;
    fr.refFrameNumberOffsetDec0 = f.ref0;
    fr.refFrameNumberOffsetDec1 = f.ref1;
    fr.coordPredMode = 1;
    fr.normalPredMode = 1;
    // The buffer is itself table syntax: one LDLayerBuffer per spatial layer.
    syntax_rt::SyntaxWriter writer(fr.buffer);
    for (size_t l = 0; l < 2; ++l) {
      const size_t n = decomposition->layers[l].vertices.size();
      std::vector<int32_t> r(3 * n);
      for (int32_t& x : r) x = rng.next() % 4 ? 0 : rng.small(f.type == 0 ? 60 : 6);
      const cabac::Vx3Streams s = cabac::encode_vx3(r, sig_init[l], abs_init[l], nullptr, 61);
      syntax::LDLayerBuffer layer;
      layer.coord.sigMapInitProb = static_cast<uint8_t>(sig_init[l]);
      layer.coord.sigMapAndSigns = s.sig_map_and_signs;
      layer.coord.absInitProb = static_cast<uint8_t>(abs_init[l]);
      layer.coord.numberOfAbsValuesBitPlanes =
          static_cast<uint8_t>(s.number_of_abs_values_bit_planes);
      layer.coord.absValuesMinusOne = s.abs_values;
      sig_init[l] = s.sig_final_init;
      abs_init[l] = s.abs_final_init;
      FAMC_TRY(syntax::visit(writer, layer, static_cast<int64_t>(n), 1, 0, 0, 0, 0, 0));
    }
    ld.LD.frame.push_back(fr);
  }
  stream.segments.push_back(ld);
  return stream;
}

StatusOr<std::vector<uint8_t>> write_demo_stream() {
  FAMC_ASSIGN_OR_RETURN(Stream stream, make_demo_stream());
  FAMC_TRY(finalize_sizes(stream));
  std::vector<uint8_t> bytes;
  FAMC_TRY(write_stream(stream, bytes));
  return bytes;
}

namespace {

void put_u32(std::vector<uint8_t>& b, size_t at, uint32_t v) {
  for (int i = 0; i < 4; ++i) b[at + static_cast<size_t>(i)] = static_cast<uint8_t>(v >> (8 * i));
}

// The byte offset of the n-th (0-based) element with that trace name.
StatusOr<size_t> offset_of(const std::vector<uint8_t>& bytes, const std::string& name, int n) {
  class Finder : public syntax_rt::TraceSink {
   public:
    Finder(const std::string& name, int n) : name_(name), n_(n) {}
    void element(size_t at, std::string_view element, std::string_view, std::string_view) override {
      if (element == name_ && n_-- == 0) found_ = at;
    }
    void mark(std::string_view) override {}
    std::string name_;
    int n_;
    size_t found_ = SIZE_MAX;
  } finder(name, n);
  FAMC_TRY(parse_stream(
      bytes.data(), bytes.size(), [](AnimationSegment&, size_t, size_t) { return Status(); },
      &finder));
  if (finder.found_ == SIZE_MAX) return Status(StatusCode::kInvalidArgument, "no " + name);
  return finder.found_;
}

}  // namespace

StatusOr<std::vector<InvalidDemoStream>> make_invalid_demo_streams() {
  FAMC_ASSIGN_OR_RETURN(std::vector<uint8_t> good, write_demo_stream());
  std::vector<InvalidDemoStream> out;
  auto add = [&](std::string name, std::vector<uint8_t> bytes, std::string rule,
                 std::string element, size_t at, bool no_normals = false) {
    out.push_back(
        {std::move(name), std::move(bytes), no_normals, std::move(rule), std::move(element), at});
  };
  {
    std::vector<uint8_t> b(good.begin(), good.begin() + 300);
    add("truncated", b, "stream.truncated", "animationSegmentSize", 4);
  }
  {
    auto b = good;
    b[1] ^= 0x40;
    add("bad-start-code", b, "syntax.start-code", "startCode", 0);
  }
  {
    auto b = good;
    const uint32_t size = b[4] | b[5] << 8 | b[6] << 16 | static_cast<uint32_t>(b[7]) << 24;
    put_u32(b, 4, size + 1);  // one byte into the next segment
    add("wrong-segment-size", b, "segment.size", "animationSegmentSize", 0);
  }
  {
    auto b = good;
    const size_t end = b.size();
    for (int x : {0x12, 0x34, 0x56, 0x78, 0x9A, 0xBC, 0xDE, 0xF0})
      b.push_back(static_cast<uint8_t>(x));
    add("trailing-bytes", b, "stream.trailing-bytes", "startCode", end);
  }
  {
    auto b = good;
    b[10] = 5;  // maskPred
    add("out-of-range-field", b, "syntax.range", "maskPred", 10);
  }
  {
    // The weights block of segment 0 with one byte more than its CABAC stream uses.
    FAMC_ASSIGN_OR_RETURN(Stream s, make_demo_stream());
    s.segments[0].weights.coded.bytes.push_back(0);
    FAMC_TRY(finalize_sizes(s));
    std::vector<uint8_t> b;
    FAMC_TRY(write_stream(s, b));
    FAMC_ASSIGN_OR_RETURN(size_t at, offset_of(b, "weights.cabac_size", 0));
    add("cabac-bytes-left", b, "cabac.consumption", "weights", at + 4);
  }
  {
    // A P frame whose reference lies before the first frame: the table's rule LDFrame.1.
    auto b = good;
    FAMC_ASSIGN_OR_RETURN(size_t at, offset_of(b, "LD.frame.mask16", 1));
    b[at] = static_cast<uint8_t>((b[at] & 0x03) | (3 << 2));  // refFrameNumberOffsetDec0 = 3
    add("reference-before-first-frame", b, "LDFrame.1", "LD.frame.mask16", at);
  }
  add("normals-without-mesh-normals", good, "mesh.consistency", "mask", 9, true);
  {
    // 2^30 clusters: refused by DecodeLimits::max_clusters before anything is sized from it.
    auto b = good;
    FAMC_ASSIGN_OR_RETURN(size_t at, offset_of(b, "partition.numberOfClusters", 0));
    put_u32(b, at, 1u << 30);
    add("huge-cluster-count", b, "decode.limit", "partition.numberOfClusters", at);
  }
  return out;
}

}  // namespace famc
