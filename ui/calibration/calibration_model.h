#pragma once
// The calibration wizard's state, shared by its pages (STYLE.md: shared state in a model object,
// not in the wizard): the board, where the views come from, the core view set
// (pipeline::CalibrationViewSet: the same rules, messages, coverage and hints as `fringe
// calibrate`), the virtual board's pose and live preview, and the solve result. Rendering,
// detection, loading and solving run on Worker threads; the view set is only changed on the
// GUI thread (a worker adds to a copy that replaces it when the job is done).
#include <QObject>
#include <QStringList>

#include <array>
#include <functional>
#include <memory>
#include <optional>

#include "core/pipeline/calibration_views.h"
#include "core/pipeline/virtual_calibration.h"

namespace fringe::ui {

class Worker;

class CalibrationModel : public QObject {
  Q_OBJECT
 public:
  using Kind = pipeline::CalibrationViewSet::Kind;
  /// The camera's model: the pinhole with OpenCV's distortion, or Scaramuzza's Taylor model for
  /// omnidirectional (mirror) and fisheye cameras, whose boards are also searched in rectified views.
  enum class Lens { kPinhole, kOmni };
  /// Virtual board pose: centre at (x, y, distance) mm in the camera frame, then yaw/pitch/roll (deg).
  using Pose = std::array<double, 6>;

  /// A live camera the views are captured from (the studio's open camera; for a rig with the
  /// projector window as its projector). Every captured view is kept as files in `keep_dir`
  /// (a camera: view_NN.png; a rig: view_NN/, a capture folder), never overwriting one there: the
  /// views can be loaded again as images or folders, and a skipped image fixed by hand.
  struct LiveDevice {
    std::function<base::StatusOr<devices::DeviceSet>()> open;  ///< called once, on the GUI thread
    QString description;  ///< what the Source page names ("Aravis camera Basler-123")
    QString keep_dir;
  };

  explicit CalibrationModel(Kind kind, QObject* parent = nullptr);
  ~CalibrationModel() override;

  Kind kind() const { return kind_; }
  /// False with `message` when the spec is invalid; a new board drops the views.
  bool setBoardSpec(const QString& spec, QString* message);
  const calib::BoardSpec& board() const { return views_.board(); }

  void useVirtualScanner();
  void useFolders(const QStringList& paths);  ///< images (camera) or capture folders (rig)
  /// Offers a live camera on the Source page (the studio does when a real camera is open).
  void offerDevice(LiveDevice device);
  bool deviceOffered() const { return offered_.has_value(); }
  QString deviceDescription() const { return offered_ ? offered_->description : QString(); }
  /// Captures from the offered camera: opens it (a failure is the source's problem).
  void useDevice();
  /// The studio takes its camera back (it switches to another device): the wizard lets go of it
  /// (a capture in flight ends first), its live image stops, and `why` is the source's problem.
  /// The views captured so far stay (they are files).
  void withdrawDevice(const QString& why);
  bool deviceSource() const { return device_source_; }
  /// Where captured views are kept (the offered default, or what the user chose).
  void setKeepDir(const QString& dir);
  QString keepDir() const { return offered_ ? offered_->keep_dir : QString(); }
  /// Device: while on, the preview captures and detects again ~live_interval_ms after each one
  /// ends (the wizard turns it on while the Views page shows).
  void setLive(bool on);
  bool live() const { return live_; }
  /// A preview capture or detection is in flight.
  bool previewBusy() const;
  int live_interval_ms = 150;
  bool virtualSource() const { return virtual_source_; }
  QStringList folders() const { return folders_; }
  /// Why the source cannot be used yet ("" when it can): no paths, a path that does not exist.
  QString sourceProblem() const;

  /// Where the virtual board starts for a lens (the omni lens is the virtual 185° fisheye).
  static Pose DefaultPose(Lens lens);
  /// The camera_from_board transform of a pose (the board's centre at x, y, distance).
  static geometry::Rigid3 BoardFromPose(const calib::BoardSpec& board, const Pose& pose);
  void setVirtualPose(const Pose& pose);
  const Pose& virtualPose() const { return pose_; }
  /// Renders and detects the virtual board at the current pose, or captures a frame from the
  /// device and detects the board in it (a rig: under white light) (async; previewUpdated).
  void refreshPreview();
  bool previewHasBoard() const { return preview_found_; }
  const cv::Mat& previewImage() const { return preview_image_; }
  const std::vector<Eigen::Vector2d>& previewCorners() const { return preview_corners_; }
  QString previewCaption() const { return preview_caption_; }

  /// Virtual: renders (the rig: projects the fringes) + detects and adds the view (async).
  /// Device: captures (the rig: shows and captures the fringes), keeps the files in keepDir() and
  /// adds the view; a view whose board is not found is kept among the skipped images.
  void captureView();
  /// Folders: loads and detects every path (async). An input the rules refuse (unreadable, another
  /// image size) stops the loading with its message, as `fringe calibrate` does.
  void loadFolders();
  void removeView(int i);
  /// Camera images (folders) whose board was not found, in order: the ones a user may fix.
  QStringList skippedImages() const;
  /// Fixes a skipped image by hand: `clicks` on its board's four outer corners
  /// (CalibrationViewSet::AddImageFileByOuterCorners, through the omni result's model when solved)
  /// (async; viewsChanged, or the reason it failed via status and lastError()).
  void fixByOuterCorners(const QString& path, const std::vector<Eigen::Vector2d>& clicks);
  const pipeline::CalibrationViewSet& views() const { return views_; }
  int viewCount() const { return static_cast<int>(views_.views().size()); }
  /// Inputs that were skipped, "source: why".
  QStringList skipped() const;
  QString hintText() const { return QString::fromStdString(views_.HintText()); }
  /// True once views were captured or loaded and not yet saved in a result file.
  bool hasUnsavedViews() const { return viewCount() > 0 && !saved_; }

  void setModels(calib::DistortionModel camera, bool camera_fix_aspect, bool camera_fix_pp,
                 calib::DistortionModel projector, bool projector_fix_aspect, bool projector_fix_pp);
  /// Camera only (a rig keeps the pinhole). Views found so far stay, later ones use the lens's
  /// finder; with the virtual scanner the camera itself changes (the omni lens: a virtual 185°
  /// fisheye, pipeline::VirtualFisheye), so its views are dropped and the board starts again.
  void setLens(Lens lens);
  Lens lens() const { return lens_; }
  void setOmniDegree(int degree);  ///< 2..12, or 0 = automatic (held-out views)
  int omniDegree() const { return omni_degree_; }
  const std::optional<calib::OmniCalibration>& omniResult() const { return omni_result_; }
  /// Solves (async; solved or failed). Fails at once with CanSolve()'s message.
  void solve();
  /// Stops the running capture, load or solve at its next poll (the solve within a Ceres iteration).
  void cancel();
  bool busy() const;
  bool solvedResult() const { return camera_result_.has_value() || rig_result_.has_value() || omni_result_.has_value(); }
  const std::optional<calib::CameraCalibration>& cameraResult() const { return camera_result_; }
  const std::optional<pipeline::RigSessionResult>& rigResult() const { return rig_result_; }
  QString summaryText() const;
  bool saveTo(const QString& path);
  QString lastError() const { return last_error_; }
  const geometry::RigCalibration& virtualRig() const { return virtual_rig_; }
  /// The virtual scanner's camera scaled to width × height (the same lens; before any view is
  /// taken: tests use 640 × 512 where full size proves nothing).
  void setVirtualCameraSize(int width, int height);

 signals:
  void viewsChanged();
  void previewUpdated();
  void solved();
  void failed(const QString& message);
  void busyChanged(bool busy);
  void progress(double fraction, const QString& stage);
  void status(const QString& html);  ///< what the views/solve pages show under their content

 private:
  void ViewsReplaced(pipeline::CalibrationViewSet set, const QString& error);
  void ResetSource();
  void RefreshDevicePreview();
  void CaptureFromDevice();
  /// The next free view_NN(.png) name in keepDir().
  QString NextKeepPath() const;
  /// The lens's board finder and coverage hints on a view set (every set the model makes).
  void ApplyLens(pipeline::CalibrationViewSet* set) const;
  void Fail(const QString& message);

  Kind kind_;
  pipeline::CalibrationViewSet views_;
  bool virtual_source_ = true;
  bool device_source_ = false;
  std::optional<LiveDevice> offered_;
  std::shared_ptr<devices::DeviceSet> device_;  ///< opened by useDevice
  QString device_problem_;
  bool live_ = false;
  bool capture_requested_ = false;  ///< Capture pressed while a device preview ran
  bool white_shown_ = false;        ///< rig: the projector shows white for the preview
  bool capturing_ = false;          ///< a device capture runs on jobs_
  QStringList folders_;
  geometry::RigCalibration virtual_rig_;
  Pose pose_ = {-40, 0, 700, 15, -10, 5};
  bool preview_found_ = false;
  bool preview_pending_ = false;
  cv::Mat preview_image_;
  std::vector<Eigen::Vector2d> preview_corners_;
  QString preview_caption_;
  int capture_counter_ = 0;
  QStringList refused_;
  std::optional<calib::CameraCalibration> camera_result_;
  std::optional<pipeline::RigSessionResult> rig_result_;
  std::optional<calib::OmniCalibration> omni_result_;
  Lens lens_ = Lens::kPinhole;
  int omni_degree_ = 4;
  bool saved_ = false;
  QString last_error_;
  Worker* jobs_ = nullptr;
  Worker* preview_jobs_ = nullptr;
};

}  // namespace fringe::ui
