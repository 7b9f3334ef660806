#pragma once
// Camera / projector / rig calibrations in OpenCV FileStorage YAML (loadable by cv::FileStorage).
//
// A rig file (docs/file-formats.md):
//   camera:    { image_width, image_height, camera_matrix (3x3), distortion_coefficients (1x5) }
//   projector: { same fields }
//   projector_from_camera: { rotation (3x3), translation (3x1, mm) }
// A single-device file has the device fields at the top level.

#include <functional>
#include <opencv2/core/persistence.hpp>
#include <string>

#include "core/base/status.h"
#include "core/geometry/camera.h"
#include "core/geometry/pose.h"

namespace fringe::geometry {

/// A calibrated camera + projector pair. Points are in millimetres in the camera frame.
struct RigCalibration {
  PinholeCamera camera;
  PinholeCamera projector;
  Rigid3 projector_from_camera;

  bool Check(std::string* why) const;
};

/// A camera + projector calibration: ReadSensorCalibration(path, camera-projector) (sensor.h) as
/// the pair; another kind of sensor file is refused naming its kind.
base::StatusOr<RigCalibration> ReadRigCalibration(const std::string& path);
/// `extra` (optional) writes more top-level nodes (e.g. a calibration's standard deviations).
using ExtraNodes = std::function<void(cv::FileStorage&)>;

/// Opens an OpenCV YAML/XML/JSON file safely and calls fn(root): only a regular file of at most
/// 16 MB, nesting at most 64 levels (FileStorage recurses), parse errors as kBadInput naming the
/// file (an empty file, a folder, /dev/null each say what they are).
base::Status ReadStorage(const std::string& path, const std::function<base::Status(const cv::FileNode&)>& fn);
/// Writes an OpenCV YAML file atomically: fn fills the storage in memory, then the text is
/// written with every write checked (a full disk is an error, never a truncated file).
base::Status WriteStorage(const std::string& path, const std::function<void(cv::FileStorage&)>& fn);
/// WriteSensorCalibration of SensorCalibration::FromRig(rig).
base::Status WriteRigCalibration(const std::string& path, const RigCalibration& rig, const ExtraNodes& extra = {});

// Nodes of these files, for the readers of files that hold cameras (sensor.cc). `where` prefixes
// every error's field ("cameras[1].").
/// A matrix `name` of `parent` (rows/cols 0: any size up to 4096 numbers); the header's size is
/// checked before OpenCV allocates for it.
base::Status ReadMatrixNode(const cv::FileNode& parent, const std::string& name, int rows, int cols, cv::Mat* out,
                            const std::string& where);
base::Status ReadPinholeNode(const cv::FileNode& node, const std::string& where, PinholeCamera* camera);
void WritePinholeNode(cv::FileStorage& fs, const PinholeCamera& camera);
/// { rotation (3x3), translation (3x1, mm) } named `name` of `parent`.
base::Status ReadPoseNode(const cv::FileNode& parent, const std::string& name, const std::string& where, Rigid3* pose);
void WritePoseNode(cv::FileStorage& fs, const std::string& name, const Rigid3& pose);
/// An orthonormal rotation, a finite translation within 1 km and, with `baseline`, not zero.
bool CheckPose(const Rigid3& pose, bool baseline, std::string* why);

base::StatusOr<PinholeCamera> ReadCameraCalibration(const std::string& path);
base::Status WriteCameraCalibration(const std::string& path, const PinholeCamera& camera, const ExtraNodes& extra = {});

}  // namespace fringe::geometry
