// Temporary files beside their destination, renamed onto it once complete, and removed when
// the process is interrupted: a command stopped by Ctrl-C or SIGTERM leaves no partial output.
#pragma once

#include <cstdint>
#include <string>
#include <utility>

#include "codec/status.h"

namespace famc {

// PATH.famc-tmp-XXXXXX, mode 0644, open for writing. Until it is committed or removed, its name
// is in a registry that remove_temporary_files() empties: the interrupt handler's list.
class TemporaryFile {
 public:
  static StatusOr<TemporaryFile> create_beside(const std::string& path);

  TemporaryFile() = default;
  TemporaryFile(TemporaryFile&& o) noexcept
      : name_(std::move(o.name_)),
        fd_(std::exchange(o.fd_, -1)),
        slot_(std::exchange(o.slot_, -1)) {}
  TemporaryFile& operator=(TemporaryFile&& o) noexcept;
  TemporaryFile(const TemporaryFile&) = delete;
  TemporaryFile& operator=(const TemporaryFile&) = delete;
  ~TemporaryFile() { remove(); }

  bool exists() const { return slot_ >= 0; }
  const std::string& name() const { return name_; }
  int fd() const { return fd_; }
  // Hands the descriptor over (to fdopen): the caller closes it.
  int release_fd() { return std::exchange(fd_, -1); }
  // Closes it and renames it onto `path`; on failure it is removed.
  Status commit(const std::string& path);
  // Closes and removes it (nothing when already committed or removed).
  void remove();

 private:
  // Closes the descriptor if still held, reporting a failed close (a late write error)
  // against `path`.
  Status close(const std::string& path);

  std::string name_;
  int fd_ = -1;
  int slot_ = -1;  // in the registry; -1 once committed or removed
};

// Removes every temporary file not yet committed or removed. Async-signal-safe: only unlink(2)
// and atomic loads.
void remove_temporary_files();

// Reserves the blocks of a file about to be written from its start, `bytes` of them: ext4's
// allocation page by page (delayed allocation) is most of a large write's kernel time on the
// machines famc is measured on. Its size becomes `bytes` (truncate it to what was written).
// False, the file left empty, where the file system cannot; nothing is written in its stead.
bool preallocate(int fd, uint64_t bytes);

// On SIGINT, SIGTERM and SIGHUP: remove_temporary_files(), then the signal's default action
// (the process ends as killed by it). For programs; the library never installs it itself.
void remove_temporary_files_on_interrupt();

}  // namespace famc
