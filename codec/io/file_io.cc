#include "codec/io/file_io.h"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstring>

namespace famc {

Status io_error(const std::string& path, const char* what) {
  return Status(StatusCode::kIoError, path + ": " + what + ": " + std::strerror(errno));
}

bool is_regular_file(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode);
}

std::string lower_extension(const std::string& path) {
  const size_t dot = path.find_last_of("./");
  std::string ext;
  if (dot != std::string::npos && path[dot] == '.') ext = path.substr(dot + 1);
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

std::string strip_extension(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  const size_t dot = path.find_last_of('.');
  return dot != std::string::npos && (slash == std::string::npos || dot > slash)
             ? path.substr(0, dot)
             : path;
}

StatusOr<std::vector<uint8_t>> read_file(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return io_error(path, "cannot open");
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd);
    errno = errno ? errno : EINVAL;
    return Status(StatusCode::kIoError, path + ": not a regular file");
  }
  std::vector<uint8_t> bytes(static_cast<size_t>(st.st_size));
  size_t got = 0;
  while (got < bytes.size()) {
    const ssize_t n = ::read(fd, bytes.data() + got, bytes.size() - got);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      ::close(fd);
      return io_error(path, "cannot read");
    }
    got += static_cast<size_t>(n);
  }
  ::close(fd);
  return bytes;
}

StatusOr<FileBytes> FileBytes::read(const std::string& path) {
  FileBytes out;
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd >= 0) {
    struct stat st {};
    if (::fstat(fd, &st) == 0 && S_ISREG(st.st_mode) && st.st_size > 0) {
      void* p = ::mmap(nullptr, static_cast<size_t>(st.st_size), PROT_READ,
                       MAP_PRIVATE | MAP_POPULATE, fd, 0);
      if (p != MAP_FAILED) {
        out.map_ = p;
        out.size_ = static_cast<size_t>(st.st_size);
      }
    }
    ::close(fd);
  }
  if (!out.map_) {  // not mappable (or empty, or not there: read_file says why)
    FAMC_ASSIGN_OR_RETURN(out.bytes_, read_file(path));
  }
  return out;
}

FileBytes::~FileBytes() {
  if (map_) ::munmap(map_, size_);
}

namespace {

// All of data to `fd`, then closes it; the error names `path`.
Status write_and_close(int fd, const std::string& path, const std::vector<BytePiece>& pieces) {
  for (const BytePiece& piece : pieces) {
    size_t done = 0;
    while (done < piece.size) {
      const ssize_t n = ::write(fd, piece.data + done, piece.size - done);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) {
        Status st = io_error(path, "cannot write");
        ::close(fd);
        return st;
      }
      done += static_cast<size_t>(n);
    }
  }
  if (::close(fd) != 0) return io_error(path, "cannot write");
  return Status();
}

Status write_in_place(const std::string& path, const std::vector<BytePiece>& pieces) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CLOEXEC);
  if (fd < 0) return io_error(path, "cannot open");
  return write_and_close(fd, path, pieces);
}

StatusOr<TemporaryFile> write_temporary_beside(const std::string& path,
                                               const std::vector<BytePiece>& pieces) {
  FAMC_ASSIGN_OR_RETURN(TemporaryFile tmp, TemporaryFile::create_beside(path));
  FAMC_TRY(write_and_close(tmp.release_fd(), path, pieces));  // failed: tmp removes itself
  return tmp;
}

}  // namespace

bool is_special_file(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0 && !S_ISREG(st.st_mode) && !S_ISDIR(st.st_mode);
}

StatusOr<TemporaryFile> write_temporary_beside(const std::string& path, const uint8_t* data,
                                               size_t size) {
  return write_temporary_beside(path, {{data, size}});
}

Status write_file_atomic(const std::string& path, const std::vector<BytePiece>& pieces) {
  if (is_special_file(path)) return write_in_place(path, pieces);
  FAMC_ASSIGN_OR_RETURN(TemporaryFile tmp, write_temporary_beside(path, pieces));
  return tmp.commit(path);
}

Status write_file_atomic(const std::string& path, const uint8_t* data, size_t size) {
  return write_file_atomic(path, std::vector<BytePiece>{{data, size}});
}

Status PendingFiles::add(const std::string& path, const uint8_t* data, size_t size) {
  if (is_special_file(path)) return write_in_place(path, {{data, size}});
  FAMC_ASSIGN_OR_RETURN(TemporaryFile tmp, write_temporary_beside(path, data, size));
  files_.emplace_back(std::move(tmp), path);
  return Status();
}

Status PendingFiles::commit() {
  for (size_t i = 0; i < files_.size(); ++i) {
    if (Status st = files_[i].first.commit(files_[i].second); !st.ok()) {
      for (size_t j = 0; j < i; ++j) ::unlink(files_[j].second.c_str());
      discard();
      return st;
    }
  }
  files_.clear();
  return Status();
}

void PendingFiles::discard() {
  files_.clear();  // each temporary file removes itself
}

}  // namespace famc
