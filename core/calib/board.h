#pragma once
// Calibration boards: a spec string shared by the CLI, files and the GUI, the board's corner
// positions, detection in an image, and drawings of the board (for the virtual scanner and for
// printing at true scale).
//
// Spec strings (sizes in mm; `x` separates columns and rows):
//   chessboard:9x6:25mm                 9 x 6 *inner* corners, 25 mm squares
//   circles:4x11:20mm                   OpenCV asymmetric circle grid, 4 x 11 circles, 20 mm
//                                       diagonal spacing (OpenCV's squareSize convention)
//   charuco:7x5:30mm:22mm[:DICT_5X5_100] 7 x 5 *squares*, 30 mm squares, 22 mm markers
//
// Board frame: origin at the first corner, x along a row, y down the columns, z = 0 on the board
// (into the board for a right-handed frame), millimetres.
#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "core/base/status.h"

namespace fringe::calib {

enum class BoardType { kChessboard, kCircles, kCharuco };

struct BoardSpec {
  BoardType type = BoardType::kChessboard;
  int cols = 9;            ///< inner corners / circles / squares along x
  int rows = 6;            ///< … along y
  double square_mm = 25;   ///< square size, or the circle grid's spacing
  double marker_mm = 0;    ///< ChArUco marker side
  std::string dictionary = "DICT_5X5_100";  ///< ChArUco marker dictionary

  static base::StatusOr<BoardSpec> Parse(const std::string& text);
  std::string ToString() const;
  bool Check(std::string* why) const;

  /// Every detectable point of the board in the board frame, indexed as detections' `ids`.
  std::vector<Eigen::Vector3d> ObjectPoints() const;
  int PointCount() const;
  /// Board extent (the whole printed area, margins excluded), mm.
  Eigen::Vector2d SizeMm() const;
};

/// Points found in one image: `image_points[i]` is object point `ids[i]`.
struct BoardDetection {
  std::vector<int> ids;
  std::vector<Eigen::Vector2d> image_points;
  bool Complete(const BoardSpec& spec) const { return static_cast<int>(ids.size()) == spec.PointCount(); }
};

struct DetectionOptions {
  /// cornerSubPix (window: a third of the corner spacing, at most `subpixel_window`) after the
  /// chessboard detector (findChessboardCornersSB with CALIB_CB_ACCURACY) and after ChArUco's
  /// interpolation. On the real SLStudio captures it lowers the camera calibration's RMS from 0.350
  /// to 0.340 px; on the virtual rig's sharp renders it raises the chessboard corner error from 0.082
  /// to 0.142 px, which is why it is an option. ChArUco on a warped drawing: worst corner error 0.77
  /// px without, below 0.35 px with it (tests/calib).
  bool refine_corners = true;
  int subpixel_window = 5;  ///< half window of cornerSubPix, px
  /// ChArUco: minimum interpolated corners for a usable view (chessboards must be complete).
  int min_charuco_corners = 6;
  /// A live preview's search (chessboards): OpenCV's classic detector with its fast check, else
  /// the SB detector once without its accuracy pass; no exhaustive retry, no wrong-size
  /// diagnosis, no cornerSubPix. On a rendered 1280x1024 board image (bench/: BM_DetectBoard)
  /// it takes ~4 ms with the board and ~0.2 s without, against ~0.9 s and ~2 s for the full
  /// search; corners within a pixel: for showing, not for calibrating.
  bool quick = false;
  /// subpixel_window in [1, 50], min_charuco_corners at least 4; `why` names the field.
  bool Check(std::string* why) const;
};

/// Finds the board in a grey (8-bit or 16-bit) image. Fails with kNoSignal and a specific message
/// ("no 9x6 chessboard found", "found 35 inner corners, expected 9x6 = 54") when it is not there.
base::StatusOr<BoardDetection> DetectBoard(const cv::Mat& image, const BoardSpec& spec,
                                           const DetectionOptions& options = {});

/// The board as an image: `px_per_mm` resolution, `margin_mm` white border; 8-bit grey (white 255).
/// `board_from_pixel` (optional) gets the 2x3 affine map from image pixel to board mm.
cv::Mat DrawBoard(const BoardSpec& spec, double px_per_mm, double margin_mm, cv::Mat* board_from_pixel = nullptr);

/// A printable SVG at true scale (mm units), written atomically.
base::Status WriteBoardSvg(const BoardSpec& spec, double margin_mm, const std::string& path);

}  // namespace fringe::calib
