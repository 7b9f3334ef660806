#pragma once
// Replaying captures from a folder described by sequence.json (docs/file-formats.md).

#include <algorithm>
#include <string>
#include <vector>

#include "core/base/image_probe.h"
#include "core/base/memory.h"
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

/// What a capture may be, checked from its header before it is decoded.
struct CaptureLimits {
  int width = 0, height = 0;  ///< the size expected (0: any); `what` names where it comes from
  std::string what = "the camera";
  /// One frame, decoded: a quarter of the memory budget (base::MemoryBudgetBytes), at most 1 GiB.
  uint64_t max_bytes = std::min<uint64_t>(uint64_t{1} << 30, base::MemoryBudgetBytes() / 4);
  /// A whole capture set, decoded: the memory budget.
  uint64_t max_total_bytes = base::MemoryBudgetBytes();
};

/// The header of capture `path` (its `bytes`) checked against `limits`, and the file whole
/// (base::ProbeImage). Errors name the file.
base::StatusOr<base::ImageProbe> ProbeCapture(const std::string& path, const std::string& bytes,
                                              const CaptureLimits& limits = {});

/// Reads one capture (8/16-bit, grey or colour as stored): a file that is not whole (a truncated
/// JPEG, PNG, TIFF, BMP or PNM) or whose header claims another size than `limits` or more memory
/// is refused before decoding. Errors name the file.
base::StatusOr<cv::Mat> ReadCapture(const std::string& path, const CaptureLimits& limits = {});

/// Reads every frame and checks they share size and bit depth (the first mismatch is named, from
/// its header, before it is decoded); the set's decoded size is budgeted before the first is read.
base::Status LoadCaptures(const CaptureFolder& folder, std::vector<cv::Mat>* frames, const CaptureLimits& limits = {});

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
