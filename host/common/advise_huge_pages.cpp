#include <sys/mman.h>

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

}  // namespace msstereo
