// The encoder side of a ScalableResiduals unit (spec §2.4): the temporal transform of each
// vector's three signals (DCT, or quantisation then integer lifting), the quantisation into
// the header's range, the frequency bands, and each coded band through the HHI residual coder
// with the inter-vector prediction chosen here. The decoder's dequantisation and inverse
// transforms (codec/decoder/scalable_residuals.h) reconstruct what this produces.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "codec/decoder/scalable_residuals.h"
#include "codec/decoder/temporal_dct.h"
#include "codec/syntax/famc_syntax.h"

namespace famc::encoder {

// The orthonormal DCT-II of `width` signals of basis.size() samples, sample-major in
// (x[k * width + j]) and coefficient-major out (c[n * width + j]), in double.
std::vector<double> forward_dct(const decoder::DctBasis& basis, const std::vector<double>& x,
                                size_t width);

// How a unit is quantised. With `quantum` > 0 the levels are `quantum` apart (per component)
// and nbits is the smallest that holds the range; otherwise the reference's rule: nbits bits
// over the largest value (DCT: the largest |coefficient|; lifting: [min, max] of the signal).
struct UnitQuantiser {
  int nbits = 10;
  double quantum[3] = {0, 0, 0};
  // DCT only: levels are rounded down by this much before rounding (0 = nearest): a dead
  // zone that saves rate at a small cost in error.
  double deadzone = 0;
  // DCT with quantum 0: each axis's spacing this many times the reference's rule's.
  double rule_scale = 1;
  // Lifting only: > 0, each sample's level any within this distance of its value, chosen for
  // the lifting's predictions (bounded_lifting_samples) instead of the nearest.
  double bound = 0;
  int bands = 1;        // NMaxLayers
  int coded_bands = 1;  // NLayers
};

struct QuantisedUnit {
  syntax::ScalableResiduals header;  // without its layers
  decoder::UnitCoefficients q;       // what the decoder dequantises (uncoded bands zero)
};

// `values` sample-major: values[k * nbr * 3 + v * 3 + c], k < len. DCT units take the signal
// and transform it here; lifting units quantise it, then lift each (v, c) signal.
QuantisedUnit quantise_dct_unit(const decoder::DctBasis& basis, const std::vector<double>& values,
                                int nbr, const UnitQuantiser& quantiser);
QuantisedUnit quantise_lifting_unit(const std::vector<double>& values, int nbr, int len,
                                    const UnitQuantiser& quantiser);
// The same for a spectrum already transformed (coefficient-major, as forward_dct gives it).
QuantisedUnit quantise_dct_spectrum(const std::vector<double>& spectrum, int nbr, int len,
                                    const UnitQuantiser& quantiser);

// A rough size of one level in bits (about 2.5 + 2 log2|q| when non-zero, 0.4 a zero).
double estimated_value_bits(int32_t q);

// A rough size of the unit's levels in bits (about 2.5 + 2 log2|q| a non-zero level, 0.4 a
// zero), without prediction or entropy coding: to compare quantisations of one signal.
double estimated_level_bits(const QuantisedUnit& unit);

// The inter-vector prediction encode_unit_layers chooses for each (v, c) of the unit's first
// band (index v * 3 + c): the earlier vector's distance (0: none) and the coefficients
// predicted. Band 0 only: meant for single-band units.
struct VectorPrediction {
  int32_t pred = 0, dim = 0;
};
std::vector<VectorPrediction> unit_predictions(const QuantisedUnit& unit);

// The CABAC block of each coded band, residual coder parameters and inter-vector prediction
// chosen to keep the blocks small; with `predictions`, also the prediction chosen in band 0.
std::vector<syntax::CabacBlock> encode_unit_layers(
    const QuantisedUnit& unit, std::vector<VectorPrediction>* predictions = nullptr);

// With every band coded, the band count changes only how the levels are coded, not the
// levels. `layers` is the unit's coding in one band, `predictions` the prediction it chose:
// the count (up to 16, `most` and the unit's length) whose estimated size is smallest is
// coded and returned if smaller, its count set in the header; otherwise `layers`.
std::vector<syntax::CabacBlock> encode_unit_layers_best_bands(
    QuantisedUnit& unit, int most, std::vector<syntax::CabacBlock> layers,
    const std::vector<VectorPrediction>& predictions);

}  // namespace famc::encoder
