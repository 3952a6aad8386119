// MD5 (RFC 1321), for the frame hashes and symbol dumps, which use the same digests as the
// reference decoder's dumps (../shared/conformance/symbols.md). Not for security.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

namespace famc::decoder {

class Md5 {
 public:
  Md5();
  // Resumes a hash whose first `length` bytes (a multiple of 64) left the state `state`.
  Md5(const std::array<uint32_t, 4>& state, uint64_t length);
  void update(const void* data, size_t size);
  std::array<uint8_t, 16> digest();  // finishes; the object must not be updated afterwards
  std::string hex();                 // lower-case hex of digest()

 private:
  void block(const uint8_t* p);
  uint32_t s_[4];
  uint64_t length_ = 0;
  uint8_t buf_[64];
  size_t fill_ = 0;
};

std::string md5_hex(std::string_view text);

// The digests of `texts` texts made piece by piece, side by side in the lanes of vector
// registers (sixteen with AVX-512, eight with AVX2, else four), so that no text need be whole
// in memory: next(text, out) writes the next piece of that text to `out` (at most `piece`
// bytes) and returns its length, 0 once the text is done. The same digests as md5_hex.
// `lanes` 0: the widest path the processor has; 8 keeps to AVX2's and 4 to four lanes (for
// the tests of those paths).
std::vector<std::string> md5_hex_pieces(size_t texts, size_t piece,
                                        const std::function<size_t(size_t, char*)>& next,
                                        int lanes = 0);

}  // namespace famc::decoder
