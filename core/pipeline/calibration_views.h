#pragma once
// The board views of a calibration, collected one by one: what `fringe calibrate camera|projector`
// and the studio's calibration wizard both use, so a view is accepted or refused by the same rules
// with the same messages, and the coverage and pose hints a user sees are the same too.
//
//   CalibrationViewSet set(CalibrationViewSet::Kind::kCamera, board, options);
//   for (auto& path : images) { auto r = set.AddImageFile(path); if (!r.ok()) return r.status(); }
//   if (Status s = set.CanSolve(); !s.ok()) ...;
//   auto result = set.SolveCamera(&job);
//
// Rules: an unreadable input, an image of another size than the first view's, or a capture
// folder for another projector are refused (a Status naming both files); a view where the board
// is not found (or, for a rig, not lit by the fringes) is kept in reports() as skipped, with why.

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "core/calib/omni_calibration.h"
#include "core/pipeline/calibrate.h"

namespace fringe::pipeline {

struct CalibrationView {
  std::string name;
  cv::Mat image;  ///< where the board was found, 8-bit grey (for display)
  calib::ViewObservations camera;
  calib::ViewObservations projector;  ///< rig: the corners mapped into the projector
  std::string note;                   ///< e.g. corners left out
};

/// Where the image has seen board points: a `cols` x `rows` grid of cells with counts.
struct CoverageReport {
  int cols = 0, rows = 0;
  int width = 0, height = 0;       ///< image size
  std::vector<int> counts;         ///< row-major, cols x rows
  double covered_fraction = 0;     ///< cells with at least one point
  bool corners_covered = false;    ///< all four corner cells have points
  std::vector<std::string> empty;  ///< names of regions without points ("top-left", …)
  /// PolarCoverage: cells are rings × sectors around the image circle (counts ring-major).
  bool polar = false;
  int rings = 0, sectors = 0;
  double centre_x = 0, centre_y = 0, radius = 0;
};

/// Why `used` views of `reports` are not enough: kNoSignal when the board was found in none,
/// kBadInput "too few views: U usable of N, at least M needed (skipped: a.png: …)" otherwise.
base::Status TooFewViews(const std::vector<ViewReport>& reports, int used, const calib::BoardSpec& board, int min_views);

class CalibrationViewSet {
 public:
  enum class Kind { kCamera, kRig };
  CalibrationViewSet(Kind kind, calib::BoardSpec board, RigSessionOptions options = {});

  Kind kind() const { return kind_; }
  const calib::BoardSpec& board() const { return board_; }
  const RigSessionOptions& options() const { return options_; }
  /// The models and solver options may change between solves (the wizard's Solve page).
  RigSessionOptions& mutable_options() { return options_; }

  /// Camera: the board finder (default calib::DetectBoard with the options' detection), e.g.
  /// calib::DetectBoardOmni for an omnidirectional camera; `how` (optional) says how it found it.
  using Detector = std::function<base::StatusOr<calib::BoardDetection>(
      const cv::Mat& image, const calib::BoardSpec& board, const calib::DetectionOptions& options, std::string* how)>;
  void SetDetector(Detector detector) { detector_ = std::move(detector); }
  /// Camera: reads and searches one image. Refuses (error) unreadable files and other sizes.
  base::StatusOr<ViewReport> AddImageFile(const std::string& path);
  base::StatusOr<ViewReport> AddImage(const std::string& name, const cv::Mat& image);
  /// Camera: an image whose board the finder missed, from clicks on the board's four outer
  /// corners (calib::DetectBoardFromOuterCorners through `model`; null: the omni guess with polar
  /// hints on, i.e. an omni lens, else the image plane of a pinhole). Same size rules
  /// as AddImageFile; an earlier skipped report of the same image is replaced by this one, used
  /// or not (kept skipped with why, e.g. the clicks do not match the board).
  base::StatusOr<ViewReport> AddImageFileByOuterCorners(const std::string& path, const std::vector<Eigen::Vector2d>& clicks,
                                                        const geometry::CameraModel* model = nullptr);
  /// Rig: one capture folder (sequence.json + frames) = one board pose.
  base::StatusOr<ViewReport> AddCaptureFolder(const std::string& dir);
  base::StatusOr<ViewReport> AddRigCapture(const std::string& name, const std::vector<cv::Mat>& frames,
                                           const patterns::PatternSequence& sequence);
  /// Live devices (the wizard's camera source). Camera: one frame from `camera`, written to
  /// `path` (PNG, atomically) and added as that image file (AddImageFile's rules), so that a
  /// skipped one can be fixed by hand and the views loaded again. Errors name the camera.
  base::StatusOr<ViewReport> CaptureImage(devices::Camera& camera, const std::string& path);
  /// Rig: CalibrationSequence for `dev`'s projector, shown and captured frame by frame
  /// (CaptureSequence), kept as the capture folder `dir` and added as it (AddRigCapture's rules).
  base::StatusOr<ViewReport> CaptureRigView(const devices::DeviceSet& dev, const std::string& dir,
                                            base::JobContext* job = nullptr);
  void Remove(int index);
  void Clear();

  const std::vector<CalibrationView>& views() const { return views_; }
  /// Every input so far, used or skipped, in order.
  const std::vector<ViewReport>& reports() const { return reports_; }
  cv::Size image_size() const { return image_size_; }
  cv::Size projector_size() const { return projector_size_; }

  /// The views needed before a solve: max(camera, projector) min_views, at least 1.
  int MinViews() const;
  /// Ok, or why a solve cannot start yet ("too few views: 2 usable of 3, at least 3 needed …").
  base::Status CanSolve() const;
  /// Coverage on a 4 x 3 grid: the corners count, since distortion is largest there.
  CoverageReport Coverage(int cols = 4, int rows = 3) const;
  /// What is still missing: tilt directions not yet seen, image regions without points, views
  /// short of MinViews(). Empty when the views are good.
  std::vector<std::string> Hints() const;
  /// One line for the hints ("Good coverage: …" or "Still missing: …").
  std::string HintText() const;

  base::StatusOr<calib::CameraCalibration> SolveCamera(base::JobContext* job = nullptr) const;
  /// Coverage of an omnidirectional or fisheye image: `rings` × `sectors` cells of its image
  /// circle (the first view's, else a circle through the image corners around the centre).
  CoverageReport PolarCoverage(int rings = 3, int sectors = 8) const;
  /// Hints by PolarCoverage (an omni or fisheye lens: no tilt hint, the board's perspective
  /// terms assume a pinhole) instead of the image's grid.
  void SetPolarHints(bool on) { polar_hints_ = on; }
  /// Camera: the Taylor omnidirectional model from the views (calib/omni_calibration.h).
  base::StatusOr<calib::OmniCalibration> SolveOmni(const calib::OmniCalibrationOptions& options,
                                                   base::JobContext* job = nullptr) const;
  /// Camera: how well a given omni model explains the views (calib::CheckOmniModel). Refuses a
  /// model made for another image size.
  base::StatusOr<calib::OmniCalibration> CheckOmni(const geometry::TaylorOmniCamera& camera) const;
  /// The views as the omni calibration takes them (board mm, image px).
  std::vector<calib::OmniView> OmniViews() const;
  /// Rig: needs projector_size (from the capture folders' sequence.json, or set_projector_size).
  base::StatusOr<RigSessionResult> SolveRig(base::JobContext* job = nullptr) const;
  void set_projector_size(cv::Size s) { projector_size_ = s; }

 private:
  bool polar_hints_ = false;
  Detector detector_;
  base::StatusOr<ViewReport> Keep(CalibrationView view, ViewReport report, const cv::Size& size);

  Kind kind_;
  calib::BoardSpec board_;
  RigSessionOptions options_;
  std::vector<CalibrationView> views_;
  std::vector<ViewReport> reports_;
  cv::Size image_size_, projector_size_;
  std::string first_;  ///< the input that set image_size_ (for messages)
};

/// A CalibrationViewSet::Detector for omnidirectional and fisheye images: calib::DetectBoardOmni
/// (the chessboard detector, then rectified views through an equidistant guess).
std::function<base::StatusOr<calib::BoardDetection>(const cv::Mat&, const calib::BoardSpec&, const calib::DetectionOptions&,
                                                    std::string*)>
OmniBoardDetector();

}  // namespace fringe::pipeline
