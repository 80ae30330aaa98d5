// prefaultHeap: memory allocated after it, up to its size, is already mapped (no page faults),
// memory beyond it is not; both it and the descriptor images use huge pages where the kernel
// offers them. Counted with getrusage's minor faults, which a busy machine does not
// change.
#include <gtest/gtest.h>

#include <malloc.h>
#include <sys/resource.h>

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "msstereo/matching.hpp"
#include "msstereo/pipeline.hpp"
#include "pipeline/prefault_heap.hpp"

namespace {

long minorFaults() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_minflt;
}

constexpr std::size_t kMB = 1u << 20;
constexpr long kPage = 4096;

// Allocates `count` blocks of `bytes`, writes one byte per page; returns the faults this took.
long allocateAndTouch(std::vector<char*>& held, int count, std::size_t bytes) {
  const long before = minorFaults();
  for (int i = 0; i < count; ++i) {
    char* p = static_cast<char*>(std::malloc(bytes));
    if (!p) return -1;
    for (std::size_t k = 0; k < bytes; k += kPage) p[k] = 1;
    held.push_back(p);
  }
  return minorFaults() - before;
}

// The kernel's transparent huge page mode ("always", "madvise" or "never"), empty if unknown.
std::string hugePageMode() {
  std::ifstream in("/sys/kernel/mm/transparent_hugepage/enabled");
  std::stringstream text;
  text << in.rdbuf();
  const std::string s = text.str();
  const std::size_t open = s.find('['), close = s.find(']');
  return open == std::string::npos || close < open ? "" : s.substr(open + 1, close - open - 1);
}

// Takes (without touching) what the arena holds free, so that the memory a test allocates next is
// fresh, whatever tests ran before in this process. Freed by the caller.
std::vector<void*> takeFreeArenaMemory() {
  std::vector<void*> filler;
  const std::size_t free_bytes = mallinfo2().fordblks;
  for (std::size_t got = 0; got < free_bytes; got += kMB) filler.push_back(std::malloc(kMB));
  return filler;
}

}  // namespace

// Only with glibc's own malloc: under AddressSanitizer its allocator serves every block.
#if defined(__GLIBC__) && !defined(__SANITIZE_ADDRESS__)
TEST(PipelinePrefaultHeap, LaterAllocationsReuseThePrefaultedPages) {
  msstereo::retainFreedMemory();
  const std::vector<void*> filler = takeFreeArenaMemory();
  msstereo::prefaultHeap(64 * kMB);
  std::vector<char*> held;
  // 48 MB inside the 64 MB made ready: (almost) no faults.
  const long inside = allocateAndTouch(held, 6, 8 * kMB);
  // 48 MB more: 16 MB still inside, 32 MB fresh, so at least the pages of those 32 MB fault. The
  // check that the count sees faults at all, so the one above can fail.
  const long beyond = allocateAndTouch(held, 6, 8 * kMB);
  for (char* p : held) std::free(p);
  for (void* p : filler) std::free(p);
  const long pages48 = static_cast<long>(48 * kMB / kPage), pages32 = pages48 * 2 / 3;
  EXPECT_LT(inside, pages48 / 20) << "faults of 48 MB allocated after prefaultHeap(64 MB)";
  EXPECT_GT(beyond, pages32 * 9 / 10) << "faults of 48 MB of which 32 MB beyond it";
}

// Where the kernel offers transparent huge pages (this project's machines: "madvise"), the heap is
// made ready in 2 MB pages: 64 MB of 4 KB pages would be 16 384 faults, 2 MB pages take 32 (plus
// the small pages at the span's unaligned ends).
TEST(PipelinePrefaultHeap, UsesHugePagesWhereTheKernelOffersThem) {
  const std::string mode = hugePageMode();
  if (mode != "always" && mode != "madvise")
    GTEST_SKIP() << "transparent huge pages are '" << mode << "' here";
  msstereo::retainFreedMemory();
  const std::vector<void*> filler = takeFreeArenaMemory();
  const long before = minorFaults();
  msstereo::prefaultHeap(64 * kMB);
  const long faults = minorFaults() - before;
  for (void* p : filler) std::free(p);
  EXPECT_LT(faults, 2048) << "faults of prefaultHeap(64 MB), mode '" << mode << "'";
}

// The descriptor images (10 MB each at 1280x1024, 4-6 per frame) on huge pages too: mapped in
// 4 KB pages they were 135 ms of Pipeline::prepare on the development VM. (Not under
// AddressSanitizer either, whose allocator keeps these blocks so that it can check them.)
TEST(PipelinePrefaultHeap, DescriptorImagesUseHugePagesWhereTheKernelOffersThem) {
  const std::string mode = hugePageMode();
  if (mode != "always" && mode != "madvise")
    GTEST_SKIP() << "transparent huge pages are '" << mode << "' here";
  msstereo::DescriptorImage d;
  const long before = minorFaults();
  d.bits.resize(1280 * 1024);  // zeroed: every page written
  const long faults = minorFaults() - before;
  EXPECT_EQ(d.bits[1280 * 1024 - 1], 0u);
  // 2 560 in 4 KB pages, 5 in 2 MB pages.
  EXPECT_LT(faults, 256) << "faults of a 1280x1024 descriptor image, mode '" << mode << "'";
}
#endif
