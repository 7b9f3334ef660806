#pragma once
// Atomic file output: write to a temporary file in the same folder, then rename over the target.
// A crash or an error never leaves a half-written file under the final name.

#include <functional>
#include <string>

#include "core/base/status.h"

namespace fringe::base {

/// Calls write(temp_path) and renames temp_path to `path` if it returns Ok; removes the temporary
/// file otherwise. `write` must create the file at the path it is given.
Status WriteFileAtomically(const std::string& path,
                           const std::function<Status(const std::string& temp_path)>& write);

/// Writes `contents` to `path` atomically.
Status WriteTextFileAtomically(const std::string& path, const std::string& contents);

/// Reads a whole file; a clear error names the file when it is missing or unreadable.
StatusOr<std::string> ReadTextFile(const std::string& path);

/// The extension of `path` in lower case without the dot ("ply"), or "" if none.
std::string LowerExtension(const std::string& path);

}  // namespace fringe::base
