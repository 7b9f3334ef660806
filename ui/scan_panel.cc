#include "ui/scan_panel.h"

#include <QCheckBox>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QFormLayout>
#include <QLabel>
#include <QHBoxLayout>
#include <QLineEdit>
#include <QSettings>
#include <QSpinBox>

namespace fringe::ui {

ScanPanel::ScanPanel(QWidget* parent) : QWidget(parent) {
  auto* f = new QFormLayout(this);
  stereo_ = new QCheckBox("Two cameras");
  stereo_->setObjectName("stereo");
  stereo_->setEnabled(false);
  stereo_->setToolTip("Both cameras capture each pattern together and are matched by their two phases: the "
                      "projector needs no calibration and its gamma cancels (needs a device with two cameras and "
                      "their calibration, fringe calibrate stereo)");
  own_pattern_ = new QCheckBox("Preset's pattern");
  own_pattern_->setObjectName("ownPattern");
  own_pattern_->setEnabled(false);
  own_pattern_->setToolTip("Project the virtual preset's own sequence (e.g. three frequencies, the 3-image "
                           "visibility-modulated set) instead of the design below");
  f->addRow("Cameras", stereo_);
  f->addRow("Pattern source", own_pattern_);
  cue_ = new QComboBox;
  cue_->setObjectName("pattern");
  for (const auto& c : patterns::UnwrapCues()) {
    cue_->addItem(c.label, c.name);
    cue_->setItemData(cue_->count() - 1, c.help, Qt::ToolTipRole);
  }
  cue_->setToolTip("How each fringe's order is found: a second fringe set, three frequencies, or a Gray code");
  f->addRow("Pattern", cue_);
  steps_ = new QSpinBox;
  steps_->setObjectName("steps");
  steps_->setRange(3, 12);
  steps_->setValue(3);
  steps_->setToolTip("Phase steps per fringe set (N-step phase shifting): more steps, less noise, longer scans");
  f->addRow("Steps", steps_);
  periods_ = new QSpinBox;
  periods_->setObjectName("periods");
  periods_->setRange(2, 128);
  periods_->setValue(16);
  periods_->setToolTip("Fringe periods across the projector (pitch = width / periods): more periods, finer depth");
  f->addRow("Periods", periods_);
  vertical_ = new QCheckBox("Vertical");
  vertical_->setObjectName("vertical");
  vertical_->setChecked(true);
  vertical_->setToolTip("Vertical fringes: encode the projector column");
  horizontal_ = new QCheckBox("Horizontal");
  horizontal_->setObjectName("horizontal");
  horizontal_->setToolTip("Horizontal fringes: encode the projector row (needed by the eight-image method)");
  auto* dirs = new QHBoxLayout;
  dirs->addWidget(vertical_);
  dirs->addWidget(horizontal_);
  f->addRow("Fringes", dirs);
  design_text_ = new QLineEdit;
  design_text_->setObjectName("designText");
  design_text_->setReadOnly(true);
  design_text_->setToolTip("The pattern design as `fringe scan --pattern` takes it");
  f->addRow("Design", design_text_);
  settle_ = new QDoubleSpinBox;
  settle_->setObjectName("settle");
  settle_->setRange(0, 2000);
  settle_->setSuffix(" ms");
  settle_->setToolTip("Wait after a pattern is shown before capturing (exposure + projector latency)");
  f->addRow("Settle time", settle_);
  min_mod_ = new QDoubleSpinBox;
  min_mod_->setObjectName("minModulation");
  min_mod_->setRange(0, 255);
  min_mod_->setValue(4);
  min_mod_->setSuffix(" DN");
  min_mod_->setToolTip("Pixels whose fringe amplitude I'' is below this (8-bit DN) are masked: unlit or dark surfaces");
  f->addRow("Min. modulation", min_mod_);
  min_gamma_ = new QDoubleSpinBox;
  min_gamma_->setObjectName("minGamma");
  min_gamma_->setRange(0, 1);
  min_gamma_->setSingleStep(0.01);
  min_gamma_->setValue(0.08);
  min_gamma_->setToolTip("Pixels whose data modulation γ = I''/I' is below this are masked: ambient light or saturation");
  f->addRow("Min. γ", min_gamma_);
  max_residual_ = new QDoubleSpinBox;
  max_residual_->setObjectName("maxUnwrapResidual");
  max_residual_->setRange(0.1, 3.1);
  max_residual_->setSingleStep(0.1);
  max_residual_->setValue(decode::DecodeOptions{}.max_unwrap_residual);
  max_residual_->setSuffix(" rad");
  max_residual_->setToolTip("Temporal unwrapping leaves out pixels whose coarse and fine phases disagree by more than this "
                            "(a distorting or uncompensated projector needs more; two cameras tolerate 2 rad: the epipolar "
                            "band rejects a wrong fringe order)");
  f->addRow("Max. unwrap residual", max_residual_);
  method_ = new QComboBox;
  method_->setObjectName("triangulation");
  for (const auto& m : reconstruct::Methods()) {
    method_->addItem(m.label, m.name);
    method_->setItemData(method_->count() - 1, m.help, Qt::ToolTipRole);
  }
  method_->setToolTip("How camera pixels and projector phase become 3D points");
  f->addRow("Triangulation", method_);
  window_label_ = new QLabel;
  window_label_->setObjectName("searchWindow");
  window_label_->setWordWrap(true);
  window_label_->setToolTip("Markers and reference lines are searched here: drag a rectangle on the "
                            "Data modulation γ map (right-click there clears it), e.g. to leave out dark or "
                            "saturated areas");
  f->addRow("Search window", window_label_);
  setSearchWindow({});
  auto emit_changed = [this] {
    UpdateDesignText();
    emit changed();
  };
  connect(cue_, QOverload<int>::of(&QComboBox::currentIndexChanged), this, emit_changed);
  connect(steps_, QOverload<int>::of(&QSpinBox::valueChanged), this, emit_changed);
  connect(periods_, QOverload<int>::of(&QSpinBox::valueChanged), this, emit_changed);
  connect(vertical_, &QCheckBox::toggled, this, [this, emit_changed](bool on) {
    if (!on && !horizontal_->isChecked()) horizontal_->setChecked(true);  // one direction at least
    emit_changed();
  });
  connect(horizontal_, &QCheckBox::toggled, this, [this, emit_changed](bool on) {
    if (!on && !vertical_->isChecked()) vertical_->setChecked(true);
    emit_changed();
  });
  connect(method_, QOverload<int>::of(&QComboBox::currentIndexChanged), this, emit_changed);
  connect(own_pattern_, &QCheckBox::toggled, this, emit_changed);
  connect(stereo_, &QCheckBox::toggled, this, emit_changed);
  connect(min_mod_, QOverload<double>::of(&QDoubleSpinBox::valueChanged), this, emit_changed);
  connect(min_gamma_, QOverload<double>::of(&QDoubleSpinBox::valueChanged), this, emit_changed);
  connect(max_residual_, QOverload<double>::of(&QDoubleSpinBox::valueChanged), this, emit_changed);
  UpdateDesignText();
}

patterns::PatternDesign ScanPanel::ownDesign() const {
  patterns::PatternDesign d;
  for (const auto& c : patterns::UnwrapCues())
    if (cue_->currentData().toString() == c.name) d.cue = c.cue;
  d.steps = steps_->value();
  d.periods = periods_->value();
  d.vertical = vertical_->isChecked();
  d.horizontal = horizontal_->isChecked();
  return d;
}

patterns::PatternDesign ScanPanel::design() const {
  return pipeline::DesignForMethod(ownDesign(), scanOptions().triangulation.method,
                                   stereo() ? geometry::SensorKind::kCameraRig : geometry::SensorKind::kCameraProjector);
}

void ScanPanel::setDesign(const patterns::PatternDesign& d) {
  cue_->setCurrentIndex(std::max(0, cue_->findData(patterns::UnwrapCueName(d.cue))));
  steps_->setValue(d.steps);
  periods_->setValue(d.periods);
  vertical_->setChecked(d.vertical);
  horizontal_->setChecked(d.horizontal);
}

void ScanPanel::setSearchWindow(const QRect& w) {
  search_window_ = w.normalized();
  window_label_->setText(search_window_.isEmpty()
                             ? QString("whole image (drag on the γ map)")
                             : QString("%1, %2  %3 × %4 px").arg(search_window_.x()).arg(search_window_.y())
                                   .arg(search_window_.width()).arg(search_window_.height()));
  emit changed();
}

std::vector<std::string> ScanPanel::OwnedOptions() {
  return {"decode.min_modulation", "decode.min_gamma", "decode.max_unwrap_residual", "triangulation.method",
          "decode.references.search_window", "sync.settle_ms"};
}

pipeline::ScanOptions ScanPanel::scanOptions(pipeline::ScanOptions base) const {
  pipeline::ScanOptions o = base;
  if (!search_window_.isEmpty())
    o.decode.references.search_window =
        cv::Rect(search_window_.x(), search_window_.y(), search_window_.width(), search_window_.height());
  o.decode.min_modulation = min_mod_->value();
  o.decode.min_gamma = min_gamma_->value();
  o.decode.max_unwrap_residual = max_residual_->value();
  reconstruct::ParseMethod(methodName().toStdString(), &o.triangulation.method);
  return o;
}

void ScanPanel::setOwnPatternAvailable(bool available) {
  own_pattern_->setEnabled(available);
  UpdateDesignText();
}
bool ScanPanel::ownPattern() const { return own_pattern_->isEnabled() && own_pattern_->isChecked(); }

void ScanPanel::setTwoCameras(bool available) {
  stereo_->setEnabled(available);
  UpdateDesignText();
  emit changed();
}
bool ScanPanel::stereo() const { return stereo_->isEnabled() && stereo_->isChecked(); }

double ScanPanel::settleMs() const { return settle_->value(); }
QString ScanPanel::methodName() const { return method_->currentData().toString(); }
void ScanPanel::setMethod(const QString& name) { method_->setCurrentIndex(std::max(0, method_->findData(name))); }

void ScanPanel::setFolderMode(bool folder) {
  folder_ = folder;
  UpdateDesignText();
}

void ScanPanel::UpdateDesignText() {
  // A Gray code alone has no fringes: steps and periods do not apply.
  const bool fringes = cue_->currentData().toString() != patterns::UnwrapCueName(patterns::UnwrapCue::kGrayOnly);
  const bool designed = !folder_ && !ownPattern();
  for (QWidget* w : std::initializer_list<QWidget*>{cue_, vertical_, horizontal_}) w->setEnabled(designed);
  steps_->setEnabled(designed && fringes);
  periods_->setEnabled(designed && fringes);
  // Two cameras are matched by phase: the triangulation method does not apply.
  method_->setEnabled(!stereo());
  design_text_->setText(folder_ ? "the recording's sequence.json"
                        : ownPattern() ? "the preset's own sequence"
                                       : QString::fromStdString(design().ToString()));
}

void ScanPanel::saveSettings(QSettings& s) const {
  // The user's own design: the directions a method or two cameras add are not the user's choice.
  s.setValue("scan/pattern", QString::fromStdString(ownDesign().ToString()));
  s.setValue("scan/method", methodName());
  s.setValue("scan/settle_ms", settle_->value());
  s.setValue("scan/min_modulation", min_mod_->value());
  s.setValue("scan/min_gamma", min_gamma_->value());
  s.setValue("scan/max_unwrap_residual", max_residual_->value());
  s.setValue("scan/stereo", stereo_->isChecked());
  s.setValue("scan/own_pattern", own_pattern_->isChecked());
}

void ScanPanel::restoreSettings(const QSettings& s) {
  // The design is restored whole (as the user chose it) or not at all.
  auto d = patterns::PatternDesign::Parse(s.value("scan/pattern", "cue").toString().toStdString());
  if (d.ok()) setDesign(*d);
  setMethod(s.value("scan/method", "nonlinear").toString());
  settle_->setValue(s.value("scan/settle_ms", 0.0).toDouble());
  min_mod_->setValue(s.value("scan/min_modulation", 4.0).toDouble());
  min_gamma_->setValue(s.value("scan/min_gamma", 0.08).toDouble());
  max_residual_->setValue(s.value("scan/max_unwrap_residual", decode::DecodeOptions{}.max_unwrap_residual).toDouble());
  stereo_->setChecked(s.value("scan/stereo", false).toBool());
  own_pattern_->setChecked(s.value("scan/own_pattern", false).toBool());
}

}  // namespace fringe::ui
