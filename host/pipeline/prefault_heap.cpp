// The first frame's temporaries without their page faults (issue 13: a first frame at most 1.3x a
// steady one). A frame allocates and frees many images and tables; the first frame takes every
// page of them fresh from the kernel (about 7 us per 4 KB page on the development VM), later frames
// reuse the pages glibc kept (retainFreedMemory). Made ready here, as huge pages where the kernel
// offers them (transparent huge pages in "madvise" or "always" mode): 2 MB per fault.
// Measured at 1280x1024 x 100 (report.json first_frame_page_faults): the first frame faulted
// 27 000 pages in, a steady frame 1 000-8 000, most of the difference in superpixel_matching,
// fuse_planes, mean_shift, fill_holes, enhance, edges and subpixel; the blocks those stages
// allocate on worker threads come from other arenas but were not where the faults were.
#include "pipeline/prefault_heap.hpp"

#include <opencv2/core/utility.hpp>

#include <malloc.h>
#include <unistd.h>

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <vector>

#include "msstereo/large_buffer.hpp"

namespace msstereo {
namespace {

// Below retainFreedMemory's 32 MB mmap threshold, so the blocks come from the arena and stay
// there once freed (a block from its own mapping would be unmapped by free()).
constexpr std::size_t kBlockBytes = 8u << 20;
constexpr std::size_t kPageBytes = 4096;
// glibc's default M_MMAP_MAX (DEFAULT_MMAP_MAX in its malloc.c), put back after the one block.
constexpr int kDefaultMmapMax = 65536;

#if defined(__GLIBC__) && !defined(__SANITIZE_ADDRESS__)
// The whole 2 MB pages of [from, to) on transparent huge pages: one fault each instead of 512,
// and they stay huge when glibc hands the memory out again. Only a 2 MB page none of whose small
// pages is mapped yet can become one, so this comes before any write.
void adviseWholeHugePages(std::uintptr_t from, std::uintptr_t to) {
  constexpr std::uintptr_t huge = kHugePageBytes;
  const std::uintptr_t begin = (from + huge - 1) & ~(huge - 1), end = to & ~(huge - 1);
  if (end > begin) adviseHugePages(reinterpret_cast<void*>(begin), end - begin);
}

// One write per small page of the blocks, on all threads (the kernel serves faults of one mapping
// on several cores at once).
void touchPages(const std::vector<char*>& blocks, std::size_t block_bytes) {
  const std::size_t pages = block_bytes / kPageBytes;
  cv::parallel_for_(cv::Range(0, static_cast<int>(blocks.size() * pages)), [&](const cv::Range& r) {
    for (int i = r.start; i < r.end; ++i) blocks[i / pages][(i % pages) * kPageBytes] = 0;
  });
  for (char* p : blocks) asm volatile("" : : "r"(p) : "memory");  // the writes are not dead
}
#endif

}  // namespace

void prefaultHeap(std::size_t bytes) {
#if defined(__GLIBC__) && !defined(__SANITIZE_ADDRESS__)
  if (bytes == 0) return;
  // Allocated here, so the memory belongs to this thread's arena; freed here, so it joins the
  // arena's free top.
  if (gettid() == getpid()) {
    // The main thread's arena is one heap grown with brk: one block of all the bytes from it (for
    // this one call mmap is off, as blocks above 32 MB would get their own mapping), so that the
    // page of its malloc header is the only one written before the advice. Blocks of 8 MB left
    // one 2 MB page of small pages at each block's header: 4 200 faults for 64 MB, not 600.
    mallopt(M_MMAP_MAX, 0);
    char* block = static_cast<char*>(std::malloc(bytes));
    mallopt(M_MMAP_MAX, kDefaultMmapMax);
    if (block) {
      adviseWholeHugePages(reinterpret_cast<std::uintptr_t>(block),
                           reinterpret_cast<std::uintptr_t>(block) + bytes);
      touchPages({block}, bytes / kPageBytes * kPageBytes);
      std::free(block);
      return;
    }
  }
  // Another thread's arena (heaps of at most 64 MB, where one block could not go, and glibc would
  // take it from the main arena instead): blocks of 8 MB, end to end at the top of its heaps, and
  // the span's whole 2 MB pages advised at once, or block by block where they are not end to end
  // (the span between them may hold other mappings).
  std::vector<char*> blocks;
  std::uintptr_t low = UINTPTR_MAX, high = 0;
  for (std::size_t done = 0; done < bytes; done += kBlockBytes) {
    char* p = static_cast<char*>(std::malloc(kBlockBytes));
    if (!p) break;  // nothing lost but the head start
    blocks.push_back(p);
    low = std::min(low, reinterpret_cast<std::uintptr_t>(p));
    high = std::max(high, reinterpret_cast<std::uintptr_t>(p) + kBlockBytes);
  }
  if (high - low <= blocks.size() * (kBlockBytes + kPageBytes))
    adviseWholeHugePages(low, high);
  else
    for (char* p : blocks)
      adviseWholeHugePages(reinterpret_cast<std::uintptr_t>(p),
                           reinterpret_cast<std::uintptr_t>(p) + kBlockBytes);
  touchPages(blocks, kBlockBytes);
  for (auto it = blocks.rbegin(); it != blocks.rend(); ++it) std::free(*it);
#else
  (void)bytes;
#endif
}

}  // namespace msstereo
