#include "ui/calibration/views_page.h"

#include <QDoubleSpinBox>
#include <QFileInfo>
#include <QFormLayout>
#include <QGroupBox>
#include <QHBoxLayout>
#include <QLabel>
#include <QListWidget>
#include <QPushButton>
#include <QVBoxLayout>

#include "core/devices/folder_camera.h"
#include "ui/calibration/calibration_model.h"
#include "ui/calibration/coverage_view.h"
#include "ui/calibration/image_overlay_view.h"

namespace fringe::ui {

ViewsPage::ViewsPage(CalibrationModel* model, QWidget* parent) : QWizardPage(parent), model_(model) {
  setTitle("Views");
  setSubTitle("Show the board in many poses: tilted 20–45° in every direction, near every image corner, "
              "filling the view. Green dots: the board as detected.");
  live_ = new ImageOverlayView;
  live_->setObjectName("liveView");
  coverage_ = new CoverageView;
  coverage_->setToolTip("Where board corners have been seen (red: none yet). The image corners matter most: lens "
                        "distortion is largest there.");
  hint_ = new QLabel;
  hint_->setWordWrap(true);
  list_ = new QListWidget;
  status_ = new QLabel;
  status_->setWordWrap(true);
  pose_box_ = new QGroupBox("Virtual board pose");
  auto* pose_form = new QFormLayout(pose_box_);
  const char* names[6] = {"x (mm)", "y (mm)", "z, ahead (mm)", "yaw (°)", "pitch (°)", "roll (°)"};
  for (int i = 0; i < 6; ++i) {
    pose_[i] = new QDoubleSpinBox;
    pose_[i]->setSingleStep(i < 3 ? 10 : 5);
    pose_form->addRow(names[i], pose_[i]);
    connect(pose_[i], QOverload<double>::of(&QDoubleSpinBox::valueChanged), this, [this, i](double v) {
      CalibrationModel::Pose p = model_->virtualPose();
      p[i] = v;
      model_->setVirtualPose(p);
    });
  }
  showPose();
  capture_ = new QPushButton("Capture view");
  capture_->setObjectName("capture");
  capture_->setShortcut(QKeySequence(Qt::Key_Space));
  reload_ = new QPushButton("Reload");
  remove_ = new QPushButton("Remove view");
  fix_ = new QPushButton("Fix a skipped image by hand…");
  fix_->setObjectName("fixByHand");
  fix_->setToolTip("Shows an image where the board was not found: click the board's four outer corners (the first "
                   "corner, the end of its first row, the last corner, the start of the last row) and the corners "
                   "between are found from them");
  connect(fix_, &QPushButton::clicked, this, &ViewsPage::StartFix);
  connect(capture_, &QPushButton::clicked, model_, &CalibrationModel::captureView);
  connect(reload_, &QPushButton::clicked, model_, &CalibrationModel::loadFolders);
  connect(remove_, &QPushButton::clicked, this, [this] { model_->removeView(list_->currentRow()); });
  auto* side = new QVBoxLayout;
  side->addWidget(pose_box_);
  side->addWidget(capture_);
  side->addWidget(reload_);
  side->addWidget(new QLabel("Coverage of the image"));
  side->addWidget(coverage_);
  side->addWidget(hint_);
  side->addWidget(list_, 1);
  side->addWidget(remove_);
  side->addWidget(fix_);
  auto* main = new QHBoxLayout;
  main->addWidget(live_, 3);
  main->addLayout(side, 1);
  auto* layout = new QVBoxLayout(this);
  layout->addLayout(main, 1);
  layout->addWidget(status_);
  connect(list_, &QListWidget::currentRowChanged, this, &ViewsPage::ShowView);
  connect(model_, &CalibrationModel::viewsChanged, this, &ViewsPage::UpdateViews);
  connect(model_, &CalibrationModel::status, status_, &QLabel::setText);
  connect(model_, &CalibrationModel::previewUpdated, this, [this] {
    live_->set(model_->previewImage(), model_->previewCorners(), {}, 1, model_->previewCaption());
  });
  connect(model_, &CalibrationModel::busyChanged, this, [this](bool busy) {
    capture_->setEnabled(!busy);
    reload_->setEnabled(!busy);
    remove_->setEnabled(!busy);
    fix_->setEnabled(!busy);
    emit completeChanged();
  });
  UpdateViews();
}

void ViewsPage::showPose() {
  // The fisheye sees past 90°: the board may sit beside the camera (z down to −300 mm), turned to it.
  const bool omni = model_->lens() == CalibrationModel::Lens::kOmni;
  const double lo[6] = {-300, -300, 250, -60, -60, -180}, hi[6] = {300, 300, 1500, 60, 60, 180};
  const double omni_lo[6] = {-700, -700, -300, -90, -90, -180}, omni_hi[6] = {700, 700, 1500, 90, 90, 180};
  for (int i = 0; i < 6; ++i) {
    const QSignalBlocker block(pose_[i]);
    pose_[i]->setRange(omni ? omni_lo[i] : lo[i], omni ? omni_hi[i] : hi[i]);
    pose_[i]->setValue(model_->virtualPose()[i]);
  }
}

void ViewsPage::initializePage() {
  const bool v = model_->virtualSource();
  pose_box_->setVisible(v);
  pose_box_->setTitle(model_->lens() == CalibrationModel::Lens::kOmni ? "Virtual board pose (185° fisheye)"
                                                                     : "Virtual board pose");
  showPose();
  const calib::BoardSpec& board = model_->board();
  live_->setGrid(board.type == calib::BoardType::kChessboard ? board.cols : 0, board.rows);
  const bool d = model_->deviceSource();
  capture_->setVisible(v || d);
  capture_->setToolTip(d && model_->kind() == CalibrationModel::Kind::kRig
                           ? "Projects the fringes on the board and captures them (hold the board still)"
                           : "Adds the view the live image shows (Space)");
  reload_->setVisible(!v && !d);
  if (v) model_->refreshPreview();
  else if (!d && model_->viewCount() == 0) model_->loadFolders();
}

bool ViewsPage::isComplete() const {
  return !model_->busy() && model_->views().CanSolve().ok();
}

void ViewsPage::UpdateViews() {
  const int keep = list_->currentRow();
  {
    const QSignalBlocker block(list_);
    list_->clear();
    const bool rig = model_->kind() == CalibrationModel::Kind::kRig;
    for (const auto& v : model_->views().views()) {
      const QString name = QString::fromStdString(v.name);
      QString text = QString("%1 — %2 corners").arg(QFileInfo(name).fileName().isEmpty() ? name : QFileInfo(name).fileName())
                         .arg(v.camera.image.size());
      if (rig) text += QString(", %1 in the projector").arg(v.projector.image.size());
      if (!v.note.empty()) text += " (" + QString::fromStdString(v.note) + ")";
      list_->addItem(text);
    }
    // The selection stays where the user put it (a new capture does not jump to view 1).
    if (keep >= 0 && keep < list_->count()) list_->setCurrentRow(keep);
  }
  std::vector<Eigen::Vector2d> corners;
  for (const auto& v : model_->views().views()) corners.insert(corners.end(), v.camera.image.begin(), v.camera.image.end());
  coverage_->set(model_->lens() == CalibrationModel::Lens::kOmni ? model_->views().PolarCoverage() : model_->views().Coverage(),
                 std::move(corners));
  hint_->setText(model_->hintText());
  fix_->setVisible(!model_->skippedImages().isEmpty());
  if (!fixing_.isEmpty() && !model_->skippedImages().contains(fixing_)) {
    fixing_.clear();  // fixed: the board is among the views now
    live_->setClickHandler({});
    live_->setMarks({});
  }
  if (!model_->virtualSource() && !model_->deviceSource() && list_->currentRow() < 0 && list_->count() > 0)
    list_->setCurrentRow(0);
  emit completeChanged();
}

void ViewsPage::ShowView(int row) {
  if (row < 0 || row >= model_->viewCount()) return;
  // Another image on show: clicks no longer belong to the skipped one.
  fixing_.clear();
  clicks_.clear();
  live_->setClickHandler({});
  live_->setMarks({});
  const auto& v = model_->views().views()[row];
  live_->set(v.image, v.camera.image, {}, 1, QString::fromStdString(v.name));
}

namespace {

QString FixCaption(const QString& path, int clicks) {
  return QFileInfo(path).fileName() +
         QString(": click the board's first corner, the end of its first row, the last corner, the start of the last row "
                 "(%1/4)").arg(clicks);
}

}  // namespace

void ViewsPage::StartFix() {
  const QStringList skipped = model_->skippedImages();
  if (skipped.isEmpty()) return;
  // The next one after the image being fixed, so every skipped image can be reached.
  const int at = fixing_.isEmpty() ? 0 : (skipped.indexOf(fixing_) + 1) % skipped.size();
  fixing_ = skipped[at];
  clicks_.clear();
  auto image = devices::ReadCapture(fixing_.toStdString());
  if (!image.ok()) {
    status_->setText(QString::fromStdString(image.status().message()).toHtmlEscaped());
    fixing_.clear();
    return;
  }
  live_->setMarks({});
  live_->setClickHandler([this](const Eigen::Vector2d& p) { FixClicked(p); });
  live_->set(*image, {}, {}, 1, FixCaption(fixing_, 0));
}

void ViewsPage::FixClicked(const Eigen::Vector2d& p) {
  if (fixing_.isEmpty() || model_->busy()) return;
  clicks_.push_back(p);
  live_->setMarks(clicks_);
  live_->setCaption(FixCaption(fixing_, static_cast<int>(clicks_.size())));
  if (clicks_.size() < 4) return;
  const std::vector<Eigen::Vector2d> clicks = clicks_;
  clicks_.clear();
  live_->setClickHandler([this](const Eigen::Vector2d& q) { FixClicked(q); });
  model_->fixByOuterCorners(fixing_, clicks);
}

}  // namespace fringe::ui
