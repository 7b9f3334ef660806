// MainWindow: cameras and the projector — the Camera dock, opening devices (virtual, folder,
// Aravis, V4L2), camera settings, hot-plug, the latency measurement.
#include <QComboBox>
#include <QDockWidget>
#include <QFileDialog>
#include <QGuiApplication>
#include <QPointer>
#include <QScreen>
#include <QScrollArea>

#include "core/base/logging.h"
#include "core/pipeline/project.h"
#include "ui/calibration_wizard.h"
#include "ui/camera_panel.h"
#include "ui/worker.h"
#include "ui/main_window.h"
#include "ui/projector_window.h"
#include "ui/scan_panel.h"
#include "ui/virtual_panel.h"

namespace fringe::ui {

namespace {

QStringList ToQt(const std::vector<std::string>& v) {
  QStringList l;
  for (const auto& s : v) l << QString::fromStdString(s);
  return l;
}

}  // namespace

QDockWidget* MainWindow::BuildCameraDock() {
  auto* dock = new QDockWidget("Camera", this);
  dock->setObjectName("camera_dock");
  camera_panel_ = new CameraPanel;
  // Scrolls on small screens (a laptop's 768 lines hold the studio).
  auto* scroll = new QScrollArea;
  scroll->setWidget(camera_panel_);
  scroll->setWidgetResizable(true);
  scroll->setFrameShape(QFrame::NoFrame);
  dock->setWidget(scroll);
  addDockWidget(Qt::LeftDockWidgetArea, dock);
  connect(camera_panel_, &CameraPanel::cameraChosen, this, [this](const QString& backend, const QString& source) {
    const bool ok = backend == "virtual" ? openDevice("virtual", virtual_panel_->scene()) : openDevice(backend, source);
    if (!ok) camera_panel_->setCurrent(session_.device == "virtual" ? "virtual" : session_.device + ":" + session_.source);
  });
  connect(camera_panel_, &CameraPanel::folderRequested, this, [this] {
    const QString dir = QFileDialog::getExistingDirectory(this, "Capture folder (with sequence.json)");
    if (dir.isEmpty() || !openDevice("folder", dir))
      camera_panel_->setCurrent(session_.device == "virtual" ? "virtual" : session_.device + ":" + session_.source);
  });
  connect(camera_panel_, &CameraPanel::applyRequested, this, &MainWindow::applyCameraPanelSettings);
  connect(camera_panel_, &CameraPanel::measureLatencyRequested, this, [this] { measureLatency(); });
  connect(camera_panel_, &CameraPanel::camerasChanged, this, &MainWindow::OnCamerasChanged);
  camera_panel_->startWatching(options_.watch_cameras_ms);
  if (options_.watch_cameras_ms <= 0) camera_panel_->refresh();
  return dock;
}

bool MainWindow::openDevice(const QString& device, const QString& source) {
  if (device == "aravis" || device == "v4l2") return OpenRealCamera(device, source);
  devices::DeviceOptions o = device == "virtual" ? VirtualDeviceOptions() : devices::DeviceOptions{};
  o.backend = device.toStdString();
  o.source = source.toStdString();
  std::string why;
  if (!o.Check(&why)) {
    ShowError("Devices", QString::fromStdString(why));
    return false;
  }
  // A description only (the folder's sequence and calibration.yaml; the preset): the virtual rig
  // is built on the preview and scan workers.
  auto about = devices::DescribeDevice(o);
  if (!about.ok()) {
    ShowError(device == "folder" ? "Image folder" : "Virtual scanner", QString::fromStdString(about.status().ToString()));
    return false;
  }
  preview_->requestStop();
  WithdrawCameraFromWizards(device == "virtual" ? "the virtual scanner" : "the image folder " + source);
  session_.SetDescribedDevice(device, source, *about);
  if (device == "virtual") virtual_panel_->setScene(source);
  camera_panel_->setCurrent(device == "virtual" ? "virtual" : device + ":" + source);
  camera_panel_->showControls({}, false);
  camera_panel_->showNotes({});
  // A recording brings its own sequence and has no scene: those panels do not apply.
  scan_panel_->setFolderMode(session_.folder_sequence.has_value());
  scan_panel_->setOwnPatternAvailable(session_.own_sequence.has_value());
  scan_panel_->setTwoCameras(about->two_cameras);
  virtual_dock_->setEnabled(device == "virtual");
  if (live_action_->isChecked() && !controller_->busy()) RestartPreview();
  UpdateStatus();
  FRINGE_LOG(kInfo) << "device: " << device.toStdString() << " " << source.toStdString()
                    << (session_.device_rig ? "" : " (no calibration.yaml: load a calibration to scan)");
  return true;
}

bool MainWindow::OpenRealCamera(const QString& device, const QString& source) {
  if (device == session_.device && source == session_.source && session_.camera) return true;  // already open
  if (controller_->busy()) {
    ShowError("Camera", "A scan is running: cancel it before changing the camera.");
    return false;
  }
  // The preview and any calibration wizard let go of the current camera first (the same
  // camera cannot be opened twice).
  preview_->stop();
  WithdrawCameraFromWizards(device + ":" + source);
  devices::DeviceOptions o;
  o.backend = device.toStdString();
  o.source = source.toStdString();
  auto opened = devices::OpenDevices(o);
  if (!opened.ok()) {
    ShowError("Camera", QString::fromStdString(opened.status().ToString()));
    if (live_action_->isChecked()) RestartPreview();
    return false;
  }
  session_.SetRealCamera(device, source, *opened, devices::MakeSerializedCamera(opened->devices.camera));
  scan_panel_->setOwnPatternAvailable(false);
  scan_panel_->setTwoCameras(false);
  const devices::CameraInfo info = session_.camera->Info();
  camera_panel_->setCurrent(device + ":" + source);
  if (QScreen* screen = projector_->screen()) camera_panel_->setRefreshHz(screen->refreshRate());
  camera_panel_->showControls(session_.camera->Controls(), true);
  camera_panel_->showNotes(ToQt(opened->notes));
  scan_panel_->setFolderMode(false);
  virtual_dock_->setEnabled(false);
  FRINGE_LOG(kInfo) << "camera: " << opened->devices.description << ", " << info.width << "x" << info.height << ", "
                    << info.bit_depth << " bit";
  // The camera must see the patterns: the projector window opens on the chosen screen.
  if (!patternsShown()) showProjectorOn(screen_combo_->currentIndex());
  if (live_action_->isChecked()) RestartPreview();
  UpdateStatus();
  return true;
}

QSize MainWindow::ProjectorSize() const {
  if (session_.calibration && session_.calibration->sensor.has_projector)
    return {session_.calibration->sensor.projector.width, session_.calibration->sensor.projector.height};
  const auto screens = ListScreens();
  const int i = screen_combo_ ? screen_combo_->currentIndex() : -1;
  if (i >= 0 && i < screens.size() && screens.size() > 1) return screens[i].device_size;
  return {1024, 768};  // one screen: the preview window shows the patterns scaled
}

std::shared_ptr<devices::Projector> MainWindow::MakeWindowProjectorForScan() const {
  const QSize size = ProjectorSize();
  return MakeWindowProjector(QPointer<ProjectorWindow>(projector_), size.width(), size.height());
}

DeviceOpener MainWindow::MakeOpener(bool loop_folder) const {
  if (realCamera()) {
    auto camera = session_.camera;
    auto alive = session_.camera_alive;
    auto projector = MakeWindowProjectorForScan();
    const std::string description = session_.description.toStdString();
    return [camera, alive, projector, description]() -> base::StatusOr<devices::DeviceSet> {
      if (!camera) return base::Status::IoError("camera: not open");
      devices::DeviceSet set;
      set.keep_alive = alive;
      set.camera = camera;
      set.projector = projector;
      set.description = description;
      return set;
    };
  }
  // Copies only: the GUI may change its settings while the worker opens the devices.
  devices::DeviceOptions o = currentPlan().device;
  o.loop = loop_folder;
  o.supersampling = 1;  // the live preview renders one sample per pixel
  QPointer<ProjectorWindow> window(projector_);
  return [o, window]() -> base::StatusOr<devices::DeviceSet> {
    auto opened = devices::OpenDevices(o);
    if (!opened.ok()) return opened.status();
    devices::DeviceSet set = opened->devices;
    set.projector = MakeMirroringProjector(set.projector, window);
    return set;
  };
}

bool MainWindow::applyCameraPanelSettings() {
  // The projector screen's refresh rate (the window's screen, else the chosen one).
  const auto screens = QGuiApplication::screens();
  const int i = screen_combo_->currentIndex();
  QScreen* screen = projector_->isVisible() ? projector_->screen() : i >= 0 && i < screens.size() ? screens[i] : nullptr;
  camera_panel_->setRefreshHz(screen ? screen->refreshRate() : 0);
  std::vector<std::string> rounding;
  const devices::CameraSettings settings = camera_panel_->settings(&rounding);
  return applyCameraSettings(settings, std::move(rounding));
}

bool MainWindow::applyCameraSettings(const devices::CameraSettings& settings, std::vector<std::string> notes) {
  if (!session_.camera) {
    ShowError("Camera settings", "The virtual scanner and recordings have no camera settings.");
    return false;
  }
  const base::Status s = session_.camera->Configure(settings, &notes);  // waits for a running capture
  camera_panel_->showControls(session_.camera->Controls(), true);
  if (!s.ok()) {
    camera_panel_->showNotes({QString::fromStdString(s.message())}, true);
    ShowError("Camera settings", QString::fromStdString(s.ToString()));
    return false;
  }
  camera_panel_->showNotes(notes.empty() ? QStringList{"applied"} : ToQt(notes));
  for (const auto& n : notes) FRINGE_LOG(kWarning) << "camera: " << n;
  return true;
}

bool MainWindow::measureLatency() {
  if (controller_->busy() || jobs_->busy()) return false;
  preview_->stop();  // the camera and projector are the measurement's alone
  if (realCamera() && !patternsShown()) showProjectorOn(screen_combo_->currentIndex());
  DeviceOpener open = MakeOpener(false);
  auto result = std::make_shared<devices::LatencyResult>();
  devices::LatencyOptions options;
  camera_panel_->setMeasuring(true);
  base::Status s;
  const bool ok = RunJobAndWait([open, result, options](base::JobContext* job) -> base::Status {
    auto set = open();
    if (!set.ok()) return set.status();
    auto m = devices::MeasureLatency(*set->projector, *set->camera, options, job);
    if (!m.ok()) return m.status();
    *result = *m;
    return base::Status::Ok();
  }, &s);
  camera_panel_->setMeasuring(false);
  if (live_action_->isChecked()) RestartPreview();
  if (!ok) {
    ShowError("Latency", QString::fromStdString(s.ToString()));
    return false;
  }
  // The measured delay and its margin, as `fringe latency --project` stores them (devices/sync.h).
  const devices::SyncOptions sync = result->Sync(options);
  session_.sync = sync;
  QString where = "for this session";
  if (!session_.project_dir.isEmpty()) {
    const base::Status stored = pipeline::SetProjectSync(session_.project_dir.toStdString(), sync);
    if (!stored.ok()) ShowError("Latency", "measured, but not stored in the project: " + QString::fromStdString(stored.ToString()));
    else where = "stored in the project";
  }
  camera_panel_->setLatency(session_.sync, where);
  FRINGE_LOG(kInfo) << "latency: " << result->latency_ms << " ms (waiting " << sync.latency_ms << " ms; dark "
                    << result->dark_level << ", bright " << result->bright_level << ", " << result->captures
                    << " captures), " << where.toStdString();
  return true;
}

void MainWindow::WithdrawCameraFromWizards(const QString& next) {
  for (const auto& w : camera_wizards_)
    if (w) w->withdrawDevice("The studio switched to " + next + ": this wizard no longer has its camera. The views "
                             "captured so far stay; choose another source to add more.");
  camera_wizards_.clear();
}

void MainWindow::OnCamerasChanged(const QStringList& added, const QStringList& removed) {
  for (const QString& id : added) FRINGE_LOG(kInfo) << "camera attached: " << id.toStdString();
  for (const QString& id : removed) FRINGE_LOG(kWarning) << "camera removed: " << id.toStdString();
  if (realCamera() && removed.contains(session_.device + ":" + session_.source)) {
    // Unplugged: the preview stops on its own (capture fails); scans are refused until the
    // camera is back or another one is chosen.
    session_.description = session_.device + ":" + session_.source + " (disconnected)";
    UpdateStatus();
  }
}

}  // namespace fringe::ui
