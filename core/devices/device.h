#pragma once
// Camera and projector interfaces. Backends: "virtual" (the simulated rig) and "folder" (replays
// captured images listed in a sequence.json). Real cameras and screens come later behind the same
// interfaces.

#include <opencv2/core.hpp>

#include <memory>
#include <string>

#include "core/base/status.h"
#include "core/patterns/sequence.h"

namespace fringe::devices {

struct CameraInfo {
  std::string name;
  int width = 0;
  int height = 0;
  int bit_depth = 8;
};

class Camera {
 public:
  virtual ~Camera() = default;
  virtual CameraInfo Info() const = 0;
  /// Grabs the next frame (what the camera sees now). Fails with kIoError/kBadInput naming the
  /// cause (unreadable file, device gone).
  virtual base::Status Capture(cv::Mat* frame) = 0;
};

class Projector {
 public:
  virtual ~Projector() = default;
  virtual int Width() const = 0;
  virtual int Height() const = 0;
  /// Shows frame `index` of `sequence` and returns once it is presented.
  virtual base::Status Show(const patterns::PatternSequence& sequence, int index) = 0;
};

/// A camera + projector pair created together (they may share state, as the virtual rig does).
struct DeviceSet {
  std::shared_ptr<Camera> camera;
  std::shared_ptr<Projector> projector;
  std::string description;
};

}  // namespace fringe::devices
