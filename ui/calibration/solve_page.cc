#include "ui/calibration/solve_page.h"

#include <QCheckBox>
#include <QComboBox>
#include <QGridLayout>
#include <QHBoxLayout>
#include <QLabel>
#include <QProgressBar>
#include <QPushButton>
#include <QVBoxLayout>

#include "ui/calibration/calibration_model.h"
#include "ui/calibration/error_bar_chart.h"
#include "ui/calibration/image_overlay_view.h"

namespace fringe::ui {

SolvePage::SolvePage(CalibrationModel* model, QWidget* parent) : QWizardPage(parent), model_(model) {
  setTitle("Solve");
  setSubTitle("Bundle adjustment over every view. Bars: each view's RMS reprojection error (click one to see "
              "its residual vectors, drawn 50x longer); drop views that stand out and solve again.");
  const bool rig = model_->kind() == CalibrationModel::Kind::kRig;
  camera_model_ = new QComboBox;
  projector_model_ = new QComboBox;
  for (auto* c : {camera_model_, projector_model_}) {
    for (auto m : {calib::DistortionModel::kNone, calib::DistortionModel::kK1, calib::DistortionModel::kK1K2,
                   calib::DistortionModel::kK1K2P1P2, calib::DistortionModel::kFull})
      c->addItem(calib::DistortionModelName(m));
    c->setCurrentText("k1k2");
    c->setToolTip("Lens distortion terms to estimate: more terms fit more, but need views that cover the image");
  }
  omni_degree_ = new QComboBox;
  omni_degree_->setObjectName("omniDegree");
  omni_degree_->addItem("auto (held-out views)");
  for (int n = 2; n <= 8; ++n) omni_degree_->addItem(QString::number(n));
  omni_degree_->setCurrentText("4");
  omni_degree_->setToolTip("Degree N of f(rho) = a0 + a2 rho^2 + … + aN rho^N; auto tries 2–6 on held-out views");
  degrees_ = new ErrorBarChart(nullptr);
  degrees_->setObjectName("degreeChart");
  degrees_->setToolTip("Each degree's RMS: blue on all views, green on held-out views (auto)");
  degrees_->setVisible(false);
  camera_fix_aspect_ = new QCheckBox("fixed aspect");
  camera_fix_pp_ = new QCheckBox("fixed principal point");
  projector_fix_aspect_ = new QCheckBox("fixed aspect");
  projector_fix_pp_ = new QCheckBox("fixed principal point");
  solve_ = new QPushButton("Solve");
  cancel_ = new QPushButton("Cancel solve");
  cancel_->setEnabled(false);
  drop_ = new QPushButton("Drop selected view and re-solve");
  progress_ = new QProgressBar;
  progress_->setRange(0, 100);
  chart_ = new ErrorBarChart([this](int i) { selectView(i); });
  residuals_ = new ImageOverlayView;
  status_ = new QLabel;
  status_->setWordWrap(true);
  // Two rows, so the page fits a laptop screen's width.
  auto* models = new QGridLayout;
  camera_label_ = new QLabel("Camera model");
  degree_label_ = new QLabel("Taylor degree");
  models->addWidget(camera_label_, 0, 0);
  models->addWidget(camera_model_, 0, 1);
  models->addWidget(degree_label_, 2, 0);
  models->addWidget(omni_degree_, 2, 1);
  models->addWidget(camera_fix_aspect_, 0, 2);
  models->addWidget(camera_fix_pp_, 0, 3);
  models->addWidget(new QLabel("Projector model"), 1, 0);
  models->addWidget(projector_model_, 1, 1);
  models->addWidget(projector_fix_aspect_, 1, 2);
  models->addWidget(projector_fix_pp_, 1, 3);
  for (QWidget* w : std::initializer_list<QWidget*>{projector_model_, projector_fix_aspect_, projector_fix_pp_,
                                                    models->itemAtPosition(1, 0)->widget()})
    w->setVisible(rig);
  auto* buttons = new QHBoxLayout;
  buttons->addWidget(solve_);
  buttons->addWidget(cancel_);
  buttons->addWidget(drop_);
  buttons->addWidget(progress_, 1);
  auto* layout = new QVBoxLayout(this);
  layout->addLayout(models);
  layout->addLayout(buttons);
  layout->addWidget(status_);
  auto* split = new QHBoxLayout;
  split->addWidget(chart_, 1);
  split->addWidget(residuals_, 1);
  split->addWidget(degrees_, 1);
  layout->addLayout(split, 1);
  ShowLens();
  connect(solve_, &QPushButton::clicked, this, [this] {
    applyModels();
    model_->solve();
  });
  connect(cancel_, &QPushButton::clicked, model_, &CalibrationModel::cancel);
  connect(drop_, &QPushButton::clicked, this, [this] {
    if (selected_ < 0 || selected_ >= model_->viewCount()) return;
    model_->removeView(selected_);
    applyModels();
    model_->solve();
  });
  connect(model_, &CalibrationModel::busyChanged, this, [this](bool busy) {
    solve_->setEnabled(!busy);
    drop_->setEnabled(!busy);
    cancel_->setEnabled(busy);
    emit completeChanged();
  });
  connect(model_, &CalibrationModel::progress, this, [this](double f, const QString&) {
    progress_->setValue(static_cast<int>(100 * f));
  });
  connect(model_, &CalibrationModel::status, status_, &QLabel::setText);
  connect(model_, &CalibrationModel::solved, this, &SolvePage::ShowResult);
  connect(model_, &CalibrationModel::failed, this, [this] { emit completeChanged(); });
  connect(model_, &CalibrationModel::viewsChanged, this, [this] {
    chart_->set({}, {}, 0);
    emit completeChanged();
  });
}

bool SolvePage::isComplete() const { return !model_->busy() && model_->solvedResult(); }

void SolvePage::ShowLens() {
  const bool omni = model_->lens() == CalibrationModel::Lens::kOmni;
  for (QWidget* w : std::initializer_list<QWidget*>{camera_label_, camera_model_, camera_fix_aspect_, camera_fix_pp_})
    w->setVisible(!omni);
  degree_label_->setVisible(omni);
  omni_degree_->setVisible(omni);
  degrees_->setVisible(omni && model_->omniResult() && model_->omniResult()->degrees.size() > 1);
}

void SolvePage::applyModels() {
  model_->setOmniDegree(omni_degree_->currentIndex() == 0 ? 0 : omni_degree_->currentText().toInt());
  calib::DistortionModel cm, pm;
  calib::ParseDistortionModel(camera_model_->currentText().toStdString(), &cm);
  calib::ParseDistortionModel(projector_model_->currentText().toStdString(), &pm);
  model_->setModels(cm, camera_fix_aspect_->isChecked(), camera_fix_pp_->isChecked(), pm,
                    projector_fix_aspect_->isChecked(), projector_fix_pp_->isChecked());
}

void SolvePage::setModels(calib::DistortionModel camera, bool camera_fix_aspect, bool camera_fix_pp,
                          calib::DistortionModel projector, bool projector_fix_aspect, bool projector_fix_pp) {
  camera_model_->setCurrentText(calib::DistortionModelName(camera));
  projector_model_->setCurrentText(calib::DistortionModelName(projector));
  camera_fix_aspect_->setChecked(camera_fix_aspect);
  camera_fix_pp_->setChecked(camera_fix_pp);
  projector_fix_aspect_->setChecked(projector_fix_aspect);
  projector_fix_pp_->setChecked(projector_fix_pp);
  applyModels();
}

void SolvePage::ShowResult() {
  progress_->setValue(100);
  if (model_->omniResult()) {
    const auto& o = *model_->omniResult();
    std::vector<double> rms;
    for (const auto& v : o.views) rms.push_back(v.used ? v.rms_px : 0.0);
    chart_->set(rms, {}, o.rms_px);
    std::vector<double> train, held;
    std::vector<QString> labels;
    for (const auto& d : o.degrees) {
      train.push_back(d.train_rms_px);
      held.push_back(d.heldout_rms_px);
      labels.push_back("N=" + QString::number(d.degree));
    }
    degrees_->setLabels(labels);
    double best = 1e9;
    for (double h : held) best = std::min(best, h > 0 ? h : best);
    degrees_->set(train, held, best < 1e9 ? best : o.rms_px);
  } else if (model_->cameraResult()) {
    const auto& c = *model_->cameraResult();
    chart_->set(c.view_rms_px, {}, c.rms_px);
  } else if (model_->rigResult()) {
    const auto& r = *model_->rigResult();
    chart_->set(r.camera.view_rms_px, r.projector.view_rms_px, r.stereo.rms_px);
    status_->setText(status_->text() + " (blue: camera, green: projector, dashed: stereo)");
  }
  ShowLens();
  selectView(0);
  emit completeChanged();
}

void SolvePage::selectView(int i) {
  selected_ = i;
  chart_->setSelected(i);
  if (model_->omniResult()) {
    const auto& o = *model_->omniResult();
    if (i < 0 || i >= model_->viewCount() || i >= static_cast<int>(o.views.size()) || !o.views[i].used) return;
    const auto& v = model_->views().views()[i];
    residuals_->set(v.image, v.camera.image, o.views[i].residuals, 50,
                    QString("view %1: RMS %2 px (residuals x50)").arg(i + 1).arg(o.views[i].rms_px, 0, 'f', 3));
    return;
  }
  const calib::CameraCalibration* c =
      model_->cameraResult() ? &*model_->cameraResult() : model_->rigResult() ? &model_->rigResult()->camera : nullptr;
  if (!c || i < 0 || i >= model_->viewCount() || i >= static_cast<int>(c->residuals.size())) return;
  const auto& v = model_->views().views()[i];
  residuals_->set(v.image, v.camera.image, c->residuals[i], 50,
                  QString("view %1: RMS %2 px (residuals x50)").arg(i + 1).arg(c->view_rms_px[i], 0, 'f', 3));
}

}  // namespace fringe::ui
