// The HHI residual coder (one CABAC stream per ScalableResiduals layer): an integer matrix
// R[v][k][c] (v < nbr vectors, k < len coefficients, c < 3 components) coded as a
// significance map, level parameters, unary/Exp-Golomb levels, bypass signs, and
// inter-vector prediction (vector v adds the first `dim` coefficients of vector v - pred).
// All contexts start at init value 64 (state 0, MPS 1).
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

#include "codec/status.h"

namespace famc::cabac {

struct ResidualBlock {
  int nbr = 0;
  int len = 0;
  // Decoded values with the prediction applied: index (v * len + k) * 3 + c.
  std::vector<int32_t> values;
  // As coded:
  std::vector<int32_t> residual;  // before the prediction, same layout (see keep_residual)
  int gol_par = 1;                // Exp-Golomb order of large levels, 1..8
  int cut_off = 1;                // contexts of the unary level prefix, 1..2
  std::vector<int32_t> pred;      // per (v, c): index v * 3 + c; 0 = no prediction
  std::vector<int32_t> dim;       // per (v, c): coefficients predicted
  std::vector<uint8_t> skip;      // per (v, c), v >= 1: pred and dim copied from v - 1

  size_t index(int v, int k, int c) const {
    return (static_cast<size_t>(v) * static_cast<size_t>(len) + static_cast<size_t>(k)) * 3 +
           static_cast<size_t>(c);
  }
};

class BinObserver;
// Without `keep_residual`, `residual` is left empty (values takes its memory). `zeroed(n)`,
// when given, supplies the n zeros the levels are written into, asked for once the
// significance map is decoded (a caller may have them made on another thread meanwhile).
StatusOr<ResidualBlock> decode_residual_block(
    const uint8_t* data, size_t size, int nbr, int len, BinObserver* observer = nullptr,
    bool keep_residual = true, const std::function<std::vector<int32_t>(size_t)>& zeroed = nullptr);
// Encodes `residual`, `gol_par`, `cut_off`, `pred`, `dim` (skip where pred and dim repeat).
std::vector<uint8_t> encode_residual_block(const ResidualBlock& block);

}  // namespace famc::cabac
