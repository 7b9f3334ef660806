#pragma once
// Replaying captures from a folder described by sequence.json (docs/file-formats.md).

#include <string>
#include <vector>

#include "core/devices/device.h"

namespace fringe::devices {

/// A capture folder: the sequence and the path of each frame in order.
struct CaptureFolder {
  std::string dir;
  patterns::PatternSequence sequence;
  std::vector<std::string> files;  ///< absolute paths, in sequence order
};

/// Reads DIR/sequence.json and checks that every listed file exists. Errors name the file.
base::StatusOr<CaptureFolder> OpenCaptureFolder(const std::string& dir);

/// Reads one capture (8/16-bit, grey or colour as stored). Errors name the file.
base::StatusOr<cv::Mat> ReadCapture(const std::string& path);

/// Reads every frame and checks they share size and bit depth (the first mismatch is named).
base::Status LoadCaptures(const CaptureFolder& folder, std::vector<cv::Mat>* frames);

/// Camera that returns the folder's frames one after the other (then fails: "no more frames").
class FolderCamera : public Camera {
 public:
  explicit FolderCamera(CaptureFolder folder);
  CameraInfo Info() const override { return info_; }
  base::Status Capture(cv::Mat* frame) override;
  /// Start again at the first frame after the last one (live preview of a recorded set).
  void set_loop(bool loop) { loop_ = loop; }

 private:
  CaptureFolder folder_;
  bool loop_ = false;
  CameraInfo info_;
  size_t next_ = 0;
};

/// Projector that accepts frames and does nothing: captures come from a folder, or the projector
/// runs its own stored sequence and triggers the camera on a line (DLP LightCrafter style, the
/// "external" projector of a real camera).
class ReplayProjector : public Projector {
 public:
  ReplayProjector(int width, int height) : width_(width), height_(height) {}
  int Width() const override { return width_; }
  int Height() const override { return height_; }
  base::Status Show(const patterns::PatternSequence&, int) override { return base::Status::Ok(); }
  /// Its frames come in the recording's (or the external projector's) own order: a retake
  /// would read the next one, so nothing is confirmed.
  bool Immediate() const override { return true; }

 private:
  int width_, height_;
};

}  // namespace fringe::devices
