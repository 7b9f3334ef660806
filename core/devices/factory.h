#pragma once
// Device backends by name, shared by the CLI, project files and the studio: one table, one way to
// open them, one set of options.
//   "virtual" + a preset name    -> the simulated rig (options move the object, set noise, gamma…)
//   "folder"  + a capture folder -> replay of sequence.json's frames
//   "aravis"  + a camera id      -> a GenICam camera (GigE Vision / USB3 Vision) through Aravis
//   "v4l2"    + a device node    -> a UVC webcam through OpenCV videoio
// Real cameras come without a projector: the studio adds its projector window, `projector =
// "external"` is a projector that runs its own sequence and triggers the camera, and an Aravis
// `fake_scene` starts Aravis's fake GigE camera in process, fed by the virtual scanner.
//
//   DeviceOptions o;  o.backend = "folder";  o.source = "caps";
//   auto opened = OpenDevices(o);   // opened->devices, opened->native_sequence, opened->exact_rig

#include <optional>
#include <string>
#include <vector>

#include "core/devices/device.h"
#include "core/geometry/sensor.h"
#include "core/sim/presets.h"

namespace fringe::devices {

struct BackendInfo {
  const char* name;    ///< "virtual", "folder"
  const char* label;   ///< what the studio's Camera box shows
  const char* source;  ///< what `source` means for it
};
const std::vector<BackendInfo>& Backends();
std::vector<std::string> BackendNames();

struct DeviceOptions {
  std::string backend = "virtual";
  std::string source = "plane500";  ///< preset (virtual) or capture folder (folder)
  // The virtual scanner; negative = the preset's own value.
  double noise_sigma = -1;      ///< camera noise σ (8-bit DN), in [0, 50]
  double projector_gamma = -1;  ///< the simulated projector's gamma, in (0, 5]
  double ambient = -1;          ///< ambient light, fraction of full scale, in [0, 1]
  int supersampling = 0;        ///< samples per pixel side, 0 = the preset's, else [1, 8]
  /// The virtual camera's sensor (0 x 0 = the preset's; e.g. 320 x 256 for quick tests): the same
  /// lens scaled to it (PinholeCamera::ScaledTo), for every camera of a two-camera preset. A preset
  /// with a lens of its own (a fisheye) keeps its size.
  int camera_width = 0, camera_height = 0;
  /// Object pose change: moved along the camera axis (mm, + = away), then turned about its
  /// centre (the first sphere's, else (0, 0, 500) mm).
  double object_offset_mm = 0, object_yaw_deg = 0, object_pitch_deg = 0;
  // The folder camera.
  bool loop = false;  ///< start again after the last frame (live preview of a recording)
  // Real cameras (aravis, v4l2).
  CameraSettings camera;  ///< applied when the camera is opened (clamped values are noted)
  /// The projector's refresh rate: the exposure is rounded up to whole periods of it (0 = as is).
  double refresh_hz = 0;
  std::string projector;  ///< "" = the front end supplies one; "external" = see above
  int projector_width = 0, projector_height = 0;  ///< the projector's size (from the calibration)
  /// A second camera for a two-camera rig (aravis:ID, v4l2:/dev/videoN), opened with the same
  /// settings as the first. Virtual stereo presets and stereo capture folders bring their own.
  std::string second_camera;
  std::string fake_scene;   ///< aravis: a preset the in-process fake camera sees
  double fake_delay_ms = 0;  ///< aravis fake: the simulated projector shows each frame this late
  bool Check(std::string* why) const;
};

/// Splits "aravis:ID", "v4l2:/dev/video0", "virtual:plane500", "folder:DIR" (or a bare backend
/// name) into backend and source. Fails naming the text when the backend is unknown.
base::Status ParseDeviceId(const std::string& text, DeviceOptions* options);

/// One device this machine can use now, as `fringe devices` lists it.
struct AttachedDevice {
  std::string id;    ///< what --device takes: "virtual:plane500", "aravis:Aravis-Fake-GV01"
  std::string kind;  ///< "virtual", "folder", "aravis", "v4l2"
  std::string name;  ///< human-readable
  std::vector<std::string> formats;  ///< pixel formats ("Mono8", "MJPG"…)
  int width = 0, height = 0;         ///< sensor size when known
  std::string note;  ///< why something is missing ("in use by another program")
};
struct ListOptions {
  /// Open each real camera briefly to read its formats and size (one in use is listed with a
  /// note). Off for hot-plug polling: a camera this program streams from is not disturbed.
  bool probe_cameras = true;
};
/// The virtual scenarios, the Aravis cameras and the V4L2 nodes.
std::vector<AttachedDevice> ListAttachedDevices(const ListOptions& options = {});

/// What a device brings, known without setting it up (no rendering, no streaming).
struct DeviceDescription {
  std::string description;  ///< "virtual scanner: plane500", "folder DIR"
  int projector_width = 0, projector_height = 0;
  /// The sequence the device must be driven with (a recording replays its own), if any.
  std::optional<patterns::PatternSequence> native_sequence;
  /// The sequence a virtual preset projects when no design is given (`fringe scan` without
  /// --pattern; the studio's "preset's own pattern").
  std::optional<patterns::PatternSequence> own_sequence;
  /// The camera + projector calibration that comes with the device (a camera-projector sensor,
  /// its camera of any lens): the virtual rig's exact one, or a folder's own calibration.yaml.
  /// Empty when the user must choose one.
  std::optional<geometry::SensorCalibration> rig;
  std::string rig_source;  ///< "virtual scanner: plane500" or the calibration.yaml path
  /// Two cameras: the device has a second (right) camera (a virtual stereo preset, a stereo
  /// capture folder DIR/left + DIR/right, or DeviceOptions::second_camera).
  bool two_cameras = false;
  /// The two cameras' calibration that comes with the device: the virtual rig's exact one or a
  /// stereo folder's stereo.yaml. Empty when the user must choose.
  std::optional<geometry::StereoPair> stereo;
  std::string stereo_source;
  /// The calibration of `kind` the device comes with (`rig` as a camera-projector sensor, `stereo`
  /// as a camera rig of two), and in `source` where it came from; nullopt when it brings none.
  std::optional<geometry::SensorCalibration> OwnCalibration(geometry::SensorKind kind, std::string* source) const;
};

struct OpenedDevices : DeviceDescription {
  DeviceSet devices;
  std::optional<sim::Scenario> scenario;  ///< virtual: the scenario as rendered (with the options)
  std::optional<sim::Scenario> second_scenario;  ///< virtual stereo: the right camera's
  std::vector<std::string> notes;         ///< camera settings the camera clamped or changed
};

/// Checks the options and describes the device (the studio's panels follow it). Errors as
/// OpenDevices.
base::StatusOr<DeviceDescription> DescribeDevice(const DeviceOptions& options);

/// The virtual scenario for `options` (preset + pose/noise/gamma changes).
base::StatusOr<sim::Scenario> VirtualScenario(const DeviceOptions& options);
/// The same for a two-camera preset (sim::IsStereoPreset): the object pose, given in the left
/// camera's frame, moves the scene of both.
base::StatusOr<sim::StereoScenario> VirtualStereoScenario(const DeviceOptions& options);

/// Opens the backend. Errors name the backend, the source and the field.
base::StatusOr<OpenedDevices> OpenDevices(const DeviceOptions& options);

/// Shorthand for OpenDevices with only backend and source set.
base::StatusOr<DeviceSet> OpenDevices(const std::string& backend, const std::string& source);

}  // namespace fringe::devices
