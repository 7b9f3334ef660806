#pragma once
// Board detection on omnidirectional images, where a board near the rim of a fisheye is bent
// too much for the chessboard detector: the detector on the image itself first, then on
// perspective views of the image through a first model (a previous calibration, or an
// equidistant guess from the image circle and the lens's field of view), each corner mapped back
// through the model and refined in the original image (cornerSubPix), so the guess's error does
// not stay in the corners.

#include <opencv2/core.hpp>
#include <string>
#include <vector>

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

/// A chessboard the detectors miss (a board without a white border, glare, a strong bend), from
/// a user's clicks on its four outer corners, as OCamCalib's manual extraction asks: corner id 0,
/// the end of the first row (cols − 1), the last corner (cols·rows − 1) and the start of the last
/// row ((rows − 1)·cols). The clicks become rays through `options.model` (a pinhole lens: any
/// pinhole, the homography on the image plane does not depend on K; null: the equidistant guess
/// from the image circle, or the image plane when there is none — a board in a dark room can pass
/// for an image circle, so name the lens when it is known); on the plane
/// facing their mean ray, a homography from the board's grid predicts every corner, which is
/// mapped back and refined with cornerSubPix in the image; a homography fitted to the refined
/// corners predicts them again for a second refinement. Corners without structure (glare, a
/// shadow: the structure tensor's smaller eigenvalue under 15 % of the median) are left out. The
/// result is checked: each square's
/// centre must be dark or light as a chessboard's alternate (≥ 90 % of them), and the refined
/// corners must fit one homography on that plane to within a quarter of their spacing (+ 1 px).
/// kBadInput: not a chessboard, a click outside the image or without a ray, four clicks that are
/// not a convex quadrilateral; kNoSignal: the checks fail (the clicks are not on this board's
/// outer corners, or in another order), or the board runs past the image circle's rim.
base::StatusOr<OmniDetection> DetectBoardFromOuterCorners(const cv::Mat& image, const BoardSpec& spec,
                                                          const std::vector<Eigen::Vector2d>& clicks,
                                                          const OmniDetectionOptions& options = {});

/// The image circle of a fisheye or mirror image: the largest bright blob's enclosing circle
/// (false when the image has none, e.g. a full-frame lens: then the caller assumes the centre).
bool FindImageCircle(const cv::Mat& grey, cv::Point2d* centre, double* radius);

}  // namespace fringe::calib
