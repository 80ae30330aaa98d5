// prefaultHeap: memory allocated after it, up to its size, is already mapped (no page faults),
// memory beyond it is not. Counted with getrusage's minor faults, which a busy machine does not
// change.
#include <gtest/gtest.h>

#include <sys/resource.h>

#include <cstdlib>
#include <vector>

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

}  // namespace

// Only with glibc's own malloc: under AddressSanitizer its allocator serves every block.
#if defined(__GLIBC__) && !defined(__SANITIZE_ADDRESS__)
TEST(PipelinePrefaultHeap, LaterAllocationsReuseThePrefaultedPages) {
  msstereo::retainFreedMemory();
  msstereo::prefaultHeap(64 * kMB);
  std::vector<char*> held;
  // 48 MB inside the 64 MB made ready: (almost) no faults.
  const long inside = allocateAndTouch(held, 6, 8 * kMB);
  // 48 MB more: 16 MB still inside, 32 MB fresh, so at least the pages of those 32 MB fault. The
  // check that the count sees faults at all, so the one above can fail.
  const long beyond = allocateAndTouch(held, 6, 8 * kMB);
  for (char* p : held) std::free(p);
  const long pages48 = static_cast<long>(48 * kMB / kPage), pages32 = pages48 * 2 / 3;
  EXPECT_LT(inside, pages48 / 20) << "faults of 48 MB allocated after prefaultHeap(64 MB)";
  EXPECT_GT(beyond, pages32 * 9 / 10) << "faults of 48 MB of which 32 MB beyond it";
}
#endif
