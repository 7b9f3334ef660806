#pragma once
// Wizard page 2: where the views come from — the virtual scanner, board images (camera) /
// capture folders (rig), or the studio's open camera (offered when one is open; its captures are
// kept in a folder the page names). Complete for the virtual scanner, once the paths given all
// exist, or once the camera opened; an empty or wrong path says so on the page (it never falls
// back to the virtual scanner).
#include <QWizardPage>

class QComboBox;
class QLabel;
class QLineEdit;
class QRadioButton;

namespace fringe::ui {

class CalibrationModel;

class SourcePage : public QWizardPage {
  Q_OBJECT
 public:
  SourcePage(CalibrationModel* model, QWidget* parent = nullptr);
  bool isComplete() const override;
  /// Next (also QWizard::next()) only once the page's work is done.
  bool validatePage() override { return isComplete(); }
  /// Mirrors the model (after useVirtualScanner/useFolders from outside the page).
  void syncFromModel();

 private:
  void ApplyFolderText();
  CalibrationModel* model_;
  QRadioButton* virtual_ = nullptr;
  QRadioButton* folder_ = nullptr;
  QRadioButton* device_ = nullptr;
  QLineEdit* keep_ = nullptr;
  QWidget* keep_row_ = nullptr;
  QLineEdit* paths_ = nullptr;
  QLabel* message_ = nullptr;
  QComboBox* lens_ = nullptr;
};

}  // namespace fringe::ui
