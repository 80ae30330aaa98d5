// Memory for the large per-frame arrays (large_buffer.hpp). A block of its own mapping: none of
// its small pages is mapped yet, so every whole 2 MiB page of it can become a huge page. A block
// from the malloc heap could lie where earlier allocations had already mapped small pages, which
// then stay small: measured on the development VM (Pipeline::prepare at 1280x1024), the six
// descriptor images took 5 ms or 92 ms to map in, depending on where the heap had put them.
#include <sys/mman.h>

#include <cstdint>
#include <cstdlib>

#include "msstereo/large_buffer.hpp"

namespace msstereo {

void adviseHugePages(void* p, std::size_t bytes) {
#ifdef MADV_HUGEPAGE
  // Advice only: failure (no THP support) leaves ordinary pages, which is still correct.
  (void)madvise(p, bytes, MADV_HUGEPAGE);
#else
  (void)p;
  (void)bytes;
#endif
}

#if defined(__SANITIZE_ADDRESS__) || !defined(MAP_ANONYMOUS)
// AddressSanitizer checks heap blocks only: there the blocks stay on the heap.
void* mapHugePages(std::size_t bytes) {
  void* p = nullptr;
  if (posix_memalign(&p, kHugePageBytes, bytes ? bytes : 1) != 0) return nullptr;
  adviseHugePages(p, bytes);
  return p;
}
void unmapHugePages(void* p, std::size_t) {
  std::free(p);
}
#else
namespace {
std::size_t pageRounded(std::size_t bytes) {
  constexpr std::size_t kPage = 4096;
  return (bytes + kPage - 1) / kPage * kPage;
}
}  // namespace

void* mapHugePages(std::size_t bytes) {
  const std::size_t size = pageRounded(bytes);
  // Mapped 2 MiB larger, then trimmed to the aligned part: mmap aligns to small pages only.
  void* raw = mmap(nullptr, size + kHugePageBytes, PROT_READ | PROT_WRITE,
                   MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  if (raw == MAP_FAILED) return nullptr;
  const std::uintptr_t start = reinterpret_cast<std::uintptr_t>(raw);
  const std::uintptr_t aligned = (start + kHugePageBytes - 1) & ~(kHugePageBytes - 1);
  if (aligned > start) munmap(raw, aligned - start);
  const std::uintptr_t tail = aligned + size, end = start + size + kHugePageBytes;
  if (end > tail) munmap(reinterpret_cast<void*>(tail), end - tail);
  void* p = reinterpret_cast<void*>(aligned);
  adviseHugePages(p, size);
  return p;
}
void unmapHugePages(void* p, std::size_t bytes) {
  if (p) munmap(p, pageRounded(bytes));
}
#endif

}  // namespace msstereo
