#pragma once
// Ceres cost functors of the calibrations (each has a gradient check in tests/calib).
//
// Intrinsics block (9): fx, aspect (= fy / fx), cx, cy, k1, k2, p1, p2, k3 — the PinholeCamera
// model of core/geometry/camera.h without skew. Pose blocks (6): angle-axis rotation, translation
// (mm), mapping board points into the device: x_dev = R·X + t.
#include <ceres/autodiff_cost_function.h>
#include <ceres/rotation.h>

#include <Eigen/Core>

namespace fringe::calib {

constexpr int kIntrinsicsSize = 9;
constexpr int kPoseSize = 6;

/// Pixel of a point in the device frame (no check for points behind the device).
template <typename T>
void ProjectWithIntrinsics(const T* intr, const T* x, T* uv) {
  const T xn = x[0] / x[2], yn = x[1] / x[2];
  const T r2 = xn * xn + yn * yn;
  const T radial = T(1) + r2 * (intr[4] + r2 * (intr[5] + r2 * intr[8]));
  const T xd = xn * radial + T(2) * intr[6] * xn * yn + intr[7] * (r2 + T(2) * xn * xn);
  const T yd = yn * radial + intr[6] * (r2 + T(2) * yn * yn) + T(2) * intr[7] * xn * yn;
  uv[0] = intr[0] * xd + intr[2];
  uv[1] = intr[0] * intr[1] * yd + intr[3];
}

template <typename T>
void TransformPoint(const T* pose, const T* x, T* out) {
  ceres::AngleAxisRotatePoint(pose, x, out);
  out[0] += pose[3];
  out[1] += pose[4];
  out[2] += pose[5];
}

/// Residual = projected − observed (px) of a board point seen by a device at `pose`.
struct ReprojectionCost {
  ReprojectionCost(const Eigen::Vector3d& object, const Eigen::Vector2d& observed)
      : object_(object), observed_(observed) {}

  template <typename T>
  bool operator()(const T* intr, const T* pose, T* residual) const {
    const T x[3] = {T(object_.x()), T(object_.y()), T(object_.z())};
    T p[3], uv[2];
    TransformPoint(pose, x, p);
    ProjectWithIntrinsics(intr, p, uv);
    residual[0] = uv[0] - T(observed_.x());
    residual[1] = uv[1] - T(observed_.y());
    return true;
  }

  static ceres::CostFunction* Create(const Eigen::Vector3d& object, const Eigen::Vector2d& observed) {
    return new ceres::AutoDiffCostFunction<ReprojectionCost, 2, kIntrinsicsSize, kPoseSize>(
        new ReprojectionCost(object, observed));
  }

  Eigen::Vector3d object_;
  Eigen::Vector2d observed_;
};

/// Residual of a board point seen by device b, whose pose is b_from_a ∘ a_from_board.
struct StereoReprojectionCost {
  StereoReprojectionCost(const Eigen::Vector3d& object, const Eigen::Vector2d& observed)
      : object_(object), observed_(observed) {}

  template <typename T>
  bool operator()(const T* intr_b, const T* b_from_a, const T* a_from_board, T* residual) const {
    const T x[3] = {T(object_.x()), T(object_.y()), T(object_.z())};
    T in_a[3], in_b[3], uv[2];
    TransformPoint(a_from_board, x, in_a);
    TransformPoint(b_from_a, in_a, in_b);
    ProjectWithIntrinsics(intr_b, in_b, uv);
    residual[0] = uv[0] - T(observed_.x());
    residual[1] = uv[1] - T(observed_.y());
    return true;
  }

  static ceres::CostFunction* Create(const Eigen::Vector3d& object, const Eigen::Vector2d& observed) {
    return new ceres::AutoDiffCostFunction<StereoReprojectionCost, 2, kIntrinsicsSize, kPoseSize, kPoseSize>(
        new StereoReprojectionCost(object, observed));
  }

  Eigen::Vector3d object_;
  Eigen::Vector2d observed_;
};

}  // namespace fringe::calib
