#include "ui/calibration_wizard.h"

#include <QMessageBox>

#include "ui/calibration/board_page.h"
#include "ui/calibration/solve_page.h"
#include "ui/calibration/source_page.h"
#include "ui/calibration/summary_page.h"
#include "ui/calibration/views_page.h"

namespace fringe::ui {

CalibrationWizard::CalibrationWizard(Kind kind, QWidget* parent)
    : QWizard(parent),
      kind_(kind),
      model_(new CalibrationModel(kind == Kind::kCamera ? CalibrationModel::Kind::kCamera : CalibrationModel::Kind::kRig,
                                  this)) {
  setWindowTitle(kind == Kind::kCamera ? "Calibrate a camera" : "Calibrate camera + projector");
  setWizardStyle(QWizard::ClassicStyle);
  setOption(QWizard::NoBackButtonOnStartPage);
  board_page_ = new BoardPage(model_);
  source_page_ = new SourcePage(model_);
  views_page_ = new ViewsPage(model_);
  solve_page_ = new SolvePage(model_);
  setPage(kBoardPage, board_page_);
  setPage(kSourcePage, source_page_);
  setPage(kViewsPage, views_page_);
  setPage(kSolvePage, solve_page_);
  setPage(kSummaryPage, new SummaryPage(model_));
  resize(1100, 720);
  connect(model_, &CalibrationModel::viewsChanged, this, &CalibrationWizard::viewsChanged);
  connect(model_, &CalibrationModel::previewUpdated, this, &CalibrationWizard::previewUpdated);
  connect(model_, &CalibrationModel::solved, this, &CalibrationWizard::solved);
  connect(model_, &CalibrationModel::failed, this, &CalibrationWizard::failed);
  // A camera's live image runs while the Views page shows, and only then.
  connect(this, &QWizard::currentIdChanged, model_, [this](int id) { model_->setLive(id == kViewsPage); });
  ask_discard_ = [this] {
    return QMessageBox::question(this, "Discard views?",
                                 QString("%1 captured view(s) and any result not saved will be lost. Close the wizard?")
                                     .arg(model_->viewCount()),
                                 QMessageBox::Discard | QMessageBox::Cancel, QMessageBox::Cancel) == QMessageBox::Discard;
  };
}

CalibrationWizard::~CalibrationWizard() { model_->cancel(); }

bool CalibrationWizard::setBoardSpec(const QString& spec) { return board_page_->setSpec(spec); }

void CalibrationWizard::useVirtualScanner() {
  model_->useVirtualScanner();
  source_page_->syncFromModel();
}

void CalibrationWizard::useFolders(const QStringList& paths) {
  model_->useFolders(paths);
  source_page_->syncFromModel();
}

void CalibrationWizard::offerDevice(CalibrationModel::LiveDevice device) {
  model_->offerDevice(std::move(device));
  source_page_->syncFromModel();
}

void CalibrationWizard::useDevice() {
  model_->useDevice();
  source_page_->syncFromModel();
}

void CalibrationWizard::withdrawDevice(const QString& why) {
  model_->withdrawDevice(why);
  source_page_->syncFromModel();
}

void CalibrationWizard::setVirtualPose(double x, double y, double distance, double yaw, double pitch, double roll) {
  model_->setVirtualPose({x, y, distance, yaw, pitch, roll});
  views_page_->showPose();
}

void CalibrationWizard::solve() {
  solve_page_->applyModels();
  model_->solve();
}

void CalibrationWizard::setModels(calib::DistortionModel camera, bool camera_fix_aspect, bool camera_fix_pp,
                                  calib::DistortionModel projector, bool projector_fix_aspect, bool projector_fix_pp) {
  solve_page_->setModels(camera, camera_fix_aspect, camera_fix_pp, projector, projector_fix_aspect, projector_fix_pp);
}

void CalibrationWizard::reject() {
  if (model_->hasUnsavedViews() && !ask_discard_()) return;
  model_->setLive(false);
  model_->cancel();  // a running capture, load or solve stops at its next poll
  QWizard::reject();
}

}  // namespace fringe::ui
