#pragma once
// Point clouds and triangle meshes as plain data shared by reconstruct, mesh, sim and the UI.

#include <Eigen/Core>

#include <array>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

namespace fringe::geometry {

/// Points in millimetres. Organized clouds keep one entry per camera pixel (row-major,
/// width × height) with NaN positions where nothing was reconstructed; unorganized clouds have
/// height 1. Optional attributes are empty or have one entry per point.
struct PointCloud {
  int width = 0;
  int height = 0;
  std::vector<Eigen::Vector3f> points;
  std::vector<Eigen::Vector3f> normals;
  std::vector<std::array<uint8_t, 3>> colors;  ///< RGB
  std::vector<float> quality;                  ///< 0..1, higher is better
  /// The projector pixel (u^p, v^p) that lit each point (NaN for a direction not decoded): with
  /// the projector fixed to the object, equal projector coordinates in two views are the same
  /// surface point (phase_shifting.md §11).
  std::vector<Eigen::Vector2f> projector;

  bool organized() const { return height > 1 && static_cast<size_t>(width) * height == points.size(); }
  size_t size() const { return points.size(); }
  static bool IsValid(const Eigen::Vector3f& p) { return std::isfinite(p.x()); }
  size_t CountValid() const {
    size_t n = 0;
    for (const auto& p : points) n += IsValid(p);
    return n;
  }
  /// Coordinates beyond this many mm are no measurement: kd-tree arithmetic (FLANN in PCL)
  /// overflows and asserts on them.
  static constexpr float kMaxCoordinateMm = 1e6f;
  /// Points that are neither invalid (NaN x marks a missing point) nor finite within
  /// ±kMaxCoordinateMm on every axis: a corrupt file's, to be refused before any search sees them.
  size_t CountImplausible() const {
    size_t n = 0;
    for (const auto& p : points)
      n += IsValid(p) && !(p.allFinite() && p.cwiseAbs().maxCoeff() <= kMaxCoordinateMm);
    return n;
  }
  /// A copy with the invalid points removed (unorganized).
  PointCloud Compacted() const {
    PointCloud out;
    for (size_t i = 0; i < points.size(); ++i) {
      if (!IsValid(points[i])) continue;
      out.points.push_back(points[i]);
      if (!normals.empty()) out.normals.push_back(normals[i]);
      if (!colors.empty()) out.colors.push_back(colors[i]);
      if (!quality.empty()) out.quality.push_back(quality[i]);
      if (!projector.empty()) out.projector.push_back(projector[i]);
    }
    out.width = static_cast<int>(out.points.size());
    out.height = 1;
    return out;
  }
};

/// A triangle mesh: vertices with attributes and faces indexing them (counter-clockwise seen from
/// the side the normals point to).
struct TriangleMesh {
  PointCloud vertices;
  std::vector<std::array<int, 3>> faces;
  /// The length unit a file declared ("mm", "cm", "m", "in"; empty when it declared none). Readers
  /// keep the numbers as written; writers always write millimetres.
  std::string units;
};

}  // namespace fringe::geometry
