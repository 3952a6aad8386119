// The H.264/AVC arithmetic coder's state tables (ITU-T H.264 clause 9.3.3.2.1.1):
// rangeTabLPS indexed by [pStateIdx][(range >> 6) & 3], and the state transitions.
#pragma once

#include <cstdint>

namespace famc::cabac {

extern const uint8_t kRangeTabLps[64][4];
extern const uint8_t kTransIdx[2][64];  // the next state: [0] after an MPS, [1] after an LPS
inline const uint8_t (&kTransIdxMps)[64] = kTransIdx[0];
inline const uint8_t (&kTransIdxLps)[64] = kTransIdx[1];

}  // namespace famc::cabac
