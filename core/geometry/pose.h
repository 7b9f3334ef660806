#pragma once
// Rigid transforms named target_from_source: x_in_target = target_from_source * x_in_source.

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace fringe::geometry {

/// A rotation + translation. Units follow the data (the project uses millimetres).
struct Rigid3 {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();

  Rigid3() = default;
  Rigid3(const Eigen::Matrix3d& r, const Eigen::Vector3d& t) : rotation(r), translation(t) {}

  Eigen::Vector3d operator*(const Eigen::Vector3d& x) const { return rotation * x + translation; }
  /// (a_from_b * b_from_c) = a_from_c.
  Rigid3 operator*(const Rigid3& other) const {
    return {rotation * other.rotation, rotation * other.translation + translation};
  }
  Rigid3 Inverse() const {
    const Eigen::Matrix3d rt = rotation.transpose();
    return {rt, -rt * translation};
  }
  /// Position of the source frame's origin... i.e. the centre of `source` seen from `target`.
  Eigen::Vector3d SourceOriginInTarget() const { return translation; }
  /// Position of the target frame's origin seen in the source frame (e.g. camera centre).
  Eigen::Vector3d TargetOriginInSource() const { return -rotation.transpose() * translation; }

  /// A transform that places a device at `position` looking at `target` with `up` roughly up.
  /// Returns device_from_world for a camera convention (+Z forward, +Y down, +X right).
  static Rigid3 LookAt(const Eigen::Vector3d& position, const Eigen::Vector3d& target,
                       const Eigen::Vector3d& up = Eigen::Vector3d(0, -1, 0));
};

inline Rigid3 Rigid3::LookAt(const Eigen::Vector3d& position, const Eigen::Vector3d& target,
                             const Eigen::Vector3d& up) {
  const Eigen::Vector3d z = (target - position).normalized();
  const Eigen::Vector3d x = (-up).cross(z).normalized();  // camera +Y is down, so image up is -Y
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Matrix3d world_from_device;
  world_from_device.col(0) = x;
  world_from_device.col(1) = y;
  world_from_device.col(2) = z;
  Rigid3 world_from_dev(world_from_device, position);
  return world_from_dev.Inverse();
}

}  // namespace fringe::geometry
