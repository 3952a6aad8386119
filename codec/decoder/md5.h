// MD5 (RFC 1321), for the frame hashes and symbol dumps, which use the same digests as the
// reference decoder's dumps (../shared/conformance/symbols.md). Not for security.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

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

// The digests of four texts at once, in the four 32-bit lanes of SSE2 registers while all four
// have whole blocks left, then each on its own: one hash is a chain of dependent steps, so four
// side by side take little longer than one. The same digests as md5_hex.
std::array<std::string, 4> md5_hex_x4(const std::array<std::string_view, 4>& texts);

}  // namespace famc::decoder
