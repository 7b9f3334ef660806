#include "core/base/memory.h"

#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace fringe::base {

uint64_t MemoryBudgetBytes() {
  uint64_t limit = uint64_t{64} << 30;
  const long pages = ::sysconf(_SC_PHYS_PAGES), page = ::sysconf(_SC_PAGESIZE);
  if (pages > 0 && page > 0) limit = std::min<uint64_t>(limit, static_cast<uint64_t>(pages) * static_cast<uint64_t>(page));
  rlimit as{};
  if (::getrlimit(RLIMIT_AS, &as) == 0 && as.rlim_cur != RLIM_INFINITY) limit = std::min<uint64_t>(limit, as.rlim_cur);
  return limit / 2;
}

void TuneAllocatorForLargeImages() {
#if defined(__GLIBC__)
  // 32 MB is glibc's largest accepted mmap threshold (64-bit): a 1280x1024 float map is 5 MB, a
  // cloud's positions 16 MB, a scan mesh's faces 31 MB.
  mallopt(M_MMAP_THRESHOLD, 32 * 1024 * 1024);
  mallopt(M_TRIM_THRESHOLD, 1024 * 1024 * 1024);  // freed heap memory is kept for reuse
#endif
}

}  // namespace fringe::base
