// retainFreedMemory: the blocks a frame frees are reused by the next frame without page faults.
// A "frame" here allocates, touches and frees four 24 MB blocks; its minor page faults are counted
// (getrusage) in the third of three frames. With glibc's default, dynamic policy the heap's free
// top (96 MB) is above the trim threshold (twice the largest block freed from a mapping), so it is
// given back to the kernel after every frame and faulted in again: about 24 000 faults a frame.
#include <gtest/gtest.h>

#include <malloc.h>
#include <sys/resource.h>

#include <cstdlib>
#include <cstring>
#include <vector>

#include "msstereo/pipeline.hpp"

namespace {

long minorFaults() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_minflt;
}

// Faults of the third of three frames of `blocks` blocks of `bytes`.
long faultsOfThirdFrame(int blocks, std::size_t bytes) {
  long faults = 0;
  for (int frame = 0; frame < 3; ++frame) {
    const long before = minorFaults();
    std::vector<char*> p(blocks);
    for (char*& b : p) {
      b = static_cast<char*>(std::malloc(bytes));
      if (!b) return -1;
      std::memset(b, frame + 1, bytes);
    }
    long sum = 0;
    for (char* b : p) sum += b[bytes / 2];
    EXPECT_EQ(sum, static_cast<long>(blocks) * (frame + 1));
    for (char* b : p) std::free(b);
    faults = minorFaults() - before;
  }
  return faults;
}

}  // namespace

// Only with glibc's own malloc: under AddressSanitizer its allocator serves every block and
// mallopt has nothing to act on.
#if defined(__GLIBC__) && !defined(__SANITIZE_ADDRESS__)
TEST(PipelineRetainMemory, FreedFrameMemoryIsReusedWithoutPageFaults) {
  const int blocks = 4;
  const std::size_t bytes = 24u << 20;
  const long pages = static_cast<long>(blocks * bytes / 4096);
  // A policy that gives freed memory back first (fixed 128 KB thresholds, what glibc starts
  // with; set here because an earlier test in this process may have called retainFreedMemory):
  // the frame's memory is faulted in again, otherwise the check below could not fail.
  mallopt(M_MMAP_THRESHOLD, 128 * 1024);
  mallopt(M_TRIM_THRESHOLD, 128 * 1024);
  ASSERT_GT(faultsOfThirdFrame(blocks, bytes), pages / 2) << "the memory was kept without the call";
  msstereo::retainFreedMemory();
  EXPECT_LT(faultsOfThirdFrame(blocks, bytes), pages / 20) << "faults of a frame of 4 x 24 MB";
}
#endif
