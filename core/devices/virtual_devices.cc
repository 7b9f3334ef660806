#include "core/devices/virtual_devices.h"

namespace fringe::devices {

base::Status VirtualProjector::Show(const patterns::PatternSequence& sequence, int index) {
  if (sequence.projector_width != width_ || sequence.projector_height != height_)
    return base::Status::BadInput("pattern is " + std::to_string(sequence.projector_width) + "x" +
                                  std::to_string(sequence.projector_height) + " but the projector is " +
                                  std::to_string(width_) + "x" + std::to_string(height_));
  if (index < 0 || index >= sequence.FrameCount())
    return base::Status::InvalidArgument("frame index out of range");
  if (!sequence_ || sequence_.get() != &sequence) {
    sequence_ = std::make_shared<const patterns::PatternSequence>(sequence);
  }
  index_ = index;
  return base::Status::Ok();
}

CameraInfo VirtualCamera::Info() const {
  CameraInfo info;
  info.name = "virtual camera";
  info.width = rig_->rig().camera.width;
  info.height = rig_->rig().camera.height;
  info.bit_depth = rig_->options().bit_depth;
  return info;
}

base::Status VirtualCamera::Capture(cv::Mat* frame) {
  if (!projector_->sequence() || projector_->index() < 0) {
    return base::Status::InvalidArgument("virtual camera: the projector shows nothing yet");
  }
  // Each capture gets fresh noise; the frame index keeps runs reproducible.
  *frame = rig_->RenderFrame(*projector_->sequence(), projector_->index());
  ++captures_;
  return base::Status::Ok();
}

DeviceSet MakeVirtualDevices(const sim::Scenario& scenario) {
  auto rig = sim::MakeVirtualRig(scenario);
  auto projector = std::make_shared<VirtualProjector>(scenario.rig.projector.width,
                                                      scenario.rig.projector.height);
  DeviceSet set;
  set.projector = projector;
  set.camera = std::make_shared<VirtualCamera>(rig, projector);
  set.description = "virtual scanner: " + scenario.name;
  return set;
}

DeviceSet MakeVirtualStereoDevices(const sim::StereoScenario& scenario) {
  const sim::Scenario& l = scenario.left;
  const sim::Scenario& r = scenario.right;
  auto projector = std::make_shared<VirtualProjector>(l.rig.projector.width, l.rig.projector.height);
  DeviceSet set;
  set.projector = projector;
  set.camera = std::make_shared<VirtualCamera>(std::make_shared<const sim::VirtualRig>(l.rig, l.scene, l.render), projector);
  set.more_cameras = {
      std::make_shared<VirtualCamera>(std::make_shared<const sim::VirtualRig>(r.rig, r.scene, r.render), projector)};
  set.description = "virtual scanner: " + scenario.name + " (two cameras)";
  return set;
}

}  // namespace fringe::devices
