// The temporal DCT of FAMC (transformType 1, global motion and affine transforms): the
// orthonormal DCT-II basis over the F coded frames, in single precision, as the reference
// decoder computes it, so that the inverse transform is bit-exact.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace famc::decoder {

class DctBasis {
 public:
  // basis(n, k) = s(n) cos(pi (2k+1) n / (2 len)), s(0) = sqrt(1/len), else sqrt(2/len),
  // evaluated in double with the reference's pi (3.141592653589) and rounded to float.
  explicit DctBasis(int len);
  int size() const { return len_; }
  float at(int n, int k) const { return b_[static_cast<size_t>(n) * len_ + k]; }
  const float* data() const { return b_.data(); }  // row-major, basis(n, k) at n * len + k

 private:
  int len_;
  std::vector<float> b_;
};

// The quantisation step of a DCT unit: (2^nbits - 1) / max in double, 1 when max is 0.
double dct_step(int nbits, float max);

// Dequantises one coefficient as the reference does: rounded to float from double.
inline float dct_dequantise(int32_t q, double step) {
  return static_cast<float>(static_cast<double>(q) / step);
}

// Inverse DCT of `width` signals stored coefficient-major: spectrum[n * width + j] is
// coefficient n of signal j; writes out[k * width + j], sample k. Each sample accumulates
// spectrum * basis in float in increasing n, the reference's order; rows flagged zero in
// `zero_rows` (may be empty) are skipped, which leaves every sum unchanged. Runs on up to
// `threads` threads, and with AVX2 where the processor has it (multiplications and additions
// stay separate: never fused, whatever the compiler flags).
void inverse_dct(const DctBasis& basis, const float* spectrum, size_t width, float* out,
                 const std::vector<char>& zero_rows = {}, int threads = 1);

// The same for `count` signals, on the calling thread, with separate row strides:
// spectrum[n * spectrum_stride + j] -> out[k * out_stride + j]; only the coefficient rows
// listed in `rows` (increasing) are read.
void inverse_dct_block(const DctBasis& basis, const std::vector<int>& rows, const float* spectrum,
                       size_t spectrum_stride, float* out, size_t out_stride, size_t count);

}  // namespace famc::decoder
