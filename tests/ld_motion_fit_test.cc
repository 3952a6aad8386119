// The affine transforms fitted for the LD modes (codec/encoder/ld_motion_fit): they minimise
// what the linear LD predictor leaves of the motion residual, which the position fit does not.

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "codec/decoder/global_motion.h"
#include "codec/encoder/ld_encoder.h"
#include "codec/encoder/ld_motion_fit.h"
#include "codec/encoder/motion_segmentation.h"
#include "codec/ld/layered_decomposition.h"
#include "codec/mesh/synthetic_animation.h"

namespace famc {
namespace {

using encoder::AffineFit;

struct Case {
  Animation anim;
  std::vector<Vec3f> x0c;
  std::vector<float> y;  // frames 1..F less their barycentre
  int frames = 0;
  LayeredDecomposition d;
  std::vector<encoder::LDFrameRef> order;
};

Case make_case(const std::string& shape, int layers, int b_frames) {
  Case c;
  SyntheticOptions so;
  so.frames = 12;
  auto a = synthetic_animation(shape, so);
  EXPECT_TRUE(a.ok()) << a.status().message();
  c.anim = std::move(*a);
  const size_t V = c.anim.vertices();
  c.x0c = decoder::centred(c.anim.mesh.coords, decoder::barycentre(c.anim.mesh.coords));
  c.frames = static_cast<int>(c.anim.frames) - 1;
  for (size_t f = 1; f < c.anim.frames; ++f) {
    std::vector<Vec3f> p(V);
    const float* x = c.anim.frame_coords(f);
    for (size_t v = 0; v < V; ++v) p[v] = {x[3 * v], x[3 * v + 1], x[3 * v + 2]};
    const Vec3f g = decoder::barycentre(p);
    for (size_t v = 0; v < V; ++v)
      for (size_t k = 0; k < 3; ++k) c.y.push_back(p[v][k] - g[k]);
  }
  auto d = decompose_from_connectivity(c.anim.mesh, layers);
  EXPECT_TRUE(d.ok()) << d.status().message();
  c.d = std::move(*d);
  auto headers = encoder::ld_frame_order(c.frames, -1, b_frames, true);
  EXPECT_TRUE(headers.ok()) << headers.status().message();
  c.order = encoder::ld_frame_refs(*headers);
  return c;
}

// Sum over frames and coded vertices of |what the linear LD predictor leaves|^2, computed
// on the unquantised residuals y - model (the quantity the LD fit minimises).
double ld_energy(const Case& c, const std::vector<int32_t>& labels, int K,
                 const std::vector<AffineFit>& fits) {
  const size_t V = c.x0c.size(), F = static_cast<size_t>(c.frames);
  std::vector<double> e(F * V * 3);
  for (size_t f = 0; f < F; ++f)
    for (size_t v = 0; v < V; ++v) {
      const double* m = fits[f * static_cast<size_t>(K) + static_cast<size_t>(labels[v])].m;
      for (size_t k = 0; k < 3; ++k)
        e[(f * V + v) * 3 + k] = double(c.y[(f * V + v) * 3 + k]) -
                                 (m[4 * k] * c.x0c[v][0] + m[4 * k + 1] * c.x0c[v][1] +
                                  m[4 * k + 2] * c.x0c[v][2] + m[4 * k + 3]);
    }
  auto signal = [&](const encoder::LDFrameRef& fr, size_t u, size_t k) {
    const size_t f = static_cast<size_t>(fr.display);
    double s = e[(f * V + u) * 3 + k];
    if (fr.type == 1) s -= e[(static_cast<size_t>(fr.r0) * V + u) * 3 + k];
    if (fr.type == 2)
      s -= 0.5 * (e[(static_cast<size_t>(fr.r0) * V + u) * 3 + k] +
                  e[(static_cast<size_t>(fr.r1) * V + u) * 3 + k]);
    return s;
  };
  double total = 0;
  for (const encoder::LDFrameRef& fr : c.order)
    for (const LDLayer& layer : c.d.layers)
      for (size_t i = 0; i < layer.vertices.size(); ++i) {
        const auto v = static_cast<size_t>(layer.vertices[i]);
        for (size_t k = 0; k < 3; ++k) {
          double r = signal(fr, v, k);
          if (!layer.from[i].empty()) {
            double mean = 0;
            for (int32_t u : layer.from[i]) mean += signal(fr, static_cast<size_t>(u), k);
            r -= mean / static_cast<double>(layer.from[i].size());
          }
          total += r * r;
        }
      }
  return total;
}

TEST(LdMotionFit, LeavesLessToTheLinearPredictorThanThePositionFit) {
  for (const char* shape : {"tube", "twist", "flag"}) {
    for (int K : {1, 3}) {
      SCOPED_TRACE(std::string(shape) + " K=" + std::to_string(K));
      const Case c = make_case(shape, 2, 3);
      auto labels = encoder::segment_by_motion(c.x0c, c.y.data(), c.frames, c.anim.mesh.faces, K);
      ASSERT_TRUE(labels.ok()) << labels.status().message();
      auto position = encoder::fit_cluster_affines(c.x0c, c.y.data(), c.frames, *labels, K);
      ASSERT_TRUE(position.ok());
      auto ld = encoder::fit_affines_for_ld(c.x0c, c.y.data(), c.frames, *labels, K, c.d,
                                            c.d.layers.size(), c.order);
      ASSERT_TRUE(ld.ok()) << ld.status().message();
      const double before = ld_energy(c, *labels, K, *position);
      const double after = ld_energy(c, *labels, K, *ld);
      EXPECT_LT(after, 0.9 * before) << before << " -> " << after;
    }
  }
}

TEST(LdMotionFit, RobustFitStillBeatsThePositionFit) {
  const Case c = make_case("tube", 1, 7);
  const std::vector<int32_t> labels(c.x0c.size(), 0);
  auto position = encoder::fit_cluster_affines(c.x0c, c.y.data(), c.frames, labels, 1);
  auto robust =
      encoder::fit_affines_for_ld(c.x0c, c.y.data(), c.frames, labels, 1, c.d, 1, c.order, 1e-3);
  ASSERT_TRUE(position.ok() && robust.ok());
  EXPECT_LT(ld_energy(c, labels, 1, *robust), ld_energy(c, labels, 1, *position));
}

TEST(LdMotionFit, RejectsInputsThatDoNotMatch) {
  const Case c = make_case("blob", 1, 1);
  const std::vector<int32_t> labels(c.x0c.size(), 0);
  std::vector<encoder::LDFrameRef> short_order(c.order.begin(), c.order.end() - 1);
  EXPECT_FALSE(
      encoder::fit_affines_for_ld(c.x0c, c.y.data(), c.frames, labels, 1, c.d, 1, short_order)
          .ok());
  EXPECT_FALSE(encoder::fit_affines_for_ld(c.x0c, c.y.data(), c.frames, labels, 1, c.d, 2,
                                           c.order)
                   .ok());  // one layer decomposed, two coded
  const std::vector<int32_t> few(c.x0c.size() - 1, 0);
  EXPECT_FALSE(
      encoder::fit_affines_for_ld(c.x0c, c.y.data(), c.frames, few, 1, c.d, 1, c.order).ok());
}

}  // namespace
}  // namespace famc
