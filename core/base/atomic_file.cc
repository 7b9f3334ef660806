#include "core/base/atomic_file.h"

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace fringe::base {
namespace fs = std::filesystem;

Status WriteFileAtomically(const std::string& path,
                           const std::function<Status(const std::string&)>& write) {
  const fs::path target(path);
  std::error_code ec;
  if (target.has_parent_path() && !fs::exists(target.parent_path(), ec)) {
    return Status::IoError(path + ": folder " + target.parent_path().string() + " does not exist");
  }
  // Keep the extension last: some writers (OpenCV imwrite, FileStorage) pick the format from it.
  const std::string temp = (target.parent_path() / ("." + target.stem().string() + ".tmp" +
                                                    std::to_string(::getpid()) +
                                                    target.extension().string()))
                               .string();
  Status status;
  try {
    status = write(temp);
  } catch (const std::exception& e) {
    status = Status::IoError(std::string("writing failed: ") + e.what());
  }
  if (status.ok() && !fs::exists(temp, ec)) status = Status::IoError("writer produced no file");
  if (!status.ok()) {
    fs::remove(temp, ec);
    return status.WithContext(path);
  }
  fs::rename(temp, target, ec);
  if (ec) {
    fs::remove(temp, ec);
    return Status::IoError(path + ": cannot rename temporary file: " + ec.message());
  }
  return Status::Ok();
}

Status WriteTextFileAtomically(const std::string& path, const std::string& contents) {
  return WriteFileAtomically(path, [&](const std::string& temp) {
    std::ofstream out(temp, std::ios::binary);
    if (!out) return Status::IoError(std::string("cannot open for writing: ") + std::strerror(errno));
    out << contents;
    out.close();
    if (!out) return Status::IoError("write failed (disk full?)");
    return Status::Ok();
  });
}

StatusOr<std::string> ReadTextFile(const std::string& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) return Status::BadInput(path + ": file does not exist");
  if (fs::is_directory(path, ec)) return Status::BadInput(path + ": is a folder, expected a file");
  std::ifstream in(path, std::ios::binary);
  if (!in) return Status::IoError(path + ": cannot open: " + std::strerror(errno));
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string LowerExtension(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  if (!ext.empty() && ext[0] == '.') ext.erase(0, 1);
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext;
}

}  // namespace fringe::base
