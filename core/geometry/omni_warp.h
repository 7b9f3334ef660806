#pragma once
// Images from an omnidirectional camera's image through its Taylor model (omni_taylor.md §4):
// a perspective view of a chosen direction (a > 180° view cannot be one perspective image), and
// the panoramic unwarp of a catadioptric image (the annulus between two radii around the centre,
// unrolled), both as OCamCalib's examples make them by default.

#include <opencv2/core.hpp>

#include "core/base/status.h"
#include "core/geometry/camera.h"
#include "core/geometry/omni_camera.h"

namespace fringe::geometry {

struct PerspectiveViewOptions {
  cv::Size size;              ///< output size; empty = the camera's image size
  double scale = 4;           ///< focal length = output width / scale (OCamCalib's sf)
  double fov_deg = 0;         ///< > 0: horizontal field of view instead of `scale`
  double yaw_deg = 0;         ///< view direction: turn about the camera's y axis (right is positive)
  double pitch_deg = 0;       ///< … then about its x axis (down is positive)
  bool Check(std::string* why) const;
};

struct PanoramaOptions {
  int width = 1200, height = 400;  ///< OCamCalib's example: 1200 x 400
  double r_min = 20, r_max = 470;  ///< radii (px) of the annulus; row 0 shows r_max
  bool Check(std::string* why) const;
};

/// The sampling maps (CV_32FC1 x and y, for cv::remap) of a perspective view; `view` (optional)
/// gets the virtual pinhole camera and `camera_from_view` the rotation of its frame.
base::Status PerspectiveViewMaps(const TaylorOmniCamera& camera, const PerspectiveViewOptions& options, cv::Mat* map_x,
                                 cv::Mat* map_y, PinholeCamera* view = nullptr, Eigen::Matrix3d* camera_from_view = nullptr);
/// The panorama's maps: column j looks at angle −2πj/width around the centre, row i at radius
/// r_max − (r_max − r_min)·i/height (OCamCalib's create_panoramic_undistortion_LUT).
base::Status PanoramaMaps(const TaylorOmniCamera& camera, const PanoramaOptions& options, cv::Mat* map_x, cv::Mat* map_y);

/// `image` must have the camera's size (else kBadInput naming both sizes); bilinear, black outside.
base::StatusOr<cv::Mat> RenderPerspectiveView(const cv::Mat& image, const TaylorOmniCamera& camera,
                                              const PerspectiveViewOptions& options);
base::StatusOr<cv::Mat> RenderPanorama(const cv::Mat& image, const TaylorOmniCamera& camera, const PanoramaOptions& options);

}  // namespace fringe::geometry
