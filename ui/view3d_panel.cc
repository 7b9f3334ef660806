#include "ui/view3d_panel.h"

#include <QSignalBlocker>

#include <QCheckBox>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QFontMetrics>
#include <QHBoxLayout>
#include <QLabel>
#include <QPushButton>
#include <QSettings>
#include <QVBoxLayout>

#include "ui/viz/scene_view.h"
#include "ui/vtk_view.h"

namespace fringe::ui {

View3dPanel::View3dPanel(QWidget* parent) : QWidget(parent) {
  auto* layout = new QVBoxLayout(this);
  layout->setContentsMargins(2, 2, 2, 2);
  // Two short rows, the tools first: nothing hides behind an overflow button (a tool bar outside a
  // main window cannot open one), and neither row asks a laptop-sized window to grow.
  auto* tools = new QWidget;
  tools->setObjectName("view3dTools");
  auto* rows = new QVBoxLayout(tools);
  rows->setContentsMargins(0, 0, 0, 0);
  rows->setSpacing(2);
  auto* row = new QHBoxLayout;
  auto* display = new QHBoxLayout;
  rows->addLayout(row);
  rows->addLayout(display);
  color_ = new QComboBox;
  color_->setObjectName("colorBy");
  for (auto m : {viz::ColorMode::kTexture, viz::ColorMode::kDepth, viz::ColorMode::kQuality,
                 viz::ColorMode::kNormal, viz::ColorMode::kSolid})
    color_->addItem(viz::ColorModeName(m), static_cast<int>(m));
  color_->setToolTip("Colour the scans by texture, depth (Z), decoding quality, normal direction or their list colour");
  row->addWidget(new QLabel("Colour by"));
  row->addWidget(color_);
  auto* show_as = new QComboBox;
  show_as->setObjectName("representation");
  show_as->addItems({"Surface", "Points", "Wireframe"});
  show_as->setToolTip("Draw meshes as triangles, as their vertices (a point cloud) or as edges");
  display->addWidget(show_as);
  auto* point_size = new QDoubleSpinBox;
  point_size->setObjectName("pointSize");
  point_size->setRange(1, 10);
  point_size->setValue(2);
  display->addWidget(new QLabel("Point size"));
  display->addWidget(point_size);
  auto* lighting = new QCheckBox("Lighting");
  lighting->setObjectName("lighting");
  lighting->setChecked(true);
  auto* axes = new QCheckBox("Axes");
  axes->setObjectName("axes");
  axes->setChecked(true);
  auto* grid = new QCheckBox("Grid");
  grid->setObjectName("grid");
  display->addWidget(lighting);
  display->addWidget(axes);
  display->addWidget(grid);
  display->addStretch(1);
  auto* pick = new QComboBox;
  pick->setObjectName("pickMode");
  pick->addItems({"Navigate", "Pick point", "Measure distance"});
  row->insertWidget(0, pick);
  auto* reset = new QPushButton("Fit");
  reset->setObjectName("fit");
  row->insertWidget(1, reset);
  row->addStretch(1);
  readout_ = new QLabel;
  readout_->setObjectName("readout");
  // Ignored: the label takes the room left and elides; it never asks the window to grow.
  readout_->setSizePolicy(QSizePolicy::Ignored, QSizePolicy::Preferred);
  readout_->setMinimumWidth(40);
  layout->addWidget(tools);
  layout->addWidget(readout_);
  view_ = new VtkView;
  layout->addWidget(view_, 1);
  connect(color_, QOverload<int>::of(&QComboBox::currentIndexChanged), this,
          [this] { emit colorModeChanged(colorMode()); });
  connect(show_as, QOverload<int>::of(&QComboBox::currentIndexChanged), this, [this](int i) {
    view_->scene().SetRepresentation(static_cast<viz::Representation>(i));
    view_->update();
  });
  connect(point_size, QOverload<double>::of(&QDoubleSpinBox::valueChanged), this, [this](double v) {
    view_->scene().SetPointSize(v);
    view_->update();
  });
  connect(lighting, &QCheckBox::toggled, this, [this](bool on) { view_->scene().SetLighting(on); view_->update(); });
  connect(axes, &QCheckBox::toggled, this, [this](bool on) { view_->scene().SetShowAxes(on); view_->update(); });
  connect(grid, &QCheckBox::toggled, this, [this](bool on) { view_->scene().SetShowGrid(on); view_->update(); });
  connect(pick, QOverload<int>::of(&QComboBox::currentIndexChanged), this, [this](int i) {
    view_->setPickMode(static_cast<VtkView::PickMode>(i));
    if (i != 2) view_->scene().ClearMeasurement();
    view_->update();
  });
  connect(reset, &QPushButton::clicked, this, [this] { view_->scene().ResetCamera(); view_->update(); });
  connect(view_, &VtkView::pointPicked, this, [this](double x, double y, double z, int) {
    SetReadout(QString("point (%1, %2, %3) mm   %4")
                   .arg(x, 0, 'f', 2).arg(y, 0, 'f', 2).arg(z, 0, 'f', 2)
                   .arg(QString::fromStdString(view_->scene().BoundsReadout())));
  });
  connect(view_, &VtkView::distanceMeasured, this, [this](double d) {
    SetReadout(QString("distance %1 mm").arg(d, 0, 'f', 3));
  });
}

int View3dPanel::colorMode() const { return color_->currentData().toInt(); }

void View3dPanel::showColorMode(int mode) {
  const QSignalBlocker block(color_);
  const int at = color_->findData(mode);
  if (at >= 0) color_->setCurrentIndex(at);
}

void View3dPanel::refreshReadout() {
  // What was picked or measured may belong to a scan that is gone or hidden now.
  view_->scene().ClearMeasurement();
  SetReadout(QString::fromStdString(view_->scene().BoundsReadout()));
  view_->update();
}

void View3dPanel::SetReadout(const QString& text) {
  readout_text_ = text;
  readout_->setToolTip(text);
  readout_->setText(readout_->fontMetrics().elidedText(text, Qt::ElideRight, std::max(40, readout_->width())));
}

void View3dPanel::resizeEvent(QResizeEvent* e) {
  QWidget::resizeEvent(e);
  SetReadout(readout_text_);
}

void View3dPanel::saveSettings(QSettings& s) const {
  s.setValue("view3d/color_mode", colorMode());
  s.setValue("view3d/representation", findChild<QComboBox*>("representation")->currentIndex());
  s.setValue("view3d/point_size", findChild<QDoubleSpinBox*>("pointSize")->value());
  for (const char* name : {"lighting", "axes", "grid"})
    s.setValue(QString("view3d/") + name, findChild<QCheckBox*>(name)->isChecked());
}

void View3dPanel::restoreSettings(const QSettings& s) {
  // Through the widgets, so the scene follows as if the user had set them.
  color_->setCurrentIndex(std::max(0, color_->findData(s.value("view3d/color_mode", colorMode()).toInt())));
  findChild<QComboBox*>("representation")->setCurrentIndex(s.value("view3d/representation", 0).toInt());
  findChild<QDoubleSpinBox*>("pointSize")->setValue(s.value("view3d/point_size", 2.0).toDouble());
  findChild<QCheckBox*>("lighting")->setChecked(s.value("view3d/lighting", true).toBool());
  findChild<QCheckBox*>("axes")->setChecked(s.value("view3d/axes", true).toBool());
  findChild<QCheckBox*>("grid")->setChecked(s.value("view3d/grid", false).toBool());
}

}  // namespace fringe::ui
