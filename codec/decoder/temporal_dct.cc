#include "codec/decoder/temporal_dct.h"

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "codec/decoder/parallel.h"

namespace famc::decoder {

namespace {
// The reference's value of pi: the basis must be rounded from the same doubles.
constexpr double kReferencePi = 3.141592653589;
// Signals per block: keeps the accumulators in L1 and the spectrum block in L2.
constexpr size_t kBlock = 512;
}  // namespace

DctBasis::DctBasis(int len) : len_(len), b_(static_cast<size_t>(len) * len) {
  for (int n = 0; n < len; ++n) {
    const double scale = std::sqrt((n == 0 ? 1.0 : 2.0) / len);
    for (int k = 0; k < len; ++k)
      b_[static_cast<size_t>(n) * len + k] =
          static_cast<float>(scale * std::cos(kReferencePi * (2 * k + 1.0) * n / (2.0 * len)));
  }
}

double dct_step(int nbits, float max) {
  if (max == 0.0f) return 1.0;
  return static_cast<double>((int64_t{1} << nbits) - 1) / static_cast<double>(max);
}

namespace {

// Samples k0..k0+kt-1 (kt <= 8) of signals [j0, j1), from the listed coefficient rows.
void idct_tile_scalar(const float* basis, int len, const float* spectrum, size_t sstride,
                      const std::vector<int>& rows, int k0, int kt, size_t j0, size_t j1,
                      float* out, size_t ostride) {
  for (size_t j = j0; j < j1; ++j) {
    float acc[8] = {0, 0, 0, 0, 0, 0, 0, 0};
    for (int n : rows) {
      const float s = spectrum[static_cast<size_t>(n) * sstride + j];
      const float* b = basis + static_cast<size_t>(n) * len + k0;
      for (int t = 0; t < kt; ++t) acc[t] += s * b[t];
    }
    for (int t = 0; t < kt; ++t) out[static_cast<size_t>(k0 + t) * ostride + j] = acc[t];
  }
}

#if defined(__x86_64__) && defined(__GNUC__)
#define FAMC_HAVE_AVX2_KERNEL 1
// The same sums, eight signals at a time; avx2 without fma, so nothing can be contracted.
__attribute__((target("avx2"))) void idct_tile_avx2(const float* basis, int len,
                                                    const float* spectrum, size_t sstride,
                                                    const std::vector<int>& rows, int k0, int kt,
                                                    size_t j0, size_t j1, float* out,
                                                    size_t ostride) {
  typedef float v8 __attribute__((vector_size(32)));
  size_t j = j0;
  for (; j + 8 <= j1; j += 8) {
    v8 acc[8] = {};
    for (int n : rows) {
      v8 s;
      __builtin_memcpy(&s, spectrum + static_cast<size_t>(n) * sstride + j, sizeof s);
      const float* b = basis + static_cast<size_t>(n) * len + k0;
      for (int t = 0; t < kt; ++t) acc[t] += s * b[t];
    }
    for (int t = 0; t < kt; ++t)
      __builtin_memcpy(out + static_cast<size_t>(k0 + t) * ostride + j, &acc[t], sizeof acc[t]);
  }
  idct_tile_scalar(basis, len, spectrum, sstride, rows, k0, kt, j, j1, out, ostride);
}
#endif

}  // namespace

void inverse_dct_block(const DctBasis& basis, const std::vector<int>& rows, const float* spectrum,
                       size_t spectrum_stride, float* out, size_t out_stride, size_t count) {
  const int len = basis.size();
  const float* b = basis.data();
#ifdef FAMC_HAVE_AVX2_KERNEL
  static const bool avx2 = __builtin_cpu_supports("avx2");
#endif
  for (size_t j0 = 0; j0 < count; j0 += kBlock) {
    const size_t j1 = std::min(count, j0 + kBlock);
    for (int k0 = 0; k0 < len; k0 += 8) {
      const int kt = std::min(8, len - k0);
#ifdef FAMC_HAVE_AVX2_KERNEL
      if (avx2) {
        idct_tile_avx2(b, len, spectrum, spectrum_stride, rows, k0, kt, j0, j1, out, out_stride);
        continue;
      }
#endif
      idct_tile_scalar(b, len, spectrum, spectrum_stride, rows, k0, kt, j0, j1, out, out_stride);
    }
  }
}

void inverse_dct(const DctBasis& basis, const float* spectrum, size_t width, float* out,
                 const std::vector<char>& zero_rows, int threads) {
  std::vector<int> rows;
  for (int n = 0; n < basis.size(); ++n)
    if (zero_rows.empty() || !zero_rows[static_cast<size_t>(n)]) rows.push_back(n);
  parallel_for(width, threads, 4096, [&](size_t begin, size_t end) {
    inverse_dct_block(basis, rows, spectrum + begin, width, out + begin, width, end - begin);
  });
}

}  // namespace famc::decoder
