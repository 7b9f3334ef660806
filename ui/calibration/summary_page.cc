#include "ui/calibration/summary_page.h"

#include <QFileDialog>
#include <QMessageBox>
#include <QPushButton>
#include <QTextEdit>
#include <QVBoxLayout>

#include "ui/calibration/calibration_model.h"

namespace fringe::ui {

SummaryPage::SummaryPage(CalibrationModel* model, QWidget* parent) : QWizardPage(parent), model_(model) {
  setTitle("Summary");
  setSubTitle("The parameters with their standard deviations. Save writes OpenCV YAML that the studio and "
              "`fringe` read; Finish uses a camera + projector result for the studio's next scans.");
  setFinalPage(true);
  text_ = new QTextEdit;
  text_->setReadOnly(true);
  text_->setFontFamily("monospace");
  auto* save = new QPushButton("Save…");
  auto* layout = new QVBoxLayout(this);
  layout->addWidget(text_, 1);
  layout->addWidget(save, 0, Qt::AlignRight);
  connect(save, &QPushButton::clicked, this, [this] {
    const bool camera = model_->kind() == CalibrationModel::Kind::kCamera;
    const QString path = QFileDialog::getSaveFileName(this, "Save calibration", camera ? "camera.yaml" : "calibration.yaml",
                                                      "OpenCV YAML (*.yaml *.yml)");
    if (!path.isEmpty() && !model_->saveTo(path)) QMessageBox::warning(this, "Save calibration", model_->lastError());
  });
}

void SummaryPage::initializePage() { text_->setPlainText(model_->summaryText()); }

}  // namespace fringe::ui
