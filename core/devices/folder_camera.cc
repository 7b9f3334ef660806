#include "core/devices/folder_camera.h"

#include <filesystem>
#include <opencv2/imgcodecs.hpp>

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

base::StatusOr<cv::Mat> ReadCapture(const std::string& path) {
  cv::Mat m;
  try {
    m = cv::imread(path, cv::IMREAD_ANYDEPTH | cv::IMREAD_ANYCOLOR);
  } catch (const cv::Exception& e) {
    return Status::BadInput(path + ": cannot read image: " + e.what());
  }
  if (m.empty()) return Status::BadInput(path + ": cannot read image (missing, unreadable or not an image)");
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
