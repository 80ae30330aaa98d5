// Storage for the large per-frame arrays (cost volumes: 132 MB at 1280x1024 x 101). Page faults,
// not arithmetic, dominated a fresh allocation of that size (0.4 s on the development VM), so
// these buffers get mappings of their own, aligned to 2 MiB and marked for transparent huge
// pages, and the pipeline reuses them from frame to frame.
#pragma once

#include <cstddef>
#include <cstdlib>
#include <new>
#include <vector>

namespace msstereo {

template <class T>
struct HugePageAllocator {
  using value_type = T;
  HugePageAllocator() = default;
  template <class U>
  HugePageAllocator(const HugePageAllocator<U>&) {}
  T* allocate(std::size_t n);
  void deallocate(T* p, std::size_t n);
  template <class U>
  bool operator==(const HugePageAllocator<U>&) const {
    return true;
  }
  template <class U>
  bool operator!=(const HugePageAllocator<U>&) const {
    return false;
  }
};

/// Advises the kernel to back [p, p+bytes) with huge pages where it can (no-op elsewhere).
void adviseHugePages(void* p, std::size_t bytes);

/// `bytes` in a mapping of its own (a heap block under AddressSanitizer), aligned to 2 MiB and
/// advised for huge pages; nullptr where the kernel refuses. Freed with unmapHugePages(p, bytes).
void* mapHugePages(std::size_t bytes);
void unmapHugePages(void* p, std::size_t bytes);

constexpr std::size_t kHugePageBytes = std::size_t{2} << 20;

template <class T>
T* HugePageAllocator<T>::allocate(std::size_t n) {
  const std::size_t bytes = n * sizeof(T);
  void* p = nullptr;
  if (bytes >= kHugePageBytes) {
    p = mapHugePages(bytes);
    if (!p) throw std::bad_alloc();
  } else {
    const std::size_t align = alignof(std::max_align_t) < 64 ? 64 : alignof(std::max_align_t);
    if (posix_memalign(&p, align, bytes ? bytes : 1) != 0) throw std::bad_alloc();
  }
  return static_cast<T*>(p);
}

template <class T>
void HugePageAllocator<T>::deallocate(T* p, std::size_t n) {
  if (n * sizeof(T) >= kHugePageBytes)
    unmapHugePages(p, n * sizeof(T));
  else
    std::free(p);
}

/// A std::vector on huge-page storage.
template <class T>
using LargeBuffer = std::vector<T, HugePageAllocator<T>>;

}  // namespace msstereo
