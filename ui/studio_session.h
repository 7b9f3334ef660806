#pragma once
// The studio's session: what is open and what scans are made with — the device (and a real
// camera held open), the sensor calibrations, the gamma LUT and colour compensation, the sync
// waits, the open project — and what follows from it: the plan the next scan runs, the sequence
// the preview and the projector show, the calibration text of the status bar. The main window
// only wires widgets to it (COLMAP's main window over its model is the pattern): panels give
// their choices (ScanChoices), the session answers. No widget here, so it is tested headless.
//
//   StudioSession session;
//   session.SetDescribedDevice("virtual", "plane500", *devices::DescribeDevice(o));
//   pipeline::ScanPlan plan = session.Plan(choices);   // what `fringe scan` would run

#include <QString>

#include <memory>
#include <optional>
#include <vector>

#include "core/decode/colour.h"
#include "core/devices/factory.h"
#include "core/devices/sync.h"
#include "core/geometry/sensor.h"
#include "core/patterns/design.h"
#include "core/pipeline/project.h"
#include "core/pipeline/scan.h"

namespace fringe::ui {

/// The calibration scans use when the user chose one (a file, or a wizard's result): a sensor of
/// any kind (geometry/sensor.h), shown in the status bar by its kind.
struct ActiveCalibration {
  geometry::SensorCalibration sensor;
  QString label;  ///< file path or "calibration wizard"
  QString info;   ///< "RMS 0.34 px, 2026-12-15 20:01"
};

/// What the panels say about the next scan.
struct ScanChoices {
  patterns::PatternDesign design;  ///< the scan panel's design
  bool own_pattern = false;        ///< the virtual preset's own sequence instead of the design
  bool two_cameras = false;        ///< a camera-rig scan (the scan panel's *Two cameras*)
  pipeline::ScanOptions options;   ///< the options panel's, with the scan panel's fields
  devices::DeviceOptions virtual_device;  ///< the virtual panel's scene changes (virtual scanner only)
};

class StudioSession {
 public:
  // --- the device ---
  QString device = "virtual", source = "plane500";  ///< backend and its source
  int projector_width = 1024, projector_height = 768;  ///< of the device's projector
  std::optional<patterns::PatternSequence> folder_sequence;  ///< a recording replays its own
  std::optional<patterns::PatternSequence> own_sequence;     ///< the virtual preset's own
  std::optional<geometry::SensorCalibration> device_rig;    ///< the camera + projector calibration it brings
  QString device_rig_source;
  std::optional<geometry::StereoPair> device_stereo;  ///< the two cameras' calibration it brings
  QString device_stereo_source;
  QString description;  ///< devices::DeviceDescription::description
  bool two_cameras = false;
  /// The open real camera (aravis, v4l2): shared by preview, scans and the settings panel.
  std::shared_ptr<devices::Camera> camera;
  std::shared_ptr<void> camera_alive;

  // --- what scans are made with ---
  std::optional<ActiveCalibration> calibration;         ///< a camera + projector (or other) sensor the user chose
  std::optional<ActiveCalibration> stereo_calibration;  ///< a two-camera rig the user chose
  std::vector<double> gamma_lut;  ///< pre-compensation LUT, empty = none
  QString gamma_file;
  std::optional<decode::ColourCompensation> colour;  ///< crosstalk compensation of a colour camera
  QString colour_file;
  std::optional<devices::SyncOptions> sync;  ///< measured latency, or the project's

  // --- the project ---
  QString project_dir;
  /// Scans of the open project that could not be opened (a folder gone): saved again as stored.
  std::vector<pipeline::ProjectScan> unopened_scans;
  int scan_counter = 0;  ///< the last "scan N" name given
  bool unsaved = false;

  bool RealCamera() const { return device == "aravis" || device == "v4l2"; }

  /// A virtual scanner or a folder, as DescribeDevice said (releases a real camera).
  void SetDescribedDevice(const QString& backend, const QString& src, const devices::DeviceDescription& about);
  /// A real camera, opened: its projector is the studio's window, it brings no calibration.
  void SetRealCamera(const QString& backend, const QString& src, const devices::OpenedDevices& opened,
                     std::shared_ptr<devices::Camera> serialized);

  /// A user-chosen sensor: a camera rig serves two-camera scans, any other kind one-camera scans.
  void SetCalibration(ActiveCalibration active);
  /// A calibration file of any kind as the status bar shows it (path, "RMS 0.34 px, DATE"); an
  /// old file without `sensor:` as `kind` when given. Refuses a kind that does not scan fringes.
  static base::StatusOr<ActiveCalibration> ReadCalibration(const QString& path,
                                                           std::optional<geometry::SensorKind> kind = std::nullopt);
  /// What Save calibration writes: the user's, else the device's own, for (two-camera) scans.
  std::optional<geometry::SensorCalibration> CalibrationToSave(bool two) const;
  /// The gamma LUT (fringe calibrate gamma's YAML) and the colour compensation (fringe calibrate
  /// colour's) for the following scans; an empty path clears it. Errors name the file.
  base::Status LoadGammaLut(const QString& path);
  base::Status LoadColourCalibration(const QString& path);
  /// Back to the device's own calibration for one-camera scans.
  void ClearCalibration() { calibration.reset(); }
  /// The user's calibration for a scan with (or without) two cameras.
  const std::optional<ActiveCalibration>& CalibrationFor(bool two) const { return two ? stereo_calibration : calibration; }

  /// The plan the next scan runs (without the real camera's window projector and capture
  /// folder, which the window adds): `fringe scan` with it scans the same way.
  pipeline::ScanPlan Plan(const ScanChoices& choices) const;
  /// What the projector shows for the choices (the preview's and the scan's sequence): a
  /// recording's own, the preset's own, or the design at the projector's size (`real_projector`
  /// for a real camera: the calibration's or the projector screen's), gamma pre-compensated.
  patterns::PatternSequence Sequence(const ScanChoices& choices, int real_projector_width,
                                     int real_projector_height) const;
  /// The status bar's calibration text: kind, where from, RMS; the gamma LUT and colour files.
  QString CalibrationText(bool two) const;
  /// The next unused "scan N" name, skipping `taken`.
  QString NextScanName(const std::function<bool(const QString&)>& taken);
};

}  // namespace fringe::ui
