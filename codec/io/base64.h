// Base64 (RFC 4648, with padding), for binary data inside text formats: glTF data URIs, the
// arrays of famc inspect's page.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace famc {

std::string base64(const uint8_t* data, size_t size);
inline std::string base64(const std::vector<uint8_t>& d) {
  return base64(d.data(), d.size());
}

}  // namespace famc
