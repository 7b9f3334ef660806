#pragma once
// Process-wide allocator tuning for programs that process large images repeatedly.

namespace fringe::base {

/// Keeps freed large blocks (frames, maps, clouds: 1–40 MB each) inside the process instead of
/// returning them to the kernel after every scan. Without this glibc serves each such block with
/// a fresh mmap, and first-touch page faults of ~100 MB per scan cost more than the scan itself
/// on a virtual machine. Peak memory is unchanged. Call once at start-up (the CLI and the GUI do);
/// a no-op on non-glibc platforms.
void TuneAllocatorForLargeImages();

}  // namespace fringe::base
