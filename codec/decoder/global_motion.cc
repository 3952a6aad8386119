#include "codec/decoder/global_motion.h"

namespace famc::decoder {

Vec3f barycentre(const std::vector<Vec3f>& coords) {
  Vec3f g = {0.0f, 0.0f, 0.0f};
  for (const Vec3f& p : coords)
    for (int c = 0; c < 3; ++c) g[c] += p[c];
  const float n = static_cast<float>(coords.size());
  for (int c = 0; c < 3; ++c) g[c] /= n;
  return g;
}

std::vector<Vec3f> centred(const std::vector<Vec3f>& coords, const Vec3f& g0) {
  std::vector<Vec3f> out(coords.size());
  for (size_t v = 0; v < coords.size(); ++v)
    for (int c = 0; c < 3; ++c) out[v][c] = coords[v][c] - g0[c];
  return out;
}

std::vector<Vec3f> trajectory_from_samples(const std::vector<float>& samples) {
  std::vector<Vec3f> g(samples.size() / 3);
  for (size_t f = 0; f < g.size(); ++f)
    g[f] = {samples[3 * f], samples[3 * f + 1], samples[3 * f + 2]};
  return g;
}

}  // namespace famc::decoder
