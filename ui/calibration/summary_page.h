#pragma once
// Wizard page 5: the parameters with their standard deviations (pipeline::FullReport, what
// `fringe calibrate` prints) and Save (OpenCV YAML with the std devs). Finish offers a rig
// result to the studio for its following scans.
#include <QWizardPage>

class QTextEdit;

namespace fringe::ui {

class CalibrationModel;

class SummaryPage : public QWizardPage {
  Q_OBJECT
 public:
  SummaryPage(CalibrationModel* model, QWidget* parent = nullptr);
  void initializePage() override;

 private:
  CalibrationModel* model_;
  QTextEdit* text_ = nullptr;
};

}  // namespace fringe::ui
