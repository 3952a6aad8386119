// DefaultInitAllocator: resizing a vector with it leaves the new elements as they are.
// TextBuffer: bytes for text formatted into them, sized for the longest text; a
// std::vector<char> would zero them all, touching every page (a page fault each).
#pragma once

#include <memory>
#include <new>
#include <utility>
#include <vector>

namespace famc {

template <class T>
struct DefaultInitAllocator : std::allocator<T> {
  template <class U>
  struct rebind {
    using other = DefaultInitAllocator<U>;
  };
  DefaultInitAllocator() = default;
  template <class U>
  DefaultInitAllocator(const DefaultInitAllocator<U>&) noexcept {}
  template <class U>
  void construct(U* p) noexcept {
    ::new (static_cast<void*>(p)) U;  // default-initialised: no value written
  }
  template <class U, class... Args>
  void construct(U* p, Args&&... args) {
    ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
  }
};

using TextBuffer = std::vector<char, DefaultInitAllocator<char>>;

}  // namespace famc
