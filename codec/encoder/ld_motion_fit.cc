#include "codec/encoder/ld_motion_fit.h"

#include <Eigen/Dense>
#include <algorithm>
#include <memory>
#include <string>

#include "codec/decoder/parallel.h"

namespace famc::encoder {

namespace {

Status invalid(const std::string& what) {
  return Status(StatusCode::kInvalidArgument, "LD motion fit: " + what);
}

// One vertex's row of the least-squares problem: sum over entries of coef * (x0c(u), 1) in
// the columns of cluster k, entries merged by cluster.
struct RowEntry {
  int32_t k;
  double phi[4];
};

}  // namespace

StatusOr<std::vector<AffineFit>> fit_affines_for_ld(const std::vector<Vec3f>& x0c, const float* y,
                                                    int frames, const std::vector<int32_t>& labels,
                                                    int clusters, const LayeredDecomposition& d,
                                                    size_t coded_layers,
                                                    const std::vector<LDFrameRef>& order,
                                                    double robust_scale, int threads, int window) {
  const int iterations = robust_scale > 0 ? 4 : 1;
  const size_t V = x0c.size(), K = static_cast<size_t>(clusters), F = static_cast<size_t>(frames);
  if (labels.size() != V || clusters < 1) return invalid("labels do not match the vertices");
  if (order.size() != F) return invalid("the coding order does not have one entry per frame");
  if (coded_layers > d.layers.size()) return invalid("more coded layers than decomposed");
  FAMC_ASSIGN_OR_RETURN(std::vector<AffineFit> fits,
                        fit_cluster_affines(x0c, y, frames, labels, clusters));

  const Eigen::Index n = static_cast<Eigen::Index>(4 * K);
  // Each coded vertex's row, the same in every frame: its entries merged by cluster.
  struct Row {
    size_t v = 0, first = 0, count = 0;
    const std::vector<int32_t>* from = nullptr;
  };
  std::vector<Row> rows;
  std::vector<RowEntry> entries;
  for (size_t l = 0; l < coded_layers; ++l) {
    const LDLayer& layer = d.layers[l];
    for (size_t i = 0; i < layer.vertices.size(); ++i) {
      Row r;
      r.v = static_cast<size_t>(layer.vertices[i]);
      r.from = &layer.from[i];
      r.first = entries.size();
      auto add = [&](size_t u, double coef) {
        const int32_t k = labels[u];
        auto it = std::find_if(entries.begin() + static_cast<ptrdiff_t>(r.first), entries.end(),
                               [&](const RowEntry& a) { return a.k == k; });
        if (it == entries.end()) it = entries.insert(entries.end(), RowEntry{k, {0, 0, 0, 0}});
        for (int c = 0; c < 3; ++c) it->phi[c] += coef * double(x0c[u][static_cast<size_t>(c)]);
        it->phi[3] += coef;
      };
      add(r.v, 1.0);
      if (!r.from->empty()) {
        const double w = 1.0 / static_cast<double>(r.from->size());
        for (int32_t u : *r.from) add(static_cast<size_t>(u), -w);
      }
      r.count = entries.size() - r.first;
      rows.push_back(r);
    }
  }
  for (const LDFrameRef& fr : order)
    if (fr.display < 0 || static_cast<size_t>(fr.display) >= F) return invalid("bad frame order");
  // Row ri's entries times rw added to the normal matrix's lower triangle (all that the
  // Cholesky factorisation reads).
  auto add_normal = [&](Eigen::MatrixXd& N, const Row& r, double rw) {
    const RowEntry* row = &entries[r.first];
    for (size_t ai = 0; ai < r.count; ++ai) {
      const RowEntry& a = row[ai];
      const Eigen::Index ia = 4 * a.k;
      for (size_t bi = 0; bi < r.count; ++bi) {
        const RowEntry& b = row[bi];
        const Eigen::Index ib = 4 * b.k;
        if (ib > ia) continue;
        for (int p = 0; p < 4; ++p)
          for (int q = 0; q < (ib == ia ? p + 1 : 4); ++q)
            N(ia + p, ib + q) += rw * a.phi[p] * b.phi[q];
      }
    }
  };
  // The neighbour means cancel a translation common to the clusters (and a cluster's whole
  // transform where no coded vertex sees it): a tiny pull towards the position fit decides
  // those directions and leaves the others as they are.
  auto add_pull = [n](Eigen::MatrixXd& N) {
    Eigen::VectorXd mu(n);
    const double mean_diag = std::max(N.diagonal().mean(), 1e-30);
    for (Eigen::Index i = 0; i < n; ++i) {
      mu(i) = 1e-7 * N(i, i) + 1e-10 * mean_diag;
      N(i, i) += mu(i);
    }
    return mu;
  };
  // Without reweighting the normal matrix is the same in every frame: factored once.
  // Positive definite with the pull: Cholesky (blocked, several times faster than LDLT at
  // 64 clusters).
  Eigen::MatrixXd unweighted_n = Eigen::MatrixXd::Zero(n, n);
  for (const Row& r : rows) add_normal(unweighted_n, r, 1.0);
  const Eigen::VectorXd unweighted_mu = add_pull(unweighted_n);
  const Eigen::LLT<Eigen::MatrixXd> unweighted(unweighted_n);

  std::vector<double> e(F * V * 3, 0.0);  // each fitted frame's residual y - model
  // One frame's fit, against its references' residuals (fitted before).
  auto fit_frame = [&](const LDFrameRef& fr) {
    const size_t f = static_cast<size_t>(fr.display);
    const float* yf = y + f * V * 3;
    const double* e0 = fr.type >= 1 ? &e[static_cast<size_t>(fr.r0) * V * 3] : nullptr;
    const double* e1 = fr.type == 2 ? &e[static_cast<size_t>(fr.r1) * V * 3] : nullptr;
    std::vector<double> z(V * 3);  // y less what the predictor takes from references
    for (size_t i = 0; i < V * 3; ++i) {
      double p = 0;
      if (e1)
        p = 0.5 * (e0[i] + e1[i]);
      else if (e0)
        p = e0[i];
      z[i] = double(yf[i]) - p;
    }

    // Each row's target, the same in every iteration.
    std::vector<double> targets(3 * rows.size());
    for (size_t ri = 0; ri < rows.size(); ++ri) {
      const Row& r = rows[ri];
      double* target = &targets[3 * ri];
      for (size_t c = 0; c < 3; ++c) target[c] = z[3 * r.v + c];
      if (!r.from->empty()) {
        const double w = 1.0 / static_cast<double>(r.from->size());
        for (int32_t u : *r.from)
          for (size_t c = 0; c < 3; ++c) target[c] -= w * z[3 * static_cast<size_t>(u) + c];
      }
    }
    const int passes = window > 0 && fr.display >= window ? 1 : iterations;
    Eigen::MatrixXd N;  // reweighted, factored in place
    for (int iteration = 0; iteration < passes; ++iteration) {
      const bool weighted = iteration > 0;
      if (weighted) N.setZero(n, n);
      Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(n, 3);
      for (size_t ri = 0; ri < rows.size(); ++ri) {
        const Row& r = rows[ri];
        const RowEntry* row = &entries[r.first];
        const double* target = &targets[3 * ri];
        double rw = 1.0;
        if (weighted) {
          // Iteratively reweighted: |d| approximates the coded magnitude's cost better than d^2.
          double dd = 0;
          for (size_t c = 0; c < 3; ++c) {
            double pred = 0;
            for (size_t ai = 0; ai < r.count; ++ai) {
              const RowEntry& a = row[ai];
              const double* m = fits[f * K + static_cast<size_t>(a.k)].m;
              pred += m[4 * c] * a.phi[0] + m[4 * c + 1] * a.phi[1] + m[4 * c + 2] * a.phi[2] +
                      m[4 * c + 3] * a.phi[3];
            }
            dd += (target[c] - pred) * (target[c] - pred);
          }
          rw = 1.0 / std::max(std::sqrt(dd), robust_scale);
        }
        for (size_t ai = 0; ai < r.count; ++ai) {
          const RowEntry& a = row[ai];
          const Eigen::Index ia = 4 * a.k;
          for (int p = 0; p < 4; ++p)
            for (size_t c = 0; c < 3; ++c)
              rhs(ia + p, static_cast<Eigen::Index>(c)) += rw * a.phi[p] * target[c];
        }
        if (weighted) add_normal(N, r, rw);
      }
      const Eigen::VectorXd mu = weighted ? add_pull(N) : unweighted_mu;
      for (size_t k = 0; k < K; ++k)
        for (Eigen::Index p = 0; p < 4; ++p) {
          const Eigen::Index i = static_cast<Eigen::Index>(4 * k) + p;
          for (Eigen::Index c = 0; c < 3; ++c) rhs(i, c) += mu(i) * fits[f * K + k].m[4 * c + p];
        }
      Eigen::MatrixXd theta;
      bool solved = false;
      if (weighted) {
        const Eigen::LLT<Eigen::Ref<Eigen::MatrixXd>> llt(N);
        theta = llt.solve(rhs);
        solved = llt.info() == Eigen::Success;
      } else {
        theta = unweighted.solve(rhs);
        solved = unweighted.info() == Eigen::Success;
      }
      if (solved && theta.allFinite())  // else the position fit stays
        for (size_t k = 0; k < K; ++k)
          for (Eigen::Index c = 0; c < 3; ++c)
            for (Eigen::Index p = 0; p < 4; ++p)
              fits[f * K + k].m[4 * c + p] = theta(static_cast<Eigen::Index>(4 * k) + p, c);
    }

    double* ef = &e[f * V * 3];
    for (size_t v = 0; v < V; ++v) {
      const double* m = fits[f * K + static_cast<size_t>(labels[v])].m;
      for (size_t c = 0; c < 3; ++c)
        ef[3 * v + c] = double(yf[3 * v + c]) - (m[4 * c] * x0c[v][0] + m[4 * c + 1] * x0c[v][1] +
                                                 m[4 * c + 2] * x0c[v][2] + m[4 * c + 3]);
    }
  };
  // In coding order, each frame after its references: the frames whose references are all
  // fitted are independent, fitted side by side (the same fits on any number of threads).
  std::vector<char> fitted(F, 0);
  auto ready = [&](const LDFrameRef& fr) {
    return (fr.type < 1 || fitted[static_cast<size_t>(fr.r0)]) &&
           (fr.type != 2 || fitted[static_cast<size_t>(fr.r1)]);
  };
  for (size_t j = 0; j < order.size();) {
    size_t end = j + 1;  // a frame whose references are not fitted yet goes alone
    while (end < order.size() && ready(order[j]) && ready(order[end])) ++end;
    decoder::parallel_for(end - j, threads, 1, [&](size_t i0, size_t i1) {
      for (size_t i = i0; i < i1; ++i) fit_frame(order[j + i]);
    });
    for (; j < end; ++j) fitted[static_cast<size_t>(order[j].display)] = 1;
  }
  return fits;
}

}  // namespace famc::encoder
