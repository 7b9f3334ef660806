#pragma once
// Files of the Taylor omnidirectional model (docs/file-formats.md):
//  - the project's YAML (OpenCV FileStorage): model: "taylor-omni", image_width, image_height,
//    center [x, y] (x column, y row), affine [c, d, e], taylor [a0, a1, …, aN], inverse
//    [p0, p1, …] with inverse_theta_range [θmin, θmax] and inverse_max_error_px; a calibration adds
//    rms_px, view_rms_px and std_dev;
//  - OCamCalib's calib_results.txt: five data lines after '#' comments — the direct polynomial
//    (count, a0 … aN), the inverse polynomial (count, p0 …), the centre as "row column" (MATLAB's
//    order: the first number is y), the affine "c d e", the size "height width";
//  - py-OCamCalib's calibration JSON: taylor_coefficient [a0, 0, a2, …] with a0 > 0 (its axis is
//    +z), distortion_center [x, y], stretch_matrix [[c, d], [e, 1]] acting on (x, y) in column–row
//    order, inverse_poly (highest power first, θ from its +z axis). It is converted exactly to the
//    toolbox's form (the sensor plane rescaled by 1/c; the same rays for every pixel).
// Counts in a file are not trusted: a count that disagrees with the numbers on its line, or is
// larger than 64, is an error naming the file and the line.

#include <string>

#include "core/base/status.h"
#include "core/geometry/calibration_io.h"
#include "core/geometry/omni_camera.h"

namespace fringe::geometry {

base::StatusOr<TaylorOmniCamera> ReadOcamCalibResults(const std::string& path);
/// Writes calib_results.txt as OCamCalib does (FitInverse is run first when `inverse` is empty).
base::Status WriteOcamCalibResults(const std::string& path, const TaylorOmniCamera& camera);
base::StatusOr<TaylorOmniCamera> ReadPyOcamCalibJson(const std::string& path);

base::StatusOr<TaylorOmniCamera> ReadOmniYaml(const std::string& path);
/// The YAML's fields as a node (a camera of a sensor file, sensor.h); `where` prefixes errors'
/// fields. The inverse polynomial is refitted when the node has none.
base::Status ReadOmniNode(const cv::FileNode& node, const std::string& where, TaylorOmniCamera* camera);
base::Status WriteOmniNode(cv::FileStorage& fs, const TaylorOmniCamera& camera);
base::Status WriteOmniYaml(const std::string& path, const TaylorOmniCamera& camera, const ExtraNodes& extra = {});

/// Any of the three, told apart by content (a JSON object with taylor_coefficient, a YAML with
/// model: taylor-omni, else calib_results.txt). The inverse polynomial is refitted when the file
/// has none.
base::StatusOr<TaylorOmniCamera> ReadOmniCalibration(const std::string& path);

}  // namespace fringe::geometry
