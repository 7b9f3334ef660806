#include "core/base/atomic_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace fringe::base {
namespace fs = std::filesystem;

namespace {

// Copies `from` into the existing special file `to` (a device or FIFO), checking every write.
Status CopyIntoSpecialFile(const std::string& from, const std::string& to) {
  const int in = ::open(from.c_str(), O_RDONLY | O_CLOEXEC);
  if (in < 0) return Status::IoError(to + ": cannot reopen the temporary output: " + std::strerror(errno));
  const int out = ::open(to.c_str(), O_WRONLY | O_CLOEXEC | O_NONBLOCK);
  if (out < 0) {
    const int e = errno;
    ::close(in);
    return Status::IoError(to + ": cannot open for writing: " + std::strerror(e));
  }
  Status status;
  char buf[1 << 16];
  for (;;) {
    const ssize_t n = ::read(in, buf, sizeof buf);
    if (n == 0) break;
    if (n < 0) {
      status = Status::IoError(to + ": read error: " + std::strerror(errno));
      break;
    }
    for (ssize_t done = 0; done < n;) {
      const ssize_t w = ::write(out, buf + done, static_cast<size_t>(n - done));
      if (w < 0) {
        if (errno == EINTR) continue;
        status = Status::IoError(to + ": write failed: " + std::strerror(errno));
        break;
      }
      done += w;
    }
    if (!status.ok()) break;
  }
  ::close(in);
  if (::close(out) != 0 && status.ok()) status = Status::IoError(to + ": write failed: " + std::strerror(errno));
  return status;
}

}  // namespace

namespace {
constexpr char kTemporaryPrefix[] = ".fringe-tmp-";
}  // namespace

std::string TemporaryName(const std::string& extension) {
  static std::atomic<unsigned> counter{0};
  std::string name = kTemporaryPrefix + std::to_string(::getpid()) + "-" + std::to_string(counter++);
  const bool plain = extension.size() >= 2 && extension.size() <= 16 && extension[0] == '.' &&
                     std::all_of(extension.begin() + 1, extension.end(), [](unsigned char c) { return std::isalnum(c); });
  return plain ? name + extension : name;
}

bool IsTemporaryName(const std::string& name) {
  const size_t n = sizeof(kTemporaryPrefix) - 1;
  if (name.compare(0, n, kTemporaryPrefix) != 0) return false;
  // <pid>-<n>[.ext]
  size_t i = n, digits = 0;
  while (i < name.size() && std::isdigit(static_cast<unsigned char>(name[i]))) ++i, ++digits;
  if (digits == 0 || i >= name.size() || name[i] != '-') return false;
  ++i;
  digits = 0;
  while (i < name.size() && std::isdigit(static_cast<unsigned char>(name[i]))) ++i, ++digits;
  return digits > 0 && (i == name.size() || name[i] == '.');
}

// One file is a set of one.
Status WriteFileAtomically(const std::string& path,
                           const std::function<Status(const std::string&)>& write) {
  AtomicFileSet set;
  FRINGE_RETURN_IF_ERROR(set.Add(path, write));
  return set.Commit();
}

AtomicFileSet::~AtomicFileSet() {
  std::error_code ec;
  for (const auto& f : staged_) fs::remove(f.temp, ec);
}

Status AtomicFileSet::Add(const std::string& path, const std::function<Status(const std::string&)>& write) {
  const fs::path target(path);
  std::error_code ec;
  if (path.empty()) return Status::InvalidArgument("output path is empty");
  if (target.has_parent_path() && !fs::exists(target.parent_path(), ec))
    return Status::IoError(path + ": folder " + target.parent_path().string() + " does not exist");
  const auto type = fs::status(target, ec).type();
  if (type == fs::file_type::directory) return Status::IoError(path + ": is a folder, expected a file name");
  const bool special = type != fs::file_type::not_found && type != fs::file_type::regular &&
                       type != fs::file_type::none && type != fs::file_type::unknown;
  // Keep the extension last: some writers (OpenCV imwrite, FileStorage) pick the format from it.
  // A device node's folder (/dev) may not take files: its temporary file goes to the temp folder.
  const fs::path dir = special ? fs::temp_directory_path(ec) : target.parent_path();
  Staged f{(dir / TemporaryName(target.extension().string())).string(), path, special};
  Status status;
  try {
    status = write(f.temp);
  } catch (const std::exception& e) {
    status = Status::IoError(std::string("writing failed: ") + e.what());
  }
  if (status.ok() && !fs::exists(f.temp, ec)) status = Status::IoError("writer produced no file");
  if (!status.ok()) {
    fs::remove(f.temp, ec);
    return status.WithContext(path);
  }
  staged_.push_back(f);
  return Status::Ok();
}

Status AtomicFileSet::AddText(const std::string& path, const std::string& contents) {
  return Add(path, [&](const std::string& temp) {
    std::ofstream out(temp, std::ios::binary);
    if (!out) return Status::IoError(std::string("cannot open for writing: ") + std::strerror(errno));
    out << contents;
    out.close();
    if (!out) return Status::IoError("write failed (disk full?)");
    return Status::Ok();
  });
}

Status AtomicFileSet::Commit() {
  std::error_code ec;
  Status result;
  for (const auto& f : staged_) {
    if (!result.ok()) break;
    if (f.special) {
      result = CopyIntoSpecialFile(f.temp, f.target);
    } else {
      fs::rename(f.temp, f.target, ec);
      if (ec) result = Status::IoError(f.target + ": cannot replace the file: " + ec.message());
    }
  }
  for (const auto& f : staged_) fs::remove(f.temp, ec);
  staged_.clear();
  return result;
}

Status WriteTextFileAtomically(const std::string& path, const std::string& contents) {
  AtomicFileSet set;
  FRINGE_RETURN_IF_ERROR(set.AddText(path, contents));
  return set.Commit();
}

StatusOr<std::string> ReadTextFile(const std::string& path, size_t max_bytes) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) {
    if (errno == ENOENT || errno == ENOTDIR) return Status::BadInput(path + ": file does not exist");
    return Status::IoError(path + ": cannot read: " + std::strerror(errno));
  }
  if (S_ISDIR(st.st_mode)) return Status::BadInput(path + ": is a folder, expected a file");
  if (!S_ISREG(st.st_mode))
    return Status::BadInput(path + ": is not a regular file (a device, FIFO or socket); give a file");
  if (static_cast<size_t>(st.st_size) > max_bytes)
    return Status::BadInput(path + ": is " + std::to_string(st.st_size) + " bytes, more than the " +
                            std::to_string(max_bytes) + " this reader accepts");
  std::ifstream in(path, std::ios::binary);
  if (!in) return Status::IoError(path + ": cannot open: " + std::strerror(errno));
  std::string out;
  out.resize(static_cast<size_t>(st.st_size));
  in.read(out.data(), static_cast<std::streamsize>(out.size()));
  out.resize(static_cast<size_t>(in.gcount()));
  if (in.bad()) return Status::IoError(path + ": read error");
  return out;
}

std::string LowerExtension(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  if (!ext.empty() && ext[0] == '.') ext.erase(0, 1);
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext;
}

}  // namespace fringe::base
