#pragma once
// A test suite's rendered inputs, made once and shared by the processes ctest runs (one per test
// case, in parallel): the first process to need `name` renders it into a cache folder under a
// lock, the others wait for it, and each copies it into its own folder (which it may then change).
// The cache is keyed by the test binary's modification time, so a rebuilt renderer never serves
// stale frames; older caches of the same name are removed.

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>

namespace fringe::testing_support {

/// Copies the fixture `name` into `dest` (created), making it first with `make(folder)` when no
/// process of this build has. `make` returns false on failure (nothing is cached then).
inline bool CachedFixture(const std::string& name, const std::function<bool(const std::string&)>& make,
                          const std::filesystem::path& dest) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const auto stamp = fs::last_write_time("/proc/self/exe", ec);
  const long long key = ec ? 0 : static_cast<long long>(stamp.time_since_epoch().count());
  const fs::path root = fs::temp_directory_path() / ("fringe_test_cache_" + std::to_string(::getuid()));
  fs::create_directories(root, ec);
  const fs::path dir = root / (name + "_" + std::to_string(key));
  const int fd = ::open((root / (name + ".lock")).c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0) return false;
  ::flock(fd, LOCK_EX);  // released when the descriptor is closed (or the process dies)
  bool ok = fs::exists(dir / ".complete", ec);
  if (!ok) {
    for (const auto& e : fs::directory_iterator(root, ec))  // an older build's, or a half-made one
      if (e.is_directory() && e.path().filename().string().rfind(name + "_", 0) == 0) fs::remove_all(e.path(), ec);
    ok = make(dir.string());
    if (ok) ok = static_cast<bool>(std::ofstream(dir / ".complete"));
    else fs::remove_all(dir, ec);
  }
  ::close(fd);
  if (!ok) return false;
  fs::remove_all(dest, ec);
  fs::create_directories(dest.parent_path(), ec);
  fs::copy(dir, dest, fs::copy_options::recursive, ec);
  fs::remove(dest / ".complete", ec);
  return !ec;
}

}  // namespace fringe::testing_support
