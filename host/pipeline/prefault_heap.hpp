#pragma once

#include <cstddef>

namespace msstereo {

/// Has the kernel map `bytes` of the calling thread's malloc arena now (the pages are touched on
/// all of OpenCV's threads), then frees them. After retainFreedMemory() glibc keeps freed memory
/// (no trimming below 1 GB), so a first frame that allocates up to that much on this thread reuses
/// these pages instead of faulting fresh ones in, stage by stage. glibc only, and nothing under
/// AddressSanitizer (its allocator ignores mallopt).
void prefaultHeap(std::size_t bytes);

}  // namespace msstereo
