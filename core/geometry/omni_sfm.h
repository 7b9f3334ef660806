#pragma once
// Two-view structure from motion with omnidirectional cameras (omni_taylor.md §5): matches
// between two images -> unit-sphere rays (each camera's CameraModel) -> the essential matrix by
// the normalised eight-point algorithm on p2ᵀ E p1 = 0 -> the nearest essential matrix (two equal
// singular values, one zero) -> of its four (R, t), the one that puts the points at positive depth
// *along the rays* (λ1, λ2 > 0; not z > 0, since a view beyond 180° sees points behind its image
// plane) -> triangulation (midpoint of the two rays) -> metric scale from one known length. The
// evaluation: planes fitted to labelled groups of points and the angles between them.

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "core/base/status.h"
#include "core/geometry/omni_camera.h"
#include "core/geometry/pose.h"
#include "core/geometry/triangulation.h"

namespace fringe::geometry {

struct TwoViewOptions {
  /// Matches whose ray misses the epipolar plane by more than this are outliers after the first
  /// estimate; the essential matrix is estimated again without them (0 = keep all).
  double max_epipolar_deg = 0.5;
  bool Check(std::string* why) const;
};

struct TwoViewResult {
  Eigen::Matrix3d essential = Eigen::Matrix3d::Zero();
  Rigid3 second_from_first;             ///< |t| = 1 until ScaleTwoView
  std::vector<Eigen::Vector3d> points;  ///< in the first camera's frame; NaN where not triangulated
  std::vector<bool> inlier;
  int inliers = 0;
  double epipolar_rms_deg = 0;  ///< of the inliers: the angle between a ray and the other's epipolar plane
  double scale = 1;             ///< applied by ScaleTwoView
};

/// `rays1[i]` and `rays2[i]` (unit or not) are one match. Fails with kBadInput for fewer than 8
/// matches, different counts, or rays that do not fix E (all on one plane through both centres),
/// and kNoSignal when no (R, t) puts most points in front of both cameras.
base::StatusOr<TwoViewResult> RelativePoseFromRays(const std::vector<Eigen::Vector3d>& rays1,
                                                   const std::vector<Eigen::Vector3d>& rays2,
                                                   const TwoViewOptions& options = {});

/// Scales the points and the translation so that points i and j lie `length` apart.
base::Status ScaleTwoView(int i, int j, double length, TwoViewResult* result);

struct PlaneGroupFit {
  std::string label;
  int points = 0;
  Plane plane;
  double rms = 0;  ///< point-to-plane distance
};

/// One plane per label (labels[i] names point i's group; empty labels are skipped), each from
/// at least 3 valid points.
std::vector<PlaneGroupFit> FitPlaneGroups(const std::vector<Eigen::Vector3d>& points, const std::vector<std::string>& labels);
/// The angle between two planes, in [0, 90] degrees (a fitted normal has no side: a dihedral of
/// 94.6° reads 85.4°; its distance from 90° is the same).
double PlaneAngleDeg(const Plane& a, const Plane& b);

/// Matches between two images as a file holds them: "x1 y1 x2 y2 [label]" per line (spaces,
/// tabs or commas), '#' comments; the label names a plane's group.
struct ImageMatches {
  std::vector<Eigen::Vector2d> first, second;
  std::vector<std::string> labels;
};
/// Reads a match file; errors name the file and line ("m.txt:4: expected 'x1 y1 x2 y2
/// [label]'"), an empty file and more than 1 000 000 matches.
base::StatusOr<ImageMatches> ReadMatchFile(const std::string& path);

/// A two-view session: the matches' pixels through each camera's model to rays, the relative pose
/// and points, the metric scale from one known length (when `known` is set: match indices i, j
/// and their distance in mm), the labelled groups' planes.
struct KnownLength {
  int i = -1, j = -1;
  double length_mm = 0;
};
struct TwoViewSession {
  TwoViewResult views;
  std::vector<PlaneGroupFit> planes;
  bool metric = false;  ///< scaled by a known length
};
/// Fails naming the match that lies outside a camera model, and as RelativePoseFromRays and
/// ScaleTwoView do.
base::StatusOr<TwoViewSession> RunTwoViewSession(const CameraModel& first, const CameraModel& second,
                                                 const ImageMatches& matches, const TwoViewOptions& options,
                                                 const std::optional<KnownLength>& known);

}  // namespace fringe::geometry
