#include "codec/encoder/ld_motion_fit.h"

#include <Eigen/Dense>
#include <Eigen/SparseCholesky>
#include <algorithm>
#include <map>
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
  // The normal matrix is sparse in 4x4 blocks: cluster a's with cluster b's where a row holds
  // both (clusters that meet across the coded vertices' neighbourhoods), and every diagonal
  // block. Its lower triangle (all the Cholesky factorisation reads), compressed by columns:
  // slot[4 * block + q] is where column 4 b + q of block (a, b) starts (at row 4 a, or 4 a + q
  // on the diagonal); row_blocks lists each row's entry pairs' blocks in add_normal's order.
  struct Block {
    int32_t a, b;
  };
  std::vector<Block> blocks;
  std::vector<uint32_t> row_blocks;
  {
    std::map<std::pair<int32_t, int32_t>, uint32_t> id;
    auto block = [&](int32_t a, int32_t b) {
      const auto it = id.emplace(std::make_pair(b, a), static_cast<uint32_t>(blocks.size()));
      if (it.second) blocks.push_back({a, b});
      return it.first->second;
    };
    for (int32_t k = 0; k < clusters; ++k) block(k, k);
    for (const Row& r : rows)
      for (size_t ai = 0; ai < r.count; ++ai)
        for (size_t bi = 0; bi < r.count; ++bi) {
          const int32_t a = entries[r.first + ai].k, b = entries[r.first + bi].k;
          if (b <= a) row_blocks.push_back(block(a, b));
        }
  }
  Eigen::SparseMatrix<double> pattern(n, n);
  std::vector<Eigen::Index> slot(4 * blocks.size()), diagonal(static_cast<size_t>(n));
  {
    std::vector<Eigen::Triplet<double>> t;
    for (const Block& bl : blocks)
      for (int p = 0; p < 4; ++p)
        for (int q = 0; q < (bl.a == bl.b ? p + 1 : 4); ++q)
          t.emplace_back(4 * bl.a + p, 4 * bl.b + q, 0.0);
    pattern.setFromTriplets(t.begin(), t.end());
    pattern.makeCompressed();
    auto at = [&](Eigen::Index i, Eigen::Index j) {
      const int* inner = pattern.innerIndexPtr();
      return static_cast<Eigen::Index>(std::lower_bound(inner + pattern.outerIndexPtr()[j],
                                                        inner + pattern.outerIndexPtr()[j + 1],
                                                        static_cast<int>(i)) -
                                       inner);
    };
    for (size_t bi = 0; bi < blocks.size(); ++bi)
      for (int q = 0; q < 4; ++q)
        slot[4 * bi + static_cast<size_t>(q)] =
            at(4 * blocks[bi].a + (blocks[bi].a == blocks[bi].b ? q : 0), 4 * blocks[bi].b + q);
    for (Eigen::Index i = 0; i < n; ++i) diagonal[static_cast<size_t>(i)] = at(i, i);
  }
  std::vector<size_t> row_block_start(rows.size() + 1, 0);
  for (size_t ri = 0; ri < rows.size(); ++ri)
    row_block_start[ri + 1] = row_block_start[ri] + rows[ri].count * (rows[ri].count + 1) / 2;
  // Row ri's entries times rw added to the normal matrix's values.
  auto add_normal = [&](double* values, size_t ri, double rw) {
    const Row& r = rows[ri];
    const RowEntry* row = &entries[r.first];
    const uint32_t* pair = &row_blocks[row_block_start[ri]];
    for (size_t ai = 0; ai < r.count; ++ai) {
      const RowEntry& a = row[ai];
      for (size_t bi = 0; bi < r.count; ++bi) {
        const RowEntry& b = row[bi];
        if (b.k > a.k) continue;
        const Eigen::Index* column = &slot[4 * *pair++];
        if (a.k == b.k) {
          for (int p = 0; p < 4; ++p)
            for (int q = 0; q <= p; ++q) values[column[q] + p - q] += rw * a.phi[p] * b.phi[q];
        } else {
          for (int p = 0; p < 4; ++p)
            for (int q = 0; q < 4; ++q) values[column[q] + p] += rw * a.phi[p] * b.phi[q];
        }
      }
    }
  };
  // The neighbour means cancel a translation common to the clusters (and a cluster's whole
  // transform where no coded vertex sees it): a tiny pull towards the position fit decides
  // those directions and leaves the others as they are.
  auto add_pull = [&](double* values) {
    Eigen::VectorXd mu(n);
    double sum = 0;
    for (Eigen::Index at : diagonal) sum += values[at];
    const double mean_diag = std::max(sum / static_cast<double>(n), 1e-30);
    for (Eigen::Index i = 0; i < n; ++i) {
      double& nii = values[diagonal[static_cast<size_t>(i)]];
      mu(i) = 1e-7 * nii + 1e-10 * mean_diag;
      nii += mu(i);
    }
    return mu;
  };
  // Positive definite with the pull: sparse Cholesky, its ordering (minimum degree) found once
  // per frame. Without reweighting the normal matrix is the same in every frame: factored once.
  using Cholesky = Eigen::SimplicialLLT<Eigen::SparseMatrix<double>, Eigen::Lower>;
  Eigen::SparseMatrix<double> unweighted_n = pattern;
  for (size_t ri = 0; ri < rows.size(); ++ri) add_normal(unweighted_n.valuePtr(), ri, 1.0);
  const Eigen::VectorXd unweighted_mu = add_pull(unweighted_n.valuePtr());
  const Cholesky unweighted(unweighted_n);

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
    Eigen::SparseMatrix<double> N;  // reweighted
    Cholesky llt;
    for (int iteration = 0; iteration < passes; ++iteration) {
      const bool weighted = iteration > 0;
      if (weighted) {
        if (iteration == 1) {
          N = pattern;
          llt.analyzePattern(N);
        }
        std::fill_n(N.valuePtr(), N.nonZeros(), 0.0);
      }
      // Row-major: a row's three coordinates are added side by side.
      Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor> rhs =
          Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>::Zero(n, 3);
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
        if (weighted) add_normal(N.valuePtr(), ri, rw);
      }
      const Eigen::VectorXd mu = weighted ? add_pull(N.valuePtr()) : unweighted_mu;
      for (size_t k = 0; k < K; ++k)
        for (Eigen::Index p = 0; p < 4; ++p) {
          const Eigen::Index i = static_cast<Eigen::Index>(4 * k) + p;
          for (Eigen::Index c = 0; c < 3; ++c) rhs(i, c) += mu(i) * fits[f * K + k].m[4 * c + p];
        }
      Eigen::MatrixXd theta;
      bool solved = false;
      if (weighted) {
        llt.factorize(N);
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
