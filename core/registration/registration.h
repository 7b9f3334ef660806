#pragma once
// Multi-view registration and merging (phase_shifting.md §11): scans of one object, each in its
// own frame (mm), brought into the first scan's frame and merged into one de-duplicated model.
//
// Three ways to pair the views:
//   phase     the projector stays fixed to the object while the camera moves, so points lit by the
//             same projector pixel (u^p, v^p) in two views are the same surface point: 3D–3D pairs
//             (sub-pixel, by a local fit of the other view's points around that projector
//             coordinate) give the pose by Umeyama, with robust re-weighting; then a PCL ICP pass
//   icp       the scans are roughly aligned already (a turntable's small steps): PCL ICP alone
//   features  arbitrary scans: FPFH features on a thinned copy, RANSAC (PCL's prerejective sample
//             consensus) for the coarse pose, then ICP
// Every view pair with enough overlap becomes an edge; the first scan is the world frame; a
// maximum spanning tree over the edges (most pairs first) initialises the poses, and a global
// alignment (all edges' pairs at once, Ceres with a robust loss; for icp/features the pairs are
// re-found at each round — a simultaneous ICP) spreads the error over all views. A view without an
// edge to the registered ones stays unregistered (reported, never aligned badly).
//
//   std::vector<ScanView> scans = ...;            // clouds in their own frames
//   auto r = registration::RegisterViews(scans, {});
//   registration::MergeViews(scans, r->views, {}, &merged);

#include <string>
#include <vector>

#include "core/base/job.h"
#include "core/base/status.h"
#include "core/geometry/point_cloud.h"
#include "core/geometry/pose.h"

namespace fringe::registration {

enum class Method { kPhase, kIcp, kFeatures };
/// "phase", "icp", "features" (the CLI's names).
const char* MethodName(Method method);
base::StatusOr<Method> ParseMethod(const std::string& name);

struct ScanView {
  std::string name;           ///< shown in reports and written to poses.json
  geometry::PointCloud cloud; ///< mm, the view's own frame; invalid (NaN) points are ignored
};

struct RegistrationOptions {
  Method method = Method::kPhase;
  // phase: pairs by projector coordinate
  double projector_radius_px = 1.5;  ///< the other view's points within this projector distance are fitted
                                     ///< (widened where it has fewer than ~12 points per that disc)
  size_t max_pairs_per_edge = 20000; ///< pairs kept per view pair (an even subsample)
  bool refine_icp = true;            ///< phase: a PCL ICP pass after Umeyama (pairwise)
  // icp / features
  double icp_voxel_mm = 1.0;          ///< ICP and the global alignment run on clouds thinned to this voxel
  double icp_max_distance_mm = 3.0;   ///< ICP's correspondence gate (a second pass at a quarter of it)
  int icp_iterations = 20;
  double feature_voxel_mm = 3.0;      ///< features: thinning for normals + FPFH
  int ransac_iterations = 1000;
  // which view pairs count
  double min_overlap = 0.1;  ///< fraction of the smaller view's points with a partner in the other
  size_t min_pairs = 300;    ///< and at least this many pairs
  // global alignment
  bool global = true;
  int global_rounds = 3;     ///< icp/features: rounds of re-found pairs + joint solve
  size_t global_pairs_per_edge = 4000;  ///< icp/features: closest-point pairs per view pair in each round
  /// Pairs farther apart than this after alignment are outliers (mm; 0 = 4 × the median residual,
  /// at least 0.2 mm).
  double outlier_mm = 0;
  int threads = 0;  ///< 0 = all cores
  /// Positive, finite sizes and distances; counts of at least one (pairs: three); `why` names the field.
  bool Check(std::string* why) const;
};

/// One view's outcome.
struct ViewPose {
  std::string name;
  bool registered = false;
  geometry::Rigid3 world_from_view;  ///< world = the first scan's frame
  double rms_mm = 0;       ///< residual of its pairs with the views it is joined to, after the global alignment
  double overlap = 0;      ///< its best edge's overlap (fraction of the smaller view)
  size_t pairs = 0;        ///< pairs over all its edges
  int anchor = -1;         ///< the view it was first placed against (-1 for the world view)
  std::string reason;      ///< why it stayed unregistered
};

/// A view pair that overlaps enough.
struct Edge {
  int a = 0, b = 0;
  geometry::Rigid3 a_from_b;
  size_t pairs = 0;
  double overlap = 0;
  double rms_mm = 0;  ///< pairwise, before the global alignment
};

struct RegistrationResult {
  std::vector<ViewPose> views;
  std::vector<Edge> edges;
  double seconds = 0;
  double pairing_seconds = 0;  ///< finding pairs and pairwise poses
  double global_seconds = 0;
};

/// Fails with kBadInput (naming the scan) for fewer than two scans, a scan without valid points,
/// or — for the phase method — a scan without projector coordinates in both directions.
base::StatusOr<RegistrationResult> RegisterViews(const std::vector<ScanView>& scans,
                                                 const RegistrationOptions& options = {},
                                                 base::JobContext* job = nullptr);

struct MergeOptions {
  double voxel_mm = 0;   ///< de-duplication cell; 0 = 2 × the first scan's median point spacing
  bool poisson = false;  ///< also a Poisson surface (PCL) of the merged points
  int poisson_depth = 9;  ///< octree depth of the Poisson surface, 1..16
  bool Check(std::string* why) const;
};

struct MergeResult {
  geometry::PointCloud points;   ///< one averaged point per occupied voxel (normals, colours averaged)
  geometry::TriangleMesh surface; ///< Poisson surface (empty unless asked), trimmed to the data
  double voxel_mm = 0;
  size_t input_points = 0;
};

/// The registered views in the world frame, merged: points of all views falling in the same voxel
/// are averaged into one. Unregistered views are left out.
base::StatusOr<MergeResult> MergeViews(const std::vector<ScanView>& scans, const std::vector<ViewPose>& poses,
                                       const MergeOptions& options = {});

/// Per point of each scan (its `cloud.points` order): the distance in mm to the nearest point of the
/// other registered views, all in the world frame (their copies thinned to `voxel_mm`); NaN where
/// none lies within `max_distance_mm`, for invalid points and for unregistered views. What the
/// studio colours the registered views by.
std::vector<std::vector<float>> PointResiduals(const std::vector<ScanView>& scans, const std::vector<ViewPose>& poses,
                                               double max_distance_mm = 2.0, double voxel_mm = 0.5);

/// Median distance from a point to its nearest neighbour (a sample of up to 2000 points).
double MedianSpacing(const geometry::PointCloud& cloud);

/// Rotation angle of `r` in degrees.
double RotationAngleDeg(const Eigen::Matrix3d& r);

}  // namespace fringe::registration
