#include "codec/ld/ld_nonlinear_batch.h"

#include <atomic>
#include <limits>

#if defined(__x86_64__)
#include <immintrin.h>
#endif

namespace famc::ld {

static_assert(sizeof(ReferenceTerms) == 6 * sizeof(double), "terms are gathered as 6 doubles");
static_assert(sizeof(Vec3d) == 3 * sizeof(double), "values are gathered as 3 doubles");

namespace {
std::atomic<bool> allowed{true};
}  // namespace

bool nonlinear_batch_supported() {
#if defined(__x86_64__)
  static const bool yes = __builtin_cpu_supports("avx512f");
  return yes;
#else
  return false;
#endif
}

bool nonlinear_batch_enabled() {
  return allowed.load(std::memory_order_relaxed) && nonlinear_batch_supported();
}

void enable_nonlinear_batch(bool on) {
  allowed.store(on, std::memory_order_relaxed);
}

#if defined(__x86_64__)
// GCC 12 warns of the undefined vectors its own AVX-512 intrinsics start from.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Wuninitialized"
namespace {

#define FAMC_LD_TARGET __attribute__((target("avx512f"), always_inline)) inline

struct V3 {
  __m512d c[3];
};

FAMC_LD_TARGET V3 sub(const V3& a, const V3& b) {
  return {{_mm512_sub_pd(a.c[0], b.c[0]), _mm512_sub_pd(a.c[1], b.c[1]),
           _mm512_sub_pd(a.c[2], b.c[2])}};
}
FAMC_LD_TARGET V3 add(const V3& a, const V3& b) {
  return {{_mm512_add_pd(a.c[0], b.c[0]), _mm512_add_pd(a.c[1], b.c[1]),
           _mm512_add_pd(a.c[2], b.c[2])}};
}
// a·b as the scalar dot: (a0 b0 + a1 b1) + a2 b2.
FAMC_LD_TARGET __m512d dot(const V3& a, const V3& b) {
  return _mm512_add_pd(_mm512_add_pd(_mm512_mul_pd(a.c[0], b.c[0]), _mm512_mul_pd(a.c[1], b.c[1])),
                       _mm512_mul_pd(a.c[2], b.c[2]));
}
FAMC_LD_TARGET V3 cross(const V3& a, const V3& b) {
  return {{_mm512_sub_pd(_mm512_mul_pd(a.c[1], b.c[2]), _mm512_mul_pd(a.c[2], b.c[1])),
           _mm512_sub_pd(_mm512_mul_pd(a.c[2], b.c[0]), _mm512_mul_pd(a.c[0], b.c[2])),
           _mm512_sub_pd(_mm512_mul_pd(a.c[0], b.c[1]), _mm512_mul_pd(a.c[1], b.c[0]))}};
}
// The scalar normalize in lanes: a scaled by 1/|a| where |a| != 0; the lanes whose result has a
// non-zero norm (computed again only where |a| is not finite).
FAMC_LD_TARGET __mmask8 normalize(V3& a) {
  const __m512d n = _mm512_sqrt_pd(dot(a, a));
  const __mmask8 nonzero = _mm512_cmp_pd_mask(n, _mm512_setzero_pd(), _CMP_NEQ_UQ);
  const __m512d s = _mm512_div_pd(_mm512_set1_pd(1.0), n);
  for (__m512d& c : a.c) c = _mm512_mask_mul_pd(c, nonzero, c, s);
  const __mmask8 finite =
      _mm512_cmp_pd_mask(n, _mm512_set1_pd(std::numeric_limits<double>::infinity()), _CMP_LT_OQ);
  __mmask8 ok = finite & nonzero;
  if (finite != 0xff) {
    const __mmask8 again =
        _mm512_cmp_pd_mask(_mm512_sqrt_pd(dot(a, a)), _mm512_setzero_pd(), _CMP_NEQ_UQ);
    ok |= static_cast<__mmask8>(~finite & again);
  }
  return ok;
}

FAMC_LD_TARGET V3 gather(const double* base, __m256i index3, __mmask8 m) {
  const __m512d z = _mm512_setzero_pd();
  return {{_mm512_mask_i32gather_pd(z, m, index3, base, 8),
           _mm512_mask_i32gather_pd(z, m, index3, base + 1, 8),
           _mm512_mask_i32gather_pd(z, m, index3, base + 2, 8)}};
}
FAMC_LD_TARGET void scatter(double* base, __m256i index, __mmask8 m, const V3& v) {
  for (int c = 0; c < 3; ++c) _mm512_mask_i32scatter_pd(base + c, m, index, v.c[c], 8);
}
FAMC_LD_TARGET __m256i times(__m256i v, int k) {
  return _mm256_mullo_epi32(v, _mm256_set1_epi32(k));
}
FAMC_LD_TARGET __m256i load(const int32_t* p) {
  return _mm256_loadu_si256(reinterpret_cast<const __m256i*>(p));
}
FAMC_LD_TARGET __mmask8 lanes_where(const int32_t* v, int lanes, bool (*test)(int32_t, int),
                                    int arg) {
  unsigned m = 0;
  for (int k = 0; k < lanes; ++k) m |= test(v[k], arg) ? 1u << k : 0u;
  return static_cast<__mmask8>(m);
}

// One reference's prediction: through both local frames (`local`, kLocalTerm), by the offset
// kept (`offset`, kOffsetTerm), or by the offset from the reference's mean (the others: fewer
// than 3 'from' vertices or a canonical frame), as Predictors::rotated.
FAMC_LD_TARGET V3 from_reference(const V3& mf, const V3 basis[3], const double* value_base,
                                 __m256i to3, const ReferenceTerms* terms, __m256i at6,
                                 __mmask8 lanes, __mmask8 local, __mmask8 offset) {
  // Each lane reads only what its way needs: the value and mean (the degenerate ways) are
  // scattered reads, rare where the frames rotate.
  const double* t = reinterpret_cast<const double*>(terms);
  const __mmask8 degenerate = lanes & static_cast<__mmask8>(~(local | offset));
  const V3 kept = gather(t + 3, at6, local | offset);
  V3 out = mf;
  if (degenerate)
    out = add(mf, sub(gather(value_base, to3, degenerate), gather(t, at6, degenerate)));
  const V3 plain = add(mf, kept);
  for (int c = 0; c < 3; ++c) {
    const __m512d rotated = _mm512_add_pd(_mm512_add_pd(_mm512_mul_pd(basis[0].c[c], kept.c[0]),
                                                        _mm512_mul_pd(basis[1].c[c], kept.c[1])),
                                          _mm512_mul_pd(basis[2].c[c], kept.c[2]));
    out.c[c] = _mm512_mask_blend_pd(offset, out.c[c], plain.c[c]);
    out.c[c] = _mm512_mask_blend_pd(local, out.c[c], _mm512_add_pd(mf.c[c], rotated));
  }
  return out;
}

// The reference terms a later batch reads (in place order, mostly consecutive): they were
// written frames ago and are out of the nearer caches, and a gather waits for all its lanes.
FAMC_LD_TARGET void prefetch_terms(const BatchFrame& a, const VertexBatch& b) {
  const ReferenceTerms* terms[2] = {a.terms0, a.terms1};
  for (int r = 0; r < a.type && r < 2; ++r) {
    if (!terms[r]) continue;
    const char* first = reinterpret_cast<const char*>(terms[r] + b.at[0]);
    const char* last = reinterpret_cast<const char*>(terms[r] + b.at[b.lanes - 1] + 1);
    if (last > first && last - first <= 16 * 64) {
      for (const char* p = first; p < last; p += 64) _mm_prefetch(p, _MM_HINT_T0);
      _mm_prefetch(last - 1, _MM_HINT_T0);
    } else {
      for (int k = 0; k < b.lanes; ++k) _mm_prefetch(terms[r] + b.at[k], _MM_HINT_T0);
    }
  }
}

__attribute__((target("avx512f"))) bool decode_batch_avx512(const BatchFrame& a,
                                                            const VertexBatch& b,
                                                            const VertexBatch* ahead) {
  if (ahead) prefetch_terms(a, *ahead);
  const int n_lanes = b.lanes;
  const __mmask8 lanes = static_cast<__mmask8>((1u << n_lanes) - 1);
  const __m512d zero = _mm512_setzero_pd();
  const double* cur = reinterpret_cast<const double*>(a.frames[a.f]);

  // The mean of the 'from' vertices, summed from 0 in list order; the first two kept for the
  // local frame.
  V3 mf{{zero, zero, zero}}, p[2] = {mf, mf};
  for (int j = 0; j < b.slots; ++j) {
    const __mmask8 has = lanes & lanes_where(
                                     b.count, n_lanes, [](int32_t n, int k) { return n > k; }, j);
    const V3 g = gather(cur, times(load(a.from + b.from_at + j * kBatchLanes), 3), has);
    for (int c = 0; c < 3; ++c) mf.c[c] = _mm512_mask_add_pd(mf.c[c], has, mf.c[c], g.c[c]);
    if (j < 2) p[j] = g;
  }
  const __m512d count = _mm512_cvtepi32_pd(load(b.count));
  const __mmask8 some = lanes & lanes_where(
                                    b.count, n_lanes, [](int32_t n, int) { return n > 0; }, 0);
  for (__m512d& c : mf.c) c = _mm512_mask_div_pd(c, some, c, count);

  // This frame's local basis where there are 3 'from' vertices (type > 0), canonical elsewhere.
  const __mmask8 three =
      a.type == 0 ? 0
                  : lanes & lanes_where(
                                b.count, n_lanes, [](int32_t n, int) { return n >= 3; }, 0);
  const __m512d one = _mm512_set1_pd(1.0);
  V3 basis[3] = {{{one, zero, zero}}, {{zero, one, zero}}, {{zero, zero, one}}};
  __mmask8 rotating = 0;  // a non-canonical basis
  if (three) {
    V3 z = cross(sub(p[0], mf), sub(p[1], mf));
    const __mmask8 z_ok = normalize(z);
    V3 x = sub(p[0], mf);
    const __mmask8 x_ok = normalize(x);
    V3 y = cross(z, x);
    const __mmask8 y_ok = normalize(y);
    const __mmask8 ok = three & z_ok & x_ok & y_ok;
    const __mmask8 canonical =
        _mm512_cmp_pd_mask(x.c[0], one, _CMP_EQ_OQ) & _mm512_cmp_pd_mask(x.c[1], zero, _CMP_EQ_OQ) &
        _mm512_cmp_pd_mask(x.c[2], zero, _CMP_EQ_OQ) &
        _mm512_cmp_pd_mask(y.c[0], zero, _CMP_EQ_OQ) & _mm512_cmp_pd_mask(y.c[1], one, _CMP_EQ_OQ) &
        _mm512_cmp_pd_mask(y.c[2], zero, _CMP_EQ_OQ) &
        _mm512_cmp_pd_mask(z.c[0], zero, _CMP_EQ_OQ) &
        _mm512_cmp_pd_mask(z.c[1], zero, _CMP_EQ_OQ) & _mm512_cmp_pd_mask(z.c[2], one, _CMP_EQ_OQ);
    const V3 axes[3] = {x, y, z};
    for (int k = 0; k < 3; ++k)
      for (int c = 0; c < 3; ++c)
        basis[k].c[c] = _mm512_mask_blend_pd(ok, basis[k].c[c], axes[k].c[c]);
    rotating = ok & static_cast<__mmask8>(~canonical);
  }

  const __m256i to3 = times(load(b.to), 3);
  const __m256i at6 = times(load(b.at), 6);
  V3 pred = mf;
  if (a.type >= 1) {
    // What each lane needs of a reference's terms: the mean, and with a non-canonical basis
    // the offset in the reference's basis. Decline when one is missing (nothing written yet).
    const ReferenceTerms* terms[2] = {a.terms0, a.terms1};
    const uint8_t* states[2] = {a.state0, a.state1};
    const int refs[2] = {a.r0, a.r1};
    V3 from[2];
    for (int r = 0; r < a.type; ++r) {
      if (!terms[r] || !states[r]) return false;
      unsigned local = 0, offset = 0;
      for (int k = 0; k < n_lanes; ++k) {
        const uint8_t s = states[r][b.at[k]];
        const bool rotates = (rotating >> k) & 1;
        if (s == kNoTerms || (rotates && s == kMeanTerm)) return false;
        if (rotates) (s == kLocalTerm ? local : offset) |= 1u << k;
      }
      from[r] = from_reference(mf, basis, reinterpret_cast<const double*>(a.frames[refs[r]]), to3,
                               terms[r], at6, lanes, static_cast<__mmask8>(local),
                               static_cast<__mmask8>(offset));
    }
    pred = from[0];
    if (a.type == 2)
      for (int c = 0; c < 3; ++c)
        pred.c[c] = _mm512_mul_pd(_mm512_add_pd(from[0].c[c], from[1].c[c]), _mm512_set1_pd(0.5));
  }

  // pred + q step, or floor(pred + 0.5) + q when lossless.
  alignas(32) int32_t q[3][kBatchLanes] = {};
  for (int k = 0; k < n_lanes; ++k)
    for (int c = 0; c < 3; ++c) q[c][k] = a.residuals[3 * static_cast<size_t>(b.index[k]) + c];
  V3 x;
  for (int c = 0; c < 3; ++c) {
    const __m512d qc = _mm512_cvtepi32_pd(load(q[c]));
    x.c[c] = a.lossless
                 ? _mm512_add_pd(_mm512_roundscale_pd(_mm512_add_pd(pred.c[c], _mm512_set1_pd(0.5)),
                                                      _MM_FROUND_TO_NEG_INF | _MM_FROUND_NO_EXC),
                                 qc)
                 : _mm512_add_pd(pred.c[c], _mm512_mul_pd(qc, _mm512_set1_pd(a.step)));
  }
  scatter(reinterpret_cast<double*>(a.out), to3, lanes, x);

  // The terms kept of this frame (Predictors::keep): the mean, and where the basis was made the
  // offset in it (or as it is, in a canonical basis).
  if (a.own_terms) {
    double* t = reinterpret_cast<double*>(a.own_terms);
    scatter(t, at6, lanes, mf);
    const V3 off = sub(x, mf);
    V3 local = off;
    local.c[0] = _mm512_mask_blend_pd(rotating, off.c[0], dot(off, basis[0]));
    local.c[1] = _mm512_mask_blend_pd(rotating, off.c[1], dot(off, basis[1]));
    local.c[2] = _mm512_mask_blend_pd(rotating, off.c[2], dot(off, basis[2]));
    scatter(t + 3, at6, three, local);
    for (int k = 0; k < n_lanes; ++k)
      a.own_state[b.at[k]] = !((three >> k) & 1)     ? kMeanTerm
                             : ((rotating >> k) & 1) ? kLocalTerm
                                                     : kOffsetTerm;
  }
  return true;
}

}  // namespace
#pragma GCC diagnostic pop
#endif

bool decode_nonlinear_batch(const BatchFrame& a, const VertexBatch& b, const VertexBatch* ahead) {
#if defined(__x86_64__)
  if (!nonlinear_batch_supported() || b.lanes == 0 || b.lanes > kBatchLanes) return false;
  if (ahead && (ahead->lanes == 0 || ahead->lanes > kBatchLanes)) ahead = nullptr;
  return decode_batch_avx512(a, b, ahead);
#else
  (void)a;
  (void)b;
  (void)ahead;
  return false;
#endif
}

}  // namespace famc::ld
