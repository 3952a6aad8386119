// The LD predictors and frame reconstruction on hand-made decompositions, with the expected
// values worked out by hand from spec §4.3.

#include <gtest/gtest.h>

#include <cmath>

#include "codec/ld/ld_reconstruction.h"

namespace famc {
namespace {

// Layer 0: v0 (no from), v1 (from v0), v2 (from v0, v1); layer 1: v3 (from v0, v1, v2).
LayeredDecomposition tiny() {
  LayeredDecomposition d;
  d.vertexLayer = {0, 0, 0, 1};
  d.layers.resize(2);
  d.layers[0].vertices = {0, 1, 2};
  d.layers[0].from = {{}, {0}, {0, 1}};
  d.layers[1].vertices = {3};
  d.layers[1].from = {{0, 1, 2}};
  return d;
}

syntax::LDFrame frame(int8_t offset, uint8_t type, uint8_t ref0, uint8_t ref1, uint8_t mode) {
  syntax::LDFrame f;
  f.frameNumberOffsetDis = offset;
  f.frameType = type;
  f.refFrameNumberOffsetDec0 = ref0;
  f.refFrameNumberOffsetDec1 = ref1;
  f.coordPredMode = mode;
  return f;
}

LDFrameContent content(std::vector<int32_t> layer0, std::vector<int32_t> layer1) {
  LDFrameContent c;
  c.coord.push_back({std::move(layer0), {}});
  c.coord.push_back({std::move(layer1), {}});
  return c;
}

TEST(LdReconstruction, DeltaAndLinearOverIPB) {
  syntax::LDSegment ld;
  // Coding order: I at display 0, P at display 2 (ref: I), B at display 1 (refs: P, I).
  ld.frame = {frame(0, 0, 0, 0, 1), frame(2, 1, 1, 0, 1), frame(-1, 2, 1, 2, 0)};
  std::vector<LDFrameContent> c = {
      content({4, 0, 0, 2, 2, 0, 0, 6, 0}, {1, 1, 1}),
      content({1, 0, 0, 0, 1, 0, 0, 0, 1}, {0, 0, 0}),
      content({0, 0, 0, 0, 0, 0, 0, 0, 0}, {2, 0, 0}),
  };
  auto rec = reconstruct_ld_attribute(ld, c, tiny(), 4, LDAttribute::kCoord, 0.5, false);
  ASSERT_TRUE(rec.ok()) << rec.status().message();
  // I, linear: v0 = 0 + (4,0,0)/2; v1 = mean(v0) + (2,2,0)/2 = (3,1,0); v2 = mean(v0,v1) +
  // (0,3,0) = (2.5,3.5,0); v3 = mean(v0..v2) + (.5,.5,.5) = (2.5+.5, 1.5+.5, 0+.5).
  EXPECT_EQ(rec->at(0, 0), (Vec3d{2, 0, 0}));
  EXPECT_EQ(rec->at(0, 1), (Vec3d{3, 1, 0}));
  EXPECT_EQ(rec->at(0, 2), (Vec3d{2.5, 3.5, 0}));
  EXPECT_EQ(rec->at(0, 3), (Vec3d{3, 2, 0.5}));
  // P (display 2), linear from display 0: v0 (no from) = 0 + (v0_r - 0) + (.5,0,0) = (2.5,0,0);
  // v1 = v0 + (v1_r - v0_r) + (0,.5,0) = (3.5,1.5,0); v2 = mean(v0,v1) + (v2_r - mean_r) +
  // (0,0,.5) = (3,.75,0) + (0,3,0) + (0,0,.5); v3 = mean + (v3_r - mean_r) with residual 0.
  EXPECT_EQ(rec->at(2, 0), (Vec3d{2.5, 0, 0}));
  EXPECT_EQ(rec->at(2, 1), (Vec3d{3.5, 1.5, 0}));
  EXPECT_EQ(rec->at(2, 2), (Vec3d{3, 3.75, 0.5}));
  const Vec3d m2{(2.5 + 3.5 + 3) / 3, (0 + 1.5 + 3.75) / 3, 0.5 / 3};
  const Vec3d m0{2.5, 1.5, 0};
  for (int k = 0; k < 3; ++k)
    EXPECT_DOUBLE_EQ(rec->at(2, 3)[static_cast<size_t>(k)],
                     m2[static_cast<size_t>(k)] + rec->at(0, 3)[static_cast<size_t>(k)] -
                         m0[static_cast<size_t>(k)]);
  // B (display 1), delta: the average of the two references, v3 plus (1,0,0).
  for (int v = 0; v < 3; ++v)
    for (int k = 0; k < 3; ++k)
      EXPECT_DOUBLE_EQ(rec->at(1, static_cast<size_t>(v))[static_cast<size_t>(k)],
                       0.5 * (rec->at(2, static_cast<size_t>(v))[static_cast<size_t>(k)] +
                              rec->at(0, static_cast<size_t>(v))[static_cast<size_t>(k)]));
  EXPECT_DOUBLE_EQ(rec->at(1, 3)[0], 0.5 * (rec->at(2, 3)[0] + rec->at(0, 3)[0]) + 1.0);
}

TEST(LdReconstruction, LosslessRoundsThePredictionHalfUp) {
  syntax::LDSegment ld;
  ld.frame = {frame(0, 0, 0, 0, 1)};
  std::vector<LDFrameContent> c = {content({3, 0, 0, 0, 1, 0, 0, 0, 0}, {0, 0, 0})};
  auto rec = reconstruct_ld_attribute(ld, c, tiny(), 4, LDAttribute::kCoord, 123.0, true);
  ASSERT_TRUE(rec.ok());
  EXPECT_EQ(rec->at(0, 0), (Vec3d{3, 0, 0}));  // step ignored
  EXPECT_EQ(rec->at(0, 1), (Vec3d{3, 1, 0}));  // mean (3,0,0), residual (0,1,0)
  EXPECT_EQ(rec->at(0, 2), (Vec3d{3, 1, 0}));  // mean (3,.5,0) rounds to (3,1,0)
  EXPECT_EQ(rec->at(0, 3), (Vec3d{3, 1, 0}));  // mean (3,2/3,0) rounds to (3,1,0)
}

// The non-linear predictor is invariant under a rotation of the neighbourhood: when frame 1's
// neighbours are frame 0's turned by 90 degrees about z, v3's prediction is v3 turned too.
TEST(LdReconstruction, NonLinearPredictionFollowsTheLocalFrame) {
  LayeredDecomposition d;
  d.vertexLayer = {0, 0, 0, 1};
  d.layers.resize(2);
  d.layers[0].vertices = {0, 1, 2};
  d.layers[0].from = {{}, {}, {}};  // coded directly (delta from 0 in the I frame)
  d.layers[1].vertices = {3};
  d.layers[1].from = {{0, 1, 2}};
  syntax::LDSegment ld;
  ld.frame = {frame(0, 0, 0, 0, 0), frame(1, 1, 1, 0, 2)};
  ld.frame[1].coordPredMode = 2;  // non-linear for every vertex of the P frame
  // Frame 0: a triangle in the xy plane and v3 above it; frame 1 (delta for layer 0 since
  // its from lists are empty: mean 0, so the values are the residuals, rotated).
  std::vector<LDFrameContent> c = {content({4, 1, 0, -1, 4, 0, -3, -5, 0}, {1, 2, 4}),
                                   content({0, 0, 0, 0, 0, 0, 0, 0, 0}, {0, 0, 0})};
  // Layer 0 of the P frame: non-linear with no 'from' gives the reference value itself
  // (mean 0, no reprojection): set the rotated positions through the residuals instead.
  const int rot[3][2] = {{4, 1}, {-1, 4}, {-3, -5}};  // (x, y) at frame 0, mean 0
  for (int v = 0; v < 3; ++v) {
    const int x = rot[v][0], y = rot[v][1];
    // rotated by 90 degrees: (-y, x); residual = rotated - reference value
    c[1].coord[0].r[3 * static_cast<size_t>(v)] = -y - x;
    c[1].coord[0].r[3 * static_cast<size_t>(v) + 1] = x - y;
  }
  auto rec = reconstruct_ld_attribute(ld, c, d, 4, LDAttribute::kCoord, 1.0, false);
  ASSERT_TRUE(rec.ok()) << rec.status().message();
  const Vec3d v3_0 = rec->at(0, 3);  // mean 0 + residual (1, 2, 4)
  const Vec3d v3_1 = rec->at(1, 3);
  EXPECT_NEAR(v3_1[0], -v3_0[1], 1e-12);
  EXPECT_NEAR(v3_1[1], v3_0[0], 1e-12);
  EXPECT_NEAR(v3_1[2], v3_0[2], 1e-12);
  EXPECT_EQ(v3_0, (Vec3d{1, 2, 4}));
  // The linear predictor would have kept (1, 2, 4): the local frame matters here.
  EXPECT_GT(std::fabs(v3_1[0] - 1), 1.0);
}

TEST(LdReconstruction, BadDisplayOrderIsRejected) {
  syntax::LDSegment ld;
  ld.frame = {frame(0, 0, 0, 0, 0), frame(0, 1, 1, 0, 0)};  // display 0 twice
  auto order = ld_display_order(ld);
  ASSERT_FALSE(order.ok());
  EXPECT_NE(order.status().message().find("LD.frame[1].frameNumberOffsetDis"), std::string::npos);
  ld.frame[1].frameNumberOffsetDis = 5;  // outside the 2 frames
  EXPECT_FALSE(ld_display_order(ld).ok());
}

}  // namespace
}  // namespace famc
