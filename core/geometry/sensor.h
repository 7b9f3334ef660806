#pragma once
// What a sensor is: the typed calibration of every kind of scanner the project drives, one YAML
// file with a `sensor:` key for all of them (docs/file-formats.md "Sensor calibrations").
//
//   auto sensor = ReadSensorCalibration("rig.yaml", SensorKind::kCameraRig);   // names the kind on a mismatch
//   const StereoPair pair = sensor->Stereo(0, 1);                              // two cameras' geometry
//
// The kinds (SensorKinds(), the table every front end lists):
//  - camera-projector: one camera (any lens) + a calibrated projector (the phase-shifting rig);
//  - camera-rig: N ≥ 1 cameras, each with any lens and its pose in the rig's frame (camera 0's),
//    and an optional calibrated projector. Two-camera stereo is N = 2 without a projector.
// The rig (issue "Camera systems that move") and laser (issue "Laser triangulation sensors")
// sensors add their kinds here: a SensorKind, a row of SensorKinds(), their fields and their YAML.
//
// Files written before the `sensor:` key still read: a file with camera / projector /
// projector_from_camera and no `sensor:` is a camera + projector rig, unless it is a two-camera
// file (`fringe calibrate stereo` wrote stereo_rms_px; presets and projects name it stereo.yaml),
// which reads as a camera rig of two pinholes (left = camera, right = "projector"). A reader that is
// told the kind it needs reads such an old file as that kind.

#include <string>
#include <variant>
#include <vector>

#include "core/base/status.h"
#include "core/geometry/calibration_io.h"
#include "core/geometry/camera.h"
#include "core/geometry/omni_camera.h"
#include "core/geometry/pose.h"

namespace fringe::geometry {

enum class SensorKind { kCameraProjector, kCameraRig };

struct SensorKindInfo {
  SensorKind kind;
  const char* name;   ///< the `sensor:` value, the CLI's and project.json's name
  const char* label;  ///< for the studio
  const char* help;
};
const std::vector<SensorKindInfo>& SensorKinds();
const char* SensorKindName(SensorKind kind);
/// kBadInput naming the known kinds for an unknown name.
base::StatusOr<SensorKind> ParseSensorKind(const std::string& name);

/// A camera's lens: any of the project's camera models that a file can hold.
using Lens = std::variant<PinholeCamera, TaylorOmniCamera, EquidistantFisheye, CatadioptricUnified>;
/// "pinhole", "taylor-omni", "equidistant-fisheye", "unified" (the YAML's `model:`).
const char* LensName(const Lens& lens);
cv::Size LensSize(const Lens& lens);
/// Checks the lens's fields; `why` names the field.
bool CheckLens(const Lens& lens, std::string* why);

/// One camera of a sensor.
struct SensorCamera {
  std::string name;  ///< "camera", "left", "right", "cam2", …
  Lens lens;
  /// This camera's frame from the sensor's reference frame (camera 0's: identity for camera 0).
  Rigid3 camera_from_reference;

  /// The pinhole, or nullptr for another lens.
  const PinholeCamera* Pinhole() const { return std::get_if<PinholeCamera>(&lens); }
  /// The lens behind CameraModel (projection, unit rays), owned by the caller.
  std::unique_ptr<CameraModel> Model() const;
};

/// Two pinhole cameras' geometry, as the stereo matchers take it.
struct StereoPair {
  PinholeCamera left, right;
  Rigid3 right_from_left;
};

struct SensorCalibration {
  SensorKind kind = SensorKind::kCameraProjector;
  std::vector<SensorCamera> cameras;  ///< camera-projector: exactly one
  bool has_projector = false;         ///< camera-projector: always; camera-rig: optional
  PinholeCamera projector;
  Rigid3 projector_from_reference;

  /// A camera + projector sensor from today's rig.
  static SensorCalibration FromRig(const RigCalibration& rig);
  /// A two-camera rig (no projector calibration).
  static SensorCalibration FromStereo(const StereoPair& pair);

  const char* KindName() const { return SensorKindName(kind); }
  /// Kind's constraints, every camera's lens, orthonormal rotations, finite and non-zero
  /// baselines; `why` names the field ("cameras[1].camera_matrix: …").
  bool Check(std::string* why) const;
  /// "camera-projector: pinhole 1280x1024 + projector 1024x768" / "camera-rig: 2 cameras (pinhole
  /// 1280x1024, pinhole 1280x1024), no projector": the status bar's and the CLI's description.
  std::string Describe() const;

  /// The camera + projector pair of a camera-projector sensor with a pinhole camera (the
  /// triangulators' form). kInvalidArgument naming what is missing otherwise.
  base::StatusOr<RigCalibration> CameraProjector() const;
  /// Cameras a and b of a camera rig as a stereo pair of pinholes; kInvalidArgument otherwise.
  base::StatusOr<StereoPair> Stereo(int a = 0, int b = 1) const;
};

/// Reads any sensor calibration (see the header comment for files without a `sensor:` key).
/// Errors name the file and the field.
base::StatusOr<SensorCalibration> ReadSensorCalibration(const std::string& path);
/// The same, for a command that needs `kind`: another kind fails kInvalidArgument naming both
/// ("rig.yaml: is a camera-rig calibration (2 cameras, no projector); this needs a camera-projector
/// calibration"); an old file without `sensor:` is read as `kind`.
base::StatusOr<SensorCalibration> ReadSensorCalibration(const std::string& path, SensorKind kind);
/// Writes `sensor` (checked first: kInvalidArgument naming the field) atomically; `extra` adds
/// top-level nodes (a calibration's report). A camera-projector sensor with a pinhole camera is
/// written in the old layout plus `sensor:`, so older readers still read it.
base::Status WriteSensorCalibration(const std::string& path, const SensorCalibration& sensor,
                                    const ExtraNodes& extra = {});

}  // namespace fringe::geometry
