// famc's operator new: blocks of 2 MiB or more on transparent huge pages.
//
// On the virtual machines famc is measured on, every page fault goes through the hypervisor
// and costs about 13 us; a decoder that fills 30 MB of fresh memory (its coefficients, the
// decoded frames, the text buffers) spent more time in faults than in decoding (bigarm DCT:
// 9,355 faults, half its CPU time). A 2 MiB huge page takes one fault where 4 KiB pages take
// 512. glibc can do this itself (the tunable glibc.malloc.hugetlb=1), but only when the
// environment asks for it before the program starts.
//
// Only in this executable (the library leaves the allocation policy to its users), and not
// under AddressSanitizer, which checks new and delete itself.

#include <sys/mman.h>

#include <cstddef>
#include <cstdlib>
#include <new>

#if defined(__SANITIZE_ADDRESS__)
#define FAMC_HUGE_PAGES 0
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define FAMC_HUGE_PAGES 0
#endif
#endif
#if !defined(FAMC_HUGE_PAGES) && defined(__linux__) && defined(MADV_HUGEPAGE)
#define FAMC_HUGE_PAGES 1
#endif

#if FAMC_HUGE_PAGES

namespace {

constexpr std::size_t kHugePage = std::size_t{2} << 20;

void* allocate(std::size_t n) {
  for (;;) {
    void* p = nullptr;
    if (n < kHugePage) {
      p = std::malloc(n ? n : 1);
    } else if (::posix_memalign(&p, kHugePage, n) == 0) {
      // The whole huge pages the block covers, and the last one too when the block fills
      // most of it: a huge page there costs resident memory past the block's end (the peak
      // memory), 4 KiB pages a fault each (up to 255 here).
      const size_t whole = n & ~(kHugePage - 1), tail = n - whole;
      ::madvise(p, tail > kHugePage / 2 ? whole + kHugePage : whole, MADV_HUGEPAGE);
    } else {
      p = nullptr;
    }
    if (p) return p;
    std::new_handler handler = std::get_new_handler();
    if (!handler) throw std::bad_alloc();
    handler();
  }
}

}  // namespace

void* operator new(std::size_t n) {
  return allocate(n);
}
void* operator new[](std::size_t n) {
  return allocate(n);
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete[](void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}
void operator delete[](void* p, std::size_t) noexcept {
  std::free(p);
}

#endif
