#include "codec/decoder/integer_lifting.h"

#include <cstddef>

#include "codec/coverage/coverage.h"

namespace famc::decoder {

namespace {

// round(num / den) half away from zero, den > 0.
int64_t round_div(int64_t num, int64_t den) {
  if (num >= 0) return (num + den / 2) / den;
  return -((-num + den / 2) / den);
}

// The prediction of odd sample k from the evens e[0..posd-1], times 16.
int64_t predict16(const int64_t* e, int posd, int k) {
  // The reference checks k == 0, then k == posd-1, then k == posd-2, the later one winning.
  if (k == posd - 2) return e[posd - 4] - 5 * e[posd - 3] + 15 * e[posd - 2] + 5 * e[posd - 1];
  if (k == posd - 1)
    return -5 * e[posd - 4] + 21 * e[posd - 3] - 35 * e[posd - 2] + 35 * e[posd - 1];
  if (k == 0) return 5 * e[0] + 15 * e[1] - 5 * e[2] + e[3];
  return -e[k - 1] + 9 * e[k] + 9 * e[k + 1] - e[k + 2];
}

void predict(int64_t* x, int n, int sign) {
  const int posd = n - n / 2;
  for (int k = 0; k < n / 2; ++k) x[posd + k] += sign * lifting_prediction(x, posd, k);
}

void update(int64_t* x, int n, int sign) {
  const int posd = n - n / 2;
  for (int k = 1; k < posd - 1; ++k) x[k] += sign * round_div(x[posd + k - 1] + x[posd + k], 4);
}

}  // namespace

int64_t lifting_prediction(const int64_t* e, int posd, int k) {
  return round_div(predict16(e, posd, k), 16);
}

std::vector<int> lifting_levels(int n) {
  std::vector<int> out;
  while (n >= 7) {
    out.push_back(n);
    n = n - n / 2;
  }
  return out;
}

void inverse_integer_lifting(int64_t* x, int n, std::vector<int64_t>& scratch) {
  const std::vector<int> lv = lifting_levels(n);
  if (coverage::enabled()) {
    if (lv.empty())
      FAMC_COVER(kLiftingNoLevel);
    else if (lv.size() == 1)
      FAMC_COVER(kLiftingOneLevel);
    else
      FAMC_COVER(kLiftingLevels);
    for (int m : lv) {
      if (m % 2)
        FAMC_COVER(kLiftingOddLevel);
      else
        FAMC_COVER(kLiftingEvenLevel);
    }
  }
  scratch.resize(static_cast<size_t>(n));
  for (auto it = lv.rbegin(); it != lv.rend(); ++it) {
    const int m = *it;
    update(x, m, -1);
    predict(x, m, +1);
    const int posd = m - m / 2;
    for (int k = 0; k < m; ++k) scratch[k] = x[k];
    for (int k = 0; k < posd; ++k) x[2 * k] = scratch[k];
    for (int k = 0; k < m / 2; ++k) x[2 * k + 1] = scratch[posd + k];
  }
}

void forward_integer_lifting(int64_t* x, int n, std::vector<int64_t>& scratch) {
  scratch.resize(static_cast<size_t>(n));
  for (int m : lifting_levels(n)) {
    const int posd = m - m / 2;
    for (int k = 0; k < m; ++k) scratch[k] = x[k];
    for (int k = 0; k < posd; ++k) x[k] = scratch[2 * k];
    for (int k = 0; k < m / 2; ++k) x[posd + k] = scratch[2 * k + 1];
    predict(x, m, -1);
    update(x, m, +1);
  }
}

}  // namespace famc::decoder
