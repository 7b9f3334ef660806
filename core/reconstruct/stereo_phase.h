#pragma once
// Combined phase shifting + stereo (phase_shifting.md §8): two calibrated cameras and a projector
// that needs no calibration. Each camera decodes the absolute phase in two directions, as
// projector coordinates (u^p, v^p); the phases only guide the matching, so the projector's gamma
// and pattern errors, which both cameras see at the same surface point, cancel.
//
// Matching a left pixel: the right position whose two phases equal the left pixel's, found
// through the right camera's inverse projector map (decode/inverse_map.h: homography quads, so
// sub-pixel by interpolating the phase maps), kept only
//   - inside the epipolar band: its distance to the left pixel's epipolar curve (the line in
//     undistorted coordinates) ≤ half of `epipolar_band_px`;
//   - left–right consistent: the right position's phases, looked up in the left inverse map, lead
//     back to within `consistency_px` of the left pixel.
// Triangulation: both pixels undistorted by their camera's nonlinear model, then the midpoint of
// the common perpendicular of the two rays (camera-left frame, mm).

#include <opencv2/core.hpp>

#include "core/base/status.h"
#include "core/decode/decoder.h"
#include "core/decode/inverse_map.h"
#include "core/geometry/sensor.h"
#include "core/geometry/point_cloud.h"

namespace fringe::reconstruct {

struct StereoPhaseOptions {
  double epipolar_band_px = 4.0;  ///< full width of the band searched around the epipolar curve (rows)
  double consistency_px = 1.0;    ///< left–right round trip tolerance (left pixels)
  double max_ray_gap_mm = 2.0;    ///< the two rays must pass this close (a wrong match does not)
  decode::InverseMapOptions inverse;
  bool Check(std::string* why) const;
};

struct StereoPhaseReport {
  long candidates = 0;      ///< left pixels with both projector coordinates
  long no_match = 0;        ///< … whose phases the right camera never saw
  long off_epipolar = 0;    ///< … matched outside the epipolar band
  long inconsistent = 0;    ///< … failing the left–right check
  long ray_gap = 0;         ///< … whose rays pass too far apart
  long matched = 0;         ///< triangulated points
  double epipolar_rms_px = 0;  ///< distance of the kept matches to their epipolar curve
};

/// Each camera's undistorted normalized ray (x, y) at every pixel (CV_32FC2), made once per rig and
/// shared by every pair matched with it: undistorting each pixel again would dominate the matching.
/// Sub-pixel positions are interpolated bilinearly (distortion is smooth over a pixel).
///
/// With them, a common rectification of the pair, for matchers that search along epipolar lines:
/// both cameras' rays rotated into one frame whose x axis is the baseline, seen through one
/// pinhole (focal length f, principal row cy) with each view's own principal column, so that a
/// row of one rectified view is the same epipolar line in the other. Only resampling uses it: the
/// maps say which original pixel each rectified pixel looks at (through each camera's nonlinear
/// model), and a rectified position (x, y) of either view is the exact ray
/// rect_from_leftᵀ · ((x − cx) / f, (y − cy) / f, 1) in the left camera's frame.
struct StereoRectification {
  Eigen::Matrix3d rect_from_left = Eigen::Matrix3d::Identity();
  double f = 0, cy = 0, cx_left = 0, cx_right = 0;
  cv::Mat left_from_rect, right_from_rect;  ///< CV_32FC2, rectified size: the original pixel; NaN where none
  cv::Mat left_to_rect;                     ///< CV_32FC2, left size: each left pixel's rectified position
  bool empty() const { return left_to_rect.empty(); }
};
struct StereoRays {
  cv::Mat left, right;
  StereoRectification rect;  ///< empty unless made by MakeStereoRays (TriangulateStereoPhase needs none)
};
/// The rays and the rectification.
StereoRays MakeStereoRays(const geometry::StereoPair& stereo);
/// The ray of `rays` at sub-pixel (x, y); false outside or where the model has no inverse.
bool RayAt(const cv::Mat& rays, double x, double y, Eigen::Vector2d* ray);
/// Bilinear sample of a CV_32F map at (x, y); false outside or where a neighbour is NaN.
bool SampleMap(const cv::Mat& map, double x, double y, double* value);
/// The parameters (a, b) of the closest points a·d1 and c2 + b·d2 of two rays; false when parallel.
bool ClosestOnRays(const Eigen::Vector3d& d1, const Eigen::Vector3d& d2, const Eigen::Vector3d& c2, Eigen::Vector2d* ab);

// The output both two-camera matchers write (stereo_phase.cc, stereo_visibility.cc).
namespace stereo_output {
/// The organized cloud on the left camera's grid, sized once (each row is reset by MatchRow).
void Prepare(cv::Size left, geometry::PointCloud* cloud);
/// Resets row y (no point, black, quality 0, no projector coordinate) before it is matched.
void ResetRow(int y, geometry::PointCloud* cloud);
/// The midpoint of the rays a·d1 (left) and c2 + b·d2 (right) in front of both cameras and
/// passing within `max_gap_mm`; false otherwise (a wrong match's rays pass far apart).
bool Midpoint(const Eigen::Vector3d& d1, const Eigen::Vector3d& d2, const Eigen::Vector3d& c2, double max_gap_mm,
              Eigen::Vector3d* point);
/// Point i of the cloud, coloured by the left camera's texture (scaled by `tex_scale`) and with its quality.
void Set(size_t i, int x, int y, const Eigen::Vector3f& point, const Eigen::Vector2f& projector,
         const decode::DecodeResult& left, float tex_scale, geometry::PointCloud* cloud);
/// The counts a matcher keeps per thread and adds up.
struct Tally {
  long candidates = 0, no_match = 0, off_epipolar = 0, inconsistent = 0, ray_gap = 0, matched = 0;
  double epipolar_ss = 0;  ///< sum of the kept matches' squared epipolar distances (px²)
  void Add(const Tally& t);
  /// The report; kNoSignal naming what was tried when nothing matched (`what`: its band's words).
  base::Status Finish(const std::string& what, StereoPhaseReport* report) const;
};
}  // namespace stereo_output

/// `stereo`: the two cameras (SensorCalibration::Stereo of a camera rig, what `fringe calibrate
/// stereo` writes). `left`/`right`: decodes with
/// both fringe directions and absolute phase. `projector`: the projector's size in pixels.
/// `cloud`: organized on the left camera's grid (NaN where unmatched), coloured by the left texture.
base::Status TriangulateStereoPhase(const decode::DecodeResult& left, const decode::DecodeResult& right,
                                    const geometry::StereoPair& stereo, cv::Size projector,
                                    const StereoPhaseOptions& options, geometry::PointCloud* cloud,
                                    StereoPhaseReport* report, const StereoRays* rays = nullptr);

}  // namespace fringe::reconstruct
