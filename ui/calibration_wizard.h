#pragma once
// The click-through calibration wizard: a camera alone, or a camera + projector rig.
//
//   1. Board      — board spec (chessboard / circles / ChArUco), a preview, a printable SVG or PDF
//                   at true scale.
//   2. Source     — the virtual scanner (a board you move with sliders) or captured folders.
//   3. Views      — the live image with the detected board drawn over it, a coverage map of where
//                   corners have been seen, hints for the poses still missing; Capture adds a view
//                   (the rig also projects the fringes and maps the corners into the projector);
//                   folder mode loads every image / capture folder and lists what was skipped.
//   4. Solve      — bundle adjustment on a worker (progress, Cancel), per-view error bars, the
//                   residual vectors of a selected view, drop a view and re-solve.
//   5. Summary    — parameters ± standard deviation, Save (OpenCV YAML with the std devs).
//
// Heavy work (rendering, detection, decoding, solving) runs off the GUI thread.
#include <QWizard>
#include <atomic>
#include <memory>
#include <opencv2/core.hpp>
#include <optional>
#include <vector>

#include "core/calib/board.h"
#include "core/pipeline/calibrate.h"
#include "core/pipeline/virtual_calibration.h"

class QCheckBox;
class QComboBox;
class QDoubleSpinBox;
class QLabel;
class QLineEdit;
class QListWidget;
class QProgressBar;
class QPushButton;
class QRadioButton;
class QSpinBox;
class QTextEdit;

namespace fringe::ui {

class ImageOverlayView;
class CoverageView;
class ErrorBarChart;

class CalibrationWizard : public QWizard {
  Q_OBJECT
 public:
  enum class Kind { kCamera, kRig };
  enum PageId { kBoardPage, kSourcePage, kViewsPage, kSolvePage, kSummaryPage };

  struct View {
    QString name;
    cv::Mat image;                          ///< the camera's board image (8-bit grey)
    calib::ViewObservations camera;         ///< corners in the camera
    calib::ViewObservations projector;      ///< rig: corners mapped into the projector
    QString note;                           ///< e.g. corners left out
    cv::Size projector_size;                ///< rig: the projector's resolution (from sequence.json)
  };

  explicit CalibrationWizard(Kind kind, QWidget* parent = nullptr);
  ~CalibrationWizard() override;

  Kind kind() const { return kind_; }
  // --- what the pages drive; public so tests can drive them like a user -----------------------
  bool setBoardSpec(const QString& spec);  ///< false (and a message on the page) when invalid
  calib::BoardSpec board() const { return board_; }
  void useVirtualScanner();
  void useFolders(const QStringList& paths);  ///< images (camera) or capture folders (rig)
  /// Virtual board pose: centre at (x, y, distance) mm in the camera frame, then yaw/pitch/roll (deg).
  void setVirtualPose(double x, double y, double distance, double yaw, double pitch, double roll);
  /// Virtual: renders + detects at the current pose and adds the view (async; `viewsChanged`).
  void captureView();
  /// Folder mode: loads and detects every path (async; `viewsChanged` at the end).
  void loadFolders();
  int viewCount() const { return static_cast<int>(views_.size()); }
  const View& view(int i) const { return views_[i]; }
  void removeView(int i);
  QStringList skippedSources() const { return skipped_; }
  QString hintText() const;
  /// Solves (async; `solved` or `failed`).
  void solve();
  void cancelSolve();
  /// The models the Solve page offers (what its combo boxes and check boxes set).
  void setModels(calib::DistortionModel camera, bool camera_fix_aspect, bool camera_fix_pp,
                 calib::DistortionModel projector, bool projector_fix_aspect, bool projector_fix_pp);
  bool busy() const { return busy_; }
  const std::optional<calib::CameraCalibration>& cameraResult() const { return camera_result_; }
  const std::optional<pipeline::RigSessionResult>& rigResult() const { return rig_result_; }
  QString summaryText() const;
  QString lastError() const { return last_error_; }
  /// Writes the result (camera or rig YAML). Returns false with lastError() set.
  bool saveTo(const QString& path);
  /// The live image of the virtual board (render + detection; async, `previewUpdated`).
  void refreshPreview();
  bool previewHasBoard() const { return preview_found_; }
  /// Truth of the virtual scanner (for tests and the summary's comparison).
  const geometry::RigCalibration& virtualRig() const { return virtual_rig_; }

 signals:
  void viewsChanged();
  void previewUpdated();
  void solved();
  void failed(const QString& message);

 private:
  QWizardPage* BuildBoardPage();
  QWizardPage* BuildSourcePage();
  QWizardPage* BuildViewsPage();
  QWizardPage* BuildSolvePage();
  QWizardPage* BuildSummaryPage();
  void UpdateViewList();
  void UpdateSolveDisplay();
  void ShowSelectedResiduals();
  geometry::Rigid3 VirtualPose() const;
  void RunAsync(std::function<void()> work, std::function<void()> done);

  Kind kind_;
  calib::BoardSpec board_;
  bool virtual_source_ = true;
  QStringList folder_paths_;
  geometry::RigCalibration virtual_rig_;
  double pose_[6] = {-40, 0, 700, 15, -10, 5};  // x, y, distance, yaw, pitch, roll
  std::vector<View> views_;
  QStringList skipped_;
  std::optional<calib::CameraCalibration> camera_result_;
  std::optional<pipeline::RigSessionResult> rig_result_;
  QString last_error_;
  bool busy_ = false;
  bool preview_found_ = false;
  bool preview_pending_ = false;
  std::shared_ptr<std::atomic<bool>> cancel_;
  cv::Mat preview_image_;
  std::vector<Eigen::Vector2d> preview_corners_;
  int capture_counter_ = 0;

  // widgets
  QComboBox* board_type_ = nullptr;
  QSpinBox* board_cols_ = nullptr;
  QSpinBox* board_rows_ = nullptr;
  QDoubleSpinBox* board_square_ = nullptr;
  QDoubleSpinBox* board_marker_ = nullptr;
  QLabel* board_preview_ = nullptr;
  QLabel* board_message_ = nullptr;
  QRadioButton* source_virtual_ = nullptr;
  QRadioButton* source_folder_ = nullptr;
  QLineEdit* folder_edit_ = nullptr;
  QDoubleSpinBox* pose_spins_[6] = {};
  QWidget* pose_box_ = nullptr;
  QPushButton* capture_button_ = nullptr;
  QPushButton* load_button_ = nullptr;
  ImageOverlayView* live_view_ = nullptr;
  CoverageView* coverage_ = nullptr;
  QLabel* hint_label_ = nullptr;
  QListWidget* view_list_ = nullptr;
  QLabel* views_status_ = nullptr;
  QPushButton* solve_button_ = nullptr;
  QPushButton* cancel_button_ = nullptr;
  QPushButton* drop_button_ = nullptr;
  QProgressBar* progress_ = nullptr;
  ErrorBarChart* chart_ = nullptr;
  ImageOverlayView* residual_view_ = nullptr;
  QLabel* solve_status_ = nullptr;
  QTextEdit* summary_ = nullptr;
  QComboBox* camera_model_ = nullptr;
  QComboBox* projector_model_ = nullptr;
  QCheckBox* camera_fix_aspect_ = nullptr;
  QCheckBox* camera_fix_pp_ = nullptr;
  QCheckBox* projector_fix_aspect_ = nullptr;
  QCheckBox* projector_fix_pp_ = nullptr;
};

}  // namespace fringe::ui
