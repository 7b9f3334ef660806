#pragma once
// Board detection on omnidirectional images, where a board near the rim of a fisheye is bent
// too much for the chessboard detector: the detector on the image itself first, then on
// perspective views of the image through a first model (a previous calibration, or an
// equidistant guess from the image circle and the lens's field of view), each corner mapped back
// through the model and refined in the original image (cornerSubPix), so the guess's error does
// not stay in the corners.

#include <opencv2/core.hpp>
#include <string>

#include "core/base/status.h"
#include "core/calib/board.h"
#include "core/geometry/omni_camera.h"

namespace fringe::calib {

struct OmniDetectionOptions {
  DetectionOptions detection;
  /// The model to rectify with; null = an equidistant guess from the image circle and fov_deg.
  const geometry::CameraModel* model = nullptr;
  double fov_deg = 185;        ///< the lens's field of view, for the guess
  double view_fov_deg = 120;   ///< each perspective view's field of view (a close board spans 90°)
  int view_size = 640;         ///< each perspective view's side, px
  bool try_direct = true;      ///< the plain detector on the image first (false: rectified views only)
  bool Check(std::string* why) const;
};

/// How the board was found: "direct" or "rectified view (yaw Y°, pitch P°)".
struct OmniDetection {
  BoardDetection board;
  std::string how;
};

/// kNoSignal naming both tries when neither finds the board.
base::StatusOr<OmniDetection> DetectBoardOmni(const cv::Mat& image, const BoardSpec& spec, const OmniDetectionOptions& options = {});

/// The image circle of a fisheye or mirror image: the largest bright blob's enclosing circle
/// (false when the image has none, e.g. a full-frame lens: then the caller assumes the centre).
bool FindImageCircle(const cv::Mat& grey, cv::Point2d* centre, double* radius);

}  // namespace fringe::calib
