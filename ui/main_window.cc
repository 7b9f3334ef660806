#include "ui/main_window.h"

#include <QAction>
#include <QApplication>
#include <QCheckBox>
#include <QCloseEvent>
#include <QColorDialog>
#include <QComboBox>
#include <QDockWidget>
#include <QElapsedTimer>
#include <QDoubleSpinBox>
#include <QFileDialog>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QInputDialog>
#include <QLabel>
#include <QMenuBar>
#include <QPlainTextEdit>
#include <QProgressBar>
#include <QPushButton>
#include <QScreen>
#include <QSettings>
#include <QSpinBox>
#include <QStatusBar>
#include <QTabWidget>
#include <QTimer>
#include <QToolBar>
#include <QVBoxLayout>
#include <filesystem>

#include "core/base/logging.h"
#include "core/devices/folder_camera.h"
#include "core/devices/virtual_devices.h"
#include "core/mesh/mesh_io.h"
#include "core/pipeline/project.h"
#include "ui/calibration_wizard.h"
#include "ui/map_view.h"
#include "ui/projector_window.h"
#include "ui/scan_list.h"
#include "ui/viz/scene_view.h"
#include "ui/vtk_view.h"

namespace fringe::ui {
namespace fs = std::filesystem;

namespace {

const char* kMapNames[] = {"Camera", "Wrapped phase", "Unwrapped phase", "Modulation", "Data modulation γ",
                           "Quality"};

QColor ScanColor(int i) {
  static const QColor palette[] = {QColor(230, 159, 0), QColor(86, 180, 233), QColor(0, 158, 115),
                                   QColor(240, 228, 66), QColor(0, 114, 178), QColor(213, 94, 0),
                                   QColor(204, 121, 167)};
  return palette[i % 7];
}

// Mirrors what a device projector shows onto the projector window (queued, never blocking the
// worker): the operator sees the patterns of the virtual scanner too.
class MirroringProjector : public devices::Projector {
 public:
  MirroringProjector(std::shared_ptr<devices::Projector> inner, QPointer<ProjectorWindow> window)
      : inner_(std::move(inner)), window_(std::move(window)) {}
  int Width() const override { return inner_->Width(); }
  int Height() const override { return inner_->Height(); }
  base::Status Show(const patterns::PatternSequence& s, int i) override {
    base::Status st = inner_->Show(s, i);
    if (st.ok() && window_) {
      auto seq = std::make_shared<patterns::PatternSequence>(s);
      QPointer<ProjectorWindow> w = window_;
      QMetaObject::invokeMethod(w.data(), [w, seq, i] {
        if (w && w->isVisible()) w->showFrame(*seq, i);
      }, Qt::QueuedConnection);
    }
    return st;
  }

 private:
  std::shared_ptr<devices::Projector> inner_;
  QPointer<ProjectorWindow> window_;
};

}  // namespace

MainWindow::MainWindow(const StudioOptions& options, QWidget* parent)
    : QMainWindow(parent), options_(options) {
  setWindowTitle("Fringe Studio");
  preview_ = new LivePreview(this);
  controller_ = new ScanController(this);
  projector_ = new ProjectorWindow(this);
  ask_unsaved_ = [this] {
    return QMessageBox::question(this, "Unsaved scans",
                                 "The session has scans that are not saved in a project. Save them?",
                                 QMessageBox::Save | QMessageBox::Discard | QMessageBox::Cancel,
                                 QMessageBox::Save);
  };
  BuildUi();
  BuildMenus();

  base::SetLogSink([this](base::LogLevel level, const std::string& m) {
    std::lock_guard<std::mutex> lock(log_mutex_);
    log_queue_.push_back(QString("[%1] %2").arg(base::LogLevelName(level)).arg(QString::fromStdString(m)));
  });
  base::SetLogLevel(base::LogLevel::kInfo);
  log_timer_ = new QTimer(this);
  connect(log_timer_, &QTimer::timeout, this, &MainWindow::FlushLog);
  log_timer_->start(100);

  rebuild_timer_ = new QTimer(this);
  rebuild_timer_->setSingleShot(true);
  rebuild_timer_->setInterval(250);
  connect(rebuild_timer_, &QTimer::timeout, this, &MainWindow::RebuildScenario);

  connect(preview_, &LivePreview::frameReady, this, &MainWindow::OnPreviewFrame);
  connect(preview_, &LivePreview::failed, this, [this](const QString& m) {
    live_action_->setChecked(false);
    ShowError("Live preview stopped", m);
  });
  connect(controller_, &ScanController::progress, this, [this](double f, const QString& stage) {
    progress_->setValue(static_cast<int>(f * 1000));
    progress_->setFormat(stage + " %p%");
  });
  connect(controller_, &ScanController::finished, this, &MainWindow::OnScanFinished);
  connect(controller_, &ScanController::failed, this, [this](const QString& m) {
    progress_->setVisible(false);
    scan_action_->setEnabled(true);
    cancel_action_->setEnabled(false);
    if (!closing_) ShowError("Scan failed", m);
    if (live_action_->isChecked()) RestartPreview();
    emit scanEnded();
  });
  connect(controller_, &ScanController::cancelled, this, [this] {
    progress_->setVisible(false);
    scan_action_->setEnabled(true);
    cancel_action_->setEnabled(false);
    FRINGE_LOG(kInfo) << "scan cancelled";
    if (live_action_->isChecked() && !closing_) RestartPreview();
    emit scanEnded();
  });
  auto* status_timer = new QTimer(this);
  connect(status_timer, &QTimer::timeout, this, &MainWindow::UpdateStatus);
  status_timer->start(500);

  if (options_.use_settings) {
    QSettings s;
    restoreGeometry(s.value("window/geometry").toByteArray());
    steps_spin_->setValue(s.value("scan/steps", 3).toInt());
    periods_spin_->setValue(s.value("scan/periods", 16).toInt());
    RefreshRecentMenu();
  }
  if (!openDevice(options_.device, options_.source)) openDevice("virtual", "plane500");
  live_action_->setChecked(options_.live);
  // Create the 3D view's OpenGL context and compile VTK's shaders for scan-like data once, at
  // start-up: Mesa's llvmpipe JIT-compiles each shader variant in 0.1–0.2 s, which would
  // otherwise stall the GUI thread when the first scan appears.
  QTimer::singleShot(0, this, [this] {
    if (!isVisible()) return;
    geometry::TriangleMesh warm;
    auto& v = warm.vertices;
    for (int i = 0; i < 4; ++i) {
      v.points.emplace_back(static_cast<float>(i % 2), static_cast<float>(i / 2), 500.0f);
      v.normals.emplace_back(0.f, 0.f, -1.f);
      v.colors.push_back({128, 128, 128});
      v.quality.push_back(1.0f);
    }
    v.width = 4;
    v.height = 1;
    warm.faces = {{0, 2, 1}, {1, 2, 3}};
    const int mesh_id = view3d_->scene().AddScan(warm);
    warm.faces.clear();
    const int cloud_id = view3d_->scene().AddScan(warm);
    view3d_->grabView();
    view3d_->scene().RemoveScan(mesh_id);
    view3d_->scene().RemoveScan(cloud_id);
    view3d_->scene().SetStandardView(viz::StandardView::kFront);
  });
}

MainWindow::~MainWindow() {
  closing_ = true;
  base::SetLogSink(nullptr);
  preview_->stop();
  controller_->cancel();
  controller_->join();
}

MapView* MainWindow::mapView(const QString& name) const {
  for (const auto& [n, v] : maps_)
    if (n == name) return v;
  return nullptr;
}

void MainWindow::BuildUi() {
  // Device bar.
  auto* bar = addToolBar("Devices");
  bar->setObjectName("devices");
  bar->addWidget(new QLabel(" Camera: "));
  device_combo_ = new QComboBox;
  device_combo_->addItem("Virtual scanner", "virtual");
  device_combo_->addItem("Image folder…", "folder");
  bar->addWidget(device_combo_);
  connect(device_combo_, QOverload<int>::of(&QComboBox::activated), this, [this](int i) {
    if (device_combo_->itemData(i).toString() == "folder") {
      const QString dir = QFileDialog::getExistingDirectory(this, "Capture folder (with sequence.json)");
      if (dir.isEmpty() || !openDevice("folder", dir)) device_combo_->setCurrentIndex(0);
    } else {
      openDevice("virtual", scene_combo_->currentData().toString());
    }
  });
  bar->addWidget(new QLabel("  Projector screen: "));
  screen_combo_ = new QComboBox;
  for (const auto& s : ListScreens()) screen_combo_->addItem(s.Label());
  screen_combo_->setToolTip("Where the projector window goes: full screen on a second screen, "
                            "a preview window with one screen");
  bar->addWidget(screen_combo_);
  auto* show_proj = new QPushButton("Show patterns");
  bar->addWidget(show_proj);
  connect(show_proj, &QPushButton::clicked, this, [this] { showProjectorOn(screen_combo_->currentIndex()); });
  bar->addSeparator();
  live_action_ = bar->addAction("Live");
  live_action_->setCheckable(true);
  live_action_->setShortcut(QKeySequence("Ctrl+L"));
  live_action_->setToolTip("Live preview of the maps (Ctrl+L)");
  connect(live_action_, &QAction::toggled, this, &MainWindow::setLivePreview);
  scan_action_ = bar->addAction("Scan");
  scan_action_->setShortcuts({QKeySequence("Ctrl+R"), QKeySequence(Qt::Key_F5)});
  scan_action_->setToolTip("Run a scan (Ctrl+R / F5)");
  connect(scan_action_, &QAction::triggered, this, [this] { startScan(); });
  cancel_action_ = bar->addAction("Cancel");
  cancel_action_->setShortcut(QKeySequence(Qt::Key_Escape));
  cancel_action_->setEnabled(false);
  connect(cancel_action_, &QAction::triggered, this, &MainWindow::cancelScan);

  // Central tabs: maps and the 3D view.
  tabs_ = new QTabWidget;
  tabs_->setObjectName("tabs");
  const QString units[] = {"DN", "rad", "rad", "DN", "", ""};
  for (int i = 0; i < 6; ++i) {
    auto* v = new MapView(kMapNames[i], units[i], i == 0 ? MapView::Style::kGrey : MapView::Style::kFalseColor);
    maps_.emplace_back(kMapNames[i], v);
    tabs_->addTab(MakeMapTab(v), kMapNames[i]);
  }
  tabs_->addTab(Build3dTab(), "3D view");
  connect(tabs_, &QTabWidget::currentChanged, this, [this] {
    if (shown_preview_) OnPreviewFrame();
  });
  setCentralWidget(tabs_);

  // Docks.
  auto* scan_dock = new QDockWidget("Scan settings", this);
  scan_dock->setObjectName("scan_dock");
  scan_dock->setWidget(BuildScanPanel());
  addDockWidget(Qt::LeftDockWidgetArea, scan_dock);
  auto* virt_dock = new QDockWidget("Virtual scanner", this);
  virt_dock->setObjectName("virtual_dock");
  virt_dock->setWidget(BuildVirtualPanel());
  addDockWidget(Qt::LeftDockWidgetArea, virt_dock);

  auto* list_dock = new QDockWidget("Scans", this);
  list_dock->setObjectName("scans_dock");
  auto* list_box = new QWidget;
  auto* list_layout = new QVBoxLayout(list_box);
  scan_list_ = new ScanList;
  list_layout->addWidget(scan_list_);
  auto* buttons = new QHBoxLayout;
  auto* color_btn = new QPushButton("Colour…");
  auto* rename_btn = new QPushButton("Rename…");
  auto* delete_btn = new QPushButton("Delete");
  buttons->addWidget(color_btn);
  buttons->addWidget(rename_btn);
  buttons->addWidget(delete_btn);
  list_layout->addLayout(buttons);
  list_dock->setWidget(list_box);
  addDockWidget(Qt::RightDockWidgetArea, list_dock);
  connect(color_btn, &QPushButton::clicked, this, [this] {
    const int r = scan_list_->currentRow();
    if (r < 0) return;
    const QColor c = QColorDialog::getColor(scan_list_->entry(r).color, this, "Scan colour");
    if (c.isValid()) scan_list_->setColor(r, c);
  });
  connect(rename_btn, &QPushButton::clicked, this, [this] {
    const int r = scan_list_->currentRow();
    if (r < 0) return;
    bool ok = false;
    const QString n = QInputDialog::getText(this, "Rename scan", "Name:", QLineEdit::Normal,
                                            scan_list_->entry(r).name, &ok);
    if (ok) scan_list_->rename(r, n);
  });
  connect(delete_btn, &QPushButton::clicked, this, [this] { scan_list_->removeRow(scan_list_->currentRow()); });
  connect(scan_list_, &ScanList::visibilityChanged, this, [this](int r, bool v) {
    view3d_->scene().SetVisible(scan_list_->entry(r).view_id, v);
    view3d_->update();
  });
  connect(scan_list_, &ScanList::colorChanged, this, [this](int r, const QColor& c) {
    const int id = scan_list_->entry(r).view_id;
    view3d_->scene().SetSolidColor(id, {static_cast<unsigned char>(c.red()), static_cast<unsigned char>(c.green()),
                                        static_cast<unsigned char>(c.blue())});
    view3d_->scene().SetColorMode(id, viz::ColorMode::kSolid);
    view3d_->update();
    unsaved_ = true;
  });
  connect(scan_list_, &ScanList::renamed, this, [this](int, const QString&) { unsaved_ = true; });
  connect(scan_list_, &ScanList::removed, this, [this](int id) {
    view3d_->scene().RemoveScan(id);
    view3d_->update();
    unsaved_ = true;
  });

  auto* log_dock = new QDockWidget("Log", this);
  log_dock->setObjectName("log_dock");
  log_ = new QPlainTextEdit;
  log_->setReadOnly(true);
  log_->setMaximumBlockCount(2000);
  log_dock->setWidget(log_);
  addDockWidget(Qt::BottomDockWidgetArea, log_dock);

  // Status bar.
  device_label_ = new QLabel;
  fps_label_ = new QLabel;
  scan_label_ = new QLabel("no scan yet");
  progress_ = new QProgressBar;
  progress_->setRange(0, 1000);
  progress_->setVisible(false);
  progress_->setMaximumWidth(220);
  statusBar()->addWidget(device_label_, 1);
  statusBar()->addPermanentWidget(progress_);
  statusBar()->addPermanentWidget(fps_label_);
  statusBar()->addPermanentWidget(scan_label_);
  resize(1400, 900);
}

QWidget* MainWindow::BuildScanPanel() {
  auto* w = new QWidget;
  auto* f = new QFormLayout(w);
  method_combo_ = new QComboBox;
  method_combo_->addItem("Fringes + 1-period cue", "cue");
  method_combo_->addItem("Three frequencies", "three");
  method_combo_->addItem("Fringes + Gray code", "gray");
  f->addRow("Pattern", method_combo_);
  steps_spin_ = new QSpinBox;
  steps_spin_->setRange(3, 12);
  steps_spin_->setValue(3);
  steps_spin_->setToolTip("Phase steps per fringe set (N-step phase shifting)");
  f->addRow("Steps", steps_spin_);
  periods_spin_ = new QSpinBox;
  periods_spin_->setRange(2, 128);
  periods_spin_->setValue(16);
  periods_spin_->setToolTip("Fringe periods across the projector (pitch = width / periods)");
  f->addRow("Periods", periods_spin_);
  both_dirs_check_ = new QCheckBox("Vertical + horizontal fringes");
  f->addRow("", both_dirs_check_);
  settle_spin_ = new QDoubleSpinBox;
  settle_spin_->setRange(0, 2000);
  settle_spin_->setSuffix(" ms");
  settle_spin_->setToolTip("Wait after a pattern is shown before capturing (exposure + projector latency)");
  f->addRow("Settle time", settle_spin_);
  min_mod_spin_ = new QDoubleSpinBox;
  min_mod_spin_->setRange(0, 255);
  min_mod_spin_->setValue(4);
  min_mod_spin_->setSuffix(" DN");
  f->addRow("Min. modulation", min_mod_spin_);
  min_gamma_spin_ = new QDoubleSpinBox;
  min_gamma_spin_->setRange(0, 1);
  min_gamma_spin_->setSingleStep(0.01);
  min_gamma_spin_->setValue(0.08);
  f->addRow("Min. γ", min_gamma_spin_);
  recon_combo_ = new QComboBox;
  recon_combo_->addItem("Camera nonlinear", "nonlinear");
  recon_combo_->addItem("Linear", "linear");
  recon_combo_->addItem("Eight-image (both directions)", "eight-image");
  recon_combo_->addItem("Iterative (projector distortion)", "iterative");
  recon_combo_->addItem("Cubic (projector k1)", "cubic");
  f->addRow("Triangulation", recon_combo_);
  auto restart = [this] { rebuild_timer_->start(); };
  connect(method_combo_, QOverload<int>::of(&QComboBox::currentIndexChanged), this, restart);
  connect(steps_spin_, QOverload<int>::of(&QSpinBox::valueChanged), this, restart);
  connect(periods_spin_, QOverload<int>::of(&QSpinBox::valueChanged), this, restart);
  connect(both_dirs_check_, &QCheckBox::toggled, this, restart);
  connect(min_mod_spin_, QOverload<double>::of(&QDoubleSpinBox::valueChanged), this, restart);
  connect(min_gamma_spin_, QOverload<double>::of(&QDoubleSpinBox::valueChanged), this, restart);
  return w;
}

QWidget* MainWindow::BuildVirtualPanel() {
  auto* w = new QWidget;
  auto* f = new QFormLayout(w);
  scene_combo_ = new QComboBox;
  for (const char* p : {"plane500", "sphere", "step", "mesh", "board"}) {
    for (const auto& info : sim::ListPresets())
      if (info.name == p) scene_combo_->addItem(QString::fromStdString(info.name), QString::fromStdString(info.name));
  }
  f->addRow("Scene", scene_combo_);
  auto spin = [&](double lo, double hi, double value, double step, const char* suffix) {
    auto* s = new QDoubleSpinBox;
    s->setRange(lo, hi);
    s->setValue(value);
    s->setSingleStep(step);
    s->setSuffix(suffix);
    return s;
  };
  distance_spin_ = spin(-150, 150, 0, 5, " mm");
  distance_spin_->setToolTip("Move the object towards (-) or away from (+) the scanner");
  f->addRow("Object distance", distance_spin_);
  yaw_spin_ = spin(-60, 60, 0, 5, "°");
  f->addRow("Object yaw", yaw_spin_);
  pitch_spin_ = spin(-60, 60, 0, 5, "°");
  f->addRow("Object pitch", pitch_spin_);
  noise_spin_ = spin(0, 20, 1, 0.5, " DN");
  f->addRow("Camera noise σ", noise_spin_);
  gamma_spin_ = spin(0.3, 3.0, 1.0, 0.1, "");
  gamma_spin_->setToolTip("Projector gamma (2.2 = an uncompensated projector)");
  f->addRow("Projector gamma", gamma_spin_);
  ambient_spin_ = spin(0, 1, 0.05, 0.05, "");
  f->addRow("Ambient light", ambient_spin_);
  connect(scene_combo_, QOverload<int>::of(&QComboBox::currentIndexChanged), this, [this] {
    if (options_.device == "virtual") openDevice("virtual", scene_combo_->currentData().toString());
  });
  for (auto* s : {distance_spin_, yaw_spin_, pitch_spin_, noise_spin_, gamma_spin_, ambient_spin_})
    connect(s, QOverload<double>::of(&QDoubleSpinBox::valueChanged), this, [this] { rebuild_timer_->start(); });
  return w;
}

QWidget* MainWindow::Build3dTab() {
  auto* w = new QWidget;
  auto* layout = new QVBoxLayout(w);
  layout->setContentsMargins(2, 2, 2, 2);
  auto* row = new QHBoxLayout;
  color_combo_ = new QComboBox;
  for (auto m : {viz::ColorMode::kTexture, viz::ColorMode::kDepth, viz::ColorMode::kQuality,
                 viz::ColorMode::kNormal, viz::ColorMode::kSolid})
    color_combo_->addItem(viz::ColorModeName(m), static_cast<int>(m));
  row->addWidget(new QLabel("Colour by"));
  row->addWidget(color_combo_);
  auto* show_as = new QComboBox;
  show_as->setObjectName("representation");
  show_as->addItems({"Surface", "Points", "Wireframe"});
  show_as->setToolTip("Draw meshes as triangles, as their vertices (a point cloud) or as edges");
  row->addWidget(show_as);
  auto* point_size = new QDoubleSpinBox;
  point_size->setRange(1, 10);
  point_size->setValue(2);
  row->addWidget(new QLabel("Point size"));
  row->addWidget(point_size);
  auto* lighting = new QCheckBox("Lighting");
  lighting->setChecked(true);
  auto* axes = new QCheckBox("Axes");
  axes->setChecked(true);
  auto* grid = new QCheckBox("Grid");
  row->addWidget(lighting);
  row->addWidget(axes);
  row->addWidget(grid);
  auto* pick = new QComboBox;
  pick->addItem("Navigate");
  pick->addItem("Pick point");
  pick->addItem("Measure distance");
  row->addWidget(pick);
  auto* reset = new QPushButton("Fit");
  row->addWidget(reset);
  row->addStretch(1);
  readout_ = new QLabel;
  row->addWidget(readout_);
  layout->addLayout(row);
  view3d_ = new VtkView;
  layout->addWidget(view3d_, 1);
  connect(color_combo_, QOverload<int>::of(&QComboBox::currentIndexChanged), this, [this] {
    const auto mode = static_cast<viz::ColorMode>(color_combo_->currentData().toInt());
    for (int r = 0; r < scan_list_->entryCount(); ++r) view3d_->scene().SetColorMode(scan_list_->entry(r).view_id, mode);
    view3d_->update();
  });
  connect(show_as, QOverload<int>::of(&QComboBox::currentIndexChanged), this, [this](int i) {
    view3d_->scene().SetRepresentation(static_cast<viz::Representation>(i));
    view3d_->update();
  });
  connect(point_size, QOverload<double>::of(&QDoubleSpinBox::valueChanged), this, [this](double v) {
    view3d_->scene().SetPointSize(v);
    view3d_->update();
  });
  connect(lighting, &QCheckBox::toggled, this, [this](bool on) { view3d_->scene().SetLighting(on); view3d_->update(); });
  connect(axes, &QCheckBox::toggled, this, [this](bool on) { view3d_->scene().SetShowAxes(on); view3d_->update(); });
  connect(grid, &QCheckBox::toggled, this, [this](bool on) { view3d_->scene().SetShowGrid(on); view3d_->update(); });
  connect(pick, QOverload<int>::of(&QComboBox::currentIndexChanged), this, [this](int i) {
    view3d_->setPickMode(static_cast<VtkView::PickMode>(i));
    if (i != 2) view3d_->scene().ClearMeasurement();
    view3d_->update();
  });
  connect(reset, &QPushButton::clicked, this, [this] { view3d_->scene().ResetCamera(); view3d_->update(); });
  connect(view3d_, &VtkView::pointPicked, this, [this](double x, double y, double z, int) {
    readout_->setText(QString("point (%1, %2, %3) mm   %4")
                          .arg(x, 0, 'f', 2).arg(y, 0, 'f', 2).arg(z, 0, 'f', 2)
                          .arg(QString::fromStdString(view3d_->scene().BoundsReadout())));
  });
  connect(view3d_, &VtkView::distanceMeasured, this, [this](double d) {
    readout_->setText(QString("distance %1 mm").arg(d, 0, 'f', 3));
  });
  return w;
}

void MainWindow::BuildMenus() {
  QMenu* file = menuBar()->addMenu("&File");
  QAction* open = file->addAction("&Open project…", this, [this] {
    const QString dir = QFileDialog::getExistingDirectory(this, "Open project folder");
    if (!dir.isEmpty()) openProject(dir);
  });
  open->setShortcut(QKeySequence::Open);
  QAction* save = file->addAction("&Save project…", this, [this] {
    const QString dir = QFileDialog::getExistingDirectory(this, "Save project into folder");
    if (!dir.isEmpty()) saveProject(dir);
  });
  save->setShortcut(QKeySequence::Save);
  recent_menu_ = file->addMenu("Recent projects");
  file->addSeparator();
  QAction* exp = file->addAction("&Export scan…", this, [this] {
    const int r = scan_list_->currentRow();
    if (r < 0) {
      ShowError("Export", "Select a scan in the Scans list first.");
      return;
    }
    QString filter;
    const QString path = QFileDialog::getSaveFileName(this, "Export scan", scan_list_->entry(r).name + ".ply",
                                                      "PLY binary (*.ply);;PLY ASCII (*.ply);;OBJ (*.obj)", &filter);
    if (path.isEmpty()) return;
    exportScan(r, path, !filter.startsWith("PLY ASCII"), export_colors_->isChecked(), export_normals_->isChecked());
  });
  exp->setShortcut(QKeySequence("Ctrl+E"));
  export_colors_ = file->addAction("Export colours");
  export_colors_->setCheckable(true);
  export_colors_->setChecked(true);
  export_normals_ = file->addAction("Export normals");
  export_normals_->setCheckable(true);
  export_normals_->setChecked(true);
  file->addSeparator();
  QAction* quit = file->addAction("&Quit", this, &QWidget::close);
  quit->setShortcut(QKeySequence::Quit);

  QMenu* view = menuBar()->addMenu("&View");
  const std::pair<const char*, viz::StandardView> views[] = {
      {"Front", viz::StandardView::kFront}, {"Back", viz::StandardView::kBack},
      {"Left", viz::StandardView::kLeft},   {"Right", viz::StandardView::kRight},
      {"Top", viz::StandardView::kTop},     {"Bottom", viz::StandardView::kBottom},
      {"Isometric", viz::StandardView::kIsometric}};
  int key = 1;
  for (const auto& [name, v] : views) {
    QAction* a = view->addAction(name, this, [this, v = v] {
      view3d_->scene().SetStandardView(v);
      tabs_->setCurrentIndex(tabs_->count() - 1);
      view3d_->update();
    });
    a->setShortcut(QKeySequence(QString("Ctrl+%1").arg(key++)));
  }
  QMenu* calibrate = menuBar()->addMenu("&Calibrate");
  calibrate->addAction("Camera…", this, [this] { openCalibrationWizard(false); });
  calibrate->addAction("Camera + projector…", this, [this] { openCalibrationWizard(true); });
  QMenu* scan = menuBar()->addMenu("&Scan");
  scan->addAction(live_action_);
  scan->addAction(scan_action_);
  scan->addAction(cancel_action_);
}

patterns::PatternSequence MainWindow::currentSequence() const {
  if (options_.device == "folder") return folder_sequence_;
  patterns::PatternSequence s;
  s.projector_width = scenario_.rig.projector.width;
  s.projector_height = scenario_.rig.projector.height;
  const int steps = steps_spin_->value(), periods = periods_spin_->value();
  const QString method = method_combo_->currentData().toString();
  std::vector<patterns::Direction> dirs = {patterns::Direction::kVertical};
  if (both_dirs_check_->isChecked() || recon_combo_->currentData().toString() == "eight-image")
    dirs.push_back(patterns::Direction::kHorizontal);
  for (auto d : dirs) {
    const double extent = s.Extent(d);
    if (method == "gray") {
      s.AddPhaseShift(d, extent / periods, steps);
      s.AddGrayCodeForPitch(d, extent / periods);
    } else if (method == "three") {
      const double mid = std::max(2.0, std::round(std::sqrt(static_cast<double>(periods))));
      s.AddMultiFrequency(d, {extent, extent / mid, extent / periods}, steps);
    } else {
      s.AddMultiFrequency(d, {extent / periods, extent}, steps);
    }
  }
  s.NameFiles();
  return s;
}

pipeline::ScanOptions MainWindow::CurrentScanOptions() const {
  pipeline::ScanOptions o;
  o.decode.min_modulation = min_mod_spin_->value();
  o.decode.min_gamma = min_gamma_spin_->value();
  reconstruct::ParseMethod(recon_combo_->currentData().toString().toStdString(), &o.triangulation.method);
  return o;
}

bool MainWindow::openDevice(const QString& device, const QString& source) {
  if (device == "virtual") {
    auto sc = sim::MakePreset(source.toStdString());
    if (!sc.ok()) {
      ShowError("Virtual scanner", QString::fromStdString(sc.status().ToString()));
      return false;
    }
    base_scenario_ = *sc;
    options_.device = device;
    options_.source = source;
    const int idx = scene_combo_->findData(source);
    if (idx >= 0 && idx != scene_combo_->currentIndex()) {
      const QSignalBlocker block(scene_combo_);
      scene_combo_->setCurrentIndex(idx);
    }
    device_combo_->setCurrentIndex(0);
  } else if (device == "folder") {
    auto folder = devices::OpenCaptureFolder(source.toStdString());
    if (!folder.ok()) {
      ShowError("Image folder", QString::fromStdString(folder.status().ToString()));
      return false;
    }
    const std::string calib = (fs::path(source.toStdString()) / "calibration.yaml").string();
    auto rig = geometry::ReadRigCalibration(calib);
    if (!rig.ok()) {
      ShowError("Image folder", QString::fromStdString(rig.status().ToString()));
      return false;
    }
    folder_ = source;
    folder_rig_ = *rig;
    folder_sequence_ = folder->sequence;
    options_.device = device;
    options_.source = source;
    device_combo_->setCurrentIndex(1);
  } else {
    ShowError("Devices", "unknown device '" + device + "'");
    return false;
  }
  RebuildScenario();
  FRINGE_LOG(kInfo) << "device: " << device.toStdString() << " " << source.toStdString();
  return true;
}

void MainWindow::RebuildScenario() {
  scenario_ = base_scenario_;
  if (options_.device == "virtual") {
    Eigen::Vector3d pivot(0, 0, 500);
    if (!scenario_.scene.spheres.empty()) pivot = scenario_.scene.spheres[0].center;
    sim::TransformScene(sim::ObjectPose(pivot, yaw_spin_->value(), pitch_spin_->value(),
                                        Eigen::Vector3d(0, 0, distance_spin_->value())),
                        &scenario_.scene);
    scenario_.render.noise_sigma = noise_spin_->value();
    scenario_.render.gamma = gamma_spin_->value();
    scenario_.render.ambient = ambient_spin_->value();
  }
  if (live_action_ && live_action_->isChecked() && !controller_->busy()) RestartPreview();
  UpdateStatus();
}

DeviceOpener MainWindow::MakeOpener(int supersampling, bool loop_folder) const {
  // Copies only: the GUI may change its settings while the worker opens the devices.
  const bool folder_device = options_.device == "folder";
  const std::string folder = folder_.toStdString();
  sim::Scenario sc = scenario_;
  sc.render.supersampling = supersampling;
  QPointer<ProjectorWindow> window(projector_);
  return [folder_device, folder, sc, loop_folder, window]() -> base::StatusOr<devices::DeviceSet> {
    devices::DeviceSet set;
    if (folder_device) {
      auto f = devices::OpenCaptureFolder(folder);
      if (!f.ok()) return f.status();
      auto cam = std::make_shared<devices::FolderCamera>(*f);
      cam->set_loop(loop_folder);
      set.camera = cam;
      set.projector = std::make_shared<devices::ReplayProjector>(f->sequence.projector_width,
                                                                 f->sequence.projector_height);
    } else {
      set = devices::MakeVirtualDevices(sc);
    }
    set.projector = std::make_shared<MirroringProjector>(set.projector, window);
    return set;
  };
}

void MainWindow::RestartPreview() {
  if (!live_action_->isChecked()) {
    preview_->requestStop();
    return;
  }
  // The live preview renders one sample per pixel; scans use the preset's supersampling.
  preview_->start(MakeOpener(1, true), currentSequence(), CurrentScanOptions().decode);
}

void MainWindow::setLivePreview(bool on) {
  if (on && !controller_->busy()) RestartPreview();
  else preview_->requestStop();
  if (live_action_->isChecked() != on) live_action_->setChecked(on);
  UpdateStatus();
}

void MainWindow::OnPreviewFrame() {
  QElapsedTimer timer;
  timer.start();
  struct Report {
    QElapsedTimer& t;
    ~Report() {
      if (t.elapsed() > 40) FRINGE_LOG(kDebug) << "preview frame took " << t.elapsed() << " ms in the GUI thread";
    }
  } report{timer};
  if (auto f = preview_->takeLatest()) shown_preview_ = f;
  if (!shown_preview_) return;
  // Only the visible map is converted: the others update when their tab is shown.
  const int tab = tabs_->currentIndex();
  if (tab < 0 || tab >= static_cast<int>(maps_.size())) return;
  const PreviewFrame& p = *shown_preview_;
  MapView* v = maps_[tab].second;
  switch (tab) {
    case 0: v->setMap(p.camera, 0, p.camera.depth() == CV_16U ? 65535 : 255); break;
    case 1: v->setMap(p.wrapped, 0, 2 * M_PI); break;
    case 2: v->setMap(p.unwrapped); break;
    case 3: v->setMap(p.modulation); break;
    case 4: v->setMap(p.gamma, 0, 1); break;
    case 5: v->setMap(p.quality, 0, 1); break;
    default: break;
  }
}

bool MainWindow::startScan() {
  if (controller_->busy()) return false;
  preview_->requestStop();  // the scan gets the CPU; the preview resumes afterwards
  ScanRequest req;
  const sim::Scenario sc = scenario_;
  const bool folder = options_.device == "folder";
  req.open_devices = MakeOpener(scenario_.render.supersampling, false);
  req.sequence = currentSequence();
  req.rig = folder ? folder_rig_ : sc.rig;
  req.options = CurrentScanOptions();
  req.settle_ms = settle_spin_->value();
  req.color_mode = color_combo_->currentData().toInt();
  req.name = QString("scan %1").arg(++scan_counter_);
  if (!controller_->start(std::move(req))) return false;
  scan_action_->setEnabled(false);
  cancel_action_->setEnabled(true);
  progress_->setValue(0);
  progress_->setVisible(true);
  FRINGE_LOG(kInfo) << "scan started";
  return true;
}

void MainWindow::cancelScan() { controller_->cancel(); }

void MainWindow::OnScanFinished(std::shared_ptr<const ScanSnapshot> snap) {
  progress_->setVisible(false);
  scan_action_->setEnabled(true);
  cancel_action_->setEnabled(false);
  if (closing_) return;
  QElapsedTimer timer;
  timer.start();
  ScanEntry e;
  e.name = snap->name;
  e.color = ScanColor(scan_list_->entryCount());
  e.result = snap->result;
  e.view_id = view3d_->scene().AddScan(snap->poly, snap->colored, static_cast<viz::ColorMode>(snap->color_mode));
  if (scan_list_->entryCount() == 0) view3d_->scene().ResetCamera();
  const int row = scan_list_->addEntry(e);
  readout_->setText(QString::fromStdString(view3d_->scene().BoundsReadout()));
  scan_label_->setText(QString("last scan: %L1 points in %2 s")
                           .arg(static_cast<qulonglong>(snap->result->points))
                           .arg(snap->result->timings.total_ms / 1000.0, 0, 'f', 2));
  unsaved_ = true;
  if (options_.show_result_in_3d) tabs_->setCurrentIndex(tabs_->count() - 1);
  view3d_->update();
  if (timer.elapsed() > 40) FRINGE_LOG(kDebug) << "adding the scan took " << timer.elapsed() << " ms in the GUI thread";
  FRINGE_LOG(kInfo) << "added " << e.name.toStdString() << " to the scan list";
  // The map tabs show this scan's maps until the live preview (if on) delivers newer ones.
  if (!snap->result->captures.empty()) {
    (void)preview_->takeLatest();  // a frame from before the scan is older than the scan's maps
    shown_preview_ = MakePreviewFrame(snap->result->captures.back(), snap->result->decoded, false);
    OnPreviewFrame();
  }
  if (live_action_->isChecked()) RestartPreview();
  emit scanAdded(row);
  emit scanEnded();
}

bool MainWindow::exportScan(int row, const QString& path, bool binary, bool colors, bool normals) {
  if (row < 0 || row >= scan_list_->entryCount()) return false;
  const auto& r = *scan_list_->entry(row).result;
  mesh::WriteOptions o;
  o.binary = binary;
  o.colors = colors;
  o.normals = normals;
  const base::Status s = r.mesh.faces.empty() && r.mesh.vertices.points.empty()
                             ? mesh::WritePointCloud(path.toStdString(), r.cloud, o)
                             : mesh::WriteMesh(path.toStdString(), r.mesh, o);
  if (!s.ok()) {
    ShowError("Export failed", QString::fromStdString(s.ToString()));
    return false;
  }
  FRINGE_LOG(kInfo) << "exported " << path.toStdString();
  return true;
}

bool MainWindow::saveProject(const QString& dir) {
  pipeline::Project project;
  auto existing = pipeline::LoadProject(dir.toStdString());
  if (existing.ok()) project = *existing;
  project.name = QFileInfo(dir).fileName().toStdString();
  project.device = options_.device.toStdString();
  project.source = options_.source.toStdString();
  project.scans.clear();
  const auto rig = options_.device == "folder" ? folder_rig_ : scenario_.rig;
  for (int r = 0; r < scan_list_->entryCount(); ++r) {
    const ScanEntry& e = scan_list_->entry(r);
    std::string name = e.name.toStdString();
    for (char& c : name)
      if (!std::isalnum(static_cast<unsigned char>(c)) && c != '-' && c != '_') c = '_';
    const base::Status s = pipeline::SaveProject(dir.toStdString(), &project, rig, currentSequence(), *e.result, name);
    if (!s.ok()) {
      ShowError("Save project failed", QString::fromStdString(s.ToString()));
      return false;
    }
  }
  if (scan_list_->entryCount() == 0) {
    ShowError("Save project", "There are no scans to save yet.");
    return false;
  }
  unsaved_ = false;
  AddRecentProject(dir);
  FRINGE_LOG(kInfo) << "project saved to " << dir.toStdString();
  return true;
}

bool MainWindow::openProject(const QString& dir) {
  auto project = pipeline::LoadProject(dir.toStdString());
  if (!project.ok()) {
    ShowError("Open project failed", QString::fromStdString(project.status().ToString()));
    return false;
  }
  for (const auto& s : project->scans) {
    auto mesh = mesh::ReadMesh((fs::path(dir.toStdString()) / s.file).string());
    if (!mesh.ok()) {
      ShowError("Open project failed", QString::fromStdString(mesh.status().ToString()));
      return false;
    }
    auto result = std::make_shared<pipeline::ScanResult>();
    result->mesh = std::move(mesh).value();
    result->points = result->mesh.vertices.size();
    ScanEntry e;
    e.name = QString::fromStdString(s.name);
    e.color = ScanColor(scan_list_->entryCount());
    e.view_id = view3d_->scene().AddScan(result->mesh);
    e.result = result;
    scan_list_->addEntry(e);
  }
  view3d_->scene().ResetCamera();
  view3d_->update();
  AddRecentProject(dir);
  unsaved_ = false;
  return true;
}

void MainWindow::AddRecentProject(const QString& dir) {
  if (!options_.use_settings) return;
  QSettings s;
  QStringList recent = s.value("projects/recent").toStringList();
  recent.removeAll(dir);
  recent.prepend(dir);
  while (recent.size() > 8) recent.removeLast();
  s.setValue("projects/recent", recent);
  RefreshRecentMenu();
}

void MainWindow::RefreshRecentMenu() {
  recent_menu_->clear();
  if (!options_.use_settings) return;
  for (const QString& d : QSettings().value("projects/recent").toStringList())
    recent_menu_->addAction(d, this, [this, d] { openProject(d); });
}

void MainWindow::showProjectorOn(int index) {
  const auto screens = QGuiApplication::screens();
  QScreen* screen = index >= 0 && index < screens.size() ? screens[index] : nullptr;
  // With one screen the studio itself lives there: use the preview window.
  if (screen && screens.size() > 1 && screen == this->screen()) screen = nullptr;
  projector_->placeOn(screen);
  const auto seq = currentSequence();
  if (seq.FrameCount() > 0) projector_->showFrame(seq, 0);
}

void MainWindow::ShowError(const QString& title, const QString& message) {
  last_error_ = message;
  FRINGE_LOG(kError) << title.toStdString() << ": " << message.toStdString();
  if (closing_) return;
  // Non-modal: the studio stays usable (and a headless test can read and close it).
  auto* box = new QMessageBox(QMessageBox::Warning, title, message, QMessageBox::Ok, this);
  box->setAttribute(Qt::WA_DeleteOnClose);
  box->setModal(false);
  box->show();
}

QString MainWindow::statusText() const {
  return device_label_->text() + " | " + fps_label_->text() + " | " + scan_label_->text();
}

double MainWindow::previewFps() const { return preview_->fps(); }

CalibrationWizard* MainWindow::openCalibrationWizard(bool rig) {
  auto* w = new CalibrationWizard(rig ? CalibrationWizard::Kind::kRig : CalibrationWizard::Kind::kCamera, this);
  w->setAttribute(Qt::WA_DeleteOnClose);
  if (options_.device == "folder" && !folder_.isEmpty()) w->useFolders({folder_});
  w->show();
  return w;
}

void MainWindow::UpdateStatus() {
  const QString dev = options_.device == "virtual" ? "virtual scanner: " + options_.source : "folder: " + folder_;
  device_label_->setText(dev + (preview_->running() ? " — live" : controller_->busy() ? " — scanning" : " — idle"));
  fps_label_->setText(preview_->running() ? QString("preview %1 fps").arg(preview_->fps(), 0, 'f', 1) : "preview off");
}

void MainWindow::FlushLog() {
  QStringList lines;
  {
    std::lock_guard<std::mutex> lock(log_mutex_);
    lines.swap(log_queue_);
  }
  for (const QString& l : lines) log_->appendPlainText(l);
}

void MainWindow::closeEvent(QCloseEvent* e) {
  if (unsaved_ && scan_list_->entryCount() > 0) {
    const auto answer = ask_unsaved_();
    if (answer == QMessageBox::Cancel) {
      e->ignore();
      return;
    }
    if (answer == QMessageBox::Save) {
      const QString dir = QFileDialog::getExistingDirectory(this, "Save project into folder");
      if (dir.isEmpty() || !saveProject(dir)) {
        e->ignore();
        return;
      }
    }
  }
  closing_ = true;
  controller_->cancel();  // a running scan stops at its next poll; nothing partial is kept
  controller_->join();
  preview_->stop();
  projector_->close();
  if (options_.use_settings) {
    QSettings s;
    s.setValue("window/geometry", saveGeometry());
    s.setValue("scan/steps", steps_spin_->value());
    s.setValue("scan/periods", periods_spin_->value());
  }
  e->accept();
}

}  // namespace fringe::ui
