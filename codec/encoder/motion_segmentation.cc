#include "codec/encoder/motion_segmentation.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <functional>
#include <limits>
#include <numeric>
#include <string>
#include <system_error>
#include <utility>

#include "codec/decoder/parallel.h"

namespace famc::encoder {

namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

// Ridge on the linear part, towards the identity: relative to the cluster's mean variance,
// plus a floor relative to the mesh's mean squared radius per vertex. Small enough to leave
// well-posed fits unchanged to ~1e-9; it only decides the directions a cluster does not span.
constexpr double kRidgeRelative = 1e-9;
constexpr double kRidgeFloor = 1e-12;

Status invalid(std::string message) {
  return Status(StatusCode::kInvalidArgument, std::move(message));
}

Status check_common(const std::vector<Vec3f>& x0c, const float* y, int frames, int clusters) {
  if (x0c.empty()) return invalid("motion model: the mesh has no vertex");
  if (frames < 1)
    return invalid("motion model: no frame to fit (frames = " + std::to_string(frames) + ")");
  if (y == nullptr) return invalid("motion model: no target positions");
  if (clusters < 1 || static_cast<size_t>(clusters) > x0c.size())
    return invalid("motion model: " + std::to_string(clusters) + " clusters for " +
                   std::to_string(x0c.size()) + " vertices (need 1..V)");
  return Status();
}

Status check_labels(const std::vector<int32_t>& labels, size_t vertices, int clusters) {
  if (labels.size() != vertices)
    return invalid("motion model: " + std::to_string(labels.size()) + " labels for " +
                   std::to_string(vertices) + " vertices");
  for (size_t v = 0; v < labels.size(); ++v)
    if (labels[v] < 0 || labels[v] >= clusters)
      return invalid("motion model: vertex " + std::to_string(v) + " has label " +
                     std::to_string(labels[v]) + ", not in [0, " + std::to_string(clusters) + ")");
  return Status();
}

Status check_faces(const std::vector<Face>& faces, size_t vertices) {
  for (size_t i = 0; i < faces.size(); ++i)
    for (int32_t v : faces[i])
      if (v < 0 || static_cast<size_t>(v) >= vertices)
        return invalid("motion model: face " + std::to_string(i) + " has vertex " +
                       std::to_string(v) + ", not in [0, " + std::to_string(vertices) + ")");
  return Status();
}

double mean_squared_radius(const std::vector<Vec3f>& x) {
  double s = 0.0;
  for (const Vec3f& p : x)
    for (int c = 0; c < 3; ++c) s += static_cast<double>(p[c]) * p[c];
  s /= static_cast<double>(x.size());
  return s > 0.0 ? s : 1.0;
}

// The least-squares fits from per-cluster sufficient statistics, with each cluster's
// positions centred on its own mean (keeps the 3x3 normal matrix well conditioned):
// C = sum xc xc^T, D(f) = sum xc y_f^T, s(f) = sum y_f; then H = C + lambda I,
// A^T = H^-1 (D(f) + lambda I), t = s(f)/n - A mean. O(V F) plus one 3x3 factorisation per
// cluster, since H does not depend on the frame. Empty clusters get the identity; vertices
// labelled -1 are left out.
std::vector<AffineFit> fit_affines(const std::vector<Vec3f>& x, const float* y, int frames,
                                   const std::vector<int32_t>& labels, int clusters,
                                   int threads = 1) {
  const size_t V = x.size(), K = static_cast<size_t>(clusters), F = static_cast<size_t>(frames);
  std::vector<double> count(K, 0.0), mean(3 * K, 0.0);
  for (size_t v = 0; v < V; ++v) {
    if (labels[v] < 0) continue;
    const size_t k = static_cast<size_t>(labels[v]);
    count[k] += 1.0;
    for (size_t c = 0; c < 3; ++c) mean[3 * k + c] += x[v][c];
  }
  for (size_t k = 0; k < K; ++k)
    if (count[k] > 0.0)
      for (size_t c = 0; c < 3; ++c) mean[3 * k + c] /= count[k];
  std::vector<double> xc(3 * V), cov(9 * K, 0.0);
  for (size_t v = 0; v < V; ++v) {
    if (labels[v] < 0) continue;
    const size_t k = static_cast<size_t>(labels[v]);
    double* p = &xc[3 * v];
    for (size_t c = 0; c < 3; ++c) p[c] = x[v][c] - mean[3 * k + c];
    for (size_t i = 0; i < 3; ++i)
      for (size_t j = 0; j < 3; ++j) cov[9 * k + 3 * i + j] += p[i] * p[j];
  }
  // Each cluster's members in vertex order: its sums are kept in registers, and the
  // vertices left out (a split's outsiders, most of them) cost nothing per frame.
  std::vector<size_t> start(K + 1, 0), members;
  for (size_t v = 0; v < V; ++v)
    if (labels[v] >= 0) ++start[static_cast<size_t>(labels[v]) + 1];
  for (size_t k = 0; k < K; ++k) start[k + 1] += start[k];
  members.resize(start[K]);
  {
    std::vector<size_t> at(start.begin(), start.end() - 1);
    for (size_t v = 0; v < V; ++v)
      if (labels[v] >= 0) members[at[static_cast<size_t>(labels[v])]++] = v;
  }
  // The frames' sums are apart (split over threads alike).
  std::vector<double> cross(9 * K * F, 0.0), sum(3 * K * F, 0.0);
  decoder::parallel_for(F, threads, 4, [&](size_t f0, size_t f1) {
    for (size_t f = f0; f < f1; ++f) {
      const float* yf = y + f * V * 3;
      for (size_t k = 0; k < K; ++k) {
        double d[9] = {0, 0, 0, 0, 0, 0, 0, 0, 0}, s[3] = {0, 0, 0};
        for (size_t i = start[k]; i < start[k + 1]; ++i) {
          const size_t v = members[i];
          const double* p = &xc[3 * v];
          const double q[3] = {yf[3 * v], yf[3 * v + 1], yf[3 * v + 2]};
          for (size_t a = 0; a < 3; ++a)
            for (size_t b = 0; b < 3; ++b) d[3 * a + b] += p[a] * q[b];
          for (size_t b = 0; b < 3; ++b) s[b] += q[b];
        }
        std::copy_n(d, 9, &cross[(f * K + k) * 9]);
        std::copy_n(s, 3, &sum[(f * K + k) * 3]);
      }
    }
  });
  const double floor = kRidgeFloor * mean_squared_radius(x);
  std::vector<AffineFit> out(F * K);
  for (size_t k = 0; k < K; ++k) {
    if (count[k] == 0.0) {
      for (size_t f = 0; f < F; ++f) {
        AffineFit& a = out[f * K + k];
        std::fill(a.m, a.m + 12, 0.0);
        a.m[0] = a.m[5] = a.m[10] = 1.0;
      }
      continue;
    }
    Eigen::Matrix3d h = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(&cov[9 * k]);
    const double lambda = kRidgeRelative * h.trace() / 3.0 + floor * count[k];
    h += lambda * Eigen::Matrix3d::Identity();
    const Eigen::LDLT<Eigen::Matrix3d> solver(h);
    for (size_t f = 0; f < F; ++f) {
      Eigen::Matrix3d rhs =
          Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(&cross[(f * K + k) * 9]);
      rhs += lambda * Eigen::Matrix3d::Identity();
      const Eigen::Matrix3d at = solver.solve(rhs);  // A^T: rows = input axis
      const double* s = &sum[(f * K + k) * 3];
      AffineFit& a = out[f * K + k];
      for (int r = 0; r < 3; ++r) {
        double t = s[r] / count[k];
        for (int c = 0; c < 3; ++c) {
          a.m[4 * r + c] = at(c, r);
          t -= at(c, r) * mean[3 * k + static_cast<size_t>(c)];
        }
        a.m[4 * r + 3] = t;
      }
    }
  }
  return out;
}

// Trajectories as columns: Y(3f + c, v) = y_f(v)[c].
MatrixXd trajectories(const float* y, size_t V, int frames) {
  MatrixXd out(3 * frames, static_cast<Eigen::Index>(V));
  for (int f = 0; f < frames; ++f) {
    const float* yf = y + static_cast<size_t>(f) * V * 3;
    for (size_t v = 0; v < V; ++v)
      for (int c = 0; c < 3; ++c)
        out(3 * f + c, static_cast<Eigen::Index>(v)) = yf[3 * v + static_cast<size_t>(c)];
  }
  return out;
}

// cost(k, v) = sum_f |M_k(f) xh_v - y_f(v)|^2 for every cluster and vertex, expanded as
// xh^T G_k xh - 2 xh . (M_k^T Y_v) + |Y_v|^2 with G_k = sum_f M_k(f)^T M_k(f): the middle term
// for all pairs is a matrix product, 12 K F V multiply-adds, made 64 vertices at a time into a
// buffer that stays in cache (the whole product is 4K x V: tens of megabytes written and read
// back). `cost` is reused from call to call (fresh every time it costs more in page faults
// than the product).
// The vertices split over `threads` in blocks of whole 64 columns (the last one takes the rest,
// so that no block is small enough for Eigen's coefficient-wise product): each column of the
// product is summed the same way in any block (its k-loop is not split: 3F is below Eigen's
// depth blocking), so the costs are the same on any number of threads.
void assignment_costs(const std::vector<Vec3f>& x, const MatrixXd& traj, const VectorXd& traj_norm2,
                      int frames, const std::vector<AffineFit>& fits, int clusters, MatrixXd& cost,
                      int threads = 1) {
  const Eigen::Index K = clusters, V = traj.cols();
  MatrixXd w(3 * frames, 4 * K);
  for (int f = 0; f < frames; ++f)
    for (Eigen::Index k = 0; k < K; ++k) {
      const double* m = fits[static_cast<size_t>(f * K + k)].m;
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 4; ++c) w(3 * f + r, 4 * k + c) = m[4 * r + c];
    }
  std::vector<Eigen::Matrix4d> gram(static_cast<size_t>(K));
  for (Eigen::Index k = 0; k < K; ++k)
    gram[static_cast<size_t>(k)] = w.middleCols(4 * k, 4).transpose() * w.middleCols(4 * k, 4);
  cost.resize(K, V);
  constexpr Eigen::Index kBlock = 64;
  const size_t blocks = static_cast<size_t>(std::max<Eigen::Index>(1, V / kBlock));
  decoder::parallel_for(blocks, threads, 8, [&](size_t b0, size_t b1) {
    MatrixXd z(4 * K, std::min<Eigen::Index>(V, 2 * kBlock));
    for (size_t b = b0; b < b1; ++b) {
      const Eigen::Index c0 = static_cast<Eigen::Index>(b) * kBlock;
      const Eigen::Index c1 = b + 1 == blocks ? V : c0 + kBlock;
      z.leftCols(c1 - c0).noalias() = w.transpose() * traj.middleCols(c0, c1 - c0);
      for (Eigen::Index v = c0; v < c1; ++v) {
        const Vec3f& p = x[static_cast<size_t>(v)];
        const Eigen::Vector4d xh(p[0], p[1], p[2], 1.0);
        for (Eigen::Index k = 0; k < K; ++k) {
          const double c = xh.dot(gram[static_cast<size_t>(k)] * xh) -
                           2.0 * xh.dot(z.block<4, 1>(4 * k, v - c0)) + traj_norm2[v];
          cost(k, v) = c > 0.0 ? c : 0.0;
        }
      }
    }
  });
}

// splitmix64: a fixed, portable generator (the standard distributions are not portable).
struct Rng {
  uint64_t state;
  uint64_t next() {
    uint64_t z = (state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
};

// Moves the vertex that fits its cluster worst (from a cluster that keeps a member) into each
// empty cluster; `cost[v]` is the vertex's cost under its current label.
void fill_empty_clusters(std::vector<int32_t>& labels, std::vector<double> cost, int clusters) {
  std::vector<size_t> count(static_cast<size_t>(clusters), 0);
  for (int32_t l : labels) ++count[static_cast<size_t>(l)];
  for (int k = 0; k < clusters; ++k) {
    if (count[static_cast<size_t>(k)] != 0) continue;
    size_t best = labels.size();
    for (size_t v = 0; v < labels.size(); ++v)
      if (count[static_cast<size_t>(labels[v])] > 1 &&
          (best == labels.size() || cost[v] > cost[best]))
        best = v;
    --count[static_cast<size_t>(labels[best])];
    labels[best] = k;
    ++count[static_cast<size_t>(k)];
    cost[best] = -1.0;
  }
}

// k-means++ seeding (fixed seed) and a few Lloyd iterations on the per-vertex trajectories:
// spatially coherent groups of similar motion, which the affine iterations then refine.
std::vector<int32_t> initial_labels(const MatrixXd& traj, const VectorXd& traj_norm2, int clusters,
                                    const SegmentationOptions& options) {
  const Eigen::Index V = traj.cols(), K = clusters;
  Rng rng{options.seed};
  MatrixXd centres(traj.rows(), K);
  std::vector<char> chosen(static_cast<size_t>(V), 0);
  Eigen::Index first = static_cast<Eigen::Index>(rng.next() % static_cast<uint64_t>(V));
  centres.col(0) = traj.col(first);
  chosen[static_cast<size_t>(first)] = 1;
  VectorXd d2 = (traj.colwise() - centres.col(0)).colwise().squaredNorm().transpose();
  for (Eigen::Index j = 1; j < K; ++j) {
    const double total = d2.sum();
    Eigen::Index pick = -1;
    if (total > 0.0) {
      const double r = rng.uniform() * total;
      double acc = 0.0;
      for (Eigen::Index v = 0; v < V; ++v) {
        acc += d2[v];
        if (d2[v] > 0.0 && acc >= r) {
          pick = v;
          break;
        }
      }
      if (pick < 0)  // rounding at the end of the sum
        for (Eigen::Index v = V - 1; v >= 0 && pick < 0; --v)
          if (d2[v] > 0.0) pick = v;
    } else {  // every vertex coincides with a centre: any unused vertex will do
      for (Eigen::Index v = 0; v < V && pick < 0; ++v)
        if (!chosen[static_cast<size_t>(v)]) pick = v;
    }
    chosen[static_cast<size_t>(pick)] = 1;
    centres.col(j) = traj.col(pick);
    d2 = d2.cwiseMin((traj.colwise() - centres.col(j)).colwise().squaredNorm().transpose());
  }

  std::vector<int32_t> labels(static_cast<size_t>(V), 0);
  std::vector<double> own(static_cast<size_t>(V), 0.0);
  for (int it = 0; it <= options.init_iterations; ++it) {
    const MatrixXd z = centres.transpose() * traj;  // K x V
    const VectorXd cn = centres.colwise().squaredNorm().transpose();
    for (Eigen::Index v = 0; v < V; ++v) {
      double best = std::numeric_limits<double>::infinity();
      int32_t arg = 0;
      for (Eigen::Index k = 0; k < K; ++k) {
        const double d = cn[k] - 2.0 * z(k, v) + traj_norm2[v];
        if (d < best) {
          best = d;
          arg = static_cast<int32_t>(k);
        }
      }
      labels[static_cast<size_t>(v)] = arg;
      own[static_cast<size_t>(v)] = best;
    }
    fill_empty_clusters(labels, own, clusters);
    if (it == options.init_iterations) break;
    centres.setZero();
    VectorXd count = VectorXd::Zero(K);
    for (Eigen::Index v = 0; v < V; ++v) {
      centres.col(labels[static_cast<size_t>(v)]) += traj.col(v);
      count[labels[static_cast<size_t>(v)]] += 1.0;
    }
    for (Eigen::Index k = 0; k < K; ++k) centres.col(k) /= count[k];
  }
  return labels;
}

// Unique mesh neighbours of every vertex, CSR.
void vertex_neighbours(const std::vector<Face>& faces, size_t V, std::vector<uint32_t>& start,
                       std::vector<int32_t>& list) {
  std::vector<std::vector<int32_t>> nb(V);
  for (const Face& f : faces)
    for (int i = 0; i < 3; ++i) {
      const int32_t a = f[static_cast<size_t>(i)], b = f[static_cast<size_t>((i + 1) % 3)];
      if (a == b) continue;
      nb[static_cast<size_t>(a)].push_back(b);
      nb[static_cast<size_t>(b)].push_back(a);
    }
  start.assign(V + 1, 0);
  list.clear();
  for (size_t v = 0; v < V; ++v) {
    std::sort(nb[v].begin(), nb[v].end());
    nb[v].erase(std::unique(nb[v].begin(), nb[v].end()), nb[v].end());
    list.insert(list.end(), nb[v].begin(), nb[v].end());
    start[v + 1] = static_cast<uint32_t>(list.size());
  }
}

// Cheap relabelling that shortens the partition's runs: see SegmentationOptions.
void smooth_labels(std::vector<int32_t>& labels, const MatrixXd& cost,
                   const std::vector<uint32_t>& start, const std::vector<int32_t>& nb, int clusters,
                   double tolerance) {
  const size_t V = labels.size();
  double total = 0.0;
  for (size_t v = 0; v < V; ++v) total += cost(labels[v], static_cast<Eigen::Index>(v));
  const double allowance = tolerance * total / static_cast<double>(V);
  std::vector<size_t> count(static_cast<size_t>(clusters), 0);
  for (int32_t l : labels) ++count[static_cast<size_t>(l)];
  std::vector<uint32_t> votes(static_cast<size_t>(clusters), 0);
  const auto try_move = [&](size_t v, int32_t to) {
    const int32_t from = labels[v];
    if (to == from || count[static_cast<size_t>(from)] <= 1) return;
    const Eigen::Index iv = static_cast<Eigen::Index>(v);
    if (cost(to, iv) - cost(from, iv) > allowance) return;
    --count[static_cast<size_t>(from)];
    ++count[static_cast<size_t>(to)];
    labels[v] = to;
  };
  for (int sweep = 0; sweep < 2; ++sweep) {
    for (size_t v = 0; v < V; ++v) {
      if (start[v + 1] > start[v]) {
        uint32_t best = 0;
        int32_t major = labels[v];
        for (uint32_t i = start[v]; i < start[v + 1]; ++i)
          ++votes[static_cast<size_t>(labels[nb[i]])];
        for (uint32_t i = start[v]; i < start[v + 1]; ++i) {
          const int32_t l = labels[nb[i]];
          const uint32_t n = votes[static_cast<size_t>(l)];
          if (n > best || (n == best && l < major)) {
            best = n;
            major = l;
          }
        }
        for (uint32_t i = start[v]; i < start[v + 1]; ++i)
          votes[static_cast<size_t>(labels[nb[i]])] = 0;
        // A strict majority of the neighbours: the vertex is an island in that cluster.
        if (2 * best > start[v + 1] - start[v]) try_move(v, major);
      }
      if (v > 0 && v + 1 < V && labels[v - 1] == labels[v + 1]) try_move(v, labels[v - 1]);
    }
  }
}

// What every step of the segmentation shares.
struct Problem {
  const std::vector<Vec3f>& x;
  const float* y;
  int frames;
  size_t V;
  MatrixXd traj;  // 3F x V
  VectorXd traj_norm2;
  std::vector<uint32_t> nb_start;  // mesh neighbours, CSR
  std::vector<int32_t> nb;
  const SegmentationOptions& options;
  mutable MatrixXd cost;  // assignment_costs' buffer
  // The transforms `cost` was made from: the swaps stop on the transforms they started from,
  // and the smoothing after them needs the same costs.
  mutable std::vector<AffineFit> cost_fits;
};

// p.cost for `fits`, made unless it holds them already.
const MatrixXd& costs_of(const Problem& p, const std::vector<AffineFit>& fits, int clusters) {
  const bool same =
      p.cost.rows() == clusters && p.cost_fits.size() == fits.size() &&
      std::memcmp(p.cost_fits.data(), fits.data(), fits.size() * sizeof(AffineFit)) == 0;
  if (!same) {
    assignment_costs(p.x, p.traj, p.traj_norm2, p.frames, fits, clusters, p.cost,
                     p.options.threads);
    p.cost_fits = fits;
  }
  return p.cost;
}

// sum_f |M_k(f) xh_v - y_f(v)|^2, directly (no cancellation).
double direct_cost(const Problem& p, size_t v, const std::vector<AffineFit>& fits, int clusters,
                   int k) {
  const Vec3f& x = p.x[v];
  const double* yv = p.traj.data() + static_cast<Eigen::Index>(v) * p.traj.rows();
  double e = 0.0;
  for (int f = 0; f < p.frames; ++f) {
    const double* m = fits[static_cast<size_t>(f * clusters + k)].m;
    for (int r = 0; r < 3; ++r) {
      const double d = m[4 * r] * x[0] + m[4 * r + 1] * x[1] + m[4 * r + 2] * x[2] + m[4 * r + 3] -
                       yv[3 * f + r];
      e += d * d;
    }
  }
  return e;
}

// How many vertices `changed(v)` is true of, each vertex on its own (split over the threads).
size_t count_over_vertices(const Problem& p, const std::function<bool(size_t)>& changed) {
  std::vector<size_t> counts(static_cast<size_t>(std::max(1, p.options.threads)), 0);
  const size_t step = (p.V + counts.size() - 1) / counts.size();
  decoder::parallel_for(counts.size(), p.options.threads, 1, [&](size_t i0, size_t i1) {
    for (size_t i = i0; i < i1; ++i)
      for (size_t v = i * step; v < std::min(p.V, (i + 1) * step); ++v) counts[i] += changed(v);
  });
  size_t total = 0;
  for (size_t c : counts) total += c;
  return total;
}

// Every vertex to its cheapest cluster, all clusters tried (one matrix product). Returns how
// many labels changed; `own` gets each vertex's cost.
size_t assign_full(const Problem& p, const std::vector<AffineFit>& fits, int clusters,
                   std::vector<int32_t>& labels, std::vector<double>& own) {
  const MatrixXd& cost = costs_of(p, fits, clusters);
  return count_over_vertices(p, [&](size_t v) {
    Eigen::Index arg = 0;
    cost.col(static_cast<Eigen::Index>(v)).minCoeff(&arg);
    // The expanded form loses precision; the chosen cost is recomputed directly.
    own[v] = direct_cost(p, v, fits, clusters, static_cast<int>(arg));
    const bool changed = arg != labels[v];
    labels[v] = static_cast<int32_t>(arg);
    return changed;
  });
}

// Every vertex to the cheapest of its own cluster and those of its mesh and index
// neighbours: once the clusters are roughly right only their borders move, and this costs
// a few clusters per vertex instead of K.
size_t assign_local(const Problem& p, const std::vector<AffineFit>& fits, int clusters,
                    std::vector<int32_t>& labels, std::vector<double>& own) {
  const std::vector<int32_t> before = labels;
  return count_over_vertices(p, [&](size_t v) {
    int32_t cand[64];
    int n = 0;
    const auto add = [&](int32_t l) {
      for (int i = 0; i < n; ++i)
        if (cand[i] == l) return;
      if (n < 64) cand[n++] = l;
    };
    add(before[v]);
    if (v > 0) add(before[v - 1]);
    if (v + 1 < p.V) add(before[v + 1]);
    for (uint32_t i = p.nb_start[v]; i < p.nb_start[v + 1]; ++i)
      add(before[static_cast<size_t>(p.nb[i])]);
    double best = std::numeric_limits<double>::infinity();
    int32_t arg = before[v];
    for (int i = 0; i < n; ++i) {
      const double c = direct_cost(p, v, fits, clusters, cand[i]);
      if (c < best) {
        best = c;
        arg = cand[i];
      }
    }
    own[v] = best;
    labels[v] = arg;
    return arg != before[v];
  });
}

// Lloyd iterations from `labels`: fit, re-assign (all clusters for the first
// `full_iterations`, then neighbours only), until few labels change. Returns the energy
// of the final labels under their own refitted transforms, which are left in `fits`.
// From iteration `first` on (the earlier ones done); `ran` and `converged`, when given, get
// the iterations done in all and whether they stopped as converged.
double lloyd(const Problem& p, std::vector<int32_t>& labels, int clusters, int iterations,
             int full_iterations, std::vector<AffineFit>& fits, int first = 0, int* ran = nullptr,
             bool* converged = nullptr) {
  std::vector<double> own(p.V);
  const size_t min_changes =
      static_cast<size_t>(p.options.min_changes_fraction * static_cast<double>(p.V));
  int it = first;
  bool done = false;
  for (; it < iterations && !done; ++it) {
    fits = fit_affines(p.x, p.y, p.frames, labels, clusters, p.options.threads);
    const size_t changes = it < full_iterations ? assign_full(p, fits, clusters, labels, own)
                                                : assign_local(p, fits, clusters, labels, own);
    fill_empty_clusters(labels, own, clusters);
    done = changes <= min_changes;
  }
  if (ran) *ran = it;
  if (converged) *converged = done;
  fits = fit_affines(p.x, p.y, p.frames, labels, clusters, p.options.threads);
  return motion_residual_energy(p.x, p.y, p.frames, labels, clusters, fits);
}

// Splits cluster `s` in two (k-means++ on its trajectories, then affine Lloyd inside it):
// `part[i]` is 0 or 1 for its i-th member; returns the two parts' energy (infinity when
// the cluster has a single vertex).
double split_cluster(const Problem& p, const std::vector<int32_t>& labels, int32_t s,
                     std::vector<size_t>& members, std::vector<int32_t>& part) {
  members.clear();
  for (size_t v = 0; v < p.V; ++v)
    if (labels[v] == s) members.push_back(v);
  const size_t n = members.size();
  if (n < 2) return std::numeric_limits<double>::infinity();
  MatrixXd sub(p.traj.rows(), static_cast<Eigen::Index>(n));
  for (size_t i = 0; i < n; ++i)
    sub.col(static_cast<Eigen::Index>(i)) = p.traj.col(static_cast<Eigen::Index>(members[i]));
  const VectorXd sub_norm2 = sub.colwise().squaredNorm().transpose();
  part = initial_labels(sub, sub_norm2, 2, p.options);
  std::vector<int32_t> tmp(p.V, -1);
  std::vector<double> own(n);
  double energy = 0.0;
  for (int it = 0; it < 10; ++it) {
    for (size_t i = 0; i < n; ++i) tmp[members[i]] = part[i];
    const std::vector<AffineFit> fits = fit_affines(p.x, p.y, p.frames, tmp, 2);
    size_t changes = 0;
    energy = 0.0;
    for (size_t i = 0; i < n; ++i) {
      const double c0 = direct_cost(p, members[i], fits, 2, 0);
      const double c1 = direct_cost(p, members[i], fits, 2, 1);
      const int32_t l = c1 < c0 ? 1 : 0;
      own[i] = std::min(c0, c1);
      energy += own[i];
      changes += l != part[i];
      part[i] = l;
    }
    fill_empty_clusters(part, own, 2);
    if (changes == 0) break;
  }
  return energy;
}

// Escapes Lloyd's local minima: dissolve the cluster that costs least to remove (its
// vertices to their next-best cluster) and split the one with the largest energy, when the
// split gains enough against the removal; keep the result when the energy is lower after
// Lloyd, stop at the first swap that does not help.
// `cp`, when given, gets the state after the swaps that a search with more Lloyd iterations
// would take alike (SegmentationCheckpoint).
double refine_by_swaps(const Problem& p, std::vector<int32_t>& labels, int clusters,
                       std::vector<AffineFit>& fits, double energy, int swaps,
                       SegmentationCheckpoint* cp = nullptr) {
  const size_t K = static_cast<size_t>(clusters);
  std::vector<size_t> members;
  std::vector<int32_t> part;
  bool alike = cp != nullptr;  // so far as a longer search
  auto record = [&](int done, bool final) {
    if (!alike) return;
    cp->labels = labels;
    cp->fits = fits;
    cp->energy = energy;
    cp->swaps = done;
    cp->swaps_final = final;
  };
  record(0, false);
  for (int swap = 0; swap < swaps; ++swap) {
    const MatrixXd& cost = costs_of(p, fits, clusters);
    // Per vertex, the best cluster but its own; per cluster, its energy and removal cost.
    std::vector<int32_t> next(p.V, 0);
    std::vector<double> e(K, 0.0), removal(K, 0.0);
    for (size_t v = 0; v < p.V; ++v) {
      const Eigen::Index iv = static_cast<Eigen::Index>(v);
      double alt = std::numeric_limits<double>::infinity();
      for (int k = 0; k < clusters; ++k)
        if (k != labels[v] && cost(k, iv) < alt) {
          alt = cost(k, iv);
          next[v] = k;
        }
      const double own = direct_cost(p, v, fits, clusters, labels[v]);
      e[static_cast<size_t>(labels[v])] += own;
      removal[static_cast<size_t>(labels[v])] += std::max(0.0, alt - own);
    }
    const int32_t s = static_cast<int32_t>(std::max_element(e.begin(), e.end()) - e.begin());
    const double gain = e[static_cast<size_t>(s)] - split_cluster(p, labels, s, members, part);
    int32_t j = s == 0 ? 1 : 0;
    for (int32_t k = 0; k < clusters; ++k)
      if (k != s && removal[static_cast<size_t>(k)] < removal[static_cast<size_t>(j)]) j = k;
    // The removal estimate leaves out the refit, so it is pessimistic: try anyway when the
    // gain comes close, Lloyd decides.
    if (!(gain > p.options.swap_threshold * removal[static_cast<size_t>(j)])) {
      record(swap, true);
      break;
    }
    std::vector<int32_t> trial = labels;
    for (size_t v = 0; v < p.V; ++v)
      if (labels[v] == j) trial[v] = next[v];
    for (size_t i = 0; i < members.size(); ++i)
      if (part[i] == 1) trial[members[i]] = j;
    std::vector<AffineFit> trial_fits;
    bool converged = false;
    const double e2 =
        lloyd(p, trial, clusters, p.options.max_iterations, 0, trial_fits, 0, nullptr, &converged);
    // Cut short, the longer search's Lloyd would go on: from here the two differ.
    alike = alike && converged;
    if (!(e2 < energy * (1.0 - 1e-4))) {
      record(swap, true);
      break;
    }
    labels = std::move(trial);
    fits = std::move(trial_fits);
    energy = e2;
    record(swap + 1, false);
  }
  return energy;
}

// The UEG2 bins of v (FAMC's run-length binarisation).
int ueg2_bins(uint32_t v) {
  if (v < 2) return static_cast<int>(v) + 1;
  uint64_t u = v - 2;
  int k = 0;
  while (u >= (uint64_t{1} << k)) {
    u -= uint64_t{1} << k;
    ++k;
  }
  return 2 + 2 * k + 1;
}

}  // namespace

StatusOr<std::vector<AffineFit>> fit_cluster_affines(const std::vector<Vec3f>& x0c, const float* y,
                                                     int frames, const std::vector<int32_t>& labels,
                                                     int clusters) {
  FAMC_TRY(check_common(x0c, y, frames, clusters));
  FAMC_TRY(check_labels(labels, x0c.size(), clusters));
  std::vector<size_t> count(static_cast<size_t>(clusters), 0);
  for (int32_t l : labels) ++count[static_cast<size_t>(l)];
  for (int k = 0; k < clusters; ++k)
    if (count[static_cast<size_t>(k)] == 0)
      return invalid("motion model: cluster " + std::to_string(k) + " has no vertex");
  return fit_affines(x0c, y, frames, labels, clusters);
}

double motion_residual_energy(const std::vector<Vec3f>& x0c, const float* y, int frames,
                              const std::vector<int32_t>& labels, int clusters,
                              const std::vector<AffineFit>& fits, std::vector<double>* per_vertex) {
  const size_t V = x0c.size(), K = static_cast<size_t>(clusters);
  std::vector<double> e(V, 0.0);
  for (size_t f = 0; f < static_cast<size_t>(frames); ++f) {
    const float* yf = y + f * V * 3;
    for (size_t v = 0; v < V; ++v) {
      const double* m = fits[f * K + static_cast<size_t>(labels[v])].m;
      const Vec3f& p = x0c[v];
      for (size_t r = 0; r < 3; ++r) {
        const double d = m[4 * r] * p[0] + m[4 * r + 1] * p[1] + m[4 * r + 2] * p[2] +
                         m[4 * r + 3] - yf[3 * v + r];
        e[v] += d * d;
      }
    }
  }
  double total = 0.0;
  for (double x : e) total += x;
  if (per_vertex) *per_vertex = std::move(e);
  return total;
}

namespace {

// Whether a search with options `o` for `clusters` can go on from `cp` (SegmentationCheckpoint).
bool goes_on_from(const SegmentationCheckpoint& cp, int clusters, const SegmentationOptions& o) {
  const SegmentationOptions& c = cp.options;
  return cp.clusters == clusters && c.min_changes_fraction == o.min_changes_fraction &&
         c.init_iterations == o.init_iterations && c.swap_threshold == o.swap_threshold &&
         c.seed == o.seed && c.max_iterations <= o.max_iterations && c.max_swaps <= o.max_swaps &&
         !cp.lloyd_labels.empty();
}

// segment_by_motion, going on from `from` where it can; `cp` gets where this search stood.
StatusOr<std::vector<int32_t>> segment(const std::vector<Vec3f>& x0c, const float* y, int frames,
                                       const std::vector<Face>& faces, int clusters,
                                       const SegmentationOptions& options,
                                       const SegmentationCheckpoint* from,
                                       SegmentationCheckpoint* cp) {
  FAMC_TRY(check_common(x0c, y, frames, clusters));
  FAMC_TRY(check_faces(faces, x0c.size()));
  const size_t V = x0c.size();
  if (clusters == 1) return std::vector<int32_t>(V, 0);
  if (static_cast<size_t>(clusters) == V) {  // one vertex per cluster is exact
    std::vector<int32_t> labels(V);
    for (size_t v = 0; v < V; ++v) labels[v] = static_cast<int32_t>(v);
    return labels;
  }
  Problem p{x0c, y, frames, V, trajectories(y, V, frames), {}, {}, {}, options, {}, {}};
  p.traj_norm2 = p.traj.colwise().squaredNorm().transpose();
  vertex_neighbours(faces, V, p.nb_start, p.nb);

  const int iterations = std::max(1, options.max_iterations);
  if (from && !goes_on_from(*from, clusters, options)) from = nullptr;
  std::vector<int32_t> labels;
  std::vector<AffineFit> fits;
  double energy = 0;
  int swaps = options.max_swaps;
  if (from && from->lloyd_converged && !from->labels.empty()) {
    // The first Lloyd run, and the swaps the shorter search took alike, are done.
    labels = from->labels;
    fits = from->fits;
    energy = from->energy;
    swaps = from->swaps_final ? 0 : options.max_swaps - from->swaps;
  } else {
    labels = from ? from->lloyd_labels : initial_labels(p.traj, p.traj_norm2, clusters, options);
    if (cp) {
      *cp = SegmentationCheckpoint();
      cp->clusters = clusters;
      cp->options = options;
    }
    int ran = 0;
    bool converged = false;
    // Going on from a run that converged: only its last fit is left to make.
    const int first = !from ? 0 : from->lloyd_converged ? iterations : from->lloyd_iterations;
    energy = lloyd(p, labels, clusters, iterations, 2, fits, first, &ran, &converged);
    if (cp) {
      // The labels the loop left (the last fit is made from them again on going on).
      cp->lloyd_labels = labels;
      cp->lloyd_iterations = ran;
      cp->lloyd_converged = converged;
    }
    if (!(cp && converged)) cp = nullptr;
  }
  if (swaps > 0) refine_by_swaps(p, labels, clusters, fits, energy, swaps, cp);
  if (options.smoothing_tolerance > 0.0) {
    const MatrixXd& cost = costs_of(p, fits, clusters);
    smooth_labels(labels, cost, p.nb_start, p.nb, clusters, options.smoothing_tolerance);
  }
  return labels;
}

}  // namespace

StatusOr<std::vector<int32_t>> segment_by_motion(const std::vector<Vec3f>& x0c, const float* y,
                                                 int frames, const std::vector<Face>& faces,
                                                 int clusters, const SegmentationOptions& options) {
  return segment(x0c, y, frames, faces, clusters, options, nullptr, nullptr);
}

StatusOr<ClusterChoice> choose_cluster_count(const std::vector<Vec3f>& x0c, const float* y,
                                             int frames, const std::vector<Face>& faces,
                                             const ClusterCountOptions& options) {
  FAMC_TRY(check_common(x0c, y, frames, 1));
  if (options.max_clusters < 1) return invalid("motion model: max_clusters must be at least 1");
  const size_t V = x0c.size();
  double step = options.residual_step;
  if (!(step > 0.0)) {
    double lo[3], hi[3];
    for (int c = 0; c < 3; ++c) lo[c] = hi[c] = x0c[0][static_cast<size_t>(c)];
    for (const Vec3f& p : x0c)
      for (int c = 0; c < 3; ++c) {
        lo[c] = std::min(lo[c], static_cast<double>(p[static_cast<size_t>(c)]));
        hi[c] = std::max(hi[c], static_cast<double>(p[static_cast<size_t>(c)]));
      }
    const double diag =
        std::sqrt((hi[0] - lo[0]) * (hi[0] - lo[0]) + (hi[1] - lo[1]) * (hi[1] - lo[1]) +
                  (hi[2] - lo[2]) * (hi[2] - lo[2]));
    step = diag > 0.0 ? diag / 4096.0 : 1e-6;
  }
  const int max_k =
      static_cast<int>(std::min<size_t>(static_cast<size_t>(options.max_clusters), V));
  const double coords_per_vertex = 3.0 * frames;
  // 2 pi e: the Gaussian's differential entropy is 0.5 log2(2 pi e sigma^2).
  const double gauss = 17.079468445347132 / (step * step);

  ClusterChoice out;
  double best_bits = std::numeric_limits<double>::infinity();
  // The trials run a shorter search; the count chosen is then segmented in full.
  SegmentationOptions quick = options.segmentation;
  quick.max_iterations = std::min(quick.max_iterations, 8);
  quick.max_swaps = std::min(quick.max_swaps, 2);
  struct Trial {
    StatusOr<std::vector<int32_t>> labels = std::vector<int32_t>();
    ClusterCountTrial t;
    SegmentationCheckpoint checkpoint;  // the final segmentation goes on from the count's
  };
  // `alone`: no other trial beside it, the threads are its own.
  auto trial = [&](int k, bool alone) {
    Trial r;
    SegmentationOptions o = quick;
    if (!alone) o.threads = 1;
    r.labels = segment(x0c, y, frames, faces, k, o, nullptr, &r.checkpoint);
    if (!r.labels.ok()) return r;
    const std::vector<int32_t>& labels = *r.labels;
    const std::vector<AffineFit> fits = fit_affines(x0c, y, frames, labels, k);
    std::vector<double> e;
    ClusterCountTrial& t = r.t;
    t.clusters = k;
    t.energy = motion_residual_energy(x0c, y, frames, labels, k, fits, &e);
    for (double ev : e) {
      const double var = ev / coords_per_vertex;
      if (var * gauss > 1.0) t.residual_bits += coords_per_vertex * 0.5 * std::log2(var * gauss);
    }
    t.motion_bits = 12.0 * frames * k * options.bits_per_control_coordinate;
    const int id_bits = std::max(1, k > 1 ? 32 - __builtin_clz(static_cast<uint32_t>(k - 1)) : 0);
    for (size_t v = 0; v < V;) {
      size_t end = v + 1;
      while (end < V && labels[end] == labels[v]) ++end;
      t.partition_bits += id_bits + ueg2_bins(static_cast<uint32_t>(end - v - 1));
      v = end;
    }
    return r;
  };
  // K = 1, 2, 4, ... up to max_k, while the estimate drops: taken in that order whatever ran
  // where.
  std::vector<int> counts{1};
  while (counts.back() < max_k) counts.push_back(std::min(2 * counts.back(), max_k));
  SegmentationCheckpoint best_checkpoint;
  // Returns whether the next count is to be looked at.
  auto take = [&](Trial r) -> StatusOr<bool> {
    FAMC_TRY(r.labels.status());
    const ClusterCountTrial& t = r.t;
    out.trials.push_back(t);
    if (!(t.total_bits() < best_bits)) return false;
    best_bits = t.total_bits();
    out.clusters = t.clusters;
    out.labels = std::move(*r.labels);
    best_checkpoint = std::move(r.checkpoint);
    return t.clusters < max_k;
  };
  for (size_t i = 0; i < counts.size(); i += 2) {
    std::future<Trial> next;
    bool paired = false;
    if (i + 1 < counts.size()) {
      const int k = counts[i + 1];
      paired = options.threads > 1;
      try {
        next = std::async(paired ? std::launch::async : std::launch::deferred,
                          [&trial, k, paired] { return trial(k, !paired); });
      } catch (const std::system_error&) {  // no thread to be had: in sequence
        paired = false;
        next = std::async(std::launch::deferred, [&trial, k] { return trial(k, true); });
      }
    }
    Trial first = trial(counts[i], !paired);
    StatusOr<bool> go_on = take(std::move(first));
    // The second trial is waited for even when not looked at (it uses what is here).
    if (next.valid() && (!go_on.ok() || !*go_on)) next.wait();
    if (!go_on.ok()) return go_on.status();
    if (!*go_on || !next.valid()) break;
    FAMC_ASSIGN_OR_RETURN(go_on, take(next.get()));
    if (!*go_on) break;
  }
  if (out.clusters > 1) {
    FAMC_ASSIGN_OR_RETURN(
        out.labels, options.memo ? options.memo->segment(x0c, y, frames, faces, out.clusters,
                                                         options.segmentation, &best_checkpoint)
                                 : segment(x0c, y, frames, faces, out.clusters,
                                           options.segmentation, &best_checkpoint, nullptr));
  }
  return out;
}

StatusOr<std::vector<int32_t>> SegmentationMemo::segment(
    const std::vector<Vec3f>& x0c, const float* y, int frames, const std::vector<Face>& faces,
    int clusters, const SegmentationOptions& options, const SegmentationCheckpoint* from) {
  const Key key{clusters,
                options.max_iterations,
                options.min_changes_fraction,
                options.init_iterations,
                options.max_swaps,
                options.swap_threshold,
                options.smoothing_tolerance,
                options.seed};
  std::promise<StatusOr<std::vector<int32_t>>> mine;
  std::shared_future<StatusOr<std::vector<int32_t>>> theirs;
  {
    const std::lock_guard<std::mutex> lock(mu_);
    auto it = done_.find(key);
    if (it != done_.end())
      theirs = it->second;
    else
      done_.emplace(key, mine.get_future().share());
  }
  if (theirs.valid()) return theirs.get();  // computed, or being computed, by another model
  StatusOr<std::vector<int32_t>> labels =
      famc::encoder::segment(x0c, y, frames, faces, clusters, options, from, nullptr);
  mine.set_value(labels);
  return labels;
}

}  // namespace famc::encoder
