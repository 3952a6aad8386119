#include "codec/invalid_streams.h"

#include <cmath>
#include <limits>

#include "codec/demo_segments.h"
#include "codec/demo_stream.h"
#include "codec/entropy/binarization.h"
#include "codec/entropy/cabac_encoder.h"
#include "codec/entropy/ld_side_info_coder.h"
#include "codec/entropy/normal_predictor_coder.h"
#include "codec/entropy/partition_coder.h"
#include "codec/entropy/residual_coder.h"
#include "codec/entropy/vx3_coder.h"
#include "codec/entropy/weights_coder.h"
#include "codec/famc_stream.h"
#include "codec/ld/layered_decomposition.h"
#include "codec/ld/ld_frame_buffer.h"
#include "codec/ld/ld_segment_layers.h"
#include "codec/syntax/visitors.h"
#include "codec/validate/rules.h"

namespace famc {

namespace {

using demo::kFrames;
using demo::SegmentSpec;

void put_u32(std::vector<uint8_t>& b, size_t at, uint32_t v) {
  for (int i = 0; i < 4; ++i) b[at + static_cast<size_t>(i)] = static_cast<uint8_t>(v >> (8 * i));
}

// Where the n-th (0-based) element with a trace name is.
class Finder : public syntax_rt::TraceSink {
 public:
  Finder(const std::string& name, int n) : name_(name), n_(n) {}
  void element(size_t at, std::string_view element, std::string_view, std::string_view) override {
    if (element == name_ && n_-- == 0) found_ = at;
  }
  void mark(std::string_view) override {}
  StatusOr<size_t> found(const Status& parsed) const {
    if (found_ == SIZE_MAX)
      return Status(StatusCode::kInvalidArgument, "no " + name_ + " (" + parsed.message() + ")");
    return found_;
  }

 private:
  std::string name_;
  int n_;
  size_t found_ = SIZE_MAX;
};

// The byte offset of the n-th element with that trace name, in a stream that may be broken
// after it.
StatusOr<size_t> offset_of(const std::vector<uint8_t>& bytes, const std::string& name, int n = 0) {
  Finder finder(name, n);
  const Status parsed = parse_stream(
      bytes.data(), bytes.size(), [](AnimationSegment&, size_t, size_t) { return Status(); },
      &finder);
  return finder.found(parsed);
}

// The first byte of a payload: it follows its 4-byte size field.
StatusOr<size_t> payload_after(const std::vector<uint8_t>& bytes, const std::string& size_field,
                               int n = 0) {
  FAMC_ASSIGN_OR_RETURN(size_t at, offset_of(bytes, size_field, n));
  return at + 4;
}

// The first byte of a length-prefixed CABAC block's payload.
StatusOr<size_t> payload_of(const std::vector<uint8_t>& bytes, const std::string& block,
                            int n = 0) {
  return payload_after(bytes, block + ".cabac_size", n);
}

StatusOr<std::vector<uint8_t>> written(Stream s) {
  FAMC_TRY(finalize_sizes(s));
  std::vector<uint8_t> b;
  FAMC_TRY(write_stream(s, b));
  return b;
}

StatusOr<std::vector<uint8_t>> written(AnimationSegment seg) {
  Stream s;
  s.segments.push_back(std::move(seg));
  return written(std::move(s));
}

StaticMesh with_extra_normal(StaticMesh m) {
  m.normals.push_back({0, 1, 0});
  return m;
}

// One more vertex, which no face uses: above the largest index the faces name.
StaticMesh with_unused_vertex(StaticMesh m) {
  m.coords.push_back({0, 0, 0});
  m.normals.push_back({0, 1, 0});
  return m;
}

StaticMesh with_colours(StaticMesh m) {
  for (const Vec3f& p : m.coords) m.colors.push_back({std::fabs(p[0]), std::fabs(p[1]), 0.5f});
  return m;
}

// A residual block of `nbr` vectors whose only significant coefficient (vector 0, x, k 0) has
// a level past the unary prefix with an Exp-Golomb suffix of 32 prefix bins: no 32-bit level.
// The bins are those of codec/entropy/residual_coder.cc, coded one by one.
std::vector<uint8_t> level_escape_block(int nbr, int len) {
  cabac::Encoder e;
  cabac::Context cbp = cabac::Context::from_init(64), sig = cabac::Context::from_init(64),
                 last = cabac::Context::from_init(64), unary = cabac::Context::from_init(64);
  for (int v = 0; v < nbr; ++v)
    for (int c = 0; c < 3; ++c) {
      const bool coded = v == 0 && c == 0;
      e.decision(cbp, coded);
      if (!coded) continue;
      e.decision(sig, 1);
      if (len > 1) e.decision(last, 1);
    }
  for (int i = 0; i < 4; ++i) e.bypass(0);            // golPar 1, cutOff 1
  for (int i = 0; i < 16; ++i) e.decision(unary, 1);  // the whole unary prefix
  for (int i = 0; i < 32; ++i) e.bypass(1);           // one prefix bin too many
  e.bypass(0);
  e.terminate(1);
  return e.take();
}

// A residual block of small values where vector 1's x component is predicted with `pred` and
// `dim` as given (the encoder codes them as they are).
std::vector<uint8_t> predicted_block(int nbr, int len, int32_t pred, int32_t dim) {
  cabac::ResidualBlock r;
  r.nbr = nbr;
  r.len = len;
  r.residual.assign(static_cast<size_t>(nbr) * static_cast<size_t>(len) * 3, 0);
  for (size_t i = 0; i < r.residual.size(); i += 5) r.residual[i] = 1;
  r.gol_par = 2;
  r.cut_off = 2;
  r.pred.assign(static_cast<size_t>(nbr) * 3, 0);
  r.dim = r.pred;
  r.pred[3] = pred;
  r.dim[3] = dim;
  return cabac::encode_residual_block(r);
}

// Where in the broken stream the expected violation is.
using Locate = std::function<StatusOr<size_t>(const std::vector<uint8_t>&)>;

Locate element_at(const std::string& name, int n = 0) {
  return [=](const std::vector<uint8_t>& b) { return offset_of(b, name, n); };
}
Locate payload(const std::string& block) {
  return [=](const std::vector<uint8_t>& b) { return payload_of(b, block); };
}
Locate after(const std::string& size_field) {
  return [=](const std::vector<uint8_t>& b) { return payload_after(b, size_field); };
}

// A weights block of 16-bit weights over `vertices` vertices with that cluster adjacency; only
// vertex 0 has explicit weights, `q`, if any are given.
std::vector<uint8_t> weights_block(std::vector<std::vector<int32_t>> adjacency, size_t vertices,
                                   std::vector<uint32_t> q = {}) {
  cabac::DecodedWeights w;
  w.adjacency = std::move(adjacency);
  w.filter.assign(vertices, 0);
  if (!q.empty()) w.filter[0] = 1;
  w.q = std::move(q);
  return cabac::encode_weights(w, 16);
}

class Suite {
 public:
  Status add(std::string name, StatusOr<std::vector<uint8_t>> bytes, const char* rule,
             std::string element, const Locate& locate, std::string mesh = "") {
    if (!bytes.ok()) return bytes.status();
    FAMC_ASSIGN_OR_RETURN(const size_t at, locate(*bytes));
    out.streams.push_back(
        {std::move(name), std::move(*bytes), std::move(mesh), rule, std::move(element), at});
    return Status();
  }
  Status add(std::string name, StatusOr<std::vector<uint8_t>> bytes, const char* rule,
             std::string element, size_t at, std::string mesh = "") {
    return add(
        std::move(name), std::move(bytes), rule, std::move(element),
        [at](const std::vector<uint8_t>&) { return StatusOr<size_t>(at); }, std::move(mesh));
  }
  InvalidSuite out;
};

}  // namespace

StatusOr<InvalidSuite> make_invalid_streams() {
  const StaticMesh mesh = make_demo_mesh();
  const int V = static_cast<int>(mesh.num_vertices());
  FAMC_ASSIGN_OR_RETURN(const Stream demo_stream, make_demo_stream());
  FAMC_ASSIGN_OR_RETURN(const std::vector<uint8_t> good, written(demo_stream));
  Suite suite;
  StaticMesh no_normals = mesh;
  no_normals.normals.clear();
  suite.out.meshes = {{"no-normals.static.wrl", no_normals},
                      {"extra-normal.static.wrl", with_extra_normal(mesh)},
                      {"unused-vertex.static.wrl", with_unused_vertex(mesh)},
                      {"colours.static.wrl", with_colours(mesh)}};
  // The demo stream with a change to its segment s.
  auto demo_with = [&](size_t s, const std::function<void(AnimationSegment&)>& change) {
    Stream st = demo_stream;
    change(st.segments[s]);
    return written(std::move(st));
  };
  auto patched = [&](size_t at, uint8_t value) {
    std::vector<uint8_t> b = good;
    b[at] = value;
    return b;
  };

  // ---- the syntax
  {
    std::vector<uint8_t> b(good.begin(), good.begin() + 300);
    FAMC_TRY(suite.add("truncated", b, rule::kStreamTruncated, "animationSegmentSize", 4));
  }
  FAMC_TRY(suite.add("bad-start-code", patched(1, good[1] ^ 0x40), rule::kSyntaxStartCode,
                     "startCode", 0));
  {
    auto b = good;
    const uint32_t size = b[4] | b[5] << 8 | b[6] << 16 | static_cast<uint32_t>(b[7]) << 24;
    put_u32(b, 4, size + 1);  // one byte into the next segment
    FAMC_TRY(suite.add("wrong-segment-size", b, rule::kSegmentSize, "animationSegmentSize", 0));
  }
  {
    auto b = good;
    const size_t end = b.size();
    for (int x : {0x12, 0x34, 0x56, 0x78, 0x9A, 0xBC, 0xDE, 0xF0})
      b.push_back(static_cast<uint8_t>(x));
    FAMC_TRY(suite.add("trailing-bytes", b, rule::kStreamTrailingBytes, "startCode", end));
  }
  FAMC_TRY(suite.add("out-of-range-field", patched(10, 5), rule::kSyntaxRange, "maskPred", 10));
  {
    // The weights block of segment 0 with one byte more than its CABAC stream uses.
    auto b = demo_with(0, [](AnimationSegment& s) { s.weights.coded.bytes.push_back(0); });
    FAMC_TRY(
        suite.add("cabac-bytes-left", b, rule::kCabacConsumption, "weights", payload("weights")));
  }
  {
    // A P frame whose reference lies before the first frame: the table's rule LDFrame.1.
    FAMC_ASSIGN_OR_RETURN(size_t at, offset_of(good, "LD.frame.mask16", 1));
    FAMC_TRY(suite.add("reference-before-first-frame",
                       patched(at, static_cast<uint8_t>((good[at] & 0x03) | (3 << 2))), "LDFrame.1",
                       "LD.frame.mask16", at));  // refFrameNumberOffsetDec0 = 3
  }
  FAMC_TRY(suite.add("normals-without-mesh-normals", good, rule::kMeshConsistency, "mask", 9,
                     "no-normals.static.wrl"));
  {
    // 2^30 clusters: refused by DecodeLimits::max_clusters before anything is sized from it.
    FAMC_ASSIGN_OR_RETURN(size_t at, offset_of(good, "partition.numberOfClusters"));
    auto b = good;
    put_u32(b, at, 1u << 30);
    FAMC_TRY(
        suite.add("huge-cluster-count", b, rule::kDecodeLimit, "partition.numberOfClusters", at));
  }
  // Mask bits 3 (other attributes) and 7 (interpolation): no decoding process is defined for
  // them; the reference reads them and decodes nothing behind them, famc rejects them.
  FAMC_TRY(suite.add("other-attributes-animated", patched(9, good[9] | 0x08), rule::kSyntaxRange,
                     "mask.isOtherAttributeAnimated", 9));
  FAMC_TRY(suite.add("interpolation-needed", patched(9, good[9] | 0x80), rule::kSyntaxRange,
                     "mask.isInterpolationNeeded", 9));

  // ---- the table's checks
  {
    // The B frame (coding order 2) with its second reference at offset 0.
    FAMC_ASSIGN_OR_RETURN(size_t at, offset_of(good, "LD.frame.mask16", 2));
    auto b = good;
    b[at + 1] = static_cast<uint8_t>(b[at + 1] & 0x01);  // refFrameNumberOffsetDec1 = 0
    FAMC_TRY(suite.add("b-reference-before-first-frame", b, "LDFrame.2", "LD.frame.mask16", at));
  }
  {
    // Spliced: the DCT segment, then an LD segment that reuses the decomposition of the LD
    // segment cut out between them.
    Stream three = demo_stream;
    AnimationSegment reuse = three.segments[1];
    reuse.LD.newLayeredDecompositionNeeded = 0;
    reuse.LD.layeredDecompositionIsEncoded = 0;
    three.segments.push_back(reuse);
    FAMC_ASSIGN_OR_RETURN(const std::vector<uint8_t> b3, written(three));
    FAMC_ASSIGN_OR_RETURN(size_t second, offset_of(b3, "startCode", 1));
    FAMC_ASSIGN_OR_RETURN(size_t third, offset_of(b3, "startCode", 2));
    std::vector<uint8_t> b(b3.begin(), b3.begin() + static_cast<ptrdiff_t>(second));
    b.insert(b.end(), b3.begin() + static_cast<ptrdiff_t>(third), b3.end());
    FAMC_TRY(suite.add("reused-decomposition-without-one", b, "LDSegment.1", "LD.mask",
                       element_at("LD.mask")));
  }
  {
    // coordResiduals.NLayers 1 under normalResiduals.NLayers 2 (the writer refuses it).
    FAMC_ASSIGN_OR_RETURN(size_t at, offset_of(good, "coordResiduals.NLayers"));
    const auto b = patched(at, 1);
    FAMC_TRY(suite.add("normal-layers-above-coord-layers", b, "AnimationSegment.1",
                       "normalResiduals.NLayers", element_at("normalResiduals.NLayers")));
  }
  {
    // The same for colours, in a segment animating coordinates and colours.
    const StaticMesh coloured = with_colours(mesh);
    demo::Lcg rng;
    SegmentSpec spec;
    spec.normals = false;
    spec.colors = true;
    FAMC_ASSIGN_OR_RETURN(AnimationSegment seg, demo::residual_segment(rng, coloured, spec));
    FAMC_ASSIGN_OR_RETURN(std::vector<uint8_t> b, written(seg));
    FAMC_ASSIGN_OR_RETURN(size_t at, offset_of(b, "coordResiduals.NLayers"));
    b[at] = 1;
    FAMC_TRY(suite.add("colour-layers-above-coord-layers", b, "AnimationSegment.2",
                       "colorResiduals.NLayers", element_at("colorResiduals.NLayers"),
                       "colours.static.wrl"));
  }

  // ---- CABAC streams
  {
    auto b = demo_with(0, [](AnimationSegment& s) {
      s.weights.coded.bytes.resize(s.weights.coded.bytes.size() - 2);
    });
    FAMC_TRY(
        suite.add("cabac-bytes-missing", b, rule::kCabacOverrun, "weights", payload("weights")));
  }
  {
    // The per-normal predictors end with a terminate bin of 0 (then one of 1, to flush).
    auto b = demo_with(0, [&](AnimationSegment& s) {
      cabac::Encoder e;
      cabac::Context ctx = cabac::Context::from_init(cabac::kInit61);
      for (size_t n = 0; n < mesh.num_normals(); ++n)
        cabac::encode_ueg2(e, ctx, static_cast<uint32_t>(2 - n % 3));
      e.terminate(0);
      e.terminate(1);
      s.normalPredictors.bytes = e.take();
    });
    FAMC_TRY(suite.add("cabac-terminate-bin-0", b, rule::kCabacTerminate, "normalPredictors",
                       payload("normalPredictors")));
  }

  // ---- the static mesh
  {
    demo::Lcg rng;
    SegmentSpec spec;
    spec.transform = 2;
    spec.normals = true;
    FAMC_ASSIGN_OR_RETURN(AnimationSegment seg,
                          demo::ld_segment(rng, with_extra_normal(mesh), spec));
    FAMC_TRY(suite.add("ld-normals-not-one-per-vertex", written(seg), rule::kMeshLdOnePerVertex,
                       "mask", element_at("mask"), "extra-normal.static.wrl"));
  }

  // ---- ScalableResiduals units and the residual coder (segment 0, F = 4)
  {
    auto b = demo_with(0, [](AnimationSegment& s) { s.globalMotion.NMaxLayers = 5; });
    FAMC_TRY(suite.add("empty-band", b, rule::kResidualsEmptyBand, "globalMotion.layer[0]",
                       payload("globalMotion.layer[0]")));
  }
  {
    auto b = demo_with(0, [](AnimationSegment& s) {
      s.coordResiduals.max[1] = std::numeric_limits<float>::infinity();
    });
    FAMC_TRY(suite.add("quantisation-range-not-finite", b, rule::kResidualsQuantisationRange,
                       "coordResiduals.max", element_at("coordResiduals.max")));
  }
  {
    auto b = demo_with(
        0, [&](AnimationSegment& s) { s.residualLayer[0].coord.bytes = level_escape_block(V, 2); });
    FAMC_TRY(suite.add("level-escape-too-long", b, rule::kResidualLevelSuffix,
                       "coordResiduals.layer[0]", payload("coordResiduals.layer[0]")));
  }
  {
    auto b = demo_with(0, [&](AnimationSegment& s) {
      s.residualLayer[0].coord.bytes = predicted_block(V, 2, 2, 1);  // vector 1, 2 back
    });
    FAMC_TRY(suite.add("prediction-before-first-vector", b, rule::kResidualPredictionDistance,
                       "coordResiduals.layer[0]", payload("coordResiduals.layer[0]")));
  }
  {
    auto b = demo_with(0, [&](AnimationSegment& s) {
      s.residualLayer[0].coord.bytes = predicted_block(V, 2, 1, 9);  // a step of 2, above 1
    });
    FAMC_TRY(suite.add("prediction-dimension-step", b, rule::kResidualDimensionStep,
                       "coordResiduals.layer[0]", payload("coordResiduals.layer[0]")));
  }
  {
    // Two bands, both "coded", but the stream holds layer 0 only.
    auto b = demo_with(0, [](AnimationSegment& s) {
      demo::Lcg rng;
      s.globalMotion.NMaxLayers = 2;
      s.globalMotion.NLayers = 2;
      s.globalMotion.layer[0].bytes = demo::residuals(rng, 1, kFrames / 2, 200);  // band 0
    });
    FAMC_TRY(suite.add("global-motion-layers", b, rule::kGlobalMotionLayers, "globalMotion.NLayers",
                       element_at("globalMotion.NLayers")));
  }
  {
    auto b = demo_with(0, [](AnimationSegment& s) {
      demo::Lcg rng;
      s.affineTransforms.NMaxLayers = 2;
      s.affineTransforms.NLayers = 2;
      s.affineTransforms.layer[0].bytes = demo::residuals(rng, 8, kFrames / 2, 40);
    });
    FAMC_TRY(suite.add("affine-transforms-layers", b, rule::kAffineTransformsLayers,
                       "affineTransforms.NLayers", element_at("affineTransforms.NLayers")));
  }

  // ---- the skinning model; three clusters where two id bits are needed
  auto three_clusters = [&](const std::function<void(AnimationSegment&)>& change) {
    demo::Lcg rng;
    SegmentSpec spec;
    spec.clusters = 3;
    auto seg = demo::residual_segment(rng, mesh, spec);
    if (!seg.ok()) return StatusOr<std::vector<uint8_t>>(seg.status());
    change(*seg);
    return written(std::move(*seg));
  };
  std::vector<int32_t> labels3(mesh.num_vertices());  // as SegmentSpec::clusters = 3 makes them
  for (size_t v = 0; v < labels3.size(); ++v) {
    const float y = mesh.coords[v][1];
    labels3[v] = y < -0.3f ? 1 : y > 0.3f ? 0 : 2;
  }
  {
    auto b = three_clusters([&](AnimationSegment& s) {
      std::vector<int32_t> l = labels3;
      l[0] = 3;
      s.partition.coded.bytes = cabac::encode_partition(l, 3);
    });
    FAMC_TRY(suite.add("partition-cluster-id", b, rule::kPartitionClusterId, "partition",
                       payload("partition")));
  }
  {
    auto b = demo_with(0, [&](AnimationSegment& s) {
      // The last run three vertices longer.
      std::vector<int32_t> l(mesh.num_vertices());
      for (size_t v = 0; v < l.size(); ++v) l[v] = mesh.coords[v][1] < 0;
      l.insert(l.end(), 3, l.back());
      s.partition.coded.bytes = cabac::encode_partition(l, 2);
    });
    FAMC_TRY(suite.add("partition-past-vertices", b, rule::kPartitionRunLength, "partition",
                       payload("partition")));
  }
  {
    // Cluster 2 (the equator's band) has no vertex: its vertices go to cluster 0.
    auto b = three_clusters([&](AnimationSegment& s) {
      std::vector<int32_t> l = labels3;
      for (int32_t& x : l)
        if (x == 2) x = 0;
      s.partition.coded.bytes = cabac::encode_partition(l, 3);
      s.weights.coded.bytes = weights_block({{0, 2}, {1, 2}, {2, 0, 1}}, l.size());
    });
    FAMC_TRY(suite.add("partition-empty-cluster", b, rule::kPartitionEmptyCluster, "partition",
                       payload("partition")));
  }
  {
    auto b = demo_with(0, [&](AnimationSegment& s) {
      // Cluster 0: 2 neighbours of 2 clusters.
      s.weights.coded.bytes = weights_block({{0, 1, 0}, {1, 0}}, mesh.num_vertices());
    });
    FAMC_TRY(suite.add("weights-neighbour-count", b, rule::kWeightsNeighbourCount, "weights",
                       payload("weights")));
  }
  {
    auto b = three_clusters([&](AnimationSegment& s) {
      // Id 3 of 3 clusters.
      s.weights.coded.bytes = weights_block({{0, 3}, {1, 2}, {2, 0, 1}}, mesh.num_vertices());
    });
    FAMC_TRY(suite.add("weights-neighbour-id", b, rule::kWeightsNeighbourId, "weights",
                       payload("weights")));
  }
  {
    auto b = demo_with(0, [&](AnimationSegment& s) {
      // Vertex 0's weight on its own cluster above 2^15.
      s.weights.coded.bytes = weights_block({{0, 1}, {1, 0}}, mesh.num_vertices(), {40000, 0});
    });
    FAMC_TRY(
        suite.add("weight-above-max", b, rule::kWeightsAboveMax, "weights", payload("weights")));
  }
  {
    auto b = demo_with(
        0, [](AnimationSegment& s) { s.weights.maxw = std::numeric_limits<float>::quiet_NaN(); });
    FAMC_TRY(suite.add("weight-range-not-finite", b, rule::kWeightsRangeFinite, "weights.minw",
                       element_at("weights.minw")));
  }

  // ---- normal prediction
  {
    auto b = demo_with(0, [&](AnimationSegment& s) {
      std::vector<int32_t> p(mesh.num_normals(), 0);
      p[5] = -1;  // code 3
      s.normalPredictors.bytes = cabac::encode_normal_predictors(p);
    });
    FAMC_TRY(suite.add("normal-predictor-code", b, rule::kNormalsPredictorCode, "normalPredictors",
                       payload("normalPredictors")));
  }
  {
    // Only the normals are animated, with skinning (maskPred 1): there is no skinning model.
    demo::Lcg rng;
    SegmentSpec spec;
    spec.coords = false;
    spec.mask_pred = 1;
    FAMC_ASSIGN_OR_RETURN(AnimationSegment seg, demo::residual_segment(rng, mesh, spec));
    FAMC_TRY(suite.add("skinned-normals-without-coordinates", written(seg),
                       rule::kNormalsPredictorWithoutModel, "maskPred", element_at("maskPred")));
  }
  {
    // 19 normals on 18 vertices, skinned: normal 18 has no vertex to take the weights of.
    demo::Lcg rng;
    SegmentSpec spec;
    spec.mask_pred = 1;
    FAMC_ASSIGN_OR_RETURN(AnimationSegment seg,
                          demo::residual_segment(rng, with_extra_normal(mesh), spec));
    FAMC_TRY(suite.add("skinned-normal-without-vertex", written(seg), rule::kNormalsPredictorVertex,
                       "maskPred", element_at("maskPred"), "extra-normal.static.wrl"));
  }

  // ---- the layered decomposition (segment 1 of the demo: two layers, transmitted)
  FAMC_ASSIGN_OR_RETURN(const TransmittedDecomposition transmitted,
                        derive_transmitted_decomposition(mesh, 2));
  auto ld_with = [&](const std::function<void(syntax::LDSegment&)>& change) {
    return demo_with(1, [&](AnimationSegment& s) { change(s.LD); });
  };
  {
    auto b = ld_with([&](syntax::LDSegment& ld) {
      ld.numberOfDecomposedLayers = 1;
      ld.numberOfEncodedLayers = 1;
    });
    FAMC_TRY(suite.add("one-layer-transmitted-decomposition", b, rule::kLdTransmittedLayers,
                       "LD.compressedPartitionBuffer", after("LD.compressedPartitionBufferSize")));
  }
  {
    auto b = ld_with([&](syntax::LDSegment& ld) {
      std::vector<int32_t> ids = transmitted.vertexLayer;
      ids[0] = 3;  // of 3 layers
      ld.numberOfDecomposedLayers = 3;
      ld.compressedPartitionBuffer = cabac::encode_vertex_layers(ids, 3);
    });
    FAMC_TRY(suite.add("vertex-layer-id", b, rule::kLdLayerId, "LD.compressedPartitionBuffer",
                       after("LD.compressedPartitionBufferSize")));
  }
  {
    auto b = ld_with([&](syntax::LDSegment& ld) {
      std::vector<int32_t> ids = transmitted.vertexLayer;
      ids.insert(ids.end(), 2, ids.back());
      ld.compressedPartitionBuffer = cabac::encode_vertex_layers(ids, 2);
    });
    FAMC_TRY(suite.add("vertex-layers-past-vertices", b, rule::kLdLayerRun,
                       "LD.compressedPartitionBuffer", after("LD.compressedPartitionBufferSize")));
  }
  {
    auto b = ld_with([&](syntax::LDSegment& ld) {
      auto modes = transmitted.modesPerLayer;
      modes[1][0] = 8;
      ld.simplificationModeBuffer = cabac::encode_simplification_modes(modes);
    });
    FAMC_TRY(suite.add("simplification-mode-above-7", b, rule::kLdSimplificationMode,
                       "LD.simplificationModeBuffer", after("LD.simplificationModeBufferSize")));
  }
  {
    // The first mode of layer 1, changed to the first one its vertex cannot take.
    auto modes = transmitted.modesPerLayer;
    bool found = false;
    for (size_t i = 0; i < modes[1].size() && !found; ++i)
      for (int32_t m = 0; m <= 7 && !found; ++m) {
        auto tried = modes;
        tried[1][i] = m;
        auto d = decompose_from_transmitted(mesh, 2, transmitted.vertexLayer, tried);
        if (!d.ok() && tagged_rule(d.status().message()) == rule::kLdSimplificationInapplicable) {
          modes = tried;
          found = true;
        }
      }
    if (!found)
      return Status(StatusCode::kInvalidArgument, "no simplification mode fails on the demo mesh");
    auto b = ld_with([&](syntax::LDSegment& ld) {
      ld.simplificationModeBuffer = cabac::encode_simplification_modes(modes);
    });
    FAMC_TRY(suite.add("simplification-mode-inapplicable", b, rule::kLdSimplificationInapplicable,
                       "LD.mask", element_at("LD.mask")));
  }
  {
    // Over a mesh with a vertex no face uses, that vertex put in layer 1 (its mode: 0).
    const StaticMesh unused = with_unused_vertex(mesh);
    demo::Lcg rng;
    SegmentSpec spec;
    spec.transform = 2;
    spec.normals = false;
    FAMC_ASSIGN_OR_RETURN(AnimationSegment seg, demo::ld_segment(rng, unused, spec));
    FAMC_ASSIGN_OR_RETURN(TransmittedDecomposition t, derive_transmitted_decomposition(unused, 2));
    t.vertexLayer.back() = 1;
    t.modesPerLayer[1].push_back(0);  // layer 1 in vertex order: the last vertex last
    seg.LD.compressedPartitionBuffer = cabac::encode_vertex_layers(t.vertexLayer, 2);
    seg.LD.simplificationModeBuffer = cabac::encode_simplification_modes(t.modesPerLayer);
    FAMC_ASSIGN_OR_RETURN(std::vector<uint8_t> b, written(seg));
    FAMC_TRY(suite.add("unconnected-vertex-in-layer", b, rule::kLdUnconnectedVertex, "LD.mask",
                       element_at("LD.mask"), "unused-vertex.static.wrl"));
  }
  {
    auto b = ld_with([](syntax::LDSegment& ld) { ld.frame[0].buffer.push_back(0); });
    FAMC_TRY(suite.add("ld-buffer-bytes-left", b, rule::kLdBufferSize, "LD.frame.buffer",
                       after("LD.frame.bufSize")));
  }
  {
    auto b = ld_with([](syntax::LDSegment& ld) { ld.frame[1].frameNumberOffsetDis = 10; });
    FAMC_TRY(suite.add("display-index-out-of-range", b, rule::kLdDisplayIndex,
                       "LD.frame.frameNumberOffsetDis",
                       element_at("LD.frame.frameNumberOffsetDis", 1)));
  }
  {
    // Lifting + LD: an I-frame value of 2^31 - 2 (as float, 2^31) for the lifting's int32.
    demo::Lcg rng;
    SegmentSpec spec;
    spec.transform = 3;
    spec.normals = false;
    FAMC_ASSIGN_OR_RETURN(
        AnimationSegment seg,
        demo::ld_segment(rng, mesh, spec,
                         [](size_t frame, size_t layer, int, std::vector<int32_t>& r) {
                           if (frame == 0 && layer == 0)
                             r[0] = std::numeric_limits<int32_t>::max() - 1;
                         }));
    FAMC_ASSIGN_OR_RETURN(std::vector<uint8_t> b, written(seg));
    FAMC_TRY(suite.add("lossless-value-out-of-range", b, rule::kLdLosslessRange, "LD.mask",
                       element_at("LD.mask")));
  }
  {
    // Frame 0, layer 0: one significant residual whose 31 magnitude bit-planes are all 1.
    FAMC_ASSIGN_OR_RETURN(
        const auto decomposition,
        decompose_from_transmitted(mesh, 2, transmitted.vertexLayer, transmitted.modesPerLayer));
    Stream st = demo_stream;
    syntax::LDFrame& frame = st.segments[1].LD.frame[0];
    frame.buffer.clear();
    syntax_rt::SyntaxWriter writer(frame.buffer);
    for (size_t l = 0; l < 2; ++l) {
      const size_t n = decomposition.layers[l].vertices.size();
      std::vector<int32_t> r(3 * n, 0);
      if (l == 0) r[0] = 1;
      const cabac::Vx3Streams v = cabac::encode_vx3(r, 61, 61, nullptr, 61);
      syntax::LDLayerBuffer layer;
      layer.coord.sigMapInitProb = 61;
      layer.coord.sigMapAndSigns = v.sig_map_and_signs;
      layer.coord.absInitProb = 61;
      layer.coord.numberOfAbsValuesBitPlanes =
          static_cast<uint8_t>(v.number_of_abs_values_bit_planes);
      layer.coord.absValuesMinusOne = v.abs_values;
      if (l == 0) {
        cabac::Encoder e;
        cabac::Context ctx = cabac::Context::from_init(61);
        for (int bp = 0; bp < 31; ++bp) e.decision(ctx, 1);
        e.terminate(1);
        layer.coord.numberOfAbsValuesBitPlanes = 31;
        layer.coord.absValuesMinusOne = e.take();
      }
      FAMC_TRY(syntax::visit(writer, layer, static_cast<int64_t>(n), 1, 0, 0, 0, 0, 0));
    }
    FAMC_ASSIGN_OR_RETURN(std::vector<uint8_t> b, written(st));
    // The stream follows its u8 plane count, which the buffer's reader traces.
    FAMC_ASSIGN_OR_RETURN(const size_t buffer_at, payload_after(b, "LD.frame.bufSize"));
    Finder planes("LD.coord.numberOfAbsValuesBitPlanes", 0);
    const Status parsed = parse_ld_frame_buffer(frame, buffer_at, ld_layer_sizes(decomposition), 2,
                                                {true, false, false}, &planes)
                              .status();
    FAMC_ASSIGN_OR_RETURN(const size_t planes_at, planes.found(parsed));
    FAMC_TRY(suite.add("magnitude-above-31-bits", b, rule::kVx3Magnitude,
                       "LD.coord.absValuesMinusOne", planes_at + 1));
  }
  return std::move(suite.out);
}

}  // namespace famc
