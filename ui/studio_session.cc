#include "ui/studio_session.h"

#include <QFileInfo>

#include "core/pipeline/calibrate.h"
#include "core/pipeline/colour_calibration.h"

namespace fringe::ui {

void StudioSession::SetDescribedDevice(const QString& backend, const QString& src,
                                       const devices::DeviceDescription& about) {
  camera.reset();  // a real camera is released once the preview worker lets go of it
  camera_alive.reset();
  folder_sequence = about.native_sequence;
  projector_width = about.projector_width;
  projector_height = about.projector_height;
  device_rig = about.rig;
  device_rig_source = QString::fromStdString(about.rig_source);
  device_stereo = about.stereo;
  device_stereo_source = QString::fromStdString(about.stereo_source);
  own_sequence = about.own_sequence;
  description = QString::fromStdString(about.description);
  two_cameras = about.two_cameras;
  device = backend;
  source = src;
}

void StudioSession::SetRealCamera(const QString& backend, const QString& src, const devices::OpenedDevices& opened,
                                  std::shared_ptr<devices::Camera> serialized) {
  camera = std::move(serialized);
  camera_alive = opened.devices.keep_alive;
  folder_sequence.reset();
  device_rig.reset();
  device_rig_source.clear();
  device_stereo.reset();
  device_stereo_source.clear();
  own_sequence.reset();
  two_cameras = false;
  description = QString::fromStdString(opened.devices.description);
  device = backend;
  source = src;
}

base::StatusOr<ActiveCalibration> StudioSession::ReadCalibration(const QString& path,
                                                                 std::optional<geometry::SensorKind> kind) {
  auto sensor = kind ? geometry::ReadSensorCalibration(path.toStdString(), *kind)
                     : geometry::ReadSensorCalibration(path.toStdString());
  if (!sensor.ok()) return sensor.status();
  if (!pipeline::SensorScanFor(sensor->kind).ok())
    return base::Status::Unsupported(path.toStdString() + ": a " + sensor->Describe() + " does not scan fringes");
  const auto info = pipeline::ReadCalibrationInfo(path.toStdString());
  QString text = QString::fromStdString(info.date);
  if (info.rms_px >= 0) text = QString("RMS %1 px, %2").arg(info.rms_px, 0, 'f', 3).arg(text);
  return ActiveCalibration{*sensor, path, text};
}

std::optional<geometry::SensorCalibration> StudioSession::CalibrationToSave(bool two) const {
  if (two && stereo_calibration) return stereo_calibration->sensor;
  if (two && device_stereo) return geometry::SensorCalibration::FromStereo(*device_stereo);
  if (calibration) return calibration->sensor;
  if (device_rig) return *device_rig;
  return std::nullopt;
}

base::Status StudioSession::LoadGammaLut(const QString& path) {
  if (path.isEmpty()) {
    gamma_lut.clear();
    gamma_file.clear();
    return base::Status::Ok();
  }
  auto lut = pipeline::ReadGammaLut(path.toStdString());
  if (!lut.ok()) return lut.status();
  gamma_lut = *lut;
  gamma_file = path;
  return base::Status::Ok();
}

base::Status StudioSession::LoadColourCalibration(const QString& path) {
  if (path.isEmpty()) {
    colour.reset();
    colour_file.clear();
    return base::Status::Ok();
  }
  auto c = pipeline::ReadColourCalibration(path.toStdString());
  if (!c.ok()) return c.status();
  colour = *c;
  colour_file = path;
  return base::Status::Ok();
}

void StudioSession::SetCalibration(ActiveCalibration active) {
  if (active.sensor.kind == geometry::SensorKind::kCameraRig) stereo_calibration = std::move(active);
  else calibration = std::move(active);
}

pipeline::ScanPlan StudioSession::Plan(const ScanChoices& c) const {
  pipeline::ScanPlan plan;
  // The virtual panel's changes apply to the virtual scanner only; a recording replays its own
  // sequence, every other device projects the panel's design.
  if (device == "virtual") plan.device = c.virtual_device;
  plan.device.backend = device.toStdString();
  plan.device.source = source.toStdString();
  if (!folder_sequence && !c.own_pattern) plan.pattern = c.design.ToString();
  plan.options = c.options;
  if (colour) plan.options.decode.colour = *colour;
  // Two cameras are triangulated with their own calibration (the projector needs none).
  if (c.two_cameras) plan.sensor = geometry::SensorKind::kCameraRig;
  if (const auto& active = CalibrationFor(c.two_cameras)) {
    plan.calibration = active->sensor;
    plan.calibration_label = active->label.toStdString();
  }
  if (sync) plan.sync = *sync;
  plan.gamma_lut = gamma_lut;
  if (RealCamera()) plan.camera = camera;  // the open camera; the window adds its projector
  return plan;
}

patterns::PatternSequence StudioSession::Sequence(const ScanChoices& c, int real_projector_width,
                                                  int real_projector_height) const {
  if (folder_sequence) return *folder_sequence;  // a recording keeps what it was projected with
  patterns::PatternSequence s;
  if (own_sequence && c.own_pattern) {
    s = *own_sequence;
  } else if (RealCamera()) {
    s = c.design.MakeSequence(real_projector_width, real_projector_height);
  } else {
    s = c.design.MakeSequence(projector_width, projector_height);
  }
  if (!gamma_lut.empty()) s.precompensation = gamma_lut;  // what PrepareScan projects too
  return s;
}

QString StudioSession::CalibrationText(bool two) const {
  if (two) {
    if (stereo_calibration)
      return "camera rig: " + stereo_calibration->label +
             (stereo_calibration->info.isEmpty() ? "" : " (" + stereo_calibration->info + ")");
    if (device_stereo) return "camera rig: " + device_stereo_source;
    return "two cameras: none — load one (Calibrate > Load calibration…)";
  }
  QString extra;
  if (!gamma_file.isEmpty()) extra += "; gamma LUT " + QFileInfo(gamma_file).fileName();
  if (!colour_file.isEmpty()) extra += "; colour " + QFileInfo(colour_file).fileName();
  if (calibration)
    return QString(calibration->sensor.KindName()) + ": " + calibration->label +
           (calibration->info.isEmpty() ? "" : " (" + calibration->info + ")") + extra;
  if (device_rig) return "camera-projector: " + device_rig_source + extra;
  return "none — load one (Calibrate > Load calibration…)";
}

QString StudioSession::NextScanName(const std::function<bool(const QString&)>& taken) {
  auto used = [&](const QString& name) {
    for (const auto& u : unopened_scans)
      if (QString::fromStdString(u.name) == name) return true;
    return taken(name);
  };
  QString name;
  do name = QString("scan %1").arg(++scan_counter);
  while (used(name));
  return name;
}

}  // namespace fringe::ui
