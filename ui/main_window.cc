#include "ui/main_window.h"

#include <QAction>
#include <QCloseEvent>
#include <QComboBox>
#include <QDateTime>
#include <QDir>
#include <QDockWidget>
#include <QFileDialog>
#include <QLabel>
#include <QPlainTextEdit>
#include <QProgressBar>
#include <QSignalBlocker>
#include <QPushButton>
#include <QStandardPaths>
#include <QStatusBar>
#include <QTabWidget>
#include <QScrollArea>
#include <QScrollBar>
#include <QTimer>
#include <QToolBar>

#include "core/base/logging.h"
#include "ui/worker.h"
#include "ui/map_view.h"
#include "ui/projector_window.h"
#include "ui/registration_panel.h"
#include "ui/scan_list.h"
#include "ui/options_panel.h"
#include "ui/scan_panel.h"
#include "ui/view3d_panel.h"
#include "ui/virtual_panel.h"
#include "ui/viz/scene_view.h"
#include "ui/vtk_view.h"

namespace fringe::ui {

namespace {

const char* kMapNames[] = {"Camera", "Wrapped phase", "Unwrapped phase", "Modulation", "Data modulation γ",
                           "Quality", "Confident bits"};

}  // namespace

MainWindow::MainWindow(const StudioOptions& options, QWidget* parent)
    : QMainWindow(parent), options_(options) {
  preview_ = new LivePreview(this);
  live3d_ = new Live3dRunner(this);
  connect(live3d_, &Live3dRunner::frameReady, this, &MainWindow::OnLive3dFrame);
  connect(live3d_, &Live3dRunner::failed, this, [this](const QString& m) {
    setLive3d(false);
    if (!closing_) ShowError("Live 3D stopped", m);
  });
  controller_ = new ScanController(this);
  jobs_ = new Worker(this);
  projector_ = new ProjectorWindow(this);
  ask_unsaved_ = [this] {
    return QMessageBox::question(this, "Unsaved scans",
                                 "The session has scans that are not saved in a project. Save them?",
                                 QMessageBox::Save | QMessageBox::Discard | QMessageBox::Cancel,
                                 QMessageBox::Save);
  };
  ask_use_calibration_ = [this] {
    return QMessageBox::question(this, "Calibration", "Use the new calibration for the following scans?") ==
           QMessageBox::Yes;
  };
  BuildUi();
  BuildDocks();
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
  connect(rebuild_timer_, &QTimer::timeout, this, [this] {
    if (live_action_->isChecked() && !controller_->busy()) RestartPreview();
    UpdateStatus();
  });

  connect(preview_, &LivePreview::frameReady, this, &MainWindow::OnPreviewFrame);
  connect(preview_, &LivePreview::failed, this, [this](const QString& m) {
    live_action_->setChecked(false);
    ShowError("Live preview stopped", m);
  });
  auto show_progress = [this](double f, const QString& stage) {
    progress_->setValue(static_cast<int>(f * 1000));
    progress_->setFormat(stage + " %p%");
  };
  connect(controller_, &ScanController::progress, this, show_progress);
  connect(jobs_, &Worker::progress, this, show_progress);
  connect(jobs_, &Worker::busyChanged, progress_, &QProgressBar::setVisible);
  connect(controller_, &ScanController::finished, this, &MainWindow::OnScanFinished);
  auto scan_over = [this] {
    progress_->setVisible(false);
    scan_action_->setEnabled(true);
    cancel_action_->setEnabled(false);
    if (live_action_->isChecked() && !closing_) RestartPreview();
    emit scanEnded();
  };
  connect(controller_, &ScanController::failed, this, [this, scan_over](const QString& m) {
    if (!closing_) ShowError("Scan failed", m);
    scan_over();
  });
  connect(controller_, &ScanController::cancelled, this, [this, scan_over] {
    FRINGE_LOG(kInfo) << "scan cancelled";
    emit scanCancelled();
    scan_over();
  });
  auto* status_timer = new QTimer(this);
  connect(status_timer, &QTimer::timeout, this, &MainWindow::UpdateStatus);
  status_timer->start(500);

  if (options_.use_settings) RestoreSettings();
  if (!openDevice(options_.device, options_.source)) openDevice("virtual", "plane500");
  live_action_->setChecked(options_.live);
  UpdateTitle();
  // Compile VTK's shaders once at start-up, not when the first scan appears.
  QTimer::singleShot(0, this, [this] {
    if (isVisible()) view3d()->warmUp();
  });
}

MainWindow::~MainWindow() {
  closing_ = true;
  base::SetLogSink(nullptr);
  projector_->close();  // a worker waiting for a presented frame gives up at once
  preview_->stop();
  controller_->cancel();
  controller_->join();
  jobs_->cancel();
  jobs_->join();
}

VtkView* MainWindow::view3d() const { return view3d_panel_->view(); }

MapView* MainWindow::mapView(const QString& name) const {
  for (const auto& [n, v] : maps_)
    if (n == name) return v;
  return nullptr;
}

void MainWindow::BuildUi() {
  auto* bar = addToolBar("Devices");
  bar->setObjectName("devices");
  bar->addWidget(new QLabel(" Projector screen: "));
  screen_combo_ = new QComboBox;
  for (const auto& s : ListScreens()) screen_combo_->addItem(s.Label());
  screen_combo_->setToolTip("Where the projector window goes: full screen on a second screen, "
                            "a preview window with one screen");
  bar->addWidget(screen_combo_);
  show_patterns_ = new QPushButton("Show patterns");
  show_patterns_->setObjectName("showPatterns");
  show_patterns_->setCheckable(true);
  show_patterns_->setToolTip("Show the patterns on the projector screen (Esc in the projector window closes it)");
  bar->addWidget(show_patterns_);
  connect(show_patterns_, &QPushButton::toggled, this, [this](bool on) {
    if (on) showProjectorOn(screen_combo_->currentIndex());
    else hideProjector();
  });
  connect(projector_, &ProjectorWindow::closed, this, [this] {
    const QSignalBlocker block(show_patterns_);
    show_patterns_->setChecked(false);
    UpdateStatus();
  });
  bar->addSeparator();
  live_action_ = bar->addAction("Live");
  live_action_->setCheckable(true);
  live_action_->setShortcut(QKeySequence("Ctrl+L"));
  live_action_->setToolTip("Live preview of the maps (Ctrl+L)");
  connect(live_action_, &QAction::toggled, this, &MainWindow::setLivePreview);
  live3d_action_ = bar->addAction("Live 3D");
  live3d_action_->setCheckable(true);
  live3d_action_->setShortcut(QKeySequence("Ctrl+Shift+L"));
  live3d_action_->setToolTip("Live 3D: the scene reconstructed continuously, 3 threads (Ctrl+Shift+L)");
  connect(live3d_action_, &QAction::toggled, this, [this](bool on) { setLive3d(on); });
  scan_action_ = bar->addAction("Scan");
  scan_action_->setShortcuts({QKeySequence("Ctrl+R"), QKeySequence(Qt::Key_F5)});
  scan_action_->setToolTip("Run a scan (Ctrl+R / F5)");
  connect(scan_action_, &QAction::triggered, this, [this] { startScan(); });
  cancel_action_ = bar->addAction("Cancel");
  cancel_action_->setShortcut(QKeySequence(Qt::Key_Escape));
  cancel_action_->setEnabled(false);
  connect(cancel_action_, &QAction::triggered, this, &MainWindow::cancelScan);

  tabs_ = new QTabWidget;
  tabs_->setObjectName("tabs");
  // Every tab on the bar at laptop widths (1280-1366 px): the titles elide instead of scrolling the
  // last ones, the 3D view's, out of sight.
  tabs_->setUsesScrollButtons(false);
  tabs_->setElideMode(Qt::ElideRight);
  const QString units[] = {"DN", "rad", "rad", "DN", "", "", "bits"};
  for (int i = 0; i < 7; ++i) {
    auto* v = new MapView(kMapNames[i], units[i], i == 0 ? MapView::Style::kGrey : MapView::Style::kFalseColor);
    maps_.emplace_back(kMapNames[i], v);
    tabs_->addTab(MakeMapTab(v), kMapNames[i]);
  }
  view3d_panel_ = new View3dPanel;
  tabs_->addTab(view3d_panel_, "3D view");
  connect(tabs_, &QTabWidget::currentChanged, this, [this] {
    if (shown_preview_) OnPreviewFrame();
  });
  connect(view3d_panel_, &View3dPanel::colorModeChanged, this, [this](int mode) {
    for (int r = 0; r < scan_list_->entryCount(); ++r)
      view3d()->scene().SetColorMode(scan_list_->entry(r).view_id, static_cast<viz::ColorMode>(mode));
    view3d()->update();
  });
  setCentralWidget(tabs_);

  device_label_ = new QLabel;
  calib_label_ = new QLabel;
  calib_label_->setObjectName("calibrationStatus");
  fps_label_ = new QLabel;
  scan_label_ = new QLabel("no scan yet");
  for (QLabel* l : {device_label_, calib_label_}) l->setSizePolicy(QSizePolicy::Ignored, QSizePolicy::Preferred);
  progress_ = new QProgressBar;
  progress_->setRange(0, 1000);
  progress_->setVisible(false);
  progress_->setMaximumWidth(220);
  statusBar()->addWidget(device_label_, 2);
  statusBar()->addWidget(calib_label_, 3);
  statusBar()->addPermanentWidget(progress_);
  statusBar()->addPermanentWidget(fps_label_);
  statusBar()->addPermanentWidget(scan_label_);
  resize(1280, 720);
}

pipeline::ScanOptions MainWindow::currentOptions() const {
  pipeline::ScanOptions o = scan_panel_->scanOptions(options_panel_->settings().scan);
  if (session_.colour) o.decode.colour = *session_.colour;
  return o;
}

ScanChoices MainWindow::currentChoices() const {
  ScanChoices c;
  c.design = scan_panel_->design();
  c.own_pattern = scan_panel_->ownPattern();
  c.two_cameras = scan_panel_->stereo();
  c.options = scan_panel_->scanOptions(options_panel_->settings().scan);
  c.virtual_device = VirtualDeviceOptions();
  return c;
}

devices::DeviceOptions MainWindow::VirtualDeviceOptions() const {
  devices::DeviceOptions o = virtual_panel_->deviceOptions();
  o.camera_width = options_.virtual_camera_width;
  o.camera_height = options_.virtual_camera_height;
  return o;
}

pipeline::ScanPlan MainWindow::currentPlan() const {
  pipeline::ScanPlan plan = session_.Plan(currentChoices());
  if (realCamera()) {
    // The projector window as the camera's projector; frames go to disk as they arrive, so a
    // camera lost mid-scan leaves what it delivered (the message says where).
    plan.projector = MakeWindowProjectorForScan();
    plan.options.keep_captures_dir =
        (QStandardPaths::writableLocation(QStandardPaths::AppLocalDataLocation) + "/captures/" +
         QDateTime::currentDateTime().toString("yyyyMMdd-hhmmss"))
            .toStdString();
  }
  return plan;
}

patterns::PatternSequence MainWindow::currentSequence() const {
  const QSize size = realCamera() ? ProjectorSize() : QSize();
  return session_.Sequence(currentChoices(), size.width(), size.height());
}

void MainWindow::RestartPreview() {
  if (!live_action_->isChecked()) {
    preview_->requestStop();
    return;
  }
  // With the calibration a scan would use: markers are searched along its epipolar curves, so a
  // marker pattern previews as absolute phase, as it scans.
  decode::DecodeOptions decode = currentOptions().decode;
  const geometry::SensorCalibration* sensor = session_.calibration ? &session_.calibration->sensor : session_.device_rig ? &*session_.device_rig : nullptr;
  if (sensor && !scan_panel_->stereo())
    if (auto rig = sensor->CameraProjector(); rig.ok()) decode.rig = *rig;
  preview_->start(MakeOpener(true), currentSequence(), decode);
}

void MainWindow::setLivePreview(bool on) {
  if (on && !controller_->busy()) RestartPreview();
  else preview_->requestStop();
  if (live_action_->isChecked() != on) live_action_->setChecked(on);
  UpdateStatus();
}

bool MainWindow::setLive3d(bool on) {
  auto uncheck = [this] {
    const QSignalBlocker block(live3d_action_);
    live3d_action_->setChecked(false);
  };
  if (!on) {
    live3d_->stop();
    if (live3d_view_id_ >= 0) {
      view3d()->scene().RemoveScan(live3d_view_id_);
      live3d_view_id_ = -1;
      view3d()->update();
    }
    uncheck();
    UpdateStatus();
    return true;
  }
  if (session_.device != "virtual") {
    uncheck();
    ShowError("Live 3D", "Live 3D runs on the virtual scanner here; for recorded captures use "
                         "`fringe stream --device folder --source DIR`.");
    return false;
  }
  if (base::Status known = sim::MakePreset(virtual_panel_->scene().toStdString()).status(); !known.ok()) {
    uncheck();
    ShowError("Live 3D", QString::fromStdString(known.ToString()));
    return false;
  }
  setLivePreview(false);  // one user of the virtual scene's CPU at a time
  live3d_->start(virtual_panel_->scene().toStdString(), 640, 480, currentOptions());
  if (live3d_action_->isChecked() != on) {
    const QSignalBlocker block(live3d_action_);
    live3d_action_->setChecked(true);
  }
  tabs_->setCurrentIndex(tabs_->count() - 1);
  UpdateStatus();
  return true;
}

void MainWindow::OnLive3dFrame() {
  const Live3dFrame frame = live3d_->takeLatest();
  if (!frame.cloud || !frame.poly || !live3d_->running()) return;
  if (live3d_view_id_ >= 0) view3d()->scene().RemoveScan(live3d_view_id_);
  live3d_view_id_ = view3d()->scene().AddScan(frame.poly);  // converted on the worker
  view3d()->scene().SetColorMode(live3d_view_id_, static_cast<viz::ColorMode>(view3d_panel_->colorMode()));
  view3d()->update();
}

void MainWindow::OnPreviewFrame() {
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
    case 2:
      v->setUnit(p.unwrapped_unit);
      v->setMap(p.unwrapped);
      break;
    case 3: v->setMap(p.modulation); break;
    case 4: v->setMap(p.gamma, 0, 1); break;
    case 5: v->setMap(p.quality, 0, 1); break;
    case 6:
      v->setEmptyText(p.camera.empty() ? "no data yet: start the live preview or run a scan"
                                       : "confident bits per pixel: for a Gray code alone (pattern \"Gray code alone\")");
      v->setMap(p.confident_bits, 0, std::max(1, p.bits));
      break;
    default: break;
  }
}

void MainWindow::ShowScanMaps(int row) {
  if (row < 0 || row >= scan_list_->entryCount()) return;
  const auto& r = scan_list_->entry(row).result;
  if (!r || r->captures().empty() || r->decoded().mask.empty()) return;
  (void)preview_->takeLatest();  // a preview frame from before is older than what the user picked
  shown_preview_ = MakePreviewFrame(r->captures().back(), r->decoded(), false);
  OnPreviewFrame();
}

bool MainWindow::startScan() {
  if (controller_->busy() || jobs_->busy()) return false;
  preview_->requestStop();  // the scan gets the CPU; the preview resumes afterwards
  ScanRequest req;
  req.plan = currentPlan();
  QPointer<ProjectorWindow> window(projector_);
  // A real camera's projector is the window itself; other devices project on their own and
  // the window mirrors what they show.
  if (!realCamera()) {
    req.wrap_projector = [window](std::shared_ptr<devices::Projector> p) -> std::shared_ptr<devices::Projector> {
      return MakeMirroringProjector(std::move(p), window);
    };
  }
  req.settle_ms = scan_panel_->settleMs();
  req.color_mode = view3d_panel_->colorMode();
  // The next number no scan of the session has (a reopened project's scans keep theirs).
  req.name = session_.NextScanName([this](const QString& name) {
    for (int i = 0; i < scan_list_->entryCount(); ++i)
      if (scan_list_->entry(i).name == name) return true;
    return false;
  });
  if (!controller_->start(std::move(req))) return false;
  scan_action_->setEnabled(false);
  cancel_action_->setEnabled(true);
  progress_->setValue(0);
  progress_->setVisible(true);
  FRINGE_LOG(kInfo) << "scan started: "
                    << (session_.folder_sequence              ? std::string("recorded sequence")
                        : scan_panel_->ownPattern()   ? std::string("the preset's own sequence")
                                                      : scan_panel_->design().ToString())
                    << (scan_panel_->stereo() ? ", two cameras" : "")
                    << ", calibration " << calibrationText().toStdString();
  return true;
}

void MainWindow::cancelScan() { controller_->cancel(); }

void MainWindow::OnScanFinished(std::shared_ptr<const ScanSnapshot> snap) {
  progress_->setVisible(false);
  scan_action_->setEnabled(true);
  cancel_action_->setEnabled(false);
  if (closing_) return;
  // A real camera's frames went to disk as they arrived (kept when a scan fails); the scan
  // holds them now, and a project save writes them.
  if (const auto& kept = snap->result->setup.options.keep_captures_dir; !kept.empty())
    QDir(QString::fromStdString(kept)).removeRecursively();
  ScanEntry e;
  e.name = snap->name;
  e.color = ScanColor(scan_list_->entryCount());
  e.result = snap->result;
  e.view_id = view3d()->scene().AddScan(snap->poly, snap->colored, static_cast<viz::ColorMode>(snap->color_mode));
  if (scan_list_->entryCount() == 0) view3d()->scene().ResetCamera();
  const int row = scan_list_->addEntry(e);
  view3d_panel_->refreshReadout();
  scan_label_->setText(QString("last scan: %L1 points in %2 s")
                           .arg(static_cast<qulonglong>(snap->result->points))
                           .arg(snap->result->timings.total_ms / 1000.0, 0, 'f', 2));
  // Frames the capture's check retook (a projector presenting late): said where the user looks.
  if (const std::string retakes = snap->result->capture.Describe(); !retakes.empty())
    statusBar()->showMessage(QString::fromStdString(e.name.toStdString() + ": " + retakes), 15000);
  MarkUnsaved(true);
  if (options_.show_result_in_3d) tabs_->setCurrentIndex(tabs_->count() - 1);
  FRINGE_LOG(kInfo) << "added " << e.name.toStdString() << " to the scan list";
  // The map tabs show this scan's maps until the live preview (if on) delivers newer ones.
  {
    const QSignalBlocker block(scan_list_);
    scan_list_->setCurrentRow(row);
  }
  ShowScanMaps(row);
  if (live_action_->isChecked()) RestartPreview();
  emit scanAdded(row);
  emit scanEnded();
}

void MainWindow::ShowError(const QString& title, const QString& raw) {
  // Messages quote files: their control characters are shown escaped, never acted on.
  const QString message = QString::fromStdString(base::Printable(raw.toStdString()));
  last_error_ = message;
  FRINGE_LOG(kError) << title.toStdString() << ": " << message.toStdString();
  if (closing_) return;
  // Window-modal: the user answers it before going on (it cannot hide behind the window and come
  // back later), and open() does not block the caller (a headless test reads and closes it).
  auto* box = new QMessageBox(QMessageBox::Warning, title, message, QMessageBox::Ok, this);
  box->setAttribute(Qt::WA_DeleteOnClose);
  box->setWindowModality(Qt::WindowModal);
  box->open();
}

QString MainWindow::statusText() const {
  return device_label_->text() + " | " + calib_label_->text() + " | " + fps_label_->text() + " | " + scan_label_->text();
}

double MainWindow::previewFps() const { return preview_->fps(); }

void MainWindow::UpdateStatus() {
  const QString dev = session_.description;
  device_label_->setText(dev + (live3d_->running() ? " — live 3D" : preview_->running() ? " — live" : controller_->busy() ? " — scanning" : " — idle") +
                         (patternsShown() ? " — patterns on" : ""));
  calib_label_->setText("calibration: " + calibrationText());
  calib_label_->setToolTip(calib_label_->text());
  if (live3d_->running()) {
    fps_label_->setText(QString("Live 3D %1 fps, latency %2 ms").arg(live3d_->fps(), 0, 'f', 0)
                            .arg(live3d_->latencyMs(), 0, 'f', 0));
  } else {
    fps_label_->setText(preview_->running() ? QString("preview %1 fps").arg(preview_->fps(), 0, 'f', 1) : "preview off");
  }
}

void MainWindow::MarkUnsaved(bool unsaved) {
  session_.unsaved = unsaved;
  UpdateTitle();
}

void MainWindow::UpdateTitle() {
  const QString project = session_.project_dir.isEmpty() ? "untitled" : QFileInfo(session_.project_dir).fileName();
  setWindowTitle(project + "[*] — Fringe Studio");
  setWindowModified(session_.unsaved);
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
  if (!AskToSaveFirst()) {
    e->ignore();
    return;
  }
  closing_ = true;
  projector_->close();    // a worker waiting for a presented frame gives up at once
  controller_->cancel();  // a running scan stops at its next poll; nothing partial is kept
  controller_->join();
  jobs_->cancel();
  jobs_->join();
  preview_->stop();
  live3d_->stop();
  if (options_.use_settings) SaveSettings();
  e->accept();
}

}  // namespace fringe::ui
