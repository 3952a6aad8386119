// Per-normal predictor choice (maskPred 3): for each normal, 2 - UEG(2) with one context
// initialised with 61, then a terminate bin. Values: 0 delta, 1 skinning, 2 tangent skinning.
#pragma once

#include <cstdint>
#include <vector>

#include "codec/status.h"

namespace famc::cabac {

class BinObserver;
StatusOr<std::vector<int32_t>> decode_normal_predictors(const uint8_t* data, size_t size,
                                                        size_t normals,
                                                        BinObserver* observer = nullptr);
std::vector<uint8_t> encode_normal_predictors(const std::vector<int32_t>& predictors);

}  // namespace famc::cabac
