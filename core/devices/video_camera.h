#pragma once
// UVC webcams through V4L2 (OpenCV videoio), and recordings through the same code path: a video
// file or an image sequence ("dir/frame_%03d.png") read by OpenCV, so frame handling — format
// conversion, dropping frames queued before a capture, control read-back — is tested without a
// kernel driver. Try a real node on a desktop with `modprobe vivid` or v4l2loopback
// (docs/devices.md).

#include <memory>
#include <string>
#include <vector>

#include "core/devices/device.h"

namespace cv {
class VideoCapture;
}

namespace fringe::devices {

struct AttachedV4l2 {
  std::string path;  ///< "/dev/video0"
  std::string name;  ///< the driver's card name (from sysfs), or the path
  std::vector<std::string> formats;  ///< FourCCs the device offers ("MJPG", "YUYV")
};

/// The V4L2 capture nodes on this machine (none without V4L2 support in the kernel).
std::vector<AttachedV4l2> ListV4l2Devices();

class VideoCamera : public Camera {
 public:
  /// Opens a V4L2 node. Fails naming it: not a device, busy, not a capture device.
  static base::StatusOr<std::unique_ptr<VideoCamera>> OpenV4l2(const std::string& device);
  /// Opens a recording (video file, or a printf-style image sequence) as a camera.
  static base::StatusOr<std::unique_ptr<VideoCamera>> OpenRecording(const std::string& path);
  ~VideoCamera() override;

  CameraInfo Info() const override { return info_; }
  base::Status Capture(cv::Mat* frame) override;
  CameraControls Controls() const override;
  base::Status Configure(const CameraSettings& settings, std::vector<std::string>* notes) override;
  FrameInfo LastFrameInfo() const override { return last_; }

  /// Frames the driver may hold from before a Capture() (dropped first): 1 for a live camera
  /// with a one-buffer queue, 0 for a recording.
  void set_stale_frames(int n) { stale_frames_ = n; }

 private:
  VideoCamera(std::unique_ptr<cv::VideoCapture> capture, std::string source, bool live);
  void UpdateInfo();
  std::unique_ptr<cv::VideoCapture> capture_;
  std::string source_;
  bool live_;
  int stale_frames_;
  CameraInfo info_;
  FrameInfo last_;
  std::vector<std::string> formats_;
};

}  // namespace fringe::devices
