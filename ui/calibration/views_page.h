#pragma once
// Wizard page 3: the live image with the detected board drawn over it, the coverage of the image
// (core CoverageReport: corners count), hints for the poses still missing, the list of views.
// Virtual: board pose controls and Capture (Space). Camera: the live image and Capture (Space).
// Folders: loads every path on entering.
// Complete once the model has the views a solve needs and no job runs.
#include <QString>
#include <QWizardPage>
#include <Eigen/Core>
#include <vector>

class QDoubleSpinBox;
class QGroupBox;
class QLabel;
class QListWidget;
class QPushButton;

namespace fringe::ui {

class CalibrationModel;
class CoverageView;
class ImageOverlayView;

class ViewsPage : public QWizardPage {
  Q_OBJECT
 public:
  ViewsPage(CalibrationModel* model, QWidget* parent = nullptr);
  void initializePage() override;
  bool isComplete() const override;
  /// Next (also QWizard::next()) only once the page's work is done.
  bool validatePage() override { return isComplete(); }
  /// Shows pose values in the spin boxes without re-rendering each one.
  void showPose();

 private:
  void UpdateViews();
  void ShowView(int row);
  /// Fix by hand: shows the first skipped image and collects four clicks on its board's outer corners.
  void StartFix();
  void FixClicked(const Eigen::Vector2d& p);
  QString fixing_;  ///< the skipped image being fixed ("" = none)
  std::vector<Eigen::Vector2d> clicks_;
  QPushButton* fix_ = nullptr;

  CalibrationModel* model_;
  ImageOverlayView* live_ = nullptr;
  CoverageView* coverage_ = nullptr;
  QLabel* hint_ = nullptr;
  QListWidget* list_ = nullptr;
  QLabel* status_ = nullptr;
  QGroupBox* pose_box_ = nullptr;
  QDoubleSpinBox* pose_[6] = {};
  QPushButton* capture_ = nullptr;
  QPushButton* reload_ = nullptr;
  QPushButton* remove_ = nullptr;
};

}  // namespace fringe::ui
