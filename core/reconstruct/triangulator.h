#pragma once
// Camera–projector triangulation (phase_shifting.md §5), in the camera frame (mm).
//
// With the world frame at the camera, the source's H·X = b has rows 1–2 equal to the camera ray
// X = Z·(x_n, y_n, 1), so its third row gives Z in closed form:
//   linear      d = K_c⁻¹(u, v, 1) (distortion ignored),   (u^p E_3 − E_1)·X = F_1 − u^p F_3
//   nonlinear   d from the undistorted camera pixel, same projector row (camera nonlinear,
//               projector linear; E = K_p R, F = K_p t of projector_from_camera)
//   eight-image both u^p and v^p: undistort the projector point to x^p and use
//               (x^p_1 R_3 − R_1)·X = t_1 − x^p_1 t_3
//   iterative   u^p only (4 images in the source): start with v^p = the projector's principal row,
//               solve as eight-image, re-project X into the projector (with its distortion) for a
//               new v^p, re-solve (`iterations` times; one sufficed in the source)
//   cubic       u^p only: with the projector's k1 alone, e = (u^p − c_x)/f_x equals
//               (X/Z)(1 + k1 ((X/Z)² + (Y/Z)²)) in projector coordinates; along the camera ray
//               X = a'Z + b', Y = a''Z + b'' this is O Z³ + P Z² + Q Z + T = 0 (spec §5), solved by
//               Cardano, taking the real root nearest the k1 = 0 solution Z0 = b'/(e − a')
// Horizontal fringes alone use the second projector row (v^p) instead of the first; with both
// directions the methods that need one use the one across the baseline (u^p when the camera sits
// beside the projector, v^p when above or below it).
//
//   auto tri = Triangulator::Create(rig, {});
//   tri->Triangulate(decoded, &cloud, &depth);

#include <opencv2/core.hpp>

#include <memory>
#include <string>
#include <vector>

#include "core/base/status.h"
#include "core/decode/decoder.h"

#include "core/geometry/calibration_io.h"
#include "core/geometry/point_cloud.h"

namespace fringe::reconstruct {

enum class Method { kLinear, kNonlinear, kEightImage, kIterative, kCubic };

/// "linear", "nonlinear", "eight-image", "iterative", "cubic" (the names the CLI, project files and
/// GUI share).
const char* MethodName(Method m);
bool ParseMethod(const std::string& name, Method* m);

/// The method table the CLI's --help, its error messages and the studio's combo box come from.
struct MethodInfo {
  Method method;
  const char* name;   ///< as in MethodName()
  const char* label;  ///< what the studio shows
  const char* help;   ///< tooltip / --help text
  bool needs_both_directions;  ///< needs vertical and horizontal fringes (absolute u and v)
};
const std::vector<MethodInfo>& Methods();
const MethodInfo& MethodInfoFor(Method m);
/// "linear | nonlinear | eight-image | iterative | cubic".
std::string MethodNames(const char* separator = " | ");

struct TriangulationOptions {
  Method method = Method::kNonlinear;
  double min_depth_mm = 1.0;     ///< points nearer than this are dropped (> 0)
  double max_depth_mm = 1.0e5;   ///< and farther than this
  bool compute_normals = true;   ///< normals from the organized grid, facing the camera
  /// Normals are only computed where all 4 grid neighbours lie within this many pixel
  /// footprints (Z/f) of the centre point, so they do not average across steps.
  double normal_max_gap = 8.0;
  int iterations = 2;  ///< iterative method: re-projections of v^p (≥ 1)
  bool Check(std::string* why) const;
};

class Triangulator {
 public:
  /// Precomputes the per-pixel camera rays. Fails with kInvalidArgument for a bad calibration.
  static base::StatusOr<std::shared_ptr<const Triangulator>> Create(
      const geometry::RigCalibration& rig, const TriangulationOptions& options);

  /// Organized cloud (one point per camera pixel, NaN where invalid) with colour from the
  /// texture, quality from the decode, the projector coordinates (u^p, v^p; NaN for a direction
  /// not decoded) and normals; `depth` (optional) gets CV_32F Z in mm.
  /// Fails with kBadInput when the decode's size differs from the calibration's camera, or when
  /// the method needs a fringe direction the captures lack.
  base::Status Triangulate(const decode::DecodeResult& decoded, geometry::PointCloud* cloud,
                           cv::Mat* depth = nullptr) const;

  const geometry::RigCalibration& rig() const { return rig_; }
  const TriangulationOptions& options() const { return options_; }

 private:
  Triangulator() = default;
  /// Depth (camera Z) along the normalized camera ray (dx, dy, 1) for a measured projector
  /// coordinate (u^p when `use_u`, else v^p); NaN when it fails.
  double SolveIterative(double dx, double dy, double coord, bool use_u) const;
  double SolveCubicDepth(double dx, double dy, double coord, bool use_u) const;
  geometry::RigCalibration rig_;
  TriangulationOptions options_;
  cv::Mat rays_;  ///< CV_32FC2 normalized ray (x, y) per pixel (undistorted, or linear)
  Eigen::Matrix<double, 3, 4> projection_;  ///< K_p [R | t]
  /// Per pixel, the projector rows applied to the ray (x, y, 1): E_1·d, E_2·d and E_3·d, so the
  /// per-scan solve is Z = (F_i − u F_3)/(u E_3·d − E_i·d): two multiply-adds and a division.
  cv::Mat row1_dot_, row2_dot_, row3_dot_;
};

/// Normals of an organized cloud from central differences, oriented towards the origin. A pixel's
/// footprint is Z/focal_px, or its range/focal_px with `by_range` (a wide lens: Z ≤ 0 past 90°).
void ComputeOrganizedNormals(double max_gap_footprints, double focal_px, geometry::PointCloud* cloud,
                             bool by_range = false);

struct RayTriangulationOptions {
  double min_range_mm = 1.0;    ///< points nearer than this along their ray are dropped (> 0)
  double max_range_mm = 1.0e5;  ///< and farther than this
  bool compute_normals = true;
  double normal_max_gap = 8.0;  ///< as TriangulationOptions, in the pixel's angular footprints
  int iterations = 2;           ///< one fringe direction: re-projections of the other (≥ 1)
  bool Check(std::string* why) const;
};

/// Camera–projector triangulation for any camera model (a fisheye, a mirror camera beyond 180°):
/// the pixel's unit ray d (`rays`, CV_32FC3 camera frame, NaN where the model has none, e.g.
/// TaylorOmniCamera::RayMap) meets the projector plane of its measured coordinate, X = λ d with
///   λ = (t_i − x^p_i t_3) / ((x^p_i R_3 − R_i)·d),  λ > 0,
/// x^p the undistorted projector point (both lens models). With both directions decoded, x^p comes
/// from (u^p, v^p) and the plane is the across-baseline one's; with one, the other coordinate
/// starts at the principal point and is re-projected `iterations` times (the iterative method).
/// Same cloud as Triangulator::Triangulate (normals by range); `range` (optional) gets CV_32F λ.
/// Fails with kBadInput when the sizes differ or no direction was decoded, kInvalidArgument for
/// a bad projector or options.
base::Status TriangulateRays(const cv::Mat& rays, const geometry::PinholeCamera& projector,
                             const geometry::Rigid3& projector_from_camera, const decode::DecodeResult& decoded,
                             const RayTriangulationOptions& options, geometry::PointCloud* cloud,
                             cv::Mat* range = nullptr);

}  // namespace fringe::reconstruct
