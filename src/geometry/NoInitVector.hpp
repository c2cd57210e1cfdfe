#pragma once
// A std::vector whose resize leaves new elements default-initialised (for doubles, indices and
// Eigen vectors: not written), for large buffers that are filled in full right after they are
// sized, where a value-initialising resize is a pass of memset over the whole buffer: the flux
// form's per-stage faces and weights (docs/performance.md, "Round 4", face rows) and the operator
// sets' neighbours and weights (a serial memset in the threaded build: "Round 8").
#include <memory>
#include <new>
#include <type_traits>
#include <utility>
#include <vector>

namespace lpm {

template <class T>
struct UninitialisedAllocator : std::allocator<T> {
  template <class U>
  struct rebind {
    using other = UninitialisedAllocator<U>;
  };
  UninitialisedAllocator() = default;
  template <class U>
  UninitialisedAllocator(const UninitialisedAllocator<U>&) noexcept {}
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
using NoInitVector = std::vector<T, UninitialisedAllocator<T>>;

}  // namespace lpm
