#pragma once
// Camera and projector interfaces. Backends: "virtual" (the simulated rig), "folder" (replays
// captured images listed in a sequence.json), "aravis" (GenICam GigE Vision / USB3 Vision cameras)
// and "v4l2" (UVC webcams through OpenCV videoio). Screens are projectors in the studio.
//
// The contract that keeps projector and camera in step: Projector::Show returns once the pattern
// is visible (sync.h adds the measured latency and a settle time), and Camera::Capture returns a
// frame whose exposure began after the call — never one queued before it.

#include <opencv2/core.hpp>

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/base/status.h"
#include "core/patterns/sequence.h"

namespace fringe::devices {

struct CameraInfo {
  std::string name;
  int width = 0;
  int height = 0;
  int bit_depth = 8;
};

/// When and which frame a capture was (0 when the camera does not say).
struct FrameInfo {
  uint64_t frame_id = 0;
  int64_t timestamp_ns = 0;  ///< the camera's own clock
  int64_t received_ns = 0;   ///< host steady clock when the frame arrived
  /// Host steady clock at or after the start of the exposure (an upper bound; 0 = unknown).
  int64_t exposure_steady_ns = 0;
};

/// Trigger modes every backend names the same way.
inline constexpr const char* kTriggerFree = "free";          ///< free running, newest frame
inline constexpr const char* kTriggerSoftware = "software";  ///< one frame per software trigger

/// What a camera offers and its current values, read back from the camera (a driver may have
/// clamped what was asked). An empty list or `*_available == false` means "not offered".
struct CameraControls {
  bool exposure_available = false;
  double exposure_us = 0, exposure_min_us = 0, exposure_max_us = 0;
  bool gain_available = false;
  double gain = 0, gain_min = 0, gain_max = 0;
  std::vector<std::string> pixel_formats;  ///< "Mono8", "Mono16", "MJPG", "YUYV"…
  std::string pixel_format;
  std::vector<std::string> triggers;  ///< "free", "software", hardware lines ("Line0")
  std::string trigger;
};

/// What to change; unset fields stay as they are.
struct CameraSettings {
  std::optional<double> exposure_us;
  std::optional<double> gain;
  std::optional<std::string> pixel_format;
  std::optional<std::string> trigger;
  bool empty() const { return !exposure_us && !gain && !pixel_format && !trigger; }
};

class Camera {
 public:
  virtual ~Camera() = default;
  virtual CameraInfo Info() const = 0;
  /// Grabs a frame exposed after this call began. Fails with kIoError/kBadInput naming the
  /// cause (unreadable file, device gone, no frame in time).
  virtual base::Status Capture(cv::Mat* frame) = 0;

  virtual CameraControls Controls() const { return {}; }
  /// Applies `settings`. A value outside the camera's range is clamped to it and reported in
  /// `notes` ("exposure_us: 1e+09 is above the maximum 1e+07; set to 1e+07"), as is a value the
  /// driver changed on its own; a format or trigger the camera does not offer is an error naming
  /// it and the ones it offers. The default (cameras without controls) refuses any setting.
  virtual base::Status Configure(const CameraSettings& settings, std::vector<std::string>* notes);
  /// The last captured frame's id and timestamps.
  virtual FrameInfo LastFrameInfo() const { return {}; }
};

class Projector {
 public:
  virtual ~Projector() = default;
  virtual int Width() const = 0;
  virtual int Height() const = 0;
  /// Shows frame `index` of `sequence` and returns once it is presented.
  virtual base::Status Show(const patterns::PatternSequence& sequence, int index) = 0;
  /// Called from another thread: a Show() waiting for its frame to be presented, and every later
  /// one, returns kCancelled soon. For projectors that wait on something that may not come while
  /// the caller waits for the showing thread (a window on a busy GUI thread). Others ignore it.
  virtual void Interrupt() {}
  /// True when a pattern is visible to the cameras by the time Show() returns (the virtual
  /// scanner, a replayed folder): a capture has nothing to confirm (pipeline/capture.h).
  virtual bool Immediate() const { return false; }
};

/// A camera + projector pair created together (they may share state, as the virtual rig does).
struct DeviceSet {
  /// Whatever the pair needs to live (a fake camera server). First, so it is destroyed last:
  /// after the camera that talks to it.
  std::shared_ptr<void> keep_alive;
  std::shared_ptr<Camera> camera;  ///< the first (reference) camera
  /// The rig's other cameras in order (a two-camera rig: the right one, phase_shifting.md §8),
  /// empty for one camera. They see the same projector; a scan captures each pattern with all
  /// (CaptureTogether).
  std::vector<std::shared_ptr<Camera>> more_cameras;
  std::shared_ptr<Projector> projector;
  std::string description;

  size_t CameraCount() const { return (camera ? 1 : 0) + more_cameras.size(); }
  /// Camera `i` (0 = `camera`), null when there is none.
  Camera* CameraAt(size_t i) const {
    if (i == 0) return camera.get();
    return i - 1 < more_cameras.size() ? more_cameras[i - 1].get() : nullptr;
  }
};

/// One frame from each camera for the pattern on show, all exposures begun together: every
/// camera but the first captures on a thread of its own while the first runs on the caller's
/// (with a hardware trigger all wait for the same pulse). Errors name the camera ("left camera:
/// …", "right camera: …" for two, "camera 3: …" for more); on an error no frame is kept.
base::Status CaptureTogether(const std::vector<Camera*>& cameras, std::vector<cv::Mat>* frames);

/// `camera` behind a mutex: one call at a time from any thread (the studio's live preview, a
/// scan and the settings panel share one open camera).
std::shared_ptr<Camera> MakeSerializedCamera(std::shared_ptr<Camera> camera);

/// Clamps `*value` into [min, max] and appends a note naming `field` when it had to.
void ClampToRange(const std::string& field, double min, double max, double* value,
                  std::vector<std::string>* notes);
/// Appends a note when the camera reports `read_back` for `field` after `wanted` was set
/// (relative difference above `tolerance`).
void NoteReadBack(const std::string& field, double wanted, double read_back, double tolerance,
                  std::vector<std::string>* notes);
/// Checks `value` is one of `offered`; the error names the field, the value and what is offered.
base::Status CheckOffered(const std::string& camera, const std::string& field, const std::string& value,
                          const std::vector<std::string>& offered);

}  // namespace fringe::devices
