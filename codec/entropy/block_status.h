// The end of a CABAC block, checked the same way for every block decoder.
#pragma once

#include <string>

#include "codec/entropy/cabac_decoder.h"
#include "codec/status.h"
#include "codec/validate/rules.h"

namespace famc::cabac {

// A length-prefixed block must end with a terminate bin of 1, read no bit beyond its
// bytes and consume every one of them. `size` is the block's byte count.
inline Status finish_block(Decoder& d, size_t size) {
  if (d.overrun())
    return rule_error(rule::kCabacOverrun,
                      "the CABAC stream needs more than its " + std::to_string(size) + " bytes");
  if (!d.terminate())
    return rule_error(rule::kCabacTerminate,
                      "the CABAC stream does not end with a terminate bin of 1");
  if (d.bytes_consumed() != size)
    return rule_error(rule::kCabacConsumption, "the CABAC stream ends after " +
                                                   std::to_string(d.bytes_consumed()) + " of its " +
                                                   std::to_string(size) + " bytes");
  return Status();
}

// For streams without a length (inside LD frame buffers): ends with terminate = 1 and
// reads nothing beyond `avail`; returns the bytes consumed.
inline StatusOr<size_t> finish_unsized(Decoder& d, size_t avail) {
  const bool ends = !d.overrun() && d.terminate();
  if (!ends || d.overrun())
    return rule_error(d.overrun() ? rule::kCabacOverrun : rule::kCabacTerminate,
                      "the CABAC stream runs past the " + std::to_string(avail) +
                          " bytes left in the buffer, or does not end with a terminate bin of 1");
  return d.bytes_consumed();
}

}  // namespace famc::cabac
