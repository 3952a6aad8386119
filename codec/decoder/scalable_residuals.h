// A ScalableResiduals unit: its coded frequency bands (layers) decoded by the HHI residual
// coder into one integer matrix, then dequantised and inverse-transformed along time.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "codec/decoder/diagnostics.h"
#include "codec/decoder/symbols.h"
#include "codec/decoder/temporal_dct.h"
#include "codec/status.h"
#include "codec/syntax/famc_syntax.h"

namespace famc::decoder {

// The quantised coefficients of a unit: q[(v * len + k) * 3 + c] for vector v < nbr,
// coefficient k < len, component c; zero in the bands that were not decoded, and empty when
// no band was.
struct UnitCoefficients {
  int nbr = 0;
  int len = 0;
  std::vector<int32_t> q;
  std::vector<char> zero_k;  // per k: every vector's coefficient k is 0 (skipped by the IDCT)
};

struct UnitRef {
  const syntax::ScalableResiduals* header = nullptr;
  std::string element;           // "coordResiduals"
  size_t header_offset = 0;      // byte offset of its nbits
  std::vector<BlockRef> layers;  // the coded layers, in order
};

// Band l of a unit with `bands` bands over `len` coefficients: [first, first + width).
void band_of_layer(int len, int bands, int l, int& first, int& width);

// Decodes the first `use` layers of the unit (all when use < 0). `symbol_prefix`, when
// `symbols` is given, names each layer's values "<prefix>.layer[l].q".
StatusOr<UnitCoefficients> decode_unit(const UnitRef& unit, int nbr, int len, int use,
                                       Diagnostics& diag, SymbolSink* symbols,
                                       const std::string& symbol_prefix);

// The same one layer at a time (the residual units' layers come interleaved): `u` starts
// from empty_unit and receives layer l.
UnitCoefficients empty_unit(int nbr, int len);
// `zeroed`, when given, supplies the block's zeros (decode_residual_block).
Status decode_unit_layer(const UnitRef& unit, int l, UnitCoefficients& u, Diagnostics& diag,
                         SymbolSink* symbols, const std::string& symbol_prefix,
                         const std::function<std::vector<int32_t>(size_t)>& zeroed = nullptr);

// The time samples of a unit's vectors, a block of them at a time (any thread): out[k * stride
// + i * 3 + c] for vectors v0 + i, i < count. `u` must outlive the object.
inline constexpr size_t kSignalBlock = 256;  // vectors a block, for the callers' buffers

// DCT: (float)(q / step) per coefficient, then the inverse DCT in float.
class DctSignal {
 public:
  DctSignal(const UnitCoefficients& u, const syntax::ScalableResiduals& h, const DctBasis& basis);
  void block(size_t v0, size_t count, float* out, size_t stride, std::vector<float>& scratch) const;

 private:
  const UnitCoefficients& u_;
  const DctBasis& basis_;
  bool zero_;
  double step_[3];
  std::vector<int> rows_;  // coefficient rows that are not all zero
};

// Lifting: inverse integer lifting of each (v, c) signal, then q / step + min in double (the
// reference's LiftCodec keeps doubles).
class LiftingSignal {
 public:
  LiftingSignal(const UnitCoefficients& u, const syntax::ScalableResiduals& h);
  void block(size_t v0, size_t count, double* out, size_t stride,
             std::vector<int64_t>& scratch) const;

 private:
  const UnitCoefficients& u_;
  bool zero_;
  double step_[3], min_[3];
};

// DCT units: the signal, sample-major: out[k * nbr * 3 + v * 3 + c] (float, as the reference).
std::vector<float> dct_samples(const UnitCoefficients& u, const syntax::ScalableResiduals& h,
                               const DctBasis& basis, int threads = 1);

// Lifting units: inverse integer lifting of every (v, c) signal, then q / step + min in
// double (the reference's LiftCodec keeps doubles), sample-major like dct_samples.
std::vector<double> lifting_samples(const UnitCoefficients& u, const syntax::ScalableResiduals& h,
                                    int threads = 1);

}  // namespace famc::decoder
