// Rate-distortion optimised quantisation under a max-error bound: the levels of each
// coordinate signal (one vertex's axis over the segment) chosen jointly so that every sample
// of the reconstruction stays within the bound, and otherwise as cheap to code as greedy
// moves can make them. The bound holds on every vertex and frame, so a trajectory whose
// rounding leaves slack can take levels closer to zero, and one whose rounding at a coarse
// spacing breaks the bound is repaired by the moves that bring its samples back in.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "codec/decoder/temporal_dct.h"
#include "codec/encoder/residual_unit_encoder.h"

namespace famc::encoder {

// The signed error (reconstruction - input) of every sample of a unit's signals, signal-major:
// err[(v * 3 + c) * len + k] for vector v, component c, sample k.
using SignalErrors = std::vector<double>;

// DCT units: moves the levels of `u` (coefficient n of a signal dequantised as q / step[c])
// so that every |err| stays within `bound`, updating `err` with the basis functions (in
// double: the caller leaves a margin for the decoder's float arithmetic and checks). First a
// signal outside the bound is repaired (greedy moves, then a short tabu search), then each
// level moved towards zero, or where the residual coder predicts the vector from an earlier
// one towards that one's levels, the highest coefficients first, while the bound allows.
// False when a signal cannot be brought within the bound (`u` is then left part-way).
// Without `trim`, only the repair (whether the bound can be held at this spacing).
bool bound_dct_levels(const decoder::DctBasis& basis, double bound, SignalErrors& err,
                      QuantisedUnit& u, bool trim = true);

// Lifting units: the integer samples of one signal, out[k] within `reach` levels of the
// exact level y[k] and in [0, top], chosen coarse positions first so that the lifting's
// predictions hit them where the reach allows (the detail coefficient zero): the coarsest
// band's samples rounded, then each finer level's odd samples as near their prediction from
// the samples chosen as the window [y - reach, y + reach] allows. `reach` >= 0.5 keeps the
// rounding within reach; below, the rounding is taken.
void bounded_lifting_samples(const double* y, int len, double reach, int64_t top, int64_t* out);

}  // namespace famc::encoder
