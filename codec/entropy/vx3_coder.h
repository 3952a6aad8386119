// Vx3 blocks of LD frame buffers: integer residual triples of one spatial layer in up to
// three CABAC streams without length fields (significance + signs, magnitude bit-planes,
// per-vertex predictor bits). Each stream's extent is what its decoder consumes.
#pragma once

#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

#include "codec/io/text_buffer.h"
#include "codec/status.h"

namespace famc::cabac {

class BinObserver;

class Vx3Decoder {
 public:
  void set_observer(BinObserver* o) { observer_ = o; }

  // Stream 1: a significance bin per value (vertex-major, then x y z) with one context
  // initialised from `init`, a bypass sign per significant value, terminate. Returns bytes.
  StatusOr<size_t> decode_sig_map_and_signs(const uint8_t* data, size_t avail, int64_t values,
                                            int64_t init);
  // Stream 2: bit-planes of |r|-1 from `planes`-1 down to 0, over the significant values.
  StatusOr<size_t> decode_abs_values(const uint8_t* data, size_t avail, int64_t init,
                                     int64_t planes);
  // Stream 3: one bin per vertex (1 = linear predictor).
  StatusOr<size_t> decode_pred_bits(const uint8_t* data, size_t avail, int64_t vertices,
                                    int64_t init);

  const std::vector<int32_t>& residuals() const { return r_; }  // 3 per vertex
  const std::vector<uint8_t>& pred_bits() const { return pred_; }
  // Move them out (a block's predictor bits may still follow its residuals).
  std::vector<int32_t> take_residuals() { return std::move(r_); }
  std::vector<uint8_t> take_pred_bits() { return std::move(pred_); }

 private:
  size_t values_ = 0;  // of the block's significance map
  std::vector<int32_t> r_;
  // Indices into r_, in coding order; sized for every value, written only up to the count
  // (no zeroing: the pages past it stay untouched).
  std::vector<uint32_t, DefaultInitAllocator<uint32_t>> significant_;
  std::vector<uint8_t> pred_;
  BinObserver* observer_ = nullptr;
};

// What an encoder writes for one Vx3 block, and the context state each stream ends in
// (the reference encoder starts the next stream of the same kind from it).
struct Vx3Streams {
  std::vector<uint8_t> sig_map_and_signs, abs_values, pred_bits;
  int number_of_abs_values_bit_planes = 0;
  int sig_final_init = 0, abs_final_init = 0, pred_final_init = 0;
};

// `fewest_planes`: code only the bit-planes |r|-1 needs (the reference codes those of |r|,
// one more when the largest |r| is a power of two; the decoder reads the count either way).
Vx3Streams encode_vx3(const std::vector<int32_t>& residuals, int sig_init, int abs_init,
                      const std::vector<uint8_t>* pred_bits, int pred_init,
                      bool fewest_planes = false);

// The sizes encode_vx3 would give (bytes of each stream, 0 for predictor bits not coded),
// its bit-planes and final context states, without coding: for encoders choosing between
// codings.
struct Vx3Sizes {
  size_t sig_map_and_signs = 0, abs_values = 0, pred_bits = 0;
  int number_of_abs_values_bit_planes = 0;
  int sig_final_init = 0, abs_final_init = 0, pred_final_init = 0;
};
Vx3Sizes vx3_sizes(const std::vector<int32_t>& residuals, int sig_init, int abs_init,
                   const std::vector<uint8_t>* pred_bits, int pred_init,
                   bool fewest_planes = false);

}  // namespace famc::cabac
