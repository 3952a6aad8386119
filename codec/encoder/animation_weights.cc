#include "codec/encoder/animation_weights.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>

namespace famc::encoder {

namespace {

Status invalid(std::string message) {
  return Status(StatusCode::kInvalidArgument, std::move(message));
}

Status check_adjacency(const std::vector<std::vector<int32_t>>& adjacency, int clusters) {
  if (adjacency.size() != static_cast<size_t>(clusters))
    return invalid("animation weights: adjacency has " + std::to_string(adjacency.size()) +
                   " lists for " + std::to_string(clusters) + " clusters");
  for (size_t k = 0; k < adjacency.size(); ++k) {
    const std::vector<int32_t>& list = adjacency[k];
    if (list.empty() || list[0] != static_cast<int32_t>(k))
      return invalid("animation weights: the adjacency list of cluster " + std::to_string(k) +
                     " does not start with the cluster itself");
    std::vector<int32_t> sorted(list.begin(), list.end());
    std::sort(sorted.begin(), sorted.end());
    if (std::adjacent_find(sorted.begin(), sorted.end()) != sorted.end() || sorted.front() < 0 ||
        sorted.back() >= clusters)
      return invalid("animation weights: the adjacency list of cluster " + std::to_string(k) +
                     " repeats a cluster or names one outside [0, " + std::to_string(clusters) +
                     ")");
  }
  return Status();
}

// The decoder's dequantisation (segment_decoder.cc), in float, operation for operation.
float quantiser_step(float minw, float maxw, int nbits) {
  const float range = maxw - minw;
  return range != 0.0f ? static_cast<float>(1u << (nbits - 1)) / range : 1.0f;
}
float dequantise(uint32_t q, float step, float minw) {
  return static_cast<float>(q) / step + minw;
}

// At most this many vertices get explicit weights.
size_t explicit_budget(size_t V, const WeightOptions& options) {
  return std::min(V, static_cast<size_t>(std::max(0.0, options.ratio) * static_cast<double>(V)));
}

// Least-squares weights of every vertex over its cluster's adjacency list, both without and
// with the sum-to-one constraint, and the partition error (own cluster, weight 1).
struct Fits {
  std::vector<size_t> offset;                // V + 1: start of vertex v's entries
  std::vector<double> free, sum1;            // per entry
  std::vector<double> free_gain, sum1_gain;  // per vertex: partition error - fitted error
  std::vector<double> partition;             // per vertex
};

// `partition_only`: only the partition error (what a selection of no vertex needs: the
// default ratio 0 selects none, and the fits cost most of the motion model's design).
Fits fit_weights(const decoder::SkinningModel& model, const std::vector<Vec3f>& x0c, const float* y,
                 const std::vector<std::vector<int32_t>>& adjacency, double regularization,
                 bool partition_only) {
  const size_t V = x0c.size();
  const int F = model.frames();
  Fits out;
  out.offset.assign(V + 1, 0);
  for (size_t v = 0; v < V; ++v)
    out.offset[v + 1] = out.offset[v] + adjacency[static_cast<size_t>(model.labels()[v])].size();
  out.free.resize(out.offset[V]);
  out.sum1.resize(out.offset[V]);
  out.free_gain.resize(V);
  out.sum1_gain.resize(V);
  out.partition.resize(V);
  Eigen::MatrixXd p;
  Eigen::VectorXd target(3 * F);
  for (size_t v = 0; v < V; ++v) {
    const std::vector<int32_t>& list = adjacency[static_cast<size_t>(model.labels()[v])];
    const Eigen::Index n = partition_only ? 1 : static_cast<Eigen::Index>(list.size());
    // Column i: the float transformed position under cluster list[i], as the decoder has it.
    p.resize(3 * F, n);
    for (int f = 1; f <= F; ++f) {
      const float* yf = y + (static_cast<size_t>(f - 1) * V + v) * 3;
      for (Eigen::Index i = 0; i < n; ++i) {
        const Vec3f q =
            decoder::apply_affine(model.transform(f, list[static_cast<size_t>(i)]), x0c[v]);
        for (int c = 0; c < 3; ++c) p(3 * (f - 1) + c, i) = q[static_cast<size_t>(c)];
      }
      for (int c = 0; c < 3; ++c) target(3 * (f - 1) + c) = yf[c];
    }
    const double e0 = (p.col(0) - target).squaredNorm();
    out.partition[v] = e0;
    if (partition_only) continue;
    const Eigen::MatrixXd gram = p.transpose() * p;
    const Eigen::VectorXd b = p.transpose() * target;
    const double trace = gram.trace();
    const double lambda = trace > 0.0 ? regularization * trace / static_cast<double>(n) : 1.0;
    Eigen::VectorXd w0 = Eigen::VectorXd::Zero(n);
    w0(0) = 1.0;
    const Eigen::LDLT<Eigen::MatrixXd> h(gram + lambda * Eigen::MatrixXd::Identity(n, n));
    const Eigen::VectorXd u = h.solve(b + lambda * w0);
    const Eigen::VectorXd o = h.solve(Eigen::VectorXd::Ones(n));
    // KKT of min |P w - y|^2 + lambda |w - w0|^2 subject to sum w = 1.
    const Eigen::VectorXd w1 = u - ((u.sum() - 1.0) / o.sum()) * o;
    const size_t at = out.offset[v];
    for (Eigen::Index i = 0; i < n; ++i) {
      out.free[at + static_cast<size_t>(i)] = u(i);
      out.sum1[at + static_cast<size_t>(i)] = w1(i);
    }
    // Non-finite input must not reach minw/maxw: such a vertex keeps the partition.
    const double ninf = -std::numeric_limits<double>::infinity();
    const double gu = e0 - (p * u - target).squaredNorm();
    const double g1 = e0 - (p * w1 - target).squaredNorm();
    out.free_gain[v] = std::isfinite(gu) && u.allFinite() ? gu : ninf;
    out.sum1_gain[v] = std::isfinite(g1) && w1.allFinite() ? g1 : ninf;
  }
  return out;
}

double vertex_error(const decoder::SkinningModel& model, const std::vector<Vec3f>& x0c,
                    const float* y, size_t v) {
  const size_t V = x0c.size();
  double e = 0.0;
  for (int f = 1; f <= model.frames(); ++f) {
    const Vec3f q = model.predict(x0c[v], v, f);
    const float* yf = y + (static_cast<size_t>(f - 1) * V + v) * 3;
    for (int c = 0; c < 3; ++c) {
      const double d = static_cast<double>(q[static_cast<size_t>(c)]) - yf[c];
      e += d * d;
    }
  }
  return e;
}

// Selection (largest gains first), quantisation, exact evaluation; vertices whose quantised
// weights do not beat the partition are dropped and the rest re-quantised (the range can
// only shrink), a few times at most.
AnimationWeights quantise(const decoder::SkinningModel& base, const std::vector<Vec3f>& x0c,
                          const float* y, const std::vector<std::vector<int32_t>>& adjacency,
                          const Fits& fits, bool sum_to_one, const WeightOptions& options) {
  const size_t V = x0c.size();
  const std::vector<double>& w = sum_to_one ? fits.sum1 : fits.free;
  const std::vector<double>& gain = sum_to_one ? fits.sum1_gain : fits.free_gain;
  const std::vector<int32_t>& labels = base.labels();
  const int nbits = options.nbits;
  const uint32_t qmax = 1u << (nbits - 1);

  const size_t budget = explicit_budget(V, options);
  std::vector<size_t> order(budget > 0 ? V : 0);
  std::iota(order.begin(), order.end(), size_t{0});
  std::stable_sort(order.begin(), order.end(),
                   [&](size_t a, size_t b) { return gain[a] > gain[b]; });
  std::vector<uint8_t> filter(V, 0);
  const double coords = 3.0 * base.frames();
  // 2 pi e / step^2: see WeightOptions::residual_step.
  const double gauss = options.residual_step > 0.0
                           ? 17.079468445347132 / (options.residual_step * options.residual_step)
                           : 0.0;
  const auto bits = [&](double e) {
    const double x = e / coords * gauss;
    return x > 1.0 ? coords * 0.5 * std::log2(x) : 0.0;
  };
  for (size_t i = 0, taken = 0; i < V && taken < budget; ++i) {
    const size_t v = order[i];
    if (!(gain[v] > 0.0)) break;
    if (gauss > 0.0) {
      const double entries = static_cast<double>(fits.offset[v + 1] - fits.offset[v]);
      if (bits(fits.partition[v]) - bits(fits.partition[v] - gain[v]) <= entries * nbits) continue;
    }
    filter[v] = 1;
    ++taken;
  }

  AnimationWeights out;
  out.nbits = nbits;
  out.sum_to_one = sum_to_one;
  out.partition_error = std::accumulate(fits.partition.begin(), fits.partition.end(), 0.0);
  constexpr int kPasses = 4;
  for (int pass = 0;; ++pass) {
    bool any = false;
    float minw = 0.0f, maxw = 0.0f;
    for (size_t v = 0; v < V; ++v) {
      if (!filter[v]) continue;
      for (size_t i = fits.offset[v]; i < fits.offset[v + 1]; ++i) {
        const float x = static_cast<float>(w[i]);
        minw = any ? std::min(minw, x) : x;
        maxw = any ? std::max(maxw, x) : x;
        any = true;
      }
    }
    if (!any) {
      minw = 0.0f;
      maxw = 1.0f;
    }
    const float step = quantiser_step(minw, maxw, nbits);
    decoder::SkinningModel model = base;
    std::vector<uint32_t> q;
    for (size_t v = 0; v < V; ++v) {
      if (!filter[v]) continue;
      const std::vector<int32_t>& list = adjacency[static_cast<size_t>(labels[v])];
      for (size_t i = 0; i < list.size(); ++i) {
        const double target = w[fits.offset[v] + i];
        const double t = (target - static_cast<double>(minw)) * static_cast<double>(step);
        const long long r = std::llround(std::min(std::max(t, 0.0), static_cast<double>(qmax)));
        uint32_t best = static_cast<uint32_t>(r);
        double best_err = std::fabs(static_cast<double>(dequantise(best, step, minw)) - target);
        for (long long c = r - 1; c <= r + 1; c += 2) {
          if (c < 0 || c > static_cast<long long>(qmax)) continue;
          const double err = std::fabs(
              static_cast<double>(dequantise(static_cast<uint32_t>(c), step, minw)) - target);
          if (err < best_err) {
            best_err = err;
            best = static_cast<uint32_t>(c);
          }
        }
        q.push_back(best);
        model.set_weight(v, list[i], dequantise(best, step, minw));
      }
    }
    model.finish();
    double error = 0.0;
    bool dropped = false;
    std::vector<uint8_t> keep = filter;
    for (size_t v = 0; v < V; ++v) {
      if (!filter[v]) {
        error += fits.partition[v];
        continue;
      }
      const double e = vertex_error(model, x0c, y, v);
      error += e;
      if (!(e < fits.partition[v])) {
        keep[v] = 0;
        dropped = true;
      }
    }
    if (!dropped || pass + 1 == kPasses) {
      out.coded.filter = filter;
      out.coded.adjacency = adjacency;
      out.coded.q = std::move(q);
      out.minw = minw;
      out.maxw = maxw;
      out.weights = model.weights();
      out.explicit_vertices =
          static_cast<size_t>(std::count(filter.begin(), filter.end(), uint8_t{1}));
      out.error = error;
      break;
    }
    filter = std::move(keep);
  }
  return out;
}

}  // namespace

StatusOr<std::vector<std::vector<int32_t>>> cluster_adjacency(const std::vector<Face>& faces,
                                                              const std::vector<int32_t>& labels,
                                                              int clusters) {
  if (clusters < 1) return invalid("cluster adjacency: no cluster");
  for (size_t v = 0; v < labels.size(); ++v)
    if (labels[v] < 0 || labels[v] >= clusters)
      return invalid("cluster adjacency: vertex " + std::to_string(v) + " has label " +
                     std::to_string(labels[v]) + ", not in [0, " + std::to_string(clusters) + ")");
  std::vector<std::vector<int32_t>> out(static_cast<size_t>(clusters));
  for (size_t i = 0; i < faces.size(); ++i) {
    for (int32_t v : faces[i])
      if (v < 0 || static_cast<size_t>(v) >= labels.size())
        return invalid("cluster adjacency: face " + std::to_string(i) + " has vertex " +
                       std::to_string(v) + ", not in [0, " + std::to_string(labels.size()) + ")");
    for (size_t e = 0; e < 3; ++e) {
      const int32_t a = labels[static_cast<size_t>(faces[i][e])];
      const int32_t b = labels[static_cast<size_t>(faces[i][(e + 1) % 3])];
      if (a == b) continue;
      out[static_cast<size_t>(a)].push_back(b);
      out[static_cast<size_t>(b)].push_back(a);
    }
  }
  for (size_t k = 0; k < out.size(); ++k) {
    std::vector<int32_t>& list = out[k];
    std::sort(list.begin(), list.end());
    list.erase(std::unique(list.begin(), list.end()), list.end());
    list.insert(list.begin(), static_cast<int32_t>(k));
  }
  return out;
}

StatusOr<AnimationWeights> compute_animation_weights(
    const decoder::SkinningModel& model, const std::vector<Vec3f>& x0c, const float* y,
    const std::vector<std::vector<int32_t>>& adjacency, const WeightOptions& options) {
  const int K = model.clusters(), F = model.frames();
  if (K < 1 || F < 1 || model.vertices() == 0)
    return invalid("animation weights: the skinning model has no cluster, frame or vertex");
  if (model.vertices() != x0c.size())
    return invalid("animation weights: the model has " + std::to_string(model.vertices()) +
                   " vertices, x0c " + std::to_string(x0c.size()));
  if (y == nullptr) return invalid("animation weights: no target positions");
  if (options.nbits < 1 || options.nbits > 31)
    return invalid("animation weights: nbits " + std::to_string(options.nbits) +
                   " is not in [1, 31]");
  if (!(options.ratio >= 0.0 && options.ratio <= 1.0))
    return invalid("animation weights: ratio must be in [0, 1]");
  FAMC_TRY(check_adjacency(adjacency, K));

  // A fresh model: partition weights, the caller's transforms.
  decoder::SkinningModel base(model.labels(), K, F);
  for (int f = 1; f <= F; ++f) {
    std::vector<decoder::Affine> t(static_cast<size_t>(K));
    for (int k = 0; k < K; ++k) t[static_cast<size_t>(k)] = model.transform(f, k);
    base.set_transforms(f, std::move(t));
  }
  const Fits fits = fit_weights(base, x0c, y, adjacency, options.regularization,
                                explicit_budget(x0c.size(), options) == 0);
  switch (options.constraint) {
    case WeightConstraint::kFree: return quantise(base, x0c, y, adjacency, fits, false, options);
    case WeightConstraint::kSumToOne: return quantise(base, x0c, y, adjacency, fits, true, options);
    case WeightConstraint::kAuto: break;
  }
  AnimationWeights a = quantise(base, x0c, y, adjacency, fits, false, options);
  AnimationWeights b = quantise(base, x0c, y, adjacency, fits, true, options);
  return b.error < a.error ? std::move(b) : std::move(a);
}

StatusOr<AnimationWeights> compute_animation_weights(
    const std::vector<decoder::Affine>& transforms, int frames, const std::vector<int32_t>& labels,
    int clusters, const std::vector<Vec3f>& x0c, const float* y,
    const std::vector<std::vector<int32_t>>& adjacency, const WeightOptions& options) {
  if (clusters < 1 || frames < 1) return invalid("animation weights: no cluster or no frame");
  if (transforms.size() != static_cast<size_t>(frames) * static_cast<size_t>(clusters))
    return invalid("animation weights: " + std::to_string(transforms.size()) + " transforms for " +
                   std::to_string(frames) + " frames x " + std::to_string(clusters) + " clusters");
  for (size_t v = 0; v < labels.size(); ++v)
    if (labels[v] < 0 || labels[v] >= clusters)
      return invalid("animation weights: vertex " + std::to_string(v) + " has label " +
                     std::to_string(labels[v]) + ", not in [0, " + std::to_string(clusters) + ")");
  decoder::SkinningModel model(labels, clusters, frames);
  for (int f = 1; f <= frames; ++f)
    model.set_transforms(f, std::vector<decoder::Affine>(
                                transforms.begin() + static_cast<ptrdiff_t>(f - 1) * clusters,
                                transforms.begin() + static_cast<ptrdiff_t>(f) * clusters));
  return compute_animation_weights(model, x0c, y, adjacency, options);
}

Status apply_weights(const AnimationWeights& w, decoder::SkinningModel& model) {
  const size_t K = static_cast<size_t>(model.clusters());
  if (w.weights.size() != model.vertices() * K)
    return invalid("animation weights: " + std::to_string(w.weights.size()) +
                   " weights for a model of " + std::to_string(model.vertices()) + " x " +
                   std::to_string(K));
  for (size_t v = 0; v < model.vertices(); ++v)
    for (size_t k = 0; k < K; ++k) model.set_weight(v, static_cast<int>(k), w.weights[v * K + k]);
  model.finish();
  return Status();
}

}  // namespace famc::encoder
