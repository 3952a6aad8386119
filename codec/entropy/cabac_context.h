// One adaptive binary probability model of the arithmetic coder.
#pragma once

#include <cstdint>

namespace famc::cabac {

struct Context {
  uint8_t state = 0;  // pStateIdx, 0..63 (63 is only reached by the terminate bin's model)
  uint8_t mps = 1;    // valMPS

  // FAMC initialises a context from one 7-bit value instead of H.264's slice-QP formula:
  // ini >= 64 gives state ini-64 with MPS 1, otherwise state 63-ini with MPS 0.
  static Context from_init(int ini) {
    Context c;
    if (ini >= 64) {
      c.state = static_cast<uint8_t>(ini - 64);
      c.mps = 1;
    } else {
      c.state = static_cast<uint8_t>(63 - ini);
      c.mps = 0;
    }
    return c;
  }
  // The inverse: the value an encoder transmits to start another stream in this state.
  int init_value() const { return mps ? state + 64 : 63 - state; }

  bool operator==(const Context& o) const { return state == o.state && mps == o.mps; }
  bool operator!=(const Context& o) const { return !(*this == o); }
};

// The context value FAMC uses most: state 2, MPS 0.
inline constexpr int kInit61 = 61;

}  // namespace famc::cabac
