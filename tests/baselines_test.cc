// The practical baselines of famc rd: meshopt morph targets within the max error asked for,
// decoded back to the animation's vertex order, smaller at a coarser error; Draco per frame
// within its quantisation step.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "codec/mesh/draco_frames.h"
#include "codec/mesh/meshopt_frames.h"
#include "codec/mesh/synthetic_animation.h"

namespace famc {
namespace {

Animation shape(const char* name, size_t vertices, size_t frames) {
  SyntheticOptions o;
  o.vertices = vertices;
  o.frames = frames;
  auto a = synthetic_animation(name, o);
  EXPECT_TRUE(a.ok()) << a.status().message();
  return a.ok() ? *a : Animation{};
}

double largest_error(const Animation& a, const std::vector<float>& decoded) {
  EXPECT_EQ(decoded.size(), a.coords.size());
  double e = 0;
  for (size_t i = 0; i < std::min(decoded.size(), a.coords.size()); ++i)
    e = std::max(e, std::fabs(double(decoded[i]) - double(a.coords[i])));
  return e;
}

TEST(MeshoptFrames, StaysWithinTheMaxErrorAndShrinksWithIt) {
  for (const char* name : {"cloth", "jelly"}) {
    SCOPED_TRACE(name);
    const Animation a = shape(name, 600, 20);
    size_t previous = SIZE_MAX;
    for (double e : {1e-4, 1e-3, 1e-2}) {
      auto m = meshopt_frames(a, e);
      ASSERT_TRUE(m.ok()) << m.status().message();
      EXPECT_LE(largest_error(a, m->coords), e);
      EXPECT_GT(largest_error(a, m->coords), e / 4) << "on the grid asked for, not finer";
      EXPECT_NEAR(m->step, 2 * e, 1e-2 * e);  // less a float rounding margin
      EXPECT_GT(m->bytes, 0u);
      EXPECT_GT(m->mesh_bytes, 0u);
      EXPECT_LT(m->bytes, previous);
      previous = m->bytes;
    }
  }
}

TEST(MeshoptFrames, WideDeltasTakeWiderTargets) {
  // At a fine grid the waves' deltas pass 127 levels: 16-bit targets, still exact on the grid.
  const Animation a = shape("waves", 300, 6);
  auto fine = meshopt_frames(a, 1e-5), coarse = meshopt_frames(a, 1e-2);
  ASSERT_TRUE(fine.ok() && coarse.ok());
  EXPECT_LE(largest_error(a, fine->coords), 1e-5);
  EXPECT_GT(fine->bytes, 2 * coarse->bytes);
}

TEST(MeshoptFrames, RejectsWhatItCannotCode) {
  Animation a = shape("cloth", 0, 3);
  EXPECT_FALSE(meshopt_frames(a, 0).ok());
  EXPECT_FALSE(meshopt_frames(a, 1e-12).ok()) << "below float precision";
  a.mesh.faces.clear();
  EXPECT_FALSE(meshopt_frames(a, 1e-3).ok());
}

TEST(DracoFrames, StaysWithinHalfItsStep) {
  const Animation a = shape("noise", 400, 4);
  auto d = draco_frames(a, 11);
  ASSERT_TRUE(d.ok()) << d.status().message();
  EXPECT_GT(d->bytes, 0u);
  // Half the step over the largest extent of a frame (the sphere's is about 2.6).
  EXPECT_LE(largest_error(a, d->coords), 0.5 * 3.0 / 2047);
}

}  // namespace
}  // namespace famc
