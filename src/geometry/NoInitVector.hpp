#pragma once
// A std::vector whose resize leaves new elements of trivial types uninitialised (default-
// initialised): for large buffers that are filled in parallel right after they are sized, where
// a value-initialising resize is a serial memset of the whole buffer (the operator sets' weights:
// 10 % of a two-thread step of the 2D disk, docs/performance.md, round 8).
#include <memory>
#include <new>
#include <type_traits>
#include <utility>
#include <vector>

namespace lpm {

template <class T>
struct DefaultInitAllocator : std::allocator<T> {
  using std::allocator<T>::allocator;
  template <class U>
  struct rebind {
    using other = DefaultInitAllocator<U>;
  };
  template <class U>
  void construct(U* p) noexcept(std::is_nothrow_default_constructible_v<U>) {
    ::new (static_cast<void*>(p)) U;
  }
  template <class U, class... Args>
  void construct(U* p, Args&&... args) {
    ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
  }
};

template <class T>
using NoInitVector = std::vector<T, DefaultInitAllocator<T>>;

}  // namespace lpm
