// Keeps memory that a frame frees for the next frame (glibc). A frame allocates and frees tens of
// MB of temporary images (labels, masks, per-region tables). With glibc's default, dynamic
// thresholds, blocks above a few MB are unmapped or trimmed back to the kernel when freed, and
// every frame page-faults them in again: measured on the 2-core development VM, 1280x1024 x 100,
// the mean-shift stage took 190 ms single-threaded with the defaults and 130 ms with freed memory
// kept, and the whole frame about 9 % less. The price is that the process keeps up to one
// frame's temporaries resident between frames, memory the next frame uses again.
#include <malloc.h>

#include "msstereo/pipeline.hpp"

namespace msstereo {

void retainFreedMemory() {
#if defined(__GLIBC__)
  // Blocks up to 32 MB (glibc's upper bound for this threshold) come from the heap, not from
  // their own mapping, and the heap is not trimmed back below 1 GB of free space at its top.
  mallopt(M_MMAP_THRESHOLD, 32 * 1024 * 1024);
  mallopt(M_TRIM_THRESHOLD, 1024 * 1024 * 1024);
#endif
}

}  // namespace msstereo
