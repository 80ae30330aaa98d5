// The first frame's temporaries without their page faults (issue 13: a first frame at most 1.3x a
// steady one). A frame allocates and frees many images and tables; the first frame takes every
// page of them fresh from the kernel (about 7 us per 4 KB page on the development VM, which gives
// no transparent huge pages), later frames reuse the pages glibc kept (retainFreedMemory).
// Measured at 1280x1024 x 100 (report.json first_frame_page_faults): the first frame faulted
// 27 000 pages in, a steady frame 1 000-8 000, most of the difference in superpixel_matching,
// fuse_planes, mean_shift, fill_holes, enhance, edges and subpixel; the blocks those stages
// allocate on worker threads come from other arenas but were not where the faults were.
#include "pipeline/prefault_heap.hpp"

#include <opencv2/core/utility.hpp>

#include <cstdlib>
#include <vector>

namespace msstereo {
namespace {

// Below retainFreedMemory's 32 MB mmap threshold, so the blocks come from the arena and stay
// there once freed (a block from its own mapping would be unmapped by free()).
constexpr std::size_t kBlockBytes = 8u << 20;
constexpr std::size_t kPageBytes = 4096;

}  // namespace

void prefaultHeap(std::size_t bytes) {
#if defined(__GLIBC__) && !defined(__SANITIZE_ADDRESS__)
  // Allocated here, so the blocks belong to this thread's arena; touched in parallel (the kernel
  // serves faults of one mapping on several cores at once); freed here, in reverse, so they join
  // the arena's free top.
  std::vector<char*> blocks;
  for (std::size_t done = 0; done < bytes; done += kBlockBytes) {
    char* p = static_cast<char*>(std::malloc(kBlockBytes));
    if (!p) break;  // nothing lost but the head start
    blocks.push_back(p);
  }
  constexpr std::size_t pages_per_block = kBlockBytes / kPageBytes;
  cv::parallel_for_(cv::Range(0, static_cast<int>(blocks.size() * pages_per_block)),
                    [&](const cv::Range& r) {
                      for (int i = r.start; i < r.end; ++i)
                        blocks[i / pages_per_block][(i % pages_per_block) * kPageBytes] = 0;
                    });
  for (char* p : blocks) asm volatile("" : : "r"(p) : "memory");  // the writes are not dead
  for (auto it = blocks.rbegin(); it != blocks.rend(); ++it) std::free(*it);
#else
  (void)bytes;
#endif
}

}  // namespace msstereo
