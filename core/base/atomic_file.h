#pragma once
// Atomic file output: write to a temporary file in the same folder, then rename over the target.
// A crash or an error never leaves a half-written file under the final name.

#include <functional>
#include <string>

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

/// Writes `contents` to `path` atomically.
Status WriteTextFileAtomically(const std::string& path, const std::string& contents);

/// Reads a whole regular file of at most `max_bytes`; a clear error names the file when it is
/// missing, a folder, a device/FIFO/socket (never opened: /dev/zero or a FIFO would never end),
/// too large or unreadable.
StatusOr<std::string> ReadTextFile(const std::string& path, size_t max_bytes = 64u << 20);

/// The extension of `path` in lower case without the dot ("ply"), or "" if none.
std::string LowerExtension(const std::string& path);

}  // namespace fringe::base
