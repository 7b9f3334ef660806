#pragma once
// Synthetic board views for calibration tests: random board poses that both devices of a rig see
// whole, and their noisy observations.
#include <Eigen/Geometry>
#include <random>
#include <string>
#include <vector>

#include "core/calib/board.h"
#include "core/calib/camera_calibration.h"
#include "core/geometry/camera.h"
#include "core/geometry/pose.h"

namespace fringe::testing_support {

/// `n` camera_from_board poses: the board 380–650 mm away, tilted 15–40° about a random axis in
/// the image plane and turned ±20° in its plane, every corner inside both devices' images.
inline std::vector<geometry::Rigid3> MakeBoardPoses(const calib::BoardSpec& board, const geometry::PinholeCamera& cam,
                                                    const geometry::PinholeCamera& proj,
                                                    const geometry::Rigid3& proj_from_cam, int n, std::mt19937* rng) {
  std::uniform_real_distribution<double> unit(0, 1);
  const auto object = board.ObjectPoints();
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  for (const auto& p : object) centre += p / object.size();
  std::vector<geometry::Rigid3> poses;
  for (int attempt = 0; attempt < 10000 && static_cast<int>(poses.size()) < n; ++attempt) {
    const double tilt = (15 + 25 * unit(*rng)) * M_PI / 180, axis = 2 * M_PI * unit(*rng);
    const double spin = (-20 + 40 * unit(*rng)) * M_PI / 180;
    const Eigen::Matrix3d r = (Eigen::AngleAxisd(tilt, Eigen::Vector3d(std::cos(axis), std::sin(axis), 0)) *
                               Eigen::AngleAxisd(spin, Eigen::Vector3d::UnitZ()))
                                  .toRotationMatrix();
    const Eigen::Vector3d where(-60 + 160 * unit(*rng), -50 + 100 * unit(*rng), 380 + 270 * unit(*rng));
    const geometry::Rigid3 pose(r, where - r * centre);
    bool inside = true;
    for (const auto& p : object) {
      Eigen::Vector2d a, b;
      const Eigen::Vector3d in_cam = pose * p;
      if (!cam.Project(in_cam, &a) || !proj.Project(proj_from_cam * in_cam, &b) || a.x() < 5 || a.y() < 5 ||
          a.x() > cam.width - 6 || a.y() > cam.height - 6 || b.x() < 5 || b.y() < 5 || b.x() > proj.width - 6 ||
          b.y() > proj.height - 6) {
        inside = false;
        break;
      }
    }
    if (inside) poses.push_back(pose);
  }
  return poses;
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
