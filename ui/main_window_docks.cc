// MainWindow's docks: the camera, scan settings and Options, the virtual scanner, the scan list
// and registration, the log; and how they are wired to the window.
#include <QDockWidget>
#include <QFrame>
#include <QPlainTextEdit>
#include <QScrollArea>
#include <QScrollBar>
#include <QTabWidget>
#include <QTimer>

#include "ui/main_window.h"
#include "ui/map_view.h"
#include "ui/options_panel.h"
#include "ui/registration_panel.h"
#include "ui/scan_list.h"
#include "ui/scan_panel.h"
#include "ui/view3d_panel.h"
#include "ui/virtual_panel.h"
#include "ui/viz/scene_view.h"
#include "ui/vtk_view.h"

namespace fringe::ui {


void MainWindow::BuildDocks() {
  QDockWidget* camera_dock = BuildCameraDock();
  auto* scan_dock = new QDockWidget("Scan settings", this);
  scan_dock->setObjectName("scan_dock");
  scan_panel_ = new ScanPanel;
  // Scrolls on small screens, like the camera panel (a laptop's 768 lines hold the studio).
  auto* scan_scroll = new QScrollArea;
  scan_scroll->setWidget(scan_panel_);
  scan_scroll->setWidgetResizable(true);
  scan_scroll->setFrameShape(QFrame::NoFrame);
  // Only down: the panel keeps its width (and the window its laptop size: the height scrolls).
  scan_scroll->setHorizontalScrollBarPolicy(Qt::ScrollBarAlwaysOff);
  scan_scroll->setMinimumWidth(scan_panel_->minimumSizeHint().width() +
                               scan_scroll->verticalScrollBar()->sizeHint().width());
  scan_dock->setWidget(scan_scroll);
  addDockWidget(Qt::LeftDockWidgetArea, scan_dock);
  connect(scan_panel_, &ScanPanel::changed, this, [this] {
    rebuild_timer_->start();
    UpdateStatus();  // the calibration shown follows the two-camera choice
  });
  // The marker/line search window is dragged on the γ map (phase_shifting.md §3).
  MapView* gamma_view = maps_[4].second;
  gamma_view->setWindowSelectable(true);
  connect(gamma_view, &MapView::searchWindowSelected, scan_panel_, &ScanPanel::setSearchWindow);
  // Every other option of the core's schema, generated from it, in a tab beside the scan settings.
  auto* options_dock = new QDockWidget("Options", this);
  options_dock->setObjectName("options_dock");
  // The scan panel's own fields, and the latency the camera panel measures, are shown there.
  std::vector<std::string> elsewhere = ScanPanel::OwnedOptions();
  elsewhere.push_back("sync.latency_ms");
  options_panel_ = new OptionsPanel(elsewhere);
  auto* options_scroll = new QScrollArea;
  options_scroll->setWidget(options_panel_);
  options_scroll->setWidgetResizable(true);
  options_scroll->setFrameShape(QFrame::NoFrame);
  options_scroll->setHorizontalScrollBarPolicy(Qt::ScrollBarAlwaysOff);
  options_dock->setWidget(options_scroll);
  addDockWidget(Qt::LeftDockWidgetArea, options_dock);
  tabifyDockWidget(scan_dock, options_dock);
  scan_dock->raise();
  connect(options_panel_, &OptionsPanel::changed, this, [this] { rebuild_timer_->start(); });
  auto* virt_dock = new QDockWidget("Virtual scanner", this);
  virt_dock->setObjectName("virtual_dock");
  virtual_panel_ = new VirtualPanel;
  virt_dock->setWidget(virtual_panel_);
  virtual_dock_ = virt_dock;
  addDockWidget(Qt::LeftDockWidgetArea, virt_dock);
  // Camera and virtual scanner share a place: the scene settings are the virtual camera's.
  tabifyDockWidget(camera_dock, virt_dock);
  camera_dock->raise();
  connect(virtual_panel_, &VirtualPanel::sceneChosen, this, [this](const QString& preset) {
    if (session_.device == "virtual") openDevice("virtual", preset);
  });
  connect(virtual_panel_, &VirtualPanel::changed, this, [this] { rebuild_timer_->start(); });

  auto* list_dock = new QDockWidget("Scans", this);
  list_dock->setObjectName("scans_dock");
  scan_list_ = new ScanList;
  list_dock->setWidget(MakeScanListBox(scan_list_, this));
  addDockWidget(Qt::RightDockWidgetArea, list_dock);
  connect(scan_list_, &ScanList::visibilityChanged, this, [this](int r, bool v) {
    view3d()->scene().SetVisible(scan_list_->entry(r).view_id, v);
    view3d_panel_->refreshReadout();
  });
  connect(scan_list_, &ScanList::colorChanged, this, [this](int r, const QColor& c) {
    const int id = scan_list_->entry(r).view_id;
    view3d()->scene().SetSolidColor(id, {static_cast<unsigned char>(c.red()), static_cast<unsigned char>(c.green()),
                                         static_cast<unsigned char>(c.blue())});
    view3d()->scene().SetColorMode(id, viz::ColorMode::kSolid);
    view3d()->update();
    MarkUnsaved(true);
  });
  connect(scan_list_, &ScanList::renamed, this, [this](int, const QString&) { MarkUnsaved(true); });
  // Registration of several scans into one model, below the scan list.
  auto* reg_dock = new QDockWidget("Registration", this);
  reg_dock->setObjectName("registration_dock");
  registration_panel_ = new RegistrationPanel(
      scan_list_, [this]() -> viz::SceneView& { return view3d()->scene(); },
      [this] {
        view3d()->update();
        view3d_panel_->refreshReadout();
      });
  reg_dock->setWidget(registration_panel_);
  addDockWidget(Qt::RightDockWidgetArea, reg_dock);
  tabifyDockWidget(list_dock, reg_dock);  // a tab beside the scan list: the window stays laptop-sized
  list_dock->raise();
  connect(registration_panel_, &RegistrationPanel::error, this, &MainWindow::ShowError);
  connect(registration_panel_, &RegistrationPanel::viewsColoured, view3d_panel_, &View3dPanel::showColorMode);
  connect(registration_panel_, &RegistrationPanel::registered, this, [this](bool ok) {
    if (ok) tabs_->setCurrentIndex(tabs_->count() - 1);  // the 3D view shows the registered views
  });
  connect(scan_list_, &ScanList::removed, this, [this](int id) {
    view3d()->scene().RemoveScan(id);
    view3d_panel_->refreshReadout();
    MarkUnsaved(true);
  });
  connect(scan_list_, &QListWidget::currentRowChanged, this, &MainWindow::ShowScanMaps);

  auto* log_dock = new QDockWidget("Log", this);
  log_dock->setObjectName("log_dock");
  log_ = new QPlainTextEdit;
  log_->setReadOnly(true);
  log_->setMaximumBlockCount(2000);
  log_dock->setWidget(log_);
  addDockWidget(Qt::BottomDockWidgetArea, log_dock);
  // A few lines of log: the height goes to the panels and the view (the scan settings scroll).
  resizeDocks({log_dock}, {110}, Qt::Vertical);
}

}  // namespace fringe::ui
