#pragma once
// The virtual scanner as devices: the projector remembers what it shows; the camera renders the
// scene lit by it (core/sim).

#include <memory>

#include "core/devices/device.h"
#include "core/sim/presets.h"

namespace fringe::devices {

class VirtualProjector : public Projector {
 public:
  VirtualProjector(int width, int height) : width_(width), height_(height) {}
  int Width() const override { return width_; }
  int Height() const override { return height_; }
  base::Status Show(const patterns::PatternSequence& sequence, int index) override;
  bool Immediate() const override { return true; }  ///< the camera renders what it shows

  const patterns::PatternSequence* sequence() const { return sequence_.get(); }
  int index() const { return index_; }

 private:
  int width_, height_;
  std::shared_ptr<const patterns::PatternSequence> sequence_;
  int index_ = -1;
};

class VirtualCamera : public Camera {
 public:
  VirtualCamera(std::shared_ptr<const sim::VirtualRig> rig, std::shared_ptr<VirtualProjector> projector)
      : rig_(std::move(rig)), projector_(std::move(projector)) {}
  CameraInfo Info() const override;
  base::Status Capture(cv::Mat* frame) override;
  const sim::VirtualRig& rig() const { return *rig_; }

 private:
  std::shared_ptr<const sim::VirtualRig> rig_;
  std::shared_ptr<VirtualProjector> projector_;
  int captures_ = 0;
};

/// Devices for a scenario (the rig is rendered lazily per capture).
DeviceSet MakeVirtualDevices(const sim::Scenario& scenario);
/// Two virtual cameras (left = camera, right = more_cameras[0]) lit by one virtual projector.
DeviceSet MakeVirtualStereoDevices(const sim::StereoScenario& scenario);

}  // namespace fringe::devices
