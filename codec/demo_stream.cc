#include "codec/demo_stream.h"

#include "codec/demo_segments.h"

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

using demo::kFrames;
using demo::Lcg;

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

void motion_model(syntax::AnimationSegment& s, Lcg& rng, const StaticMesh& mesh,
                  uint32_t first_time, int clusters) {
  const int V = static_cast<int>(mesh.num_vertices());
  s.isCoordAnimated = 1;
  s.numberOfFrames = kFrames + 1;
  for (uint32_t f = 0; f < kFrames; ++f) s.timeFrame.push_back(first_time + 40 * f);
  s.globalMotion = demo::unit(16, 0.5f, 1);
  s.globalMotion.layer.push_back(demo::block(demo::residuals(rng, 1, kFrames, 200)));
  // Two clusters: the upper and the lower half of the sphere; three: and the equator's band.
  std::vector<int32_t> labels(static_cast<size_t>(V));
  for (int v = 0; v < V; ++v) {
    const float y = mesh.coords[static_cast<size_t>(v)][1];
    labels[static_cast<size_t>(v)] = clusters == 2 ? y < 0 : y < -0.3f ? 1 : y > 0.3f ? 0 : 2;
  }
  s.partition.numberOfClusters = clusters;
  s.partition.coded = demo::block(cabac::encode_partition(labels, clusters));
  s.affineTransforms = demo::unit(12, 1.25f, 1);
  s.affineTransforms.layer.push_back(demo::block(demo::residuals(rng, 4 * clusters, kFrames, 40)));
  // Vertices near the equator get explicit weights on their cluster's neighbours too.
  cabac::DecodedWeights w;
  if (clusters == 2)
    w.adjacency = {{0, 1}, {1, 0}};
  else
    w.adjacency = {{0, 2}, {1, 2}, {2, 0, 1}};
  w.filter.resize(static_cast<size_t>(V));
  for (int v = 0; v < V; ++v) {
    w.filter[static_cast<size_t>(v)] = std::fabs(mesh.coords[static_cast<size_t>(v)][1]) < 0.5f;
    if (!w.filter[static_cast<size_t>(v)]) continue;
    const auto& list = w.adjacency[static_cast<size_t>(labels[static_cast<size_t>(v)])];
    w.q.push_back(20000);
    for (size_t k = 1; k < list.size(); ++k)
      w.q.push_back(static_cast<uint32_t>(12768 / (list.size() - 1)));
  }
  s.weights.nbits = 16;
  s.weights.minw = 0.0f;
  s.weights.maxw = 1.0f;
  s.weights.coded = demo::block(cabac::encode_weights(w, 16));
}

}  // namespace

namespace demo {

syntax::CabacBlock block(std::vector<uint8_t> bytes) {
  syntax::CabacBlock b;
  b.bytes = std::move(bytes);
  return b;
}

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

StatusOr<syntax::AnimationSegment> residual_segment(Lcg& rng, const StaticMesh& mesh,
                                                    const SegmentSpec& spec) {
  syntax::AnimationSegment s;
  s.transformType = spec.transform;
  if (spec.coords) {
    motion_model(s, rng, mesh, spec.first_time, spec.clusters);
  } else {
    s.numberOfFrames = kFrames + 1;
    for (uint32_t f = 0; f < kFrames; ++f) s.timeFrame.push_back(spec.first_time + 40 * f);
  }
  if (spec.normals) {
    s.isNormalAnimated = 1;
    s.maskPred = spec.mask_pred;
    if (spec.mask_pred == 3) {
      std::vector<int32_t> predictors(mesh.num_normals());
      for (size_t n = 0; n < predictors.size(); ++n) predictors[n] = static_cast<int32_t>(n % 3);
      s.normalPredictors = block(cabac::encode_normal_predictors(predictors));
    }
  }
  s.isColorAnimated = spec.colors;
  const int counts[3] = {static_cast<int>(mesh.num_vertices()),
                         static_cast<int>(mesh.num_normals()), static_cast<int>(mesh.num_colors())};
  if (spec.coords) s.coordResiduals = unit(10, 0.05f, 2);
  if (spec.normals) s.normalResiduals = unit(8, 0.125f, 2);
  if (spec.colors) s.colorResiduals = unit(8, 0.25f, 2);
  // Bands of 2 coefficients each; without coordinates the layer loop runs 3 times.
  for (int l = 0; l < (spec.coords ? 2 : 3); ++l) {
    syntax::ResidualLayer layer;
    if (spec.coords) layer.coord = block(residuals(rng, counts[0], kFrames / 2, 30));
    if (spec.normals && l < 2) layer.normal = block(residuals(rng, counts[1], kFrames / 2, 10));
    if (spec.colors && l < 2) layer.color = block(residuals(rng, counts[2], kFrames / 2, 10));
    s.residualLayer.push_back(layer);
  }
  return s;
}

StatusOr<syntax::AnimationSegment> ld_segment(Lcg& rng, const StaticMesh& mesh,
                                              const SegmentSpec& spec, const LDResiduals& change) {
  syntax::AnimationSegment ld;
  ld.transformType = spec.transform;
  motion_model(ld, rng, mesh, spec.first_time, spec.clusters);
  ld.isNormalAnimated = spec.normals;
  ld.maskPred = 0;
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
  if (spec.normals) ld.LD.normalsQuantizationStep = 0.00390625;
  if (spec.transform == 3) {  // integers, dequantised over [-1, 1]
    ld.liftLD.coord = {16, {1, 1, 1}, {-1, -1, -1}};
    if (spec.normals) ld.liftLD.normal = {16, {1, 1, 1}, {-1, -1, -1}};
  }
  struct FrameSpec {
    int8_t offset;
    uint8_t type, ref0, ref1;
  };
  const FrameSpec frames[kFrames] = {{0, 0, 0, 0}, {2, 1, 1, 0}, {-1, 2, 2, 1}, {2, 1, 2, 0}};
  // Each chain (attribute, layer) carries on from its last state.
  int sig_init[2][2] = {{61, 61}, {61, 61}}, abs_init[2][2] = {{61, 61}, {61, 61}};
  for (size_t j = 0; j < kFrames; ++j) {
    const FrameSpec& f = frames[j];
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
      syntax::LDLayerBuffer layer;
      for (int a = 0; a < (spec.normals ? 2 : 1); ++a) {
        std::vector<int32_t> r(3 * n);
        for (int32_t& x : r) x = rng.next() % 4 ? 0 : rng.small(f.type == 0 ? 60 : 6);
        if (change) change(j, l, a, r);
        const cabac::Vx3Streams v =
            cabac::encode_vx3(r, sig_init[a][l], abs_init[a][l], nullptr, 61);
        syntax::Vx3Block& b = a == 0 ? layer.coord : layer.normal;
        b.sigMapInitProb = static_cast<uint8_t>(sig_init[a][l]);
        b.sigMapAndSigns = v.sig_map_and_signs;
        b.absInitProb = static_cast<uint8_t>(abs_init[a][l]);
        b.numberOfAbsValuesBitPlanes = static_cast<uint8_t>(v.number_of_abs_values_bit_planes);
        b.absValuesMinusOne = v.abs_values;
        sig_init[a][l] = v.sig_final_init;
        abs_init[a][l] = v.abs_final_init;
      }
      FAMC_TRY(syntax::visit(writer, layer, static_cast<int64_t>(n), 1, spec.normals, 0, 0, 0, 0));
    }
    ld.LD.frame.push_back(fr);
  }
  return ld;
}

}  // namespace demo

StaticMesh make_demo_mesh() {
  return demo_mesh();
}

StatusOr<Stream> make_demo_stream() {
  const StaticMesh mesh = demo_mesh();
  demo::Lcg rng;
  Stream stream;
  // Segment 0: DCT, coordinates and normals, per-normal predictors, two quality layers.
  FAMC_ASSIGN_OR_RETURN(syntax::AnimationSegment dct, demo::residual_segment(rng, mesh, {}));
  stream.segments.push_back(std::move(dct));
  // Segment 1: LD with two spatial layers, the decomposition transmitted; I P B P frames.
  demo::SegmentSpec spec;
  spec.transform = 2;
  spec.normals = false;
  spec.first_time = 160;
  FAMC_ASSIGN_OR_RETURN(syntax::AnimationSegment ld, demo::ld_segment(rng, mesh, spec));
  stream.segments.push_back(std::move(ld));
  return stream;
}

StatusOr<std::vector<uint8_t>> write_demo_stream() {
  FAMC_ASSIGN_OR_RETURN(Stream stream, make_demo_stream());
  FAMC_TRY(finalize_sizes(stream));
  std::vector<uint8_t> bytes;
  FAMC_TRY(write_stream(stream, bytes));
  return bytes;
}

}  // namespace famc
