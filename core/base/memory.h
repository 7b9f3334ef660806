#pragma once
// Process-wide allocator tuning for programs that process large images repeatedly, and the
// memory budget readers check claims from files against before they allocate.

#include <cstdint>

namespace fringe::base {

/// The memory one input may claim: half of what this process can have (the smaller of the
/// machine's physical memory and its address-space limit, `ulimit -v`). Readers refuse a file
/// whose header claims more, before allocating for it.
uint64_t MemoryBudgetBytes();

/// Keeps freed large blocks (frames, maps, clouds: 1–40 MB each) inside the process instead of
/// returning them to the kernel after every scan. Without this glibc serves each such block with
/// a fresh mmap, and first-touch page faults of ~100 MB per scan cost more than the scan itself
/// on a virtual machine. Peak memory is unchanged. Call once at start-up (the CLI and the GUI do);
/// a no-op on non-glibc platforms.
void TuneAllocatorForLargeImages();

}  // namespace fringe::base
