#pragma once
// The virtual rig: renders what the camera captures while the projector shows each frame.
//
// Radiometry per camera sample (camera frame, mm): the ray through the sample hits the scene at
// X with normal n and albedo ρ; X is lit when the projector sees it unoccluded and inside its
// image. Captured DN = full_scale · ρ · (ambient + gain · lit · max(0, n·l) · v(u^p, v^p)^γ),
// with l the unit vector to the projector centre and v the pattern value at X's projector pixel.
// Supersampled (s × s samples per pixel, box filter), then Gaussian blur, then Gaussian noise
// (σ in 8-bit DN, scaled for 16-bit), then rounding and clipping to the bit depth.
// Ground truth is evaluated at the pixel centres: depth Z, the surface point, projector
// coordinates and a mask.
// The camera is the rig's pinhole, or any geometry::CameraModel (a fisheye, a mirror camera, the
// Taylor model) whose unit rays are traced instead; the projector is always the rig's.

#include <opencv2/core.hpp>

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "core/base/job.h"
#include "core/base/status.h"
#include "core/geometry/calibration_io.h"
#include "core/geometry/omni_camera.h"
#include "core/patterns/sequence.h"
#include "core/sim/scene.h"

namespace fringe::sim {

struct RenderOptions {
  int supersampling = 2;     ///< samples per pixel side (1..8)
  double ambient = 0.05;     ///< ambient irradiance relative to the projector's full white (≥ 0)
  double gain = 0.95;        ///< projector full white on a normal-facing ρ = 1 surface, in full scale
  double gamma = 1.0;        ///< projector transfer exponent (1 = linear; 2.2 = an uncompensated projector)
  double blur_sigma_px = 0;  ///< camera optical blur, Gaussian σ in pixels (0 = none)
  double noise_sigma = 1.0;  ///< camera noise σ in 8-bit DN (×257 for 16-bit)
  /// Contrast reduction K in percent (0..100): I' = μ + (1 − K/100)·(I − μ), μ the pixel's mean
  /// of its full-white and black levels (graycode_mrf.md §7); applied before noise.
  double contrast_reduction = 0;
  /// Distorted patterns: phase step k of the finest phase-shift set of each direction (the fringes
  /// whose phase is measured) is projected at step_gain[k] of its intensity (0.8, 0.6, 1: the
  /// source's (0.8 I1, 0.6 I2, I3)); empty = all 1.
  std::vector<double> step_gain;
  int bit_depth = 8;         ///< 8 or 16
  /// A colour camera (BGR captures): camera channel c sees Σ_p colour_mixing(c, p) · projector
  /// channel p (R, G, B order; rows = camera, columns = projector): per-channel gains on the
  /// diagonal (imbalance), crosstalk off it. Ambient light is white to every camera channel.
  bool colour_camera = false;
  cv::Matx33d colour_mixing = cv::Matx33d::eye();
  uint64_t seed = 1;         ///< noise seed (frame k uses seed + k)
  bool Check(std::string* why) const;
};

/// The same degradation applied to clean captures of one sequence (CV_8U/16U/32F, any scale):
/// I' = μ + (1 − K/100)·(I − μ) with μ each pixel's mean over `frames` (with inverse pairs, the
/// mean of its white and black), then Gaussian noise σ (8-bit DN) and quantisation to 8 bits
/// (`full_scale` is the value of 8-bit 255 in the inputs). Frame k draws its noise from seed + k.
void DegradeCaptures(const std::vector<cv::Mat>& frames, double full_scale, double contrast_reduction_percent,
                     double noise_sigma, uint64_t seed, std::vector<cv::Mat>* out);

struct GroundTruth {
  cv::Mat depth;      ///< CV_32F Z in mm at each pixel centre (NaN: no surface; < 0 behind a wide lens)
  cv::Mat points;     ///< CV_32FC3 the surface point (camera frame, mm; NaN: none; in memory only)
  cv::Mat projector;  ///< CV_32FC2 projector (u, v) of the surface point (NaN: not lit / outside)
  cv::Mat mask;       ///< CV_8U 255 where the whole pixel sees surface lit by the projector
  cv::Mat albedo;     ///< CV_32F ρ
  cv::Mat colour;     ///< CV_32FC3 R, G, B reflectance ρ·c (in memory only, not written)
};

class VirtualRig {
 public:
  VirtualRig(geometry::RigCalibration rig, Scene scene, RenderOptions options);
  // Not copied: its caches point into its own members (share one instead: sim::MakeVirtualRig).
  VirtualRig(const VirtualRig&) = delete;
  VirtualRig& operator=(const VirtualRig&) = delete;
  /// The camera's rays from `camera`, the image of its size (rig.camera is not used but for the
  /// projector's pose relative to it; rig().camera is then rig.camera scaled to the lens's
  /// image): fringe scenes and boards seen through a fisheye or a mirror.
  VirtualRig(geometry::RigCalibration rig, Scene scene, RenderOptions options,
             std::shared_ptr<const geometry::CameraModel> camera);

  /// Renders frame `index` of `sequence` (continuous band-limited pattern, see sequence.h): grey,
  /// or BGR through `colour_mixing` for a colour camera.
  cv::Mat RenderFrame(const patterns::PatternSequence& sequence, int index) const;
  /// An rgb_packed set as one capture: the three steps at once in R, G, B (a colour camera: BGR;
  /// a mono camera sees their sum through the diagonal gains).
  cv::Mat RenderRgbPacked(const patterns::PatternSequence& sequence, int group) const;
  /// Renders the scene under a uniform projector level (1 = full white: a board image).
  cv::Mat RenderUniform(double level, int index) const;
  /// Renders an arbitrary projector image (bilinear sampling of its pixels; grey, 8 or 16-bit).
  cv::Mat RenderImage(const cv::Mat& projector_image, int index) const;
  /// All frames of a sequence, reporting progress per frame; fails only when cancelled.
  base::Status RenderSequence(const patterns::PatternSequence& sequence, std::vector<cv::Mat>* frames,
                              base::JobContext* job = nullptr) const;
  GroundTruth Truth() const;

  const geometry::RigCalibration& rig() const { return rig_; }
  const Scene& scene() const { return scene_; }
  const RenderOptions& options() const { return options_; }

 private:
  struct Sample {
    float u, v;      ///< projector coordinates (NaN = not lit)
    float ambient;   ///< ρ · ambient
    float direct;    ///< ρ · gain · n·l
    float colour[3];  ///< the surface's R, G, B relative to ρ (Hit::colour)
  };
  /// A pattern value at projector (u, v) for a sample of surface colour `colour` (R, G, B).
  using PatternFn = std::function<float(float u, float v, const float* colour)>;
  void Init();  ///< checks, then Prepare()
  void Prepare();
  /// `linear`: the pattern already includes the projector's gamma. `channel` ≥ 0: a colour
  /// camera's channel (R, G, B = 0, 1, 2), whose ambient light the surface colour scales.
  cv::Mat Finish(const PatternFn& pattern, int index, bool linear = false, int channel = -1) const;
  /// Camera channel images (BGR merged) for projector RGB levels `rgb(u, v)` (before gamma).
  cv::Mat FinishColour(const std::function<cv::Vec3d(float, float)>& rgb, int index) const;
  bool TraceSample(double px, double py, Sample* s, Eigen::Vector3f* point, Eigen::Vector2f* uv) const;

  geometry::RigCalibration rig_;
  Scene scene_;
  RenderOptions options_;
  std::shared_ptr<const geometry::CameraModel> camera_;  ///< null: the rig's pinhole
  std::vector<Sample> samples_;  ///< (height·s) × (width·s), row-major
  Eigen::Vector3d projector_center_;
  double projector_max_radius2_ = 100;  ///< the projector lens's reach (MonotonicRadius2)
};

}  // namespace fringe::sim
