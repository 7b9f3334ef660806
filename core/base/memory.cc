#include "core/base/memory.h"

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace fringe::base {

void TuneAllocatorForLargeImages() {
#if defined(__GLIBC__)
  // 32 MB is glibc's largest accepted mmap threshold (64-bit): a 1280x1024 float map is 5 MB, a
  // cloud's positions 16 MB, a scan mesh's faces 31 MB.
  mallopt(M_MMAP_THRESHOLD, 32 * 1024 * 1024);
  mallopt(M_TRIM_THRESHOLD, 1024 * 1024 * 1024);  // freed heap memory is kept for reuse
#endif
}

}  // namespace fringe::base
