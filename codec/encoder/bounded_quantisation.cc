#include "codec/encoder/bounded_quantisation.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>

#include "codec/decoder/integer_lifting.h"
#include "codec/decoder/scalable_residuals.h"

namespace famc::encoder {

namespace {

// How far the samples would stand outside the bound after adding scale * change, squared and
// summed: what a repair reduces.
double excess(const double* e, const double* change, double scale, int len, double bound) {
  double s = 0;
  for (int t = 0; t < len; ++t) {
    const double over = std::fabs(e[t] + scale * change[t]) - bound;
    if (over > 0) s += over * over;
  }
  return s;
}

bool within(const double* e, const double* change, double scale, int len, double bound) {
  for (int t = 0; t < len; ++t)
    if (std::fabs(e[t] + scale * change[t]) > bound) return false;
  return true;
}

// One signal: levels q[n * 3] (n < len, stride 3 in the unit's layout), its errors e[t].
// rows[n * len + t] is basis function n at sample t times the level spacing. Only the first
// `coded` coefficients move (the bands after them are not coded).
struct Signal {
  const double* rows;
  int len, coded;
  int32_t top;
  double bound;
  int32_t* q;
  double* e;
  const double* row(int n) const {
    return rows + static_cast<size_t>(n) * static_cast<size_t>(len);
  }
  void apply(int n, int32_t s) const {
    q[n * 3] += s;
    const double* r = row(n);
    for (int t = 0; t < len; ++t) e[t] += s * r[t];
  }
};

// Repair: the move that takes the most excess away, while any is left. Where no move helps,
// the least harmful one that does not undo one of the last `tabu_length` moves (a tabu
// search), for at most `steps` moves. False if the signal stays outside.
bool repair(const Signal& x, int steps, int tabu_length) {
  double now = excess(x.e, x.row(0), 0.0, x.len, x.bound);
  std::vector<std::pair<int, int>> tabu(static_cast<size_t>(tabu_length), {-1, 0});
  size_t tabu_at = 0;
  for (int step = 0; now > 0 && step < steps; ++step) {
    double best = now, worse = INFINITY;
    int best_n = -1, best_s = 0, worse_n = -1, worse_s = 0;
    for (int n = 0; n < x.coded; ++n)
      for (int s : {-1, 1}) {
        if (std::abs(x.q[n * 3] + s) > x.top) continue;
        const double v = excess(x.e, x.row(n), s, x.len, x.bound);
        if (v < best) best = v, best_n = n, best_s = s;
        if (v < worse && std::find(tabu.begin(), tabu.end(), std::make_pair(n, -s)) == tabu.end())
          worse = v, worse_n = n, worse_s = s;
      }
    if (best_n < 0) {
      if (worse_n < 0) return false;
      best_n = worse_n, best_s = worse_s, best = worse;
    }
    x.apply(best_n, best_s);
    tabu[tabu_at] = {best_n, best_s};
    tabu_at = (tabu_at + 1) % tabu.size();
    now = best;
  }
  return now <= 0;
}

// Trim: each level one step towards its target (zero, or the levels of the vector the
// residual coder will likely predict it from) where the bound allows, the highest
// coefficients first (the last significant one costs the most: its significance, last flag
// and the zeros before it), until nothing moves.
void trim(const Signal& x, const int32_t* target) {
  for (bool moved = true; moved;) {
    moved = false;
    for (int n = x.coded - 1; n >= 0; --n) {
      const int32_t v = x.q[n * 3], goal = target ? target[n * 3] : 0;
      if (v == goal) continue;
      const int s = v > goal ? -1 : 1;
      if (within(x.e, x.row(n), s, x.len, x.bound)) {
        x.apply(n, s);
        moved = true;
      }
    }
  }
}

// A short repair first; where it fails (a few signals), a long one from the same start.
// Then, with `trimmed`, trimmed towards `target` (null: zero).
bool bound_signal(const Signal& x, const int32_t* target, bool trimmed) {
  const size_t L = static_cast<size_t>(x.len);
  std::vector<int32_t> q0(L);
  std::vector<double> e0(x.e, x.e + x.len);
  for (size_t n = 0; n < L; ++n) q0[n] = x.q[n * 3];
  if (!repair(x, 2 * x.len, 8)) {
    for (size_t n = 0; n < L; ++n) x.q[n * 3] = q0[n];
    std::copy(e0.begin(), e0.end(), x.e);
    if (!repair(x, 8 * x.len, 16)) return false;
  }
  if (trimmed) trim(x, target);
  return true;
}

}  // namespace

bool bound_dct_levels(const decoder::DctBasis& basis, double bound, SignalErrors& err,
                      QuantisedUnit& u, bool trim) {
  const int len = u.q.len, nbr = u.q.nbr;
  const size_t L = static_cast<size_t>(len);
  const int32_t top = static_cast<int32_t>((int64_t{1} << u.header.nbits) - 1);
  // Per component: basis function n at sample t times the spacing 1 / step.
  std::vector<double> rows[3];
  for (int c = 0; c < 3; ++c) {
    const double spacing = 1.0 / decoder::dct_step(u.header.nbits, u.header.max[size_t(c)]);
    rows[c].resize(L * L);
    for (int n = 0; n < len; ++n)
      for (int t = 0; t < len; ++t)
        rows[c][static_cast<size_t>(n) * L + static_cast<size_t>(t)] =
            spacing * double(basis.at(n, t));
  }
  int first = 0, width = 0;
  decoder::band_of_layer(len, u.header.NMaxLayers, u.header.NLayers - 1, first, width);
  const int coded = first + width;
  // Where the residual coder predicts a vector from an earlier one (as it would code the
  // levels rounded), the levels are trimmed towards that one's as trimmed: the difference is
  // what it codes. In vector order, then.
  std::vector<VectorPrediction> predictions;
  if (trim && u.header.NMaxLayers == 1) predictions = unit_predictions(u);
  std::vector<int32_t> target(L * 3);
  for (size_t v = 0; v < static_cast<size_t>(nbr); ++v)
    for (size_t c = 0; c < 3; ++c) {
      if (u.header.max[c] == 0.0f) continue;
      int32_t* q = &u.q.q[v * L * 3 + c];
      const int32_t* goal = nullptr;
      if (!predictions.empty() && predictions[v * 3 + c].pred > 0) {
        const VectorPrediction& p = predictions[v * 3 + c];
        const int32_t* from = q - static_cast<size_t>(p.pred) * L * 3;
        for (size_t k = 0; k < L; ++k)
          target[k * 3] = k < static_cast<size_t>(p.dim) ? from[k * 3] : 0;
        goal = target.data();
      }
      // One signal outside leaves the unit outside: the caller gives it up.
      if (!bound_signal({rows[c].data(), len, coded, top, bound, q, &err[(v * 3 + c) * L]}, goal,
                        trim))
        return false;
    }
  // Which coefficient rows are all zero, as the quantiser leaves it.
  std::fill(u.q.zero_k.begin(), u.q.zero_k.end(), 1);
  for (size_t v = 0; v < static_cast<size_t>(nbr); ++v)
    for (size_t k = 0; k < L; ++k)
      for (size_t c = 0; c < 3; ++c)
        if (u.q.q[(v * L + k) * 3 + c]) u.q.zero_k[k] = 0;
  return true;
}
void bounded_lifting_samples(const double* y, int len, double reach, int64_t top, int64_t* out) {
  auto rounded = [&](int k) { return std::clamp<int64_t>(std::llround(y[k]), 0, top); };
  const std::vector<int> levels = decoder::lifting_levels(len);
  if (reach < 0.5 || levels.empty()) {
    for (int k = 0; k < len; ++k) out[k] = rounded(k);
    return;
  }
  // The low band after j splits holds the samples at multiples of 2^j.
  const int J = static_cast<int>(levels.size());
  for (int k = 0; (k << J) < len; ++k) out[k << J] = rounded(k << J);
  std::vector<int64_t> evens;
  for (int j = J; j >= 1; --j) {
    const int m = levels[static_cast<size_t>(j - 1)], posd = m - m / 2, shift = j - 1;
    evens.resize(static_cast<size_t>(posd));
    for (int k = 0; k < posd; ++k) evens[static_cast<size_t>(k)] = out[(2 * k) << shift];
    for (int k = 0; k < m / 2; ++k) {
      const int t = (2 * k + 1) << shift;
      const int64_t lo = std::max<int64_t>(0, static_cast<int64_t>(std::ceil(y[t] - reach)));
      const int64_t hi = std::min<int64_t>(top, static_cast<int64_t>(std::floor(y[t] + reach)));
      const int64_t p = decoder::lifting_prediction(evens.data(), posd, k);
      out[t] = lo <= hi ? std::clamp(p, lo, hi) : rounded(t);
    }
  }
}

}  // namespace famc::encoder
