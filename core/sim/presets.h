#pragma once
// Named scenarios of the virtual scanner (`fringe simulate --list`): a rig, a scene, the pattern
// sequence and the render options. Writing a scenario produces a capture folder that the CLI and
// the folder camera can decode: frame PNGs, sequence.json, calibration.yaml (the exact rig) and
// ground truth (truth/depth.tiff, truth/projector_u.tiff, truth/projector_v.tiff, truth/mask.png; with a Gray code
// truth/code_u.tiff, truth/code_v.tiff, the stripe index at each pixel centre).

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/base/job.h"
#include "core/base/status.h"
#include "core/geometry/sensor.h"
#include "core/sim/renderer.h"

namespace fringe::sim {

struct Scenario {
  std::string name;
  std::string description;
  geometry::RigCalibration rig;
  /// The camera's lens when it is not rig.camera's pinhole (a fisheye, a mirror camera): the scene
  /// is seen through it at its own image size; rig.camera is then unused (the renderer's
  /// rig().camera is derived from the lens).
  std::optional<geometry::Lens> lens;
  Scene scene;
  patterns::PatternSequence sequence;
  RenderOptions render;
  /// Motion of the scene's objects between exposures (mm per capture, camera frame): exposure e
  /// of n sees them moved by (e − (n − 1)/2)·motion, so the ground truth is the middle one. A
  /// colour single shot is one exposure and does not move.
  Eigen::Vector3d motion_mm_per_frame = Eigen::Vector3d::Zero();
};

/// The renderer of `scenario` (through its lens when it has one), of `scene` instead of its own
/// when given (a moved scene). Shared: a renderer is built once and never copied.
std::shared_ptr<const VirtualRig> MakeVirtualRig(const Scenario& scenario, const Scene* scene = nullptr);
/// The camera's image size: its lens's, or rig.camera's.
cv::Size CameraImageSize(const Scenario& scenario);
/// The scenario's sensor: a camera-projector with its lens (or rig.camera) and rig.projector.
geometry::SensorCalibration ScenarioSensor(const Scenario& scenario);
/// The virtual 185° equidistant fisheye (960×768, the image circle 0.48 × its height).
geometry::EquidistantFisheye VirtualFisheyeLens();

struct PresetInfo {
  std::string name;
  std::string description;
};

/// All presets, in display order.
std::vector<PresetInfo> ListPresets();
/// Fails with kInvalidArgument naming the known presets for an unknown name.
base::StatusOr<Scenario> MakePreset(const std::string& name);

/// The standard virtual rig: camera 1280×1024 (f = 2000 px, mild barrel distortion), projector
/// 1024×768 (f = 1500 px) 200 mm to the camera's right, toed in towards (0, 0, 500) mm.
geometry::RigCalibration StandardRig();

/// The planes-gray scene (graycode_mrf.md §7) seen by camera `index` of a row of identical cameras
/// `baseline_mm` apart (camera i at x = −i·baseline in camera 0's frame, the projector fixed):
/// camera i's disparity to camera 0 is f·i·baseline/Z. Index 0 is the preset itself.
/// `sensor` crops the camera's sensor around its centre (empty: the full 1008×1018); `pixel_scale`
/// scales its focal length and sensor (0.5: a camera pixel sees two projector pixels, ρ ≈ 0.5).
base::StatusOr<Scenario> PlanesGrayCamera(int index, double baseline_mm, cv::Size sensor = cv::Size(),
                                          double pixel_scale = 1.0);

/// A two-camera scenario (phase_shifting.md §8): the same scene and projected sequence seen by a
/// left and a right camera, each with its own intrinsics and distortion. `left`/`right` are each
/// camera with the projector (their calibration.yaml); `stereo` the two cameras (what `fringe
/// calibrate stereo` measures; written as a camera-rig sensor).
struct StereoScenario {
  std::string name, description;
  Scenario left, right;
  geometry::StereoPair stereo;
};
bool IsStereoPreset(const std::string& name);
/// stereo-plane, stereo-plane-distorted. (MakePreset of these names gives the left camera's scenario.)
base::StatusOr<StereoScenario> MakeStereoPreset(const std::string& name);
/// DIR/left and DIR/right (capture folders with truth; each calibration.yaml is that camera +
/// the projector) and DIR/stereo.yaml (the two cameras).
base::Status WriteStereoScenario(const StereoScenario& scenario, const std::string& dir,
                                 base::JobContext* job = nullptr);

/// Several views of one object (phase_shifting.md §11): the projector stays fixed to the object
/// while the camera moves around it. `views[i]` is camera i with the projector (its own
/// calibration.yaml); `world_from_view[i]` its true pose, the world being view 0's camera frame.
struct MultiViewScenario {
  std::string name, description;
  std::vector<std::string> view_names;  ///< view0, view1, ...
  std::vector<Scenario> views;
  std::vector<geometry::Rigid3> world_from_view;
};
bool IsMultiViewPreset(const std::string& name);
/// views-relief: the relief mesh alone (no wall), the projector 560 mm in front of it on its axis,
/// `views` cameras (StandardRig's) 520 mm away on a 25° cone around that axis, looking at its
/// centre; vertical + horizontal 3-step fringes (16 periods + 1-period cue, 12 images per view).
/// `pixel_scale` scales the cameras' focal length and sensor (tests use 0.5).
base::StatusOr<MultiViewScenario> MakeMultiViewPreset(const std::string& name, int views = 6,
                                                      double pixel_scale = 1.0);
/// DIR/<view name> capture folders (each with its calibration.yaml and truth) and DIR/poses.json
/// (the true world_from_view of each, registration/poses_io.h).
base::Status WriteMultiViewScenario(const MultiViewScenario& scenario, const std::string& dir,
                                    base::JobContext* job = nullptr);

/// Where resources/ lives: $FRINGE_RESOURCE_DIR, else the source tree, else the install prefix.
std::string ResourceDir();

/// Renders the scenario and writes the capture folder (atomically per file; the folder is created).
base::Status WriteScenario(const Scenario& scenario, const std::string& dir,
                           base::JobContext* job = nullptr);

/// Ground truth written by WriteScenario.
base::StatusOr<GroundTruth> ReadGroundTruth(const std::string& dir);

}  // namespace fringe::sim
