#include "core/devices/folder_camera.h"

#include <array>
#include <cstdint>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>

#include "core/base/atomic_file.h"

namespace fringe::devices {
namespace fs = std::filesystem;
using base::Status;

base::StatusOr<CaptureFolder> OpenCaptureFolder(const std::string& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return Status::BadInput(dir + ": not a folder");
  const std::string seq_path = (fs::path(dir) / "sequence.json").string();
  auto seq = patterns::PatternSequence::Load(seq_path);
  if (!seq.ok()) return seq.status();
  CaptureFolder f;
  f.dir = dir;
  f.sequence = *seq;
  for (size_t g = 0; g < f.sequence.groups.size(); ++g) {
    const auto& group = f.sequence.groups[g];
    if (group.files.empty())
      return Status::BadInput(seq_path + ": groups[" + std::to_string(g) + "].files: missing (the " +
                              std::to_string(group.FrameCount()) + " capture files of this set)");
    for (const auto& file : group.files) {
      const fs::path p = fs::path(file).is_absolute() ? fs::path(file) : fs::path(dir) / file;
      if (!fs::exists(p, ec))
        return Status::BadInput(p.string() + ": missing frame (listed in " + seq_path + ")");
      f.files.push_back(p.string());
    }
  }
  return f;
}

namespace {

uint32_t Crc32(const unsigned char* data, size_t n, uint32_t crc = 0xffffffffu) {
  static const auto table = [] {
    std::array<uint32_t, 256> t{};
    for (uint32_t i = 0; i < 256; ++i) {
      uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xedb88320u ^ (c >> 1) : c >> 1;
      t[i] = c;
    }
    return t;
  }();
  for (size_t i = 0; i < n; ++i) crc = table[(crc ^ data[i]) & 0xff] ^ (crc >> 8);
  return crc;
}

uint32_t BigEndian32(const unsigned char* p) {
  return (uint32_t{p[0]} << 24) | (uint32_t{p[1]} << 16) | (uint32_t{p[2]} << 8) | uint32_t{p[3]};
}

// A PNG's structure, checked before libpng sees it: chunks within the file with correct CRCs,
// a sane IHDR, IEND last. Truncated or damaged captures (a killed writer, a bad disk) get our
// message instead of libpng's own "libpng error: …" on stderr and a vague failure.
Status CheckPng(const std::string& path, const std::string& bytes) {
  const auto* b = reinterpret_cast<const unsigned char*>(bytes.data());
  const size_t n = bytes.size();
  size_t at = 8;
  bool ihdr = false;
  while (at + 12 <= n) {
    const uint32_t length = BigEndian32(b + at);
    if (length > n - at - 12)
      return Status::BadInput(path + ": truncated PNG (a chunk at byte " + std::to_string(at) + " runs past the end)");
    const unsigned char* type = b + at + 4;
    const uint32_t crc = BigEndian32(b + at + 8 + length);
    if ((Crc32(type, 4 + length) ^ 0xffffffffu) != crc)
      return Status::BadInput(path + ": damaged PNG (checksum error in the " + std::string(type, type + 4) +
                              " chunk at byte " + std::to_string(at) + ")");
    const std::string name(type, type + 4);
    if (!ihdr) {
      if (name != "IHDR" || length != 13) return Status::BadInput(path + ": malformed PNG (no IHDR chunk first)");
      const uint32_t w = BigEndian32(type + 4), h = BigEndian32(type + 8);
      if (w == 0 || h == 0 || w > 16384 || h > 16384)
        return Status::BadInput(path + ": PNG of " + std::to_string(w) + "x" + std::to_string(h) +
                                " pixels (captures are 1..16384 pixels a side)");
      ihdr = true;
    }
    if (name == "IEND") return Status::Ok();
    at += 12 + length;
  }
  return Status::BadInput(path + ": truncated PNG (it ends before its IEND chunk)");
}

}  // namespace

base::StatusOr<cv::Mat> ReadCapture(const std::string& path) {
  // Regular files only, of bounded size (never a FIFO or a device).
  auto bytes = base::ReadTextFile(path, size_t{1} << 30);
  if (!bytes.ok()) return bytes.status();
  static const char kPngMagic[] = "\x89PNG\r\n\x1a\n";
  if (bytes->compare(0, 8, kPngMagic, 8) == 0) FRINGE_RETURN_IF_ERROR(CheckPng(path, *bytes));
  cv::Mat m;
  try {
    const cv::Mat buffer(1, static_cast<int>(bytes->size()), CV_8U, bytes->data());
    m = cv::imdecode(buffer, cv::IMREAD_ANYDEPTH | cv::IMREAD_ANYCOLOR);
  } catch (const cv::Exception& e) {
    return Status::BadInput(path + ": cannot read image: " + e.what());
  }
  if (m.empty()) return Status::BadInput(path + ": cannot read image (not an image, or damaged)");
  if (m.depth() != CV_8U && m.depth() != CV_16U)
    return Status::BadInput(path + ": unsupported pixel type (need 8 or 16-bit)");
  if (m.channels() == 4) cv::extractChannel(m, m, 0);
  return m;
}

Status LoadCaptures(const CaptureFolder& folder, std::vector<cv::Mat>* frames) {
  frames->clear();
  for (size_t i = 0; i < folder.files.size(); ++i) {
    auto img = ReadCapture(folder.files[i]);
    if (!img.ok()) return img.status();
    if (!frames->empty()) {
      const cv::Mat& first = frames->front();
      if (img->size() != first.size())
        return Status::BadInput(folder.files[i] + ": image is " + std::to_string(img->cols) + "x" +
                                std::to_string(img->rows) + ", but " + folder.files[0] + " is " +
                                std::to_string(first.cols) + "x" + std::to_string(first.rows));
      if (img->depth() != first.depth())
        return Status::BadInput(folder.files[i] + ": bit depth differs from " + folder.files[0]);
    }
    frames->push_back(std::move(img).value());
  }
  return Status::Ok();
}

FolderCamera::FolderCamera(CaptureFolder folder) : folder_(std::move(folder)) {
  info_.name = "folder " + folder_.dir;
  if (!folder_.files.empty()) {
    auto first = ReadCapture(folder_.files.front());
    if (first.ok()) {
      info_.width = first->cols;
      info_.height = first->rows;
      info_.bit_depth = first->depth() == CV_16U ? 16 : 8;
    }
  }
}

Status FolderCamera::Capture(cv::Mat* frame) {
  if (loop_ && next_ >= folder_.files.size()) next_ = 0;
  if (next_ >= folder_.files.size())
    return Status::BadInput(folder_.dir + ": no more frames (the folder has " +
                            std::to_string(folder_.files.size()) + ")");
  auto img = ReadCapture(folder_.files[next_++]);
  if (!img.ok()) return img.status();
  *frame = std::move(img).value();
  return Status::Ok();
}

}  // namespace fringe::devices
