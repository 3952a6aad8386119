// Whole-file reading, and writing that never leaves a partial file behind (one file, or
// several all together); the path helpers the readers and writers share.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "codec/io/temporary_file.h"
#include "codec/status.h"

namespace famc {

StatusOr<std::vector<uint8_t>> read_file(const std::string& path);

// A whole file's bytes for reading: a regular file mapped read-only with its pages populated
// (no copy, no zeroed buffer and no page fault a page: most of reading a large static mesh
// on machines where faults are dear), anything else read into memory.
class FileBytes {
 public:
  static StatusOr<FileBytes> read(const std::string& path);
  FileBytes(FileBytes&& o) noexcept
      : map_(std::exchange(o.map_, nullptr)), size_(o.size_), bytes_(std::move(o.bytes_)) {}
  FileBytes& operator=(FileBytes&&) = delete;
  FileBytes(const FileBytes&) = delete;
  ~FileBytes();
  const uint8_t* data() const { return map_ ? static_cast<const uint8_t*>(map_) : bytes_.data(); }
  size_t size() const { return map_ ? size_ : bytes_.size(); }

 private:
  FileBytes() = default;
  void* map_ = nullptr;
  size_t size_ = 0;
  std::vector<uint8_t> bytes_;
};

// Writes to a temporary file beside `path`, then renames it over `path`: readers see
// the old file or the whole new one, and a failure removes the temporary file. A device or
// pipe (/dev/null) is written in place instead (PendingFiles::add alike).
Status write_file_atomic(const std::string& path, const uint8_t* data, size_t size);
// The same with the file's bytes in pieces, written in order (no copy of them into one).
struct BytePiece {
  const uint8_t* data;
  size_t size;
};
Status write_file_atomic(const std::string& path, const std::vector<BytePiece>& pieces);
// The bytes in a new temporary file beside `path` (removed again on failure), for the caller to
// commit onto `path` once everything it writes is there.
StatusOr<TemporaryFile> write_temporary_beside(const std::string& path, const uint8_t* data,
                                               size_t size);
inline Status write_file_atomic(const std::string& path, std::string_view text) {
  return write_file_atomic(path, reinterpret_cast<const uint8_t*>(text.data()), text.size());
}
inline Status write_file_atomic(const std::string& path, const std::vector<uint8_t>& bytes) {
  return write_file_atomic(path, bytes.data(), bytes.size());
}

// Several files written all or nothing: each is a temporary file beside its destination until
// commit() renames them all onto theirs; whatever is not committed is removed (by discard()
// or the destructor).
class PendingFiles {
 public:
  PendingFiles() = default;
  PendingFiles(const PendingFiles&) = delete;
  PendingFiles& operator=(const PendingFiles&) = delete;
  ~PendingFiles() { discard(); }

  Status add(const std::string& path, const uint8_t* data, size_t size);
  Status add(const std::string& path, const std::vector<uint8_t>& bytes) {
    return add(path, bytes.data(), bytes.size());
  }
  // When a rename fails, the files already renamed are removed again: all or nothing.
  Status commit();
  void discard();

 private:
  std::vector<std::pair<TemporaryFile, std::string>> files_;  // temporary, final
};

// kIoError "PATH: WHAT: strerror(errno)".
Status io_error(const std::string& path, const char* what);

// True for an existing device, pipe or socket (/dev/null, /dev/stdout, a FIFO): written in
// place, since a temporary file renamed onto it would replace it with a regular file.
bool is_special_file(const std::string& path);

// True for an existing regular file (symbolic links followed).
bool is_regular_file(const std::string& path);

// What follows the last '.' of the file name, in lower case; "" without one.
std::string lower_extension(const std::string& path);
// `path` without the extension of its file name ("a/b.txt" -> "a/b", "a.d/b" -> "a.d/b").
std::string strip_extension(const std::string& path);

}  // namespace famc
