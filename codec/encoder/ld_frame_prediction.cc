#include "codec/encoder/ld_frame_prediction.h"

#include <algorithm>

#include "codec/ld/local_frame.h"

namespace famc::encoder {

namespace {

using ld::add;
using ld::dot;
using ld::scale;
using ld::sub;
using Basis = ld::LocalBasis;
using ld::local_basis;

// Mean of the `from` values of `values` (0 when there are none).
template <class At>
Vec3d mean_of(const std::vector<int32_t>& from, At at) {
  Vec3d m{0, 0, 0};
  if (from.empty()) return m;
  for (int32_t u : from) m = add(m, at(static_cast<size_t>(u)));
  const double n = static_cast<double>(from.size());
  return {m[0] / n, m[1] / n, m[2] / n};
}

}  // namespace

void LDFramePredictor::keep_references(const std::vector<LDFrameRef>& order) {
  keep_ = true;
  int frames = 0;
  for (const LDFrameRef& fr : order) frames = std::max(frames, fr.display + 1);
  kept_.assign(static_cast<size_t>(frames), Table());
  uses_left_.assign(static_cast<size_t>(frames), 0);
  release_.clear();
  for (const LDFrameRef& fr : order) {
    if (fr.type >= 1) ++uses_left_[static_cast<size_t>(fr.r0)];
    if (fr.type == 2) ++uses_left_[static_cast<size_t>(fr.r1)];
  }
}

void LDFramePredictor::fill(Table& t, const LDSignal& rec, const LayeredDecomposition& d,
                            size_t coded_layers, int r, unsigned wanted) const {
  size_t count = 0;
  for (size_t l = 0; l < coded_layers; ++l) count += d.layers[l].vertices.size();
  t.refs.resize(count);
  t.wanted = wanted;
  const bool means = wanted & (kLDLinear | kLDNonLinear), bases = wanted & kLDNonLinear;
  size_t k = 0;
  for (size_t l = 0; l < coded_layers; ++l) {
    const LDLayer& layer = d.layers[l];
    for (size_t i = 0; i < layer.vertices.size(); ++i) {
      Reference& ref = t.refs[k++];
      const std::vector<int32_t>& from = layer.from[i];
      ref.rotated = false;
      ref.value = rec.at(r, static_cast<size_t>(layer.vertices[i]));
      if (!means) continue;
      ref.mean = mean_of(from, [&](size_t u) -> const Vec3d& { return rec.at(r, u); });
      ref.offset = sub(ref.value, ref.mean);
      if (bases && from.size() >= 3) {
        const Basis br = local_basis(ref.mean, rec.at(r, static_cast<size_t>(from[0])),
                                     rec.at(r, static_cast<size_t>(from[1])));
        ref.rotated = !br.canonical;
        if (ref.rotated)
          ref.local = {dot(ref.offset, br.x), dot(ref.offset, br.y), dot(ref.offset, br.z)};
      }
    }
  }
}

void LDFramePredictor::prepare(const LDSignal& rec, const LayeredDecomposition& d,
                               size_t coded_layers, const LDFrameRef& fr, unsigned wanted) {
  // The frame prepared before is coded: what only it still needed goes.
  for (int r : release_) kept_[static_cast<size_t>(r)] = Table();
  release_.clear();
  type_ = fr.type;
  size_t count = 0;
  for (size_t l = 0; l < coded_layers; ++l) count += d.layers[l].vertices.size();
  vertices_.resize(count);
  const int refs[2] = {fr.r0, fr.r1};
  const Reference* table[2] = {nullptr, nullptr};
  for (int j = 0; j < fr.type && j < 2; ++j) {
    const size_t r = static_cast<size_t>(refs[j]);
    Table* t = &scratch_[j];
    if (keep_ && r < kept_.size()) {
      t = &kept_[r];
      if (--uses_left_[r] <= 0) release_.push_back(refs[j]);
    }
    if (t != &scratch_[j] && !t->refs.empty() && (t->wanted & wanted) == wanted) {
      table[j] = t->refs.data();
      continue;
    }
    fill(*t, rec, d, coded_layers, refs[j], t == &scratch_[j] ? wanted : wanted | t->wanted);
    table[j] = t->refs.data();
  }
  const bool means = wanted & (kLDLinear | kLDNonLinear);
  size_t k = 0;
  for (size_t l = 0; l < coded_layers; ++l) {
    const LDLayer& layer = d.layers[l];
    for (size_t i = 0; i < layer.vertices.size(); ++i, ++k) {
      Vertex& v = vertices_[k];
      v.from = &layer.from[i];
      for (int j = 0; j < fr.type && j < 2; ++j) v.ref[j] = &table[j][k];
      if (fr.type == 2) {
        const Reference &r0 = *v.ref[0], &r1 = *v.ref[1];
        v.delta = scale(add(r0.value, r1.value), 0.5);
        if (means) v.linear_b = scale(sub(add(sub(r0.value, r0.mean), r1.value), r1.mean), 0.5);
      } else if (fr.type == 1) {
        v.delta = v.ref[0]->value;
      } else {
        v.delta = {0, 0, 0};
      }
    }
  }
}

void LDFramePredictor::predict(size_t k, unsigned wanted, const Vec3d* cur, Vec3d out[3]) const {
  const Vertex& v = vertices_[k];
  if (wanted & kLDDelta) out[0] = v.delta;
  if (!(wanted & (kLDLinear | kLDNonLinear))) return;
  const std::vector<int32_t>& from = *v.from;
  const Vec3d m = mean_of(from, [&](size_t u) -> const Vec3d& { return cur[u]; });
  if (type_ == 0) {
    out[1] = out[2] = m;
    return;
  }
  if (wanted & kLDLinear)
    out[1] = type_ == 1 ? sub(add(m, v.ref[0]->value), v.ref[0]->mean) : add(m, v.linear_b);
  if (!(wanted & kLDNonLinear)) return;
  Basis bf;
  if (from.size() >= 3)
    bf = local_basis(m, cur[static_cast<size_t>(from[0])], cur[static_cast<size_t>(from[1])]);
  auto rotated = [&](const Reference& ref) {
    if (bf.canonical || !ref.rotated) return add(m, ref.offset);
    return add(m, add(add(scale(bf.x, ref.local[0]), scale(bf.y, ref.local[1])),
                      scale(bf.z, ref.local[2])));
  };
  out[2] =
      type_ == 1 ? rotated(*v.ref[0]) : scale(add(rotated(*v.ref[0]), rotated(*v.ref[1])), 0.5);
}

}  // namespace famc::encoder
