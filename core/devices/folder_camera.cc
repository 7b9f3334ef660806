#include "core/devices/folder_camera.h"

#include <array>
#include <cstdint>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>

#include "core/base/atomic_file.h"
#include "core/base/image_probe.h"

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

base::StatusOr<base::ImageProbe> ProbeCapture(const std::string& path, const std::string& bytes,
                                              const CaptureLimits& limits) {
  auto probe = base::ProbeImage(path, bytes);
  if (!probe.ok()) return probe.status().code() == base::StatusCode::kUnsupported
                              ? Status::BadInput(probe.status().message())
                              : probe.status();
  if (limits.width > 0 && (probe->width != limits.width || probe->height != limits.height))
    return Status::BadInput(path + ": image is " + std::to_string(probe->width) + "x" + std::to_string(probe->height) +
                            ", but " + limits.what + " is " + std::to_string(limits.width) + "x" +
                            std::to_string(limits.height));
  if (probe->DecodedBytes() > limits.max_bytes)
    return Status::BadInput(path + ": its header claims " + std::to_string(probe->width) + "x" +
                            std::to_string(probe->height) + " pixels of " + std::to_string(probe->channels) + "x" +
                            std::to_string(8 * probe->bytes_per_sample) + " bits (" +
                            std::to_string(probe->DecodedBytes() >> 20) + " MiB decoded), more than the " +
                            std::to_string(limits.max_bytes >> 20) + " MiB a capture may take; not decoded");
  return probe;
}

namespace {

base::StatusOr<cv::Mat> DecodeCapture(const std::string& path, const std::string& bytes, const base::ImageProbe& probe) {
  cv::Mat m;
  try {
    const cv::Mat buffer(1, static_cast<int>(bytes.size()), CV_8U, const_cast<char*>(bytes.data()));
    // The sensor's pixel grid as stored: an EXIF orientation is not applied (a calibration is for
    // the grid, and the header's size is the one checked).
    m = cv::imdecode(buffer, cv::IMREAD_ANYDEPTH | cv::IMREAD_ANYCOLOR | cv::IMREAD_IGNORE_ORIENTATION);
  } catch (const cv::Exception& e) {
    return Status::BadInput(path + ": cannot read image: " + e.what());
  }
  if (m.empty()) return Status::BadInput(path + ": cannot read image (not an image, or damaged)");
  if (m.cols != probe.width || m.rows != probe.height)
    return Status::BadInput(path + ": decoded as " + std::to_string(m.cols) + "x" + std::to_string(m.rows) +
                            " but its header says " + std::to_string(probe.width) + "x" + std::to_string(probe.height));
  if (m.depth() != CV_8U && m.depth() != CV_16U)
    return Status::BadInput(path + ": unsupported pixel type (need 8 or 16-bit)");
  if (m.channels() == 4) cv::extractChannel(m, m, 0);
  return m;
}

}  // namespace

base::StatusOr<cv::Mat> ReadCapture(const std::string& path, const CaptureLimits& limits) {
  // Regular files only, of bounded size (never a FIFO or a device).
  auto bytes = base::ReadTextFile(path, size_t{1} << 30);
  if (!bytes.ok()) return bytes.status();
  // The header first: a file that is not whole, or claims another size or more memory than a
  // capture may take, is refused before any decoder allocates for it.
  auto probe = ProbeCapture(path, *bytes, limits);
  if (!probe.ok()) return probe.status();
  return DecodeCapture(path, *bytes, *probe);
}

Status LoadCaptures(const CaptureFolder& folder, std::vector<cv::Mat>* frames, const CaptureLimits& limits) {
  frames->clear();
  CaptureLimits each = limits;
  for (size_t i = 0; i < folder.files.size(); ++i) {
    auto bytes = base::ReadTextFile(folder.files[i], size_t{1} << 30);
    if (!bytes.ok()) return bytes.status();
    auto probe = ProbeCapture(folder.files[i], *bytes, each);
    if (!probe.ok()) return probe.status();
    if (i == 0) {
      // Every frame must be the first one's size: the others are compared by their headers. The
      // whole set is budgeted from the first (a sequence may name one file many times).
      each.width = probe->width;
      each.height = probe->height;
      each.what = folder.files[0];
      const uint64_t need = probe->DecodedBytes() * folder.files.size();
      if (need > limits.max_total_bytes)
        return Status::BadInput(folder.dir + "/sequence.json: its " + std::to_string(folder.files.size()) + " frames of " +
                                std::to_string(probe->width) + "x" + std::to_string(probe->height) + " would take " +
                                std::to_string(need >> 20) + " MiB decoded, more than the " +
                                std::to_string(limits.max_total_bytes >> 20) + " MiB a capture set may take");
    }
    auto img = DecodeCapture(folder.files[i], *bytes, *probe);
    if (!img.ok()) return img.status();
    if (!frames->empty() && img->depth() != frames->front().depth())
      return Status::BadInput(folder.files[i] + ": bit depth differs from " + folder.files[0]);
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
