#pragma once
// GenICam cameras (GigE Vision, USB3 Vision) through Aravis. Built when libaravis is found
// (FRINGE_WITH_ARAVIS); otherwise AravisAvailable() is false and Open fails with kUnsupported.
//
//   auto cams = ListAravisCameras();                  // discovery (GigE broadcasts, USB3 scan)
//   auto cam = AravisCamera::Open(cams[0].id);        // takes the control channel
//   cam.value()->Configure({.exposure_us = 20000, .trigger = "software"}, &notes);
//   cam.value()->Capture(&frame);                     // one triggered frame, never an old one
//
// One acquisition stream with a small pool of reused buffers runs while the camera is open;
// Capture() drops whatever was queued before the call, then triggers (software) or waits for
// the next frame (free running, hardware line).

#include <memory>
#include <string>
#include <vector>

#include "core/devices/device.h"

namespace fringe::devices {

struct AttachedCamera {
  std::string id;        ///< Aravis device id ("Aravis-Fake-GV01", "Basler-21xxxxxx")
  std::string vendor, model, serial, protocol;  ///< protocol: "GigEVision", "USB3Vision"
  std::string address;   ///< IP address or USB bus path
};

/// True when this build has the Aravis backend.
bool AravisAvailable();
/// Cameras Aravis can see now (empty without Aravis). Discovery takes up to about a second.
std::vector<AttachedCamera> ListAravisCameras();

class AravisCamera : public Camera {
 public:
  /// Opens the camera with device id `id` (as listed). Fails naming the id: not found (with
  /// the ids that are), in use by another program (GigE control channel held), no Aravis.
  static base::StatusOr<std::unique_ptr<AravisCamera>> Open(const std::string& id);
  ~AravisCamera() override;

  CameraInfo Info() const override;
  base::Status Capture(cv::Mat* frame) override;
  CameraControls Controls() const override;
  base::Status Configure(const CameraSettings& settings, std::vector<std::string>* notes) override;
  FrameInfo LastFrameInfo() const override;

  /// Sets the sensor region (width × height at x, y), e.g. to match a calibration.
  base::Status SetRegion(int x, int y, int width, int height);
  /// Frame wait before Capture reports the camera lost (default 3 s + exposure).
  void set_timeout_ms(int ms);

  struct Impl;

 private:
  explicit AravisCamera(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace fringe::devices
