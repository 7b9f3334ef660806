#pragma once
// Calibration sessions over files: a camera from board images, a camera + projector rig from
// capture folders (one board pose each, fringes in both directions), and two cameras from paired
// board images. Detection problems are reported per file; the calibration fails only when too few
// usable views remain, with a message naming every file that was skipped and why.
#include <string>
#include <vector>

#include "core/base/job.h"
#include "core/base/status.h"
#include "core/calib/board.h"
#include "core/calib/camera_calibration.h"
#include "core/calib/omni_calibration.h"
#include "core/calib/gamma.h"
#include "core/calib/projector_mapping.h"
#include "core/decode/decoder.h"
#include "core/devices/device.h"
#include "core/geometry/calibration_io.h"

namespace fringe::pipeline {

/// What happened to one input (an image or a capture folder).
struct ViewReport {
  std::string source;
  bool used = false;
  int corners = 0;          ///< board points found in the camera image
  int projector_points = 0;  ///< of those, mapped into the projector (rig calibration)
  std::string problem;      ///< why it was skipped, or a warning
};

struct CameraSessionResult {
  calib::CameraCalibration calibration;
  std::vector<ViewReport> views;  ///< every input, in order; calibration views are the used ones
  std::vector<calib::ViewObservations> observations;  ///< of the used views
};

/// Detects the board in every image and calibrates. Fails with kNoSignal when the board is in no
/// image, kBadInput for unreadable images, images of different sizes (naming both) or too few views.
base::StatusOr<CameraSessionResult> CalibrateCameraFromImages(const std::vector<std::string>& images,
                                                              const calib::BoardSpec& board,
                                                              const calib::CameraCalibrationOptions& options,
                                                              const calib::DetectionOptions& detection = {},
                                                              base::JobContext* job = nullptr);

struct OmniSessionResult {
  calib::OmniCalibration calibration;
  std::vector<ViewReport> views;  ///< every input, in order
  cv::Size image_size;
};

/// Detects the board in every image and calibrates the Taylor omnidirectional model
/// (calib/omni_calibration.h). Fails with kNoSignal when the board is in no image, kBadInput for
/// unreadable images, images of different sizes (naming both) or too few views; images where the
/// board is not found, or that the calibration leaves out, are listed with the reason.
base::StatusOr<OmniSessionResult> CalibrateOmniFromImages(const std::vector<std::string>& images,
                                                          const calib::BoardSpec& board,
                                                          const calib::OmniCalibrationOptions& options,
                                                          const calib::DetectionOptions& detection = {},
                                                          base::JobContext* job = nullptr);
/// The board found in every image as CalibrateOmniFromImages finds it, then `camera` checked on
/// the views (calib::CheckOmniModel: each pose fitted with the model fixed). The result's
/// `calibration` holds the per-view errors; a model for another image size is refused.
base::StatusOr<OmniSessionResult> CheckOmniModelOnImages(const geometry::TaylorOmniCamera& camera,
                                                         const std::vector<std::string>& images,
                                                         const calib::BoardSpec& board,
                                                         const calib::DetectionOptions& detection = {},
                                                         base::JobContext* job = nullptr);

struct RigSessionOptions {
  calib::CameraCalibrationOptions camera;
  calib::CameraCalibrationOptions projector;
  calib::CornerMappingOptions mapping;
  calib::DetectionOptions detection;
  /// Decoding for calibration accepts coarse-to-fine disagreements up to 2 rad (scans: 1.2): the
  /// projector's gamma bends the 1-period cue's phase, the frequency ratio amplifies that, and
  /// the robust local homographies reject the rare pixels that did unwrap wrongly.
  decode::DecodeOptions decode = [] {
    decode::DecodeOptions d;
    d.max_unwrap_residual = 2.0;
    return d;
  }();
  calib::StereoCalibrationOptions stereo;
  /// The image the board is detected in: "texture" (I' + I'', fringe-free) or "max-cue" (the
  /// per-pixel maximum of the coarsest vertical set, as SLStudio does).
  std::string board_image = "texture";
  bool Check(std::string* why) const;
};

struct RigSessionResult {
  calib::CameraCalibration camera;
  calib::CameraCalibration projector;
  calib::StereoCalibration stereo;
  geometry::RigCalibration rig;  ///< camera, projector and projector_from_camera together
  std::vector<ViewReport> views;
  std::vector<calib::ViewObservations> camera_observations, projector_observations;
};

/// One board pose of a rig session.
struct RigView {
  calib::ViewObservations camera, projector;
  cv::Mat board_image;  ///< where the board was detected (8- or 16-bit grey)
  ViewReport report;    ///< used = false with the reason when the pose is unusable
};

/// Decodes one pose's captures, finds the board and maps its corners into the projector.
/// Problems of the pose itself (no board, no fringe contrast, too few mapped corners) are reported
/// in `report`; inconsistent input (one fringe direction only, wrong frame count) fails.
base::StatusOr<RigView> ObserveRigView(const std::string& name, const std::vector<cv::Mat>& frames,
                                       const patterns::PatternSequence& sequence, const calib::BoardSpec& board,
                                       const RigSessionOptions& options);

/// Each folder holds one board pose: a sequence.json with phase-shift sets in both directions
/// (absolute phase, e.g. fringes + a 1-period cue), and its captures.
base::StatusOr<RigSessionResult> CalibrateRigFromFolders(const std::vector<std::string>& folders,
                                                         const calib::BoardSpec& board,
                                                         const RigSessionOptions& options,
                                                         base::JobContext* job = nullptr);

/// Re-solves a rig from observations already collected (e.g. after dropping a view in the wizard).
base::StatusOr<RigSessionResult> SolveRig(std::vector<calib::ViewObservations> camera_views,
                                          std::vector<calib::ViewObservations> projector_views, int camera_width,
                                          int camera_height, int projector_width, int projector_height,
                                          const RigSessionOptions& options, base::JobContext* job = nullptr);

struct StereoSessionResult {
  CameraSessionResult a, b;
  calib::StereoCalibration stereo;
};

/// Two cameras, image i of `left` and of `right` showing the same board pose.
base::StatusOr<StereoSessionResult> CalibrateStereoFromImages(const std::vector<std::string>& left,
                                                              const std::vector<std::string>& right,
                                                              const calib::BoardSpec& board,
                                                              const calib::CameraCalibrationOptions& options,
                                                              const calib::StereoCalibrationOptions& stereo = {},
                                                              base::JobContext* job = nullptr);

struct GammaSessionOptions {
  int levels = 17;  ///< ramp levels from black to white
  int lut_size = 256;
  calib::ResponseOptions response;
  decode::DecodeOptions decode;
  bool check_phase = true;  ///< capture `fringes` without and with the LUT and compare the error
};

struct GammaSessionResult {
  calib::ResponseCurve curve;
  calib::GammaCalibration gamma;
  bool checked = false;
  calib::PhaseErrorReport before, after;  ///< residual phase error (rad) without / with the LUT
};

/// Projects a ramp with `dev`, fits the transfer curve and (optionally) checks the periodic phase
/// error on `fringes` (a flat surface in view) before and after pre-compensation.
base::StatusOr<GammaSessionResult> CalibrateGamma(const devices::DeviceSet& dev, const patterns::PatternSequence& fringes,
                                                  const GammaSessionOptions& options, base::JobContext* job = nullptr);

/// The same from recorded captures: `ramp_dir`'s sequence.json lists "flat" groups (one level
/// each). No phase check (that needs captures made with the LUT).
base::StatusOr<GammaSessionResult> CalibrateGammaFromFolder(const std::string& ramp_dir, const GammaSessionOptions& options);

/// Gamma YAML: gamma, fit_rms, levels, response, normalized, lut, and the phase check.
base::Status WriteGammaCalibration(const std::string& path, const GammaSessionResult& r);
/// The `lut` node of a gamma YAML, for PatternSequence::precompensation.
base::StatusOr<std::vector<double>> ReadGammaLut(const std::string& path);

/// Writes a calibration YAML (the foundation's node names, readable by ReadCameraCalibration /
/// ReadRigCalibration and cv::FileStorage) with the standard deviations and RMS errors added.
base::Status WriteCameraCalibrationReport(const std::string& path, const calib::CameraCalibration& c,
                                          const calib::BoardSpec& board);
base::Status WriteRigCalibrationReport(const std::string& path, const RigSessionResult& r,
                                       const calib::BoardSpec& board);

/// What a calibration file says about itself: its overall RMS (stereo RMS for a rig, else the
/// camera's) and when it was made (the report's calibration_time, else the file's date).
struct CalibrationFileInfo {
  double rms_px = -1;  ///< -1 when the file has no RMS (e.g. an exact virtual rig)
  std::string date;    ///< "2026-12-15 20:01"
};
CalibrationFileInfo ReadCalibrationInfo(const std::string& path);

/// One line for a result, used by `fringe calibrate` and the wizard alike:
/// "camera 1280x1024 k1k2: RMS 0.1234 px over 432 points in 8 views".
std::string BriefReport(const calib::CameraCalibration& c, const std::string& who = "camera");
/// "camera RMS 0.12 px, projector RMS 0.10 px, stereo RMS 0.15 px; baseline 200.1 mm".
std::string BriefReport(const RigSessionResult& r);
/// The brief line, then every estimated parameter ± its standard deviation and the per-view RMS:
/// what `fringe calibrate` prints and the wizard's summary shows.
std::string FullReport(const calib::CameraCalibration& c, const std::string& who = "camera");
/// Camera, projector and the projector_from_camera pose with its standard deviations.
std::string FullReport(const RigSessionResult& r);

/// "omni (Taylor, degree 4) 1024x768: RMS 0.3510 px over 420 points in 10 views; centre (514.21, 382.88)".
std::string BriefReport(const calib::OmniCalibration& c);
/// The brief line, the centre, affine and polynomial ± standard deviations, the degree table and
/// the per-view errors (mean ± std, RMS): `fringe calibrate omni` and the wizard's summary.
std::string FullReport(const calib::OmniCalibration& c);
/// How an omni result agrees with a known lens (the virtual scanner's): the lens, and the two
/// models' rays compared out to the farthest of `corners` from the lens's centre.
std::string TruthReport(const calib::OmniCalibration& c, const geometry::EquidistantFisheye& truth,
                        const std::vector<Eigen::Vector2d>& corners);
/// The omni YAML (geometry/omni_io.h) with rms_px, linear_rms_px, views_used, view_rms_px,
/// std_dev and the board added.
base::Status WriteOmniCalibrationReport(const std::string& path, const calib::OmniCalibration& c, const calib::BoardSpec& board);

}  // namespace fringe::pipeline
