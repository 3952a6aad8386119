// The reversible integer lifting of FAMC-Lift (transformType 0): on the low band while it
// has at least 7 samples, split (evens first), predict the odds with a 4-tap filter, update
// the evens, both rounded half away from zero. Integer arithmetic reproduces the reference's
// doubles exactly (every tap is a multiple of 1/16 of an integer).
#pragma once

#include <cstdint>
#include <vector>

namespace famc::decoder {

// The lengths the transform splits, finest first (n, n - n / 2, ... while at least 7).
std::vector<int> lifting_levels(int n);

// The prediction of odd sample k of a level from its evens e[0..posd-1] (posd = the level's
// length less half of it), rounded as the transform rounds it.
int64_t lifting_prediction(const int64_t* e, int posd, int k);

// Undoes the forward transform in place on x[0..n-1]; `scratch` is resized as needed.
void inverse_integer_lifting(int64_t* x, int n, std::vector<int64_t>& scratch);

// Forward transform (the encoder's; used by the tests to check the inverse).
void forward_integer_lifting(int64_t* x, int n, std::vector<int64_t>& scratch);

}  // namespace famc::decoder
