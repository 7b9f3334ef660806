#pragma once
// Wizard page 1: the board (chessboard / circles / ChArUco), a preview, printable SVG or PDF at
// true scale. Complete while the spec is valid.
#include <QWizardPage>

class QComboBox;
class QDoubleSpinBox;
class QLabel;
class QSpinBox;

namespace fringe::ui {

class CalibrationModel;

class BoardPage : public QWizardPage {
  Q_OBJECT
 public:
  BoardPage(CalibrationModel* model, QWidget* parent = nullptr);
  /// Sets the spec as the widgets would (false + a message on the page when invalid).
  bool setSpec(const QString& spec);
  bool isComplete() const override { return valid_; }
  /// Next (also QWizard::next()) only once the page's work is done.
  bool validatePage() override { return isComplete(); }

 private:
  void Update();
  void SavePdf(const QString& path);

  CalibrationModel* model_;
  bool valid_ = false;
  QComboBox* type_ = nullptr;
  QSpinBox* cols_ = nullptr;
  QSpinBox* rows_ = nullptr;
  QDoubleSpinBox* square_ = nullptr;
  QDoubleSpinBox* marker_ = nullptr;
  QLabel* preview_ = nullptr;
  QLabel* message_ = nullptr;
};

}  // namespace fringe::ui
