#pragma once
// The click-through calibration wizard: a camera alone, or a camera + projector rig. It wires one
// QWizardPage per step (ui/calibration/*_page) to a shared CalibrationModel; Next is enabled only
// once a page's work is done (isComplete), long work runs on the model's Worker, and Cancel
// (or Esc) with captured views asks before throwing them away and stops a running job.
//
//   1. Board    2. Source    3. Views (live detection, coverage, hints)    4. Solve    5. Summary
//
// Sources: the virtual scanner, image files / capture folders, or a live camera the studio offers
// (its own open camera; a rig's fringes on the projector window), whose views are kept as files.
//
// The methods below are what the pages drive; they are public so tests drive them like a user.
#include <QWizard>
#include <functional>
#include <optional>

#include "core/pipeline/calibration_views.h"
#include "ui/calibration/calibration_model.h"

namespace fringe::ui {

class BoardPage;
class SolvePage;
class SourcePage;
class ViewsPage;

class CalibrationWizard : public QWizard {
  Q_OBJECT
 public:
  enum class Kind { kCamera, kRig };
  enum PageId { kBoardPage, kSourcePage, kViewsPage, kSolvePage, kSummaryPage };

  explicit CalibrationWizard(Kind kind, QWidget* parent = nullptr);
  ~CalibrationWizard() override;

  Kind kind() const { return kind_; }
  CalibrationModel* model() const { return model_; }
  bool setBoardSpec(const QString& spec);  ///< false (and a message on the page) when invalid
  calib::BoardSpec board() const { return model_->board(); }
  void useVirtualScanner();
  void useFolders(const QStringList& paths);  ///< images (camera) or capture folders (rig)
  /// Offers a live camera (the studio's open one) on the Source page; useDevice selects it.
  void offerDevice(CalibrationModel::LiveDevice device);
  void useDevice();
  /// The studio switched cameras: see CalibrationModel::withdrawDevice.
  void withdrawDevice(const QString& why);
  /// Virtual board pose: centre at (x, y, distance) mm in the camera frame, then yaw/pitch/roll (deg).
  void setVirtualPose(double x, double y, double distance, double yaw, double pitch, double roll);
  void captureView() { model_->captureView(); }
  void loadFolders() { model_->loadFolders(); }
  int viewCount() const { return model_->viewCount(); }
  const pipeline::CalibrationView& view(int i) const { return model_->views().views()[i]; }
  void removeView(int i) { model_->removeView(i); }
  QStringList skippedSources() const { return model_->skipped(); }
  QString hintText() const { return model_->hintText(); }
  void solve();
  void cancelSolve() { model_->cancel(); }
  void setModels(calib::DistortionModel camera, bool camera_fix_aspect, bool camera_fix_pp,
                 calib::DistortionModel projector, bool projector_fix_aspect, bool projector_fix_pp);
  bool busy() const { return model_->busy(); }
  const std::optional<calib::CameraCalibration>& cameraResult() const { return model_->cameraResult(); }
  const std::optional<pipeline::RigSessionResult>& rigResult() const { return model_->rigResult(); }
  QString summaryText() const { return model_->summaryText(); }
  QString lastError() const { return model_->lastError(); }
  bool saveTo(const QString& path) { return model_->saveTo(path); }
  void refreshPreview() { model_->refreshPreview(); }
  bool previewHasBoard() const { return model_->previewHasBoard(); }
  const geometry::RigCalibration& virtualRig() const { return model_->virtualRig(); }
  /// Replaces the "discard the captured views?" question of Cancel (tests answer it).
  void setDiscardPrompt(std::function<bool()> ask) { ask_discard_ = std::move(ask); }

  void reject() override;

 signals:
  void viewsChanged();
  void previewUpdated();
  void solved();
  void failed(const QString& message);

 private:
  Kind kind_;
  CalibrationModel* model_;
  BoardPage* board_page_ = nullptr;
  SourcePage* source_page_ = nullptr;
  ViewsPage* views_page_ = nullptr;
  SolvePage* solve_page_ = nullptr;
  std::function<bool()> ask_discard_;
};

}  // namespace fringe::ui
