#include "ui/virtual_panel.h"

#include "core/devices/factory.h"

#include <QComboBox>
#include <QDoubleSpinBox>
#include <QFormLayout>
#include <QSettings>

#include "core/sim/presets.h"

namespace fringe::ui {

VirtualPanel::VirtualPanel(QWidget* parent) : QWidget(parent) {
  auto* f = new QFormLayout(this);
  scene_ = new QComboBox;
  scene_->setObjectName("scene");
  // Every preset the virtual scanner opens as a device (one camera, two cameras, colour, moving),
  // in the core's order; the tooltip is its description.
  for (const auto& info : sim::ListPresets()) {
    devices::DeviceOptions o;
    o.backend = "virtual";
    o.source = info.name;
    if (!devices::DescribeDevice(o).ok()) continue;  // several views are a simulation, not a device
    scene_->addItem(QString::fromStdString(info.name), QString::fromStdString(info.name));
    scene_->setItemData(scene_->count() - 1, QString::fromStdString(info.description), Qt::ToolTipRole);
  }
  scene_->setToolTip("The simulated object in front of the virtual camera and projector");
  f->addRow("Scene", scene_);
  auto spin = [&](const char* name, double lo, double hi, double value, double step, const char* suffix,
                  const char* tip) {
    auto* s = new QDoubleSpinBox;
    s->setObjectName(name);
    s->setRange(lo, hi);
    s->setValue(value);
    s->setSingleStep(step);
    s->setSuffix(suffix);
    s->setToolTip(tip);
    return s;
  };
  offset_ = spin("objectOffset", -150, 150, 0, 5, " mm", "Moves the object along the camera axis: − nearer, + farther "
                 "than the preset's distance");
  f->addRow("Object offset", offset_);
  yaw_ = spin("objectYaw", -60, 60, 0, 5, "°", "Turns the object about its vertical axis");
  f->addRow("Object yaw", yaw_);
  pitch_ = spin("objectPitch", -60, 60, 0, 5, "°", "Tilts the object about its horizontal axis");
  f->addRow("Object pitch", pitch_);
  noise_ = spin("noise", 0, 20, 1, 0.5, " DN", "Camera noise σ in 8-bit grey levels");
  f->addRow("Camera noise σ", noise_);
  gamma_ = spin("projectorGamma", 0.3, 3.0, 1.0, 0.1, "", "Projector gamma (2.2 = an uncompensated projector)");
  f->addRow("Projector gamma", gamma_);
  ambient_ = spin("ambient", 0, 1, 0.05, 0.05, "", "Ambient light as a fraction of the projector's full white");
  f->addRow("Ambient light", ambient_);
  connect(scene_, QOverload<int>::of(&QComboBox::currentIndexChanged), this, [this] { emit sceneChosen(scene()); });
  for (auto* s : {offset_, yaw_, pitch_, noise_, gamma_, ambient_})
    connect(s, QOverload<double>::of(&QDoubleSpinBox::valueChanged), this, &VirtualPanel::changed);
}

QString VirtualPanel::scene() const { return scene_->currentData().toString(); }

bool VirtualPanel::setScene(const QString& preset) {
  const int i = scene_->findData(preset);
  if (i < 0) return false;
  const QSignalBlocker block(scene_);
  scene_->setCurrentIndex(i);
  return true;
}

devices::DeviceOptions VirtualPanel::deviceOptions() const {
  devices::DeviceOptions o;
  o.backend = "virtual";
  o.source = scene().toStdString();
  o.object_offset_mm = offset_->value();
  o.object_yaw_deg = yaw_->value();
  o.object_pitch_deg = pitch_->value();
  o.noise_sigma = noise_->value();
  o.projector_gamma = gamma_->value();
  o.ambient = ambient_->value();
  return o;
}

void VirtualPanel::saveSettings(QSettings& s) const {
  s.setValue("virtual/scene", scene());
  s.setValue("virtual/offset_mm", offset_->value());
  s.setValue("virtual/yaw_deg", yaw_->value());
  s.setValue("virtual/pitch_deg", pitch_->value());
  s.setValue("virtual/noise", noise_->value());
  s.setValue("virtual/gamma", gamma_->value());
  s.setValue("virtual/ambient", ambient_->value());
}

void VirtualPanel::restoreSettings(const QSettings& s) {
  const QSignalBlocker block(this);
  setScene(s.value("virtual/scene", "plane500").toString());
  offset_->setValue(s.value("virtual/offset_mm", 0.0).toDouble());
  yaw_->setValue(s.value("virtual/yaw_deg", 0.0).toDouble());
  pitch_->setValue(s.value("virtual/pitch_deg", 0.0).toDouble());
  noise_->setValue(s.value("virtual/noise", 1.0).toDouble());
  gamma_->setValue(s.value("virtual/gamma", 1.0).toDouble());
  ambient_->setValue(s.value("virtual/ambient", 0.05).toDouble());
}

}  // namespace fringe::ui
