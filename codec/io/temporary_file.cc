#include "codec/io/temporary_file.h"

#include <fcntl.h>
#include <sys/mman.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstring>
#include <mutex>

#include "codec/io/file_io.h"

namespace famc {

namespace {

// The registry: slots holding the names of the live temporary files. Whoever turns a slot's
// `live` from true to false owns its removal: the owner after unlinking or renaming the file
// (it then frees the slot), or the interrupt handler (the slot is never reused: the process is
// ending). A name is written only while its slot is not live, so the handler never reads one
// half written.
constexpr size_t kNameBytes = 4096;  // PATH_MAX: open(2) refuses longer names anyway
constexpr int kSlotsPerChunk = 64;
constexpr int kChunks = 1024;

struct Slot {
  std::atomic<bool> live;
  int next_free;  // the free list, when not live
  char name[kNameBytes];
};

// Chunks are mapped as they are needed and never unmapped: the handler may read them at any
// moment, during exit too. Zero-filled pages: every slot starts not live.
std::atomic<Slot*> g_chunks[kChunks];
std::mutex g_mutex;  // taking and freeing slots
int g_free = -1;     // head of the free list
int g_taken = 0;     // slots handed out so far

Slot& slot_at(int i) {
  return g_chunks[i / kSlotsPerChunk].load(std::memory_order_acquire)[i % kSlotsPerChunk];
}

int take_slot() {
  std::lock_guard<std::mutex> lock(g_mutex);
  if (g_free >= 0) {
    const int i = g_free;
    g_free = slot_at(i).next_free;
    return i;
  }
  if (g_taken == kChunks * kSlotsPerChunk) return -1;
  const int chunk = g_taken / kSlotsPerChunk;
  if (!g_chunks[chunk].load(std::memory_order_relaxed)) {
    void* p = ::mmap(nullptr, sizeof(Slot) * kSlotsPerChunk, PROT_READ | PROT_WRITE,
                     MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    if (p == MAP_FAILED) return -1;
    g_chunks[chunk].store(static_cast<Slot*>(p), std::memory_order_release);
  }
  return g_taken++;
}

void free_slot(int i) {
  std::lock_guard<std::mutex> lock(g_mutex);
  slot_at(i).next_free = g_free;
  g_free = i;
}

// Gives up the slot's removal: true when it was still ours (the handler did not take it).
bool release(int i) {
  if (!slot_at(i).live.exchange(false, std::memory_order_acq_rel)) return false;
  free_slot(i);
  return true;
}

// Six characters from a mix of the process id, a counter and the clock (mkstemp's kind of
// name; O_EXCL makes it safe).
void unique_suffix(char* out) {
  static std::atomic<uint64_t> counter{0};
  uint64_t x = static_cast<uint64_t>(::getpid()) << 40 ^ counter.fetch_add(1) ^
               static_cast<uint64_t>(std::chrono::steady_clock::now().time_since_epoch().count());
  x += 0x9E3779B97F4A7C15ull;  // splitmix64's finaliser
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  x ^= x >> 31;
  static const char kAlphabet[] = "0123456789abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ";
  for (int k = 0; k < 6; ++k, x /= 62) out[k] = kAlphabet[x % 62];
}

extern "C" void remove_and_die(int sig) {
  remove_temporary_files();
  ::signal(sig, SIG_DFL);
  ::raise(sig);  // pending until the handler returns, then the default action
}

}  // namespace

StatusOr<TemporaryFile> TemporaryFile::create_beside(const std::string& path) {
  static const char kInfix[] = ".famc-tmp-";
  const size_t length = path.size() + sizeof kInfix - 1 + 6;
  if (length >= kNameBytes) {
    errno = ENAMETOOLONG;
    return io_error(path, "cannot create a temporary file beside it");
  }
  TemporaryFile t;
  t.slot_ = take_slot();
  if (t.slot_ < 0) {
    errno = EMFILE;
    return io_error(path, "cannot create a temporary file beside it");
  }
  Slot& s = slot_at(t.slot_);
  std::memcpy(s.name, path.data(), path.size());
  std::memcpy(s.name + path.size(), kInfix, sizeof kInfix - 1);
  s.name[length] = '\0';
  for (int attempt = 0; attempt < 100; ++attempt) {
    unique_suffix(s.name + length - 6);
    // Registered before it exists, so that no moment passes with the file there and the
    // handler unaware of it (an unlink of a name not yet created does nothing).
    s.live.store(true, std::memory_order_release);
    t.fd_ = ::open(s.name, O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (t.fd_ >= 0) {
      t.name_.assign(s.name, length);
      return t;
    }
    const int err = errno;
    const bool ours = s.live.exchange(false, std::memory_order_acq_rel);
    if (ours && err == EEXIST) continue;  // another name, in the same slot
    if (ours) free_slot(t.slot_);
    t.slot_ = -1;
    errno = err;
    return io_error(path, "cannot create a temporary file beside it");
  }
  free_slot(std::exchange(t.slot_, -1));
  errno = EEXIST;
  return io_error(path, "cannot create a temporary file beside it");
}

TemporaryFile& TemporaryFile::operator=(TemporaryFile&& o) noexcept {
  if (this != &o) {
    remove();
    name_ = std::move(o.name_);
    fd_ = std::exchange(o.fd_, -1);
    slot_ = std::exchange(o.slot_, -1);
  }
  return *this;
}

Status TemporaryFile::close(const std::string& path) {
  if (fd_ < 0) return Status();
  const int fd = std::exchange(fd_, -1);
  if (::close(fd) != 0) return io_error(path, "cannot write");
  return Status();
}

Status TemporaryFile::commit(const std::string& path) {
  if (slot_ < 0) return Status(StatusCode::kIoError, path + ": no temporary file to rename");
  if (Status st = close(path); !st.ok()) {
    remove();
    return st;
  }
  if (std::rename(name_.c_str(), path.c_str()) != 0) {
    Status st = io_error(path, "cannot rename the temporary file onto it");
    remove();
    return st;
  }
  release(std::exchange(slot_, -1));
  return Status();
}

void TemporaryFile::remove() {
  if (fd_ >= 0) ::close(std::exchange(fd_, -1));
  if (slot_ < 0) return;
  ::unlink(name_.c_str());  // before giving the slot up: an interrupt in between finds it
  release(std::exchange(slot_, -1));
}

bool preallocate(int fd, uint64_t bytes) {
  if (bytes == 0 || bytes > static_cast<uint64_t>(INT64_MAX)) return false;
  if (::fallocate(fd, 0, 0, static_cast<off_t>(bytes)) == 0) return true;
  // Part of it may be reserved: the file starts empty as before (a failure changes nothing).
  const int emptied = ::ftruncate(fd, 0);
  (void)emptied;
  return false;
}

void remove_temporary_files() {
  for (const std::atomic<Slot*>& chunk : g_chunks) {
    Slot* slots = chunk.load(std::memory_order_acquire);
    if (!slots) break;  // mapped in order
    for (int j = 0; j < kSlotsPerChunk; ++j)
      if (slots[j].live.exchange(false, std::memory_order_acq_rel)) ::unlink(slots[j].name);
  }
}

void remove_temporary_files_on_interrupt() {
  for (int sig : {SIGINT, SIGTERM, SIGHUP}) {
    struct sigaction old {};
    if (::sigaction(sig, nullptr, &old) == 0 && old.sa_handler == SIG_IGN)
      continue;  // ignored on purpose (nohup, a background job): left so
    struct sigaction sa {};
    sa.sa_handler = remove_and_die;
    sigemptyset(&sa.sa_mask);
    ::sigaction(sig, &sa, nullptr);
  }
}

}  // namespace famc
