// main() of msstereo_core_tests, the core tests that tools/cross_test.sh runs under qemu-user.
// OpenCV's thread pool (TBB in Debian's build) spun for minutes under user-mode emulation, where a
// sequential run finishes at once; so this binary runs OpenCV sequentially (setNumThreads(0)).
// The results do not depend on the thread count, which the x86-64 suite checks
// (CliTest.ResultIndependentOfRepeatAndThreads).
#include <gtest/gtest.h>

#include <opencv2/core/utility.hpp>

int main(int argc, char** argv) {
  cv::setNumThreads(0);
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
