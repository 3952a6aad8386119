#include "codec/demo_stream.h"

namespace famc {

namespace {

syntax::CabacBlock block(size_t n, uint8_t seed) {
  syntax::CabacBlock b;
  for (size_t i = 0; i < n; ++i) b.bytes.push_back(static_cast<uint8_t>(seed + 37 * i));
  return b;
}

syntax::ScalableResiduals unit(uint8_t nbits, float scale, uint8_t layers, size_t inline_layers,
                               uint8_t seed) {
  syntax::ScalableResiduals u;
  u.nbits = nbits;
  u.max = {scale, 2 * scale, 0.5f * scale};
  u.min = {0, 0, 0};
  u.NMaxLayers = layers;
  u.NLayers = layers;
  for (size_t l = 0; l < inline_layers; ++l) u.layer.push_back(block(12, seed));
  return u;
}

void header(syntax::AnimationSegment& s, uint8_t transform, uint32_t frames, uint32_t t0) {
  s.isCoordAnimated = 1;
  s.transformType = transform;
  s.numberOfFrames = frames + 1;
  for (uint32_t f = 0; f < frames; ++f) s.timeFrame.push_back(t0 + 40 * f);
  s.globalMotion = unit(16, 12.5f, 1, 1, 1);
  s.partition.numberOfClusters = 2;
  s.partition.coded = block(6, 2);
  s.affineTransforms = unit(12, 3.25f, 1, 1, 3);
  s.weights.nbits = 16;
  s.weights.minw = -0.125f;
  s.weights.maxw = 1.0f;
  s.weights.coded = block(9, 4);
}

}  // namespace

Stream make_demo_stream() {
  Stream stream;
  // Segment 0: DCT, coordinates and normals, per-normal predictors, two quality layers.
  syntax::AnimationSegment dct;
  header(dct, 1, 4, 0);
  dct.isNormalAnimated = 1;
  dct.maskPred = 3;
  dct.normalPredictors = block(5, 5);
  dct.coordResiduals = unit(10, 0.75f, 2, 0, 6);
  dct.normalResiduals = unit(8, 0.0625f, 2, 0, 7);
  for (int64_t l = 0; l < 2; ++l) {
    syntax::ResidualLayer layer;
    layer.coord = block(20 + static_cast<size_t>(l), 8);
    layer.normal = block(10 + static_cast<size_t>(l), 9);
    dct.residualLayer.push_back(layer);
  }
  stream.segments.push_back(dct);

  // Segment 1: LD, two spatial layers, decomposition transmitted, I P B P frames.
  syntax::AnimationSegment ld;
  header(ld, 2, 4, 160);
  ld.LD.newLayeredDecompositionNeeded = 1;
  ld.LD.layeredDecompositionIsEncoded = 1;
  ld.LD.numberOfDecomposedLayers = 2;
  ld.LD.compressedPartitionBuffer = block(7, 10).bytes;
  ld.LD.simplificationModeBuffer = block(5, 11).bytes;
  ld.LD.numberOfEncodedLayers = 2;
  ld.LD.coordsQuantizationStep = 0.001953125;
  struct FrameSpec {
    int8_t offset;
    uint8_t type, ref0, ref1;
  };
  const FrameSpec frames[] = {{0, 0, 0, 0}, {2, 1, 1, 0}, {-1, 2, 2, 1}, {2, 1, 2, 0}};
  for (const FrameSpec& f : frames) {
    syntax::LDFrame fr;
    fr.frameNumberOffsetDis = f.offset;
    fr.frameType = f.type;
    fr.refFrameNumberOffsetDec0 = f.ref0;
    fr.refFrameNumberOffsetDec1 = f.ref1;
    fr.coordPredMode = 1;
    fr.normalPredMode = 1;
    fr.buffer = block(14, static_cast<uint8_t>(12 + f.type)).bytes;
    ld.LD.frame.push_back(fr);
  }
  stream.segments.push_back(ld);
  return stream;
}

StatusOr<std::vector<uint8_t>> write_demo_stream() {
  Stream stream = make_demo_stream();
  StreamState state;
  for (AnimationSegment& seg : stream.segments) {
    FAMC_TRY(finalize_sizes(seg, state));
    state.advance(seg);
  }
  std::vector<uint8_t> bytes;
  FAMC_TRY(write_stream(stream, bytes));
  return bytes;
}

}  // namespace famc
