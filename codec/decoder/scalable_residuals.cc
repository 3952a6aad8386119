#include "codec/decoder/scalable_residuals.h"

#include <algorithm>

#include "codec/coverage/coverage.h"
#include "codec/decoder/integer_lifting.h"
#include "codec/decoder/parallel.h"
#include "codec/entropy/residual_coder.h"
#include "codec/validate/rules.h"

namespace famc::decoder {

void band_of_layer(int len, int bands, int l, int& first, int& width) {
  const int band = len / bands;
  first = band * l;
  width = (l == bands - 1) ? len - first : band;
}

UnitCoefficients empty_unit(int nbr, int len) {
  UnitCoefficients u;
  u.nbr = nbr;
  u.len = len;
  u.zero_k.assign(static_cast<size_t>(len), 1);
  return u;
}

Status decode_unit_layer(const UnitRef& unit, int l, UnitCoefficients& u, Diagnostics& diag,
                         SymbolSink* symbols, const std::string& symbol_prefix,
                         const std::function<std::vector<int32_t>(size_t)>& zeroed) {
  const syntax::ScalableResiduals& h = *unit.header;
  const int nbr = u.nbr, len = u.len, bands = h.NMaxLayers;
  int first = 0, width = 0;
  band_of_layer(len, bands, l, first, width);
  const BlockRef& ref = unit.layers[static_cast<size_t>(l)];
  if (width < 1)  // at the layer, as `famc trace` finds it when it decodes the block
    return rule_error(rule::kResidualsEmptyBand,
                      ref.element + " at byte " + std::to_string(ref.byte_offset) + ": " +
                          unit.element + ".NMaxLayers (byte " + std::to_string(unit.header_offset) +
                          "): " + std::to_string(bands) + " bands over " + std::to_string(len) +
                          " coefficients leave band " + std::to_string(l) +
                          " empty (NMaxLayers must not exceed the number of coded frames)");
  std::function<StatusOr<cabac::ResidualBlock>(const uint8_t*, size_t)> fn =
      [&](const uint8_t* data, size_t size) {
        return cabac::decode_residual_block(data, size, nbr, width, nullptr,
                                            /*keep_residual=*/false, zeroed);
      };
  FAMC_ASSIGN_OR_RETURN(cabac::ResidualBlock block, diag.decode_block(ref, fn));
  if (l > 0) FAMC_COVER(kBandsSeveral);
  if (l == bands - 1 && len % bands != 0) FAMC_COVER(kBandRemainder);
  if (symbols) symbols->ints(symbol_prefix + ".layer[" + std::to_string(l) + "].q", block.values);
  if (width == len) {  // one band holds everything: same layout, no copy
    u.q = std::move(block.values);
    const int32_t* q = u.q.data();
    for (int v = 0; v < nbr; ++v)
      for (int k = 0; k < len; ++k, q += 3)
        if (q[0] | q[1] | q[2]) u.zero_k[static_cast<size_t>(k)] = 0;
    return Status();
  }
  if (u.q.empty()) u.q.assign(static_cast<size_t>(nbr) * static_cast<size_t>(len) * 3, 0);
  for (int v = 0; v < nbr; ++v)
    for (int k = 0; k < width; ++k)
      for (int c = 0; c < 3; ++c) {
        const int32_t q = block.values[block.index(v, k, c)];
        u.q[(static_cast<size_t>(v) * len + static_cast<size_t>(first + k)) * 3 + c] = q;
        if (q) u.zero_k[static_cast<size_t>(first + k)] = 0;
      }
  return Status();
}

StatusOr<UnitCoefficients> decode_unit(const UnitRef& unit, int nbr, int len, int use,
                                       Diagnostics& diag, SymbolSink* symbols,
                                       const std::string& symbol_prefix) {
  UnitCoefficients u = empty_unit(nbr, len);
  if (unit.header->nbits == 0) return u;
  int count = static_cast<int>(unit.layers.size());
  if (use >= 0) count = std::min(count, use);
  for (int l = 0; l < count; ++l)
    FAMC_TRY(decode_unit_layer(unit, l, u, diag, symbols, symbol_prefix));
  return u;
}

DctSignal::DctSignal(const UnitCoefficients& u, const syntax::ScalableResiduals& h,
                     const DctBasis& basis)
    : u_(u), basis_(basis), zero_(h.nbits == 0) {
  for (int c = 0; c < 3; ++c) step_[c] = dct_step(h.nbits, h.max[c]);
  if (!zero_)
    for (int k = 0; k < u.len; ++k)
      if (!u.zero_k[static_cast<size_t>(k)]) rows_.push_back(k);
}

void DctSignal::block(size_t v0, size_t count, float* out, size_t stride,
                      std::vector<float>& scratch) const {
  const size_t len = static_cast<size_t>(u_.len), w = count * 3;
  if (rows_.empty()) {
    for (size_t k = 0; k < len; ++k) std::fill(out + k * stride, out + k * stride + w, 0.0f);
    return;
  }
  scratch.resize(len * w);
  for (int k : rows_)
    for (size_t i = 0; i < count; ++i) {
      const int32_t* q = &u_.q[((v0 + i) * len + static_cast<size_t>(k)) * 3];
      float* sp = &scratch[static_cast<size_t>(k) * w + i * 3];
      for (int c = 0; c < 3; ++c) sp[c] = dct_dequantise(q[c], step_[c]);
    }
  inverse_dct_block(basis_, rows_, scratch.data(), w, out, stride, w);
}

LiftingSignal::LiftingSignal(const UnitCoefficients& u, const syntax::ScalableResiduals& h)
    : u_(u), zero_(h.nbits == 0) {
  for (int c = 0; c < 3; ++c) {
    // The range is a float difference, as in the reference.
    const float range = h.max[c] - h.min[c];
    step_[c] = range != 0.0f ? static_cast<double>((int64_t{1} << h.nbits) - 1) / range : 1.0;
    min_[c] = h.min[c];
  }
}

void LiftingSignal::block(size_t v0, size_t count, double* out, size_t stride,
                          std::vector<int64_t>& scratch) const {
  const size_t len = static_cast<size_t>(u_.len);
  if (zero_) {  // the reference leaves the signal at 0 (no dequantisation either)
    for (size_t k = 0; k < len; ++k) std::fill(out + k * stride, out + k * stride + count * 3, 0.0);
    return;
  }
  scratch.resize(2 * len);
  int64_t* signal = scratch.data() + len;
  std::vector<int64_t> work;
  for (size_t i = 0; i < count; ++i)
    for (int c = 0; c < 3; ++c) {
      const size_t v = v0 + i;
      for (size_t k = 0; k < len; ++k) signal[k] = u_.q.empty() ? 0 : u_.q[(v * len + k) * 3 + c];
      inverse_integer_lifting(signal, u_.len, work);
      for (size_t k = 0; k < len; ++k)
        out[k * stride + i * 3 + c] = static_cast<double>(signal[k]) / step_[c] + min_[c];
    }
}

std::vector<float> dct_samples(const UnitCoefficients& u, const syntax::ScalableResiduals& h,
                               const DctBasis& basis, int threads) {
  const size_t width = static_cast<size_t>(u.nbr) * 3;
  std::vector<float> out(width * static_cast<size_t>(u.len));
  const DctSignal signal(u, h, basis);
  parallel_for(static_cast<size_t>(u.nbr), threads, kSignalBlock, [&](size_t begin, size_t end) {
    std::vector<float> scratch;
    for (size_t v0 = begin; v0 < end; v0 += kSignalBlock)
      signal.block(v0, std::min(kSignalBlock, end - v0), out.data() + v0 * 3, width, scratch);
  });
  return out;
}

std::vector<double> lifting_samples(const UnitCoefficients& u, const syntax::ScalableResiduals& h,
                                    int threads) {
  const size_t width = static_cast<size_t>(u.nbr) * 3;
  std::vector<double> out(width * static_cast<size_t>(u.len));
  const LiftingSignal signal(u, h);
  parallel_for(static_cast<size_t>(u.nbr), threads, kSignalBlock, [&](size_t begin, size_t end) {
    std::vector<int64_t> scratch;
    for (size_t v0 = begin; v0 < end; v0 += kSignalBlock)
      signal.block(v0, std::min(kSignalBlock, end - v0), out.data() + v0 * 3, width, scratch);
  });
  return out;
}

}  // namespace famc::decoder
