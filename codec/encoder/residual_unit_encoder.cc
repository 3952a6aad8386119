#include "codec/encoder/residual_unit_encoder.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif
#include <limits>

#include "codec/decoder/integer_lifting.h"
#include "codec/encoder/bounded_quantisation.h"
#include "codec/entropy/cabac_context.h"
#include "codec/entropy/cabac_tables.h"
#include "codec/entropy/residual_coder.h"

namespace famc::encoder {

namespace {

constexpr int kMaxNbits = 30;
constexpr int kMaxPred = 63;  // the reference encoder's search range

// Smallest nbits whose 2^nbits - 1 levels hold `levels`.
int bits_for(double levels) {
  int n = 1;
  while (n < kMaxNbits && static_cast<double>((int64_t{1} << n) - 1) < levels) ++n;
  return n;
}

decoder::UnitCoefficients empty_coefficients(int nbr, int len) {
  decoder::UnitCoefficients u = decoder::empty_unit(nbr, len);
  u.q.assign(static_cast<size_t>(nbr) * static_cast<size_t>(len) * 3, 0);
  return u;
}

void set_bands(QuantisedUnit& u, const UnitQuantiser& quantiser) {
  const int len = u.q.len;
  const int bands = std::clamp(quantiser.bands, 1, std::max(1, len));
  u.header.NMaxLayers = static_cast<uint8_t>(bands);
  u.header.NLayers = static_cast<uint8_t>(std::clamp(quantiser.coded_bands, 1, bands));
  // The bands that are not coded are not reconstructed either.
  int first = 0, width = 0;
  decoder::band_of_layer(len, bands, u.header.NLayers - 1, first, width);
  const int coded_end = first + width;
  for (int v = 0; v < u.q.nbr; ++v)
    for (int k = coded_end; k < len; ++k)
      for (int c = 0; c < 3; ++c)
        u.q.q[(static_cast<size_t>(v) * static_cast<size_t>(len) + static_cast<size_t>(k)) * 3 +
              static_cast<size_t>(c)] = 0;
  std::fill(u.q.zero_k.begin(), u.q.zero_k.end(), 1);
  for (int v = 0; v < u.q.nbr; ++v)
    for (int k = 0; k < len; ++k)
      for (int c = 0; c < 3; ++c)
        if (u.q.q[(static_cast<size_t>(v) * static_cast<size_t>(len) + static_cast<size_t>(k)) * 3 +
                  static_cast<size_t>(c)])
          u.q.zero_k[static_cast<size_t>(k)] = 0;
}

}  // namespace

std::vector<double> forward_dct(const decoder::DctBasis& basis, const std::vector<double>& x,
                                size_t width) {
  const int len = basis.size();
  std::vector<double> out(static_cast<size_t>(len) * width, 0.0);
  for (int n = 0; n < len; ++n) {
    double* o = &out[static_cast<size_t>(n) * width];
    for (int k = 0; k < len; ++k) {
      const double b = basis.at(n, k);
      const double* xs = &x[static_cast<size_t>(k) * width];
      for (size_t j = 0; j < width; ++j) o[j] += b * xs[j];
    }
  }
  return out;
}

QuantisedUnit quantise_dct_spectrum(const std::vector<double>& spectrum, int nbr, int len,
                                    const UnitQuantiser& quantiser) {
  QuantisedUnit u;
  u.q = empty_coefficients(nbr, len);
  const size_t width = static_cast<size_t>(nbr) * 3;
  double largest[3] = {0, 0, 0};
  for (size_t i = 0; i < spectrum.size(); ++i)
    largest[i % 3] = std::max(largest[i % 3], std::fabs(spectrum[i]));
  int nbits = quantiser.nbits;
  const double* quantum = quantiser.quantum;
  double scaled[3];
  if (!(quantum[0] > 0) && quantiser.rule_scale != 1) {
    const double rule_levels = static_cast<double>((int64_t{1} << nbits) - 1);
    for (int c = 0; c < 3; ++c)
      scaled[c] = largest[c] > 0 ? quantiser.rule_scale * largest[c] / rule_levels : 1.0;
    quantum = scaled;
  }
  if (quantum[0] > 0) {
    nbits = 1;
    for (int c = 0; c < 3; ++c) nbits = std::max(nbits, bits_for(largest[c] / quantum[c]));
  }
  u.header.nbits = static_cast<uint8_t>(nbits);
  const double levels = static_cast<double>((int64_t{1} << nbits) - 1);
  double step[3];
  for (int c = 0; c < 3; ++c) {
    const double top = quantum[0] > 0 ? quantum[c] * levels : largest[c];
    u.header.max[static_cast<size_t>(c)] = largest[c] > 0 ? static_cast<float>(top) : 0.0f;
    u.header.min[static_cast<size_t>(c)] = 0.0f;
    step[c] = decoder::dct_step(nbits, u.header.max[static_cast<size_t>(c)]);
  }
  const double keep = 0.5 - quantiser.deadzone;
  // In tiles of vectors: the spectrum is coefficient-major, the levels vector-major.
  constexpr size_t kTile = 16 * 3;
  const size_t L = static_cast<size_t>(len);
  for (size_t j0 = 0; j0 < width; j0 += kTile) {
    const size_t j1 = std::min(width, j0 + kTile);
    for (size_t n = 0; n < L; ++n) {
      const double* row = &spectrum[n * width];
      for (size_t j = j0; j < j1; ++j) {
        const double y = row[j] * step[j % 3];
        const double a = std::floor(std::fabs(y) + keep);
        const int32_t q = static_cast<int32_t>(std::min(a, levels));
        u.q.q[((j / 3) * L + n) * 3 + j % 3] = y < 0 ? -q : q;
      }
    }
  }
  set_bands(u, quantiser);
  return u;
}

QuantisedUnit quantise_dct_unit(const decoder::DctBasis& basis, const std::vector<double>& values,
                                int nbr, const UnitQuantiser& quantiser) {
  return quantise_dct_spectrum(forward_dct(basis, values, static_cast<size_t>(nbr) * 3), nbr,
                               basis.size(), quantiser);
}

QuantisedUnit quantise_lifting_unit(const std::vector<double>& values, int nbr, int len,
                                    const UnitQuantiser& quantiser) {
  QuantisedUnit u;
  u.q = empty_coefficients(nbr, len);
  const size_t width = static_cast<size_t>(nbr) * 3;
  double lo[3], hi[3];
  for (int c = 0; c < 3; ++c) {
    lo[c] = std::numeric_limits<double>::infinity();
    hi[c] = -lo[c];
  }
  for (size_t i = 0; i < values.size(); ++i) {
    lo[i % 3] = std::min(lo[i % 3], values[i]);
    hi[i % 3] = std::max(hi[i % 3], values[i]);
  }
  int nbits = quantiser.nbits;
  if (quantiser.quantum[0] > 0) {
    nbits = 1;
    for (int c = 0; c < 3; ++c)
      nbits = std::max(nbits, bits_for((hi[c] - lo[c]) / quantiser.quantum[c] + 1));
  }
  u.header.nbits = static_cast<uint8_t>(nbits);
  const int64_t top = (int64_t{1} << nbits) - 1;
  double step[3];
  for (int c = 0; c < 3; ++c) {
    const size_t cc = static_cast<size_t>(c);
    u.header.min[cc] = static_cast<float>(lo[c]);
    u.header.max[cc] =
        quantiser.quantum[0] > 0
            ? static_cast<float>(lo[c] + quantiser.quantum[c] * static_cast<double>(top))
            : static_cast<float>(hi[c]);
    // As the decoder computes it: (2^nbits - 1) over the float range.
    const float range = u.header.max[cc] - u.header.min[cc];
    step[c] = range != 0.0f ? static_cast<double>(top) / range : 1.0;
  }
  std::vector<int64_t> signal(static_cast<size_t>(len)), scratch;
  std::vector<double> exact(static_cast<size_t>(len));
  for (int v = 0; v < nbr; ++v)
    for (int c = 0; c < 3; ++c) {
      const size_t j = static_cast<size_t>(v) * 3 + static_cast<size_t>(c);
      for (int k = 0; k < len; ++k)
        exact[static_cast<size_t>(k)] =
            (values[static_cast<size_t>(k) * width + j] -
             static_cast<double>(u.header.min[static_cast<size_t>(c)])) *
            step[c];
      if (quantiser.bound > 0) {
        bounded_lifting_samples(exact.data(), len, quantiser.bound * step[c], top, signal.data());
      } else {
        for (int k = 0; k < len; ++k)
          signal[static_cast<size_t>(k)] =
              std::clamp<int64_t>(std::llround(exact[static_cast<size_t>(k)]), 0, top);
      }
      decoder::forward_integer_lifting(signal.data(), len, scratch);
      for (int k = 0; k < len; ++k)
        u.q.q[(static_cast<size_t>(v) * static_cast<size_t>(len) + static_cast<size_t>(k)) * 3 +
              static_cast<size_t>(c)] = static_cast<int32_t>(signal[static_cast<size_t>(k)]);
    }
  set_bands(u, quantiser);
  return u;
}

namespace {

// Estimated bits of one coded value (significance, level, sign): enough to rank choices.
struct ValueCosts {
  float small[256];
  ValueCosts() {
    small[0] = 0.4f;
    for (int a = 1; a < 256; ++a) small[a] = 2.5f + 2.0f * std::log2(static_cast<float>(a));
  }
};
const ValueCosts kValueCosts;

inline float value_cost(int32_t x) {
  const uint32_t a = static_cast<uint32_t>(x < 0 ? -x : x);
  if (a < 256) return kValueCosts.small[a];
  return 2.5f + 2.0f * std::log2(static_cast<float>(a));
}

// value_cost in 1/16 bits with log2 read off the float's exponent and mantissa (piecewise
// linear): integer sums, no table, so the shortlist's scan runs in vector lanes.
inline int32_t fixed_value_cost(int32_t x) {
  const int32_t a = x < 0 ? -x : x;
  const float f = static_cast<float>(a);
  int32_t bits;
  std::memcpy(&bits, &f, sizeof bits);
  const int32_t log2_16ths = (bits - 0x3F800000) >> 18;  // 32 log2(a), a >= 1
  return a == 0 ? 6 : 40 + log2_16ths;
}

// The shortlist's scan at coefficient k (`k1` = k + 1) for lanes 0..m-1: the earlier
// vectors' coefficient k in `col` (readable up to kLanes), x's coefficient `xk` costing
// `cost_xk`. Lanes m..kLanes-1 compute garbage that is never read.
constexpr int kLanes = 64;
static_assert(kLanes >= kMaxPred && kLanes % 4 == 0);
inline void scan_lanes(const int32_t* col, int32_t xk, int32_t cost_xk, int32_t k1, int m,
                       int32_t* total, int32_t* low, int32_t* low_k) {
#if defined(__SSE2__)
  const __m128i x4 = _mm_set1_epi32(xk), cx4 = _mm_set1_epi32(cost_xk - 40);
  const __m128i k4 = _mm_set1_epi32(k1), one = _mm_set1_epi32(0x3F800000);
  const __m128i six = _mm_set1_epi32(6 - 40), zero = _mm_setzero_si128();
  for (int j = 0; j < m; j += 4) {
    const __m128i d = _mm_sub_epi32(x4, _mm_loadu_si128(reinterpret_cast<const __m128i*>(col + j)));
    const __m128i sign = _mm_srai_epi32(d, 31);
    const __m128i a = _mm_sub_epi32(_mm_xor_si128(d, sign), sign);
    const __m128i bits = _mm_castps_si128(_mm_cvtepi32_ps(a));
    const __m128i lg = _mm_srai_epi32(_mm_sub_epi32(bits, one), 18);
    const __m128i is0 = _mm_cmpeq_epi32(a, zero);
    const __m128i c = _mm_or_si128(_mm_and_si128(is0, six), _mm_andnot_si128(is0, lg));
    __m128i* tp = reinterpret_cast<__m128i*>(total + j);
    __m128i* lp = reinterpret_cast<__m128i*>(low + j);
    __m128i* kp = reinterpret_cast<__m128i*>(low_k + j);
    const __m128i t = _mm_sub_epi32(_mm_add_epi32(_mm_load_si128(tp), c), cx4);
    _mm_store_si128(tp, t);
    const __m128i l = _mm_load_si128(lp);
    const __m128i lower = _mm_cmplt_epi32(t, l);
    _mm_store_si128(lp, _mm_or_si128(_mm_and_si128(lower, t), _mm_andnot_si128(lower, l)));
    const __m128i lk = _mm_load_si128(kp);
    _mm_store_si128(kp, _mm_or_si128(_mm_and_si128(lower, k4), _mm_andnot_si128(lower, lk)));
  }
#else
  for (int j = 0; j < m; ++j) {
    const int32_t t = total[j] + fixed_value_cost(xk - col[j]) - cost_xk;
    total[j] = t;
    const bool lower = t < low[j];
    low[j] = lower ? t : low[j];
    low_k[j] = lower ? k1 : low_k[j];
  }
#endif
}

// Exp-Golomb bits of `value` with order k (the level coder's escape).
int eg_bits(uint32_t value, int k) {
  int bits = 0;
  while (value >= (1u << k)) {
    value -= 1u << k;
    ++k;
    ++bits;
  }
  return bits + 1 + k;
}

cabac::ResidualBlock band_block(const QuantisedUnit& unit, int first, int width) {
  cabac::ResidualBlock b;
  b.nbr = unit.q.nbr;
  b.len = width;
  const size_t count = static_cast<size_t>(b.nbr) * static_cast<size_t>(width) * 3;
  b.values.resize(count);
  const size_t len = static_cast<size_t>(unit.q.len);
  for (int v = 0; v < b.nbr; ++v)
    for (int k = 0; k < width; ++k)
      for (int c = 0; c < 3; ++c)
        b.values[b.index(v, k, c)] =
            unit.q.q[(static_cast<size_t>(v) * len + static_cast<size_t>(first + k)) * 3 +
                     static_cast<size_t>(c)];
  return b;
}

// Bits of a bin under an adaptive context, and the context's update: the estimate the
// prediction search runs on (the arithmetic coder's own probabilities, p_LPS = 0.5 a^state).
struct BitCost {
  float lps[64], mps[64];
  BitCost() {
    const double alpha = std::pow(0.01875 / 0.5, 1.0 / 63.0);
    for (int s = 0; s < 64; ++s) {
      const double p = 0.5 * std::pow(alpha, s);
      lps[s] = static_cast<float>(-std::log2(p));
      mps[s] = static_cast<float>(-std::log2(1 - p));
    }
  }
};
const BitCost kBitCost;
inline const BitCost& bit_cost() {
  return kBitCost;
}

inline float code_bin(cabac::Context& c, bool bin) {
  const BitCost& t = bit_cost();
  if (bin == (c.mps != 0)) {
    const float b = t.mps[c.state];
    c.state = cabac::kTransIdxMps[c.state];
    return b;
  }
  const float b = t.lps[c.state];
  if (c.state == 0) c.mps = static_cast<uint8_t>(1 - c.mps);
  c.state = cabac::kTransIdxLps[c.state];
  return b;
}

// The residual coder's contexts, for estimating (all start at 64, as the coder's).
struct Estimator {
  cabac::Context cbp, sig[64], last[64], unary[2], skip, pred, dim;
  int cut_off = 2;
  Estimator() {
    const cabac::Context c0 = cabac::Context::from_init(64);
    cbp = skip = pred = dim = c0;
    for (auto& c : sig) c = c0;
    for (auto& c : last) c = c0;
    for (auto& c : unary) c = c0;
  }
};

inline int cell_of(int len) {
  return (len + 63) / 64;
}

// Bits of one vector's significance map, levels and signs (updating `e`).
float vector_bits(Estimator& e, const int32_t* x, int len, int cell) {
  int last_nz = -1;
  for (int k = 0; k < len; ++k)
    if (x[k]) last_nz = k;
  float bits = code_bin(e.cbp, last_nz >= 0);
  if (last_nz < 0) return bits;
  for (int k = 0; k < len; ++k) {
    const bool sig = x[k] != 0;
    bits += code_bin(e.sig[k / cell], sig);
    if (!sig) continue;
    if (k + 1 >= len) break;
    bits += code_bin(e.last[k / cell], k == last_nz);
    if (k == last_nz) break;
    if (k + 2 == len) break;  // the last coefficient is inferred significant
  }
  for (int k = 0; k <= last_nz; ++k) {
    if (!x[k]) continue;
    const uint32_t level = static_cast<uint32_t>(x[k] < 0 ? -x[k] : x[k]);
    const uint32_t ones = std::min<uint32_t>(level - 1, 16);
    for (uint32_t i = 0; i < ones; ++i)
      bits += code_bin(e.unary[std::min<int>(static_cast<int>(i), e.cut_off - 1)], true);
    if (ones < 16)
      bits += code_bin(e.unary[std::min<int>(static_cast<int>(ones), e.cut_off - 1)], false);
    else
      bits += static_cast<float>(eg_bits(level - 17, 2));
    bits += 1;  // the sign
  }
  return bits;
}

inline float ueg2_bits(cabac::Context& c, uint32_t v) {
  float b = code_bin(c, v != 0);
  if (v == 0) return b;
  b += code_bin(c, v != 1);
  if (v == 1) return b;
  return b + static_cast<float>(eg_bits(v - 2, 0));
}

// Bits of the prediction info of (v, c) (updating `e` and prev_dim).
float pred_bits(Estimator& e, int pred, int dim, int prev_pred, int prev_dim_of_prev, int& prev_dim,
                int len) {
  const bool skip = pred == prev_pred && dim == (pred ? prev_dim_of_prev : 0);
  float bits = code_bin(e.skip, skip);
  if (skip) return bits;
  bits += ueg2_bits(e.pred, static_cast<uint32_t>(pred));
  if (!pred) return bits;
  const int dim_res = std::abs(dim - prev_dim);
  bits += ueg2_bits(e.dim, static_cast<uint32_t>(dim_res >> 2));
  if (dim_res != 0 && prev_dim + dim_res < len + 4 && prev_dim - dim_res >= 0) bits += 1;
  prev_dim = dim;
  return bits;
}

// For each (v, c) in coding order: no prediction, or the earlier vector (1..63 back) and the
// number of leading coefficients (1, 5, 9, ... as PRED_QUANT_BITS allows) that cost the
// fewest bits under the coder's adaptive contexts as they stand; a quick estimate first keeps
// the few most promising vectors.
void choose_prediction(cabac::ResidualBlock& b) {
  const int nbr = b.nbr, len = b.len, cell = cell_of(len);
  const size_t n = static_cast<size_t>(nbr) * 3;
  b.pred.assign(n, 0);
  b.dim.assign(n, 0);
  b.residual = b.values;
  constexpr int kShortlist = 4;
  Estimator est;
  std::vector<int32_t> x(static_cast<size_t>(len)), best_x(static_cast<size_t>(len));
  // Each coordinate's coefficient k of every vector contiguous: the shortlist scans the
  // earlier vectors side by side (one lane each).
  std::vector<int32_t> planes[3];
  for (int c = 0; c < 3; ++c) {
    planes[c].resize(static_cast<size_t>(nbr) * static_cast<size_t>(len) + kLanes);
    for (int v = 0; v < nbr; ++v)
      for (int k = 0; k < len; ++k)
        planes[c][static_cast<size_t>(k) * static_cast<size_t>(nbr) + static_cast<size_t>(v)] =
            b.values[b.index(v, k, c)];
  }
  alignas(16) int32_t total[kLanes], low[kLanes], low_k[kLanes];
  int prev_dim[3] = {1, 1, 1};
  for (int v = 0; v < nbr; ++v)
    for (int c = 0; c < 3; ++c) {
      for (int k = 0; k < len; ++k) x[static_cast<size_t>(k)] = b.values[b.index(v, k, c)];
      const size_t at = static_cast<size_t>(v) * 3 + static_cast<size_t>(c);
      const int prev_pred = v > 0 ? b.pred[at - 3] : 0, prev_d = v > 0 ? b.dim[at - 3] : 0;
      // Without prediction.
      Estimator e0 = est;
      int pd0 = prev_dim[c];
      float best = vector_bits(e0, x.data(), len, cell);
      if (v > 0) best += pred_bits(e0, 0, 0, prev_pred, prev_d, pd0, len);
      Estimator best_est = e0;
      int best_pred = 0, best_dim = 0, best_prev_dim = pd0;
      const bool any = std::any_of(x.begin(), x.end(), [](int32_t q) { return q != 0; });
      const int max_pred = std::min(kMaxPred, v);
      if (any && max_pred > 0) {
        // Shortlist by the rough per-value estimate: the vectors whose subtraction promises
        // a gain, each with the prefix length where the gain peaks.
        struct Pick {
          int32_t score;
          int p, k;
        };
        Pick shortlist[kShortlist];
        int listed = 0;
        // Lane j is the vector v - max_pred + j (p = max_pred - j): the prefix of its
        // subtraction's estimated gain, and where the gain peaks.
        const int m = max_pred;
        std::fill_n(total, kLanes, 0);
        std::fill_n(low, kLanes, 0);
        std::fill_n(low_k, kLanes, 0);
        for (int k = 0; k < len; ++k) {
          const int32_t xk = x[static_cast<size_t>(k)], cost_xk = fixed_value_cost(xk);
          const int32_t* col = &planes[c][static_cast<size_t>(k) * static_cast<size_t>(nbr) +
                                          static_cast<size_t>(v - m)];
          scan_lanes(col, xk, cost_xk, k + 1, m, total, low, low_k);
        }
        for (int j = m - 1; j >= 0; --j) {  // p = 1 first, as before
          const int p = m - j;
          if (low[j] >= 0) continue;  // no prefix gains
          if (listed < kShortlist) {
            shortlist[listed++] = {low[j], p, low_k[j]};
          } else {
            auto worst =
                std::max_element(shortlist, shortlist + kShortlist,
                                 [](const Pick& a, const Pick& b2) { return a.score < b2.score; });
            if (low[j] < worst->score) *worst = {low[j], p, low_k[j]};
          }
        }
        for (int i = 0; i < listed; ++i) {
          const int p = shortlist[i].p;
          // The codable length (1, 5, 9, ...) at the peak, the previous one (cheapest to code)
          // and the whole vector. (The lengths either side of the peak as well cost 40% more
          // time and saved nothing on chicken, dance or the bench animation.)
          const int d0 = 1 + 4 * ((shortlist[i].k - 1) / 4);
          int dims[3] = {d0, prev_dim[c], 1 + 4 * ((len + 2) / 4)};
          for (int j = 0; j < 3; ++j) {
            const int dim = dims[j];
            if (dim < 1 || dim >= len + 4 || std::find(dims, dims + j, dim) != dims + j) continue;
            std::vector<int32_t>& y = best_x;  // scratch
            for (int k = 0; k < len; ++k)
              y[static_cast<size_t>(k)] =
                  x[static_cast<size_t>(k)] - (k < dim ? b.values[b.index(v - p, k, c)] : 0);
            Estimator e = est;
            int pd = prev_dim[c];
            const float bits = vector_bits(e, y.data(), len, cell) +
                               pred_bits(e, p, dim, prev_pred, prev_d, pd, len);
            if (bits < best) {
              best = bits;
              best_est = e;
              best_pred = p;
              best_dim = dim;
              best_prev_dim = pd;
            }
          }
        }
      }
      est = best_est;
      prev_dim[c] = best_prev_dim;
      if (!best_pred) continue;
      b.pred[at] = best_pred;
      b.dim[at] = best_dim;
      for (int k = 0; k < std::min(best_dim, len); ++k)
        b.residual[b.index(v, k, c)] =
            b.values[b.index(v, k, c)] - b.values[b.index(v - best_pred, k, c)];
    }
}

}  // namespace

double estimated_value_bits(int32_t q) {
  return value_cost(q);
}

double estimated_level_bits(const QuantisedUnit& unit) {
  double bits = 0;
  for (int32_t q : unit.q.q) bits += value_cost(q);
  return bits;
}

namespace {

// The prediction `choose_prediction` set in `b`, per (v, c).
std::vector<VectorPrediction> predictions_of(const cabac::ResidualBlock& b) {
  std::vector<VectorPrediction> out(b.pred.size());
  for (size_t i = 0; i < out.size(); ++i) out[i] = {b.pred[i], b.dim[i]};
  return out;
}

}  // namespace

std::vector<VectorPrediction> unit_predictions(const QuantisedUnit& unit) {
  int first = 0, width = 0;
  decoder::band_of_layer(unit.q.len, unit.header.NMaxLayers, 0, first, width);
  cabac::ResidualBlock b = band_block(unit, first, width);
  choose_prediction(b);
  return predictions_of(b);
}

namespace {

// Estimated bits of the unit coded in `count` bands, every one coded, each vector predicted
// from the one `one_band` names (the prediction chosen for one band) over the part of its
// predicted prefix in the band: the prediction search is what costs in coding, and the
// vectors worth predicting from stay the same.
double estimated_band_bits(const QuantisedUnit& unit, const std::vector<VectorPrediction>& one_band,
                           int count) {
  const int nbr = unit.q.nbr, len = unit.q.len;
  double bits = 0;
  std::vector<int32_t> y(static_cast<size_t>(len));
  std::vector<VectorPrediction> band(one_band.size());
  for (int l = 0; l < count; ++l) {
    int first = 0, width = 0;
    decoder::band_of_layer(len, count, l, first, width);
    const cabac::ResidualBlock values = band_block(unit, first, width);
    auto q = [&](int v, int k, int c) { return values.values[values.index(v, k, c)]; };
    Estimator e;
    const int cell = cell_of(width);
    int prev_dim[3] = {1, 1, 1};
    bits += 8 * sizeof(int32_t) + 16;  // cabac_size, the parameters and the flush
    for (int v = 0; v < nbr; ++v)
      for (int c = 0; c < 3; ++c) {
        const size_t at = static_cast<size_t>(v) * 3 + static_cast<size_t>(c);
        const VectorPrediction& p = one_band[at];
        const int predicted = p.pred ? std::min(p.dim - first, width) : 0;  // in the band
        const VectorPrediction none{}, before = v > 0 ? band[at - 3] : none;
        // Without prediction, and (where it reaches the band) with that one: the cheaper.
        for (int k = 0; k < width; ++k) y[static_cast<size_t>(k)] = q(v, k, c);
        Estimator e0 = e;
        int pd0 = prev_dim[c];
        float best = vector_bits(e0, y.data(), width, cell);
        if (v > 0) best += pred_bits(e0, 0, 0, before.pred, before.dim, pd0, width);
        band[at] = none;
        if (predicted > 0) {
          const VectorPrediction b{p.pred, 1 + 4 * ((predicted + 2) / 4)};
          for (int k = 0; k < predicted; ++k) y[static_cast<size_t>(k)] -= q(v - p.pred, k, c);
          int pd = prev_dim[c];
          const float with = vector_bits(e, y.data(), width, cell) +
                             pred_bits(e, b.pred, b.dim, before.pred, before.dim, pd, width);
          if (with < best) {
            best = with;
            e0 = e;
            pd0 = pd;
            band[at] = b;
          }
        }
        e = e0;
        prev_dim[c] = pd0;
        bits += best;
      }
  }
  return bits;
}

}  // namespace

std::vector<syntax::CabacBlock> encode_unit_layers_best_bands(
    QuantisedUnit& unit, int most, std::vector<syntax::CabacBlock> layers,
    const std::vector<VectorPrediction>& predictions) {
  if (unit.header.NMaxLayers != 1 || unit.header.NLayers != 1) return layers;
  // The count the estimate prefers, coded and kept if smaller.
  int count = 1;
  double least = estimated_band_bits(unit, predictions, 1);
  for (int c = 2; c <= std::min({unit.q.len, most, 16}); c *= 2) {
    const double bits = estimated_band_bits(unit, predictions, c);
    if (bits < least) {
      least = bits;
      count = c;
    }
  }
  if (count == 1) return layers;
  unit.header.NMaxLayers = unit.header.NLayers = static_cast<uint8_t>(count);
  std::vector<syntax::CabacBlock> tried = encode_unit_layers(unit);
  auto size = [](const std::vector<syntax::CabacBlock>& blocks) {
    size_t bytes = 0;
    for (const syntax::CabacBlock& b : blocks) bytes += sizeof b.cabac_size + b.bytes.size();
    return bytes;
  };
  if (size(tried) < size(layers)) return tried;
  unit.header.NMaxLayers = unit.header.NLayers = 1;
  return layers;
}

std::vector<syntax::CabacBlock> encode_unit_layers(const QuantisedUnit& unit,
                                                   std::vector<VectorPrediction>* predictions) {
  std::vector<syntax::CabacBlock> layers;
  const int bands = unit.header.NMaxLayers;
  for (int l = 0; l < unit.header.NLayers; ++l) {
    int first = 0, width = 0;
    decoder::band_of_layer(unit.q.len, bands, l, first, width);
    cabac::ResidualBlock b = band_block(unit, first, width);
    choose_prediction(b);
    if (predictions && l == 0) *predictions = predictions_of(b);
    // The Exp-Golomb order that codes the escaped levels (above 16) in the fewest bits.
    int64_t best_bits = -1;
    for (int k = 1; k <= 8; ++k) {
      int64_t bits = 0;
      for (int32_t x : b.residual) {
        const uint32_t a = static_cast<uint32_t>(x < 0 ? -x : x);
        if (a >= 17) bits += eg_bits(a - 17, k);
      }
      if (best_bits < 0 || bits < best_bits) {
        best_bits = bits;
        b.gol_par = k;
      }
    }
    std::vector<uint8_t> best;
    for (int cut : {1, 2}) {
      b.cut_off = cut;
      std::vector<uint8_t> bytes = cabac::encode_residual_block(b);
      if (best.empty() || bytes.size() < best.size()) best = std::move(bytes);
    }
    syntax::CabacBlock block;
    block.cabac_size = static_cast<int32_t>(best.size());
    block.bytes = std::move(best);
    layers.push_back(std::move(block));
  }
  return layers;
}

}  // namespace famc::encoder
