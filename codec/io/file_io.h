// Whole-file reading, and writing that never leaves a partial file behind.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "codec/status.h"

namespace famc {

StatusOr<std::vector<uint8_t>> read_file(const std::string& path);

// Writes to a temporary file beside `path`, then renames it over `path`: readers see
// the old file or the whole new one, and a failure removes the temporary file.
Status write_file_atomic(const std::string& path, const uint8_t* data, size_t size);
// The bytes in a new temporary file beside `path` (removed again on failure); returns its
// name, for the caller to rename onto `path` once everything it writes is there.
StatusOr<std::string> write_temporary_beside(const std::string& path, const uint8_t* data,
                                             size_t size);
inline Status write_file_atomic(const std::string& path, std::string_view text) {
  return write_file_atomic(path, reinterpret_cast<const uint8_t*>(text.data()), text.size());
}
inline Status write_file_atomic(const std::string& path, const std::vector<uint8_t>& bytes) {
  return write_file_atomic(path, bytes.data(), bytes.size());
}

}  // namespace famc
