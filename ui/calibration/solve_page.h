#pragma once
// Wizard page 4: the distortion models, Solve / Cancel (a running solve stops within a Ceres
// iteration), per-view error bars, the residual vectors of the selected view, drop a view and
// re-solve. Complete once a solve has succeeded (and none runs).
#include <QWizardPage>

#include "core/calib/camera_calibration.h"

class QCheckBox;
class QComboBox;
class QLabel;
class QProgressBar;
class QPushButton;

namespace fringe::ui {

class CalibrationModel;
class ErrorBarChart;
class ImageOverlayView;

class SolvePage : public QWizardPage {
  Q_OBJECT
 public:
  SolvePage(CalibrationModel* model, QWidget* parent = nullptr);
  bool isComplete() const override;
  /// Next (also QWizard::next()) only once the page's work is done.
  bool validatePage() override { return isComplete(); }
  /// The models the combo boxes and check boxes give, applied to the model.
  void applyModels();
  void setModels(calib::DistortionModel camera, bool camera_fix_aspect, bool camera_fix_pp,
                 calib::DistortionModel projector, bool projector_fix_aspect, bool projector_fix_pp);
  void selectView(int i);
  int selectedView() const { return selected_; }

 private:
  void ShowResult();
  /// The widgets of the camera's model: the distortion terms (pinhole) or the degree (omni).
  void ShowLens();
 protected:
  void initializePage() override { ShowLens(); }

 private:

  CalibrationModel* model_;
  int selected_ = 0;
  QComboBox* camera_model_ = nullptr;
  QComboBox* projector_model_ = nullptr;
  QComboBox* omni_degree_ = nullptr;
  QLabel* camera_label_ = nullptr;
  QLabel* degree_label_ = nullptr;
  ErrorBarChart* degrees_ = nullptr;
  QCheckBox* camera_fix_aspect_ = nullptr;
  QCheckBox* camera_fix_pp_ = nullptr;
  QCheckBox* projector_fix_aspect_ = nullptr;
  QCheckBox* projector_fix_pp_ = nullptr;
  QPushButton* solve_ = nullptr;
  QPushButton* cancel_ = nullptr;
  QPushButton* drop_ = nullptr;
  QProgressBar* progress_ = nullptr;
  ErrorBarChart* chart_ = nullptr;
  ImageOverlayView* residuals_ = nullptr;
  QLabel* status_ = nullptr;
};

}  // namespace fringe::ui
