#pragma once
// Atomic file output: write to a temporary file in the same folder, then rename over the target.
// A crash or an error never leaves a half-written file under the final name.

#include <functional>
#include <string>
#include <vector>

#include "core/base/status.h"

namespace fringe::base {

/// Calls write(temp_path) and renames temp_path to `path` if it returns Ok; removes the temporary
/// file otherwise. `write` must create the file at the path it is given. A `path` that is a
/// folder is refused; one that is a device or FIFO (/dev/null, /dev/full) is written in place,
/// never renamed over, and its write errors (ENOSPC) are reported.
Status WriteFileAtomically(const std::string& path,
                           const std::function<Status(const std::string& temp_path)>& write);

/// A name for a temporary file of this process: ".fringe-tmp-<pid>-<n>" plus `extension`
/// (kept when it is a short one: some writers pick the format from it). Never longer than 64
/// bytes, whatever the final name's length; unique within the process.
std::string TemporaryName(const std::string& extension);
/// Whether `name` (a file name, no folder) is one TemporaryName makes. Clean-up code removes
/// only such names: a user's "movie.mkv.part" or ".bashrc.tmp" is never taken for ours.
bool IsTemporaryName(const std::string& name);

/// Several outputs of one command written as a set (a textured OBJ with its MTL and PNG, a merged
/// cloud with its poses): each is written to a temporary file beside its target, and only when
/// all are written does Commit rename them, in the order they were added — add the file a reader
/// opens first (the OBJ that names the MTL, which names the PNG) last. A failure before Commit (a
/// full disk) leaves every target as it was; the temporaries go with the set.
class AtomicFileSet {
 public:
  AtomicFileSet() = default;
  AtomicFileSet(const AtomicFileSet&) = delete;
  AtomicFileSet& operator=(const AtomicFileSet&) = delete;
  ~AtomicFileSet();
  /// Writes `path`'s new contents: `write` must create the file at the path it is given.
  Status Add(const std::string& path, const std::function<Status(const std::string& temp_path)>& write);
  Status AddText(const std::string& path, const std::string& contents);
  /// Renames every staged file onto its target, in order.
  Status Commit();

 private:
  struct Staged {
    std::string temp, target;
    bool special = false;  ///< a device node or FIFO: copied into, never renamed over
  };
  std::vector<Staged> staged_;
};

/// Writes `contents` to `path` atomically.
Status WriteTextFileAtomically(const std::string& path, const std::string& contents);

/// Reads a whole regular file of at most `max_bytes`; a clear error names the file when it is
/// missing, a folder, a device/FIFO/socket (never opened: /dev/zero or a FIFO would never end),
/// too large or unreadable.
StatusOr<std::string> ReadTextFile(const std::string& path, size_t max_bytes = 64u << 20);

/// The extension of `path` in lower case without the dot ("ply"), or "" if none.
std::string LowerExtension(const std::string& path);

}  // namespace fringe::base
