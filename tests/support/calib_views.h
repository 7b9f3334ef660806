#pragma once
// Synthetic board views for calibration tests: random board poses that both devices of a rig see
// whole, and their noisy observations.
#include <random>
#include <string>
#include <vector>

#include "core/calib/board.h"
#include "core/calib/camera_calibration.h"
#include "core/geometry/camera.h"
#include "core/geometry/pose.h"
#include "core/pipeline/virtual_calibration.h"

namespace fringe::testing_support {

/// `n` camera_from_board poses that both devices of the rig see whole (pipeline::RandomBoardPoses).
inline std::vector<geometry::Rigid3> MakeBoardPoses(const calib::BoardSpec& board, const geometry::PinholeCamera& cam,
                                                    const geometry::PinholeCamera& proj,
                                                    const geometry::Rigid3& proj_from_cam, int n, std::mt19937* rng) {
  geometry::RigCalibration rig;
  rig.camera = cam;
  rig.projector = proj;
  rig.projector_from_camera = proj_from_cam;
  return pipeline::RandomBoardPoses(board, rig, n, {}, rng);
}

/// The board corners as seen by `device` at device_from_camera · camera_from_board[i], with
/// Gaussian noise of `sigma_px` per coordinate.
inline std::vector<calib::ViewObservations> Observe(const calib::BoardSpec& board, const geometry::PinholeCamera& device,
                                                    const std::vector<geometry::Rigid3>& camera_from_board,
                                                    const geometry::Rigid3& device_from_camera, double sigma_px,
                                                    std::mt19937* rng) {
  std::normal_distribution<double> noise(0, sigma_px);
  std::vector<calib::ViewObservations> views;
  for (size_t i = 0; i < camera_from_board.size(); ++i) {
    calib::ViewObservations v;
    v.name = "view_" + std::to_string(i);
    for (const auto& p : board.ObjectPoints()) {
      Eigen::Vector2d uv;
      if (!device.Project(device_from_camera * (camera_from_board[i] * p), &uv)) continue;
      v.object.push_back(p);
      v.image.push_back(uv + Eigen::Vector2d(noise(*rng), noise(*rng)));
    }
    views.push_back(v);
  }
  return views;
}

}  // namespace fringe::testing_support
