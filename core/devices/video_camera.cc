#include "core/devices/video_camera.h"

#include <fcntl.h>
#include <linux/videodev2.h>
#include <sys/ioctl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <opencv2/videoio.hpp>

#include "core/devices/pixel_formats.h"

namespace fringe::devices {
using base::Status;
namespace fs = std::filesystem;

namespace {

std::string FourccName(uint32_t f) {
  std::string s;
  for (int i = 0; i < 4; ++i) {
    const char c = static_cast<char>((f >> (8 * i)) & 0xFF);
    if (c > ' ') s += c;
  }
  return s;
}

uint32_t FourccFromName(const std::string& n) {
  char c[4] = {' ', ' ', ' ', ' '};
  for (size_t i = 0; i < 4 && i < n.size(); ++i) c[i] = n[i];
  return static_cast<uint32_t>(c[0]) | (static_cast<uint32_t>(c[1]) << 8) | (static_cast<uint32_t>(c[2]) << 16) |
         (static_cast<uint32_t>(c[3]) << 24);
}

// What the driver offers, asked directly (OpenCV has no format enumeration).
std::vector<std::string> EnumerateFormats(const std::string& path) {
  std::vector<std::string> out;
  const int fd = ::open(path.c_str(), O_RDWR | O_NONBLOCK);
  if (fd < 0) return out;
  v4l2_fmtdesc d{};
  d.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  for (d.index = 0; d.index < 64 && ::ioctl(fd, VIDIOC_ENUM_FMT, &d) == 0; ++d.index)
    out.push_back(FourccName(d.pixelformat));
  ::close(fd);
  return out;
}

// A control's range from the driver; false when the device does not have it.
bool QueryRange(const std::string& path, uint32_t id, double* min, double* max) {
  const int fd = ::open(path.c_str(), O_RDWR | O_NONBLOCK);
  if (fd < 0) return false;
  v4l2_queryctrl q{};
  q.id = id;
  const bool ok = ::ioctl(fd, VIDIOC_QUERYCTRL, &q) == 0 && !(q.flags & V4L2_CTRL_FLAG_DISABLED);
  ::close(fd);
  if (ok) {
    *min = q.minimum;
    *max = q.maximum;
  }
  return ok;
}

std::string SysfsName(const std::string& path) {
  std::ifstream in("/sys/class/video4linux/" + fs::path(path).filename().string() + "/name");
  std::string name;
  std::getline(in, name);
  return name.empty() ? path : name;
}

}  // namespace

std::vector<AttachedV4l2> ListV4l2Devices() {
  std::vector<AttachedV4l2> out;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator("/dev", ec)) {
    const std::string name = e.path().filename().string();
    if (name.rfind("video", 0) != 0 || !fs::is_character_file(e.path(), ec)) continue;
    AttachedV4l2 d;
    d.path = e.path().string();
    d.formats = EnumerateFormats(d.path);
    if (d.formats.empty()) continue;  // metadata nodes and output-only devices
    d.name = SysfsName(d.path);
    out.push_back(d);
  }
  std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.path < b.path; });
  return out;
}

VideoCamera::VideoCamera(std::unique_ptr<cv::VideoCapture> capture, std::string source, bool live)
    : capture_(std::move(capture)), source_(std::move(source)), live_(live), stale_frames_(live ? 1 : 0) {
  if (live_) formats_ = EnumerateFormats(source_);
  UpdateInfo();
}

VideoCamera::~VideoCamera() = default;

void VideoCamera::UpdateInfo() {
  info_.name = (live_ ? "v4l2:" : "recording ") + source_;
  info_.width = static_cast<int>(capture_->get(cv::CAP_PROP_FRAME_WIDTH));
  info_.height = static_cast<int>(capture_->get(cv::CAP_PROP_FRAME_HEIGHT));
  info_.bit_depth = 8;
}

base::StatusOr<std::unique_ptr<VideoCamera>> VideoCamera::OpenV4l2(const std::string& device) {
  struct stat st {};
  if (::stat(device.c_str(), &st) != 0) return Status::BadInput("v4l2:" + device + ": no such device");
  if (!S_ISCHR(st.st_mode)) return Status::BadInput("v4l2:" + device + ": not a video device (not a character device)");
  auto cap = std::make_unique<cv::VideoCapture>();
  try {
    cap->open(device, cv::CAP_V4L2);
  } catch (const cv::Exception& e) {
    return Status::IoError("v4l2:" + device + ": " + e.what());
  }
  if (!cap->isOpened())
    return Status::IoError("v4l2:" + device + ": cannot open (busy in another program, or not a capture device)");
  cap->set(cv::CAP_PROP_BUFFERSIZE, 1);
  return std::unique_ptr<VideoCamera>(new VideoCamera(std::move(cap), device, true));
}

base::StatusOr<std::unique_ptr<VideoCamera>> VideoCamera::OpenRecording(const std::string& path) {
  auto cap = std::make_unique<cv::VideoCapture>();
  const bool sequence = path.find('%') != std::string::npos;
  if (!sequence) {
    std::error_code ec;
    if (!fs::is_regular_file(path, ec)) return Status::BadInput(path + ": recording does not exist or is not a file");
  }
  try {
    cap->open(path, sequence ? cv::CAP_IMAGES : cv::CAP_ANY);
  } catch (const cv::Exception& e) {
    return Status::BadInput(path + ": cannot read recording: " + e.what());
  }
  if (!cap->isOpened()) return Status::BadInput(path + ": cannot read recording (no decoder for it, or no frames)");
  return std::unique_ptr<VideoCamera>(new VideoCamera(std::move(cap), path, false));
}

Status VideoCamera::Capture(cv::Mat* frame) {
  for (int i = 0; i < stale_frames_; ++i) {
    if (!capture_->grab()) return Status::IoError(info_.name + ": the camera stopped delivering frames (unplugged?)");
  }
  cv::Mat raw;
  if (!capture_->read(raw) || raw.empty())
    return Status::IoError(info_.name + (live_ ? ": the camera stopped delivering frames (unplugged?)" : ": no more frames"));
  *frame = ToGrey(raw);
  ++last_.frame_id;
  last_.received_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(
                          std::chrono::steady_clock::now().time_since_epoch()).count();
  info_.width = frame->cols;
  info_.height = frame->rows;
  info_.bit_depth = frame->depth() == CV_16U ? 16 : 8;
  return Status::Ok();
}

CameraControls VideoCamera::Controls() const {
  CameraControls c;
  c.triggers = {kTriggerFree};
  c.trigger = kTriggerFree;
  c.pixel_formats = formats_;
  const auto fourcc = static_cast<uint32_t>(capture_->get(cv::CAP_PROP_FOURCC));
  c.pixel_format = FourccName(fourcc);
  if (live_) {
    c.exposure_available = QueryRange(source_, V4L2_CID_EXPOSURE_ABSOLUTE, &c.exposure_min_us, &c.exposure_max_us);
    // V4L2 absolute exposure is in units of 100 µs.
    c.exposure_min_us *= 100;
    c.exposure_max_us *= 100;
    c.exposure_us = capture_->get(cv::CAP_PROP_EXPOSURE) * 100;
    c.gain_available = QueryRange(source_, V4L2_CID_GAIN, &c.gain_min, &c.gain_max);
    c.gain = capture_->get(cv::CAP_PROP_GAIN);
  }
  return c;
}

Status VideoCamera::Configure(const CameraSettings& s, std::vector<std::string>* notes) {
  const CameraControls offered = Controls();
  if (s.trigger) FRINGE_RETURN_IF_ERROR(CheckOffered(info_.name, "trigger", *s.trigger, offered.triggers));
  if (s.pixel_format) {
    FRINGE_RETURN_IF_ERROR(CheckOffered(info_.name, "pixel format", *s.pixel_format, offered.pixel_formats));
    const uint32_t want = FourccFromName(*s.pixel_format);
    capture_->set(cv::CAP_PROP_FOURCC, want);
    const auto got = static_cast<uint32_t>(capture_->get(cv::CAP_PROP_FOURCC));
    if (got != want)
      return Status::IoError(info_.name + ": the driver refused pixel format " + *s.pixel_format + " (kept " +
                             FourccName(got) + ")");
    UpdateInfo();
  }
  if (s.exposure_us) {
    if (!offered.exposure_available) return Status::Unsupported(info_.name + ": has no manual exposure control");
    double v = *s.exposure_us;
    ClampToRange("exposure_us", offered.exposure_min_us, offered.exposure_max_us, &v, notes);
    capture_->set(cv::CAP_PROP_AUTO_EXPOSURE, 1);  // V4L2_EXPOSURE_MANUAL
    capture_->set(cv::CAP_PROP_EXPOSURE, v / 100);
    NoteReadBack("exposure_us", v, capture_->get(cv::CAP_PROP_EXPOSURE) * 100, 0.01, notes);
  }
  if (s.gain) {
    if (!offered.gain_available) return Status::Unsupported(info_.name + ": has no gain control");
    double v = *s.gain;
    ClampToRange("gain", offered.gain_min, offered.gain_max, &v, notes);
    capture_->set(cv::CAP_PROP_GAIN, v);
    NoteReadBack("gain", v, capture_->get(cv::CAP_PROP_GAIN), 0.01, notes);
  }
  return Status::Ok();
}

}  // namespace fringe::devices
