// MainWindow: menus and the actions behind them (projects, export/import, the projector window,
// settings; calibrations in main_window_calibration.cc). Each action calls one core function; long
// ones run on the Worker.
#include <QAction>
#include <QApplication>
#include <QComboBox>
#include <QDateTime>
#include <QDockWidget>
#include <QEventLoop>
#include <QFileDialog>
#include <QFileInfo>
#include <QMenuBar>
#include <QProgressBar>
#include <QPushButton>
#include <QScreen>
#include <algorithm>
#include <QSettings>
#include <QStandardPaths>
#include <QTabWidget>
#include <vtkPolyData.h>

#include "core/base/logging.h"
#include "core/devices/sync.h"
#include "core/mesh/mesh_io.h"
#include "core/pipeline/calibrate.h"
#include "core/pipeline/project.h"
#include "ui/calibration_wizard.h"
#include "ui/camera_panel.h"
#include "ui/worker.h"
#include "ui/main_window.h"
#include "ui/projector_window.h"
#include "ui/scan_list.h"
#include "ui/options_panel.h"
#include "ui/scan_panel.h"
#include "ui/view3d_panel.h"
#include "ui/virtual_panel.h"
#include "ui/viz/scene_view.h"
#include "ui/vtk_view.h"

#ifndef FRINGE_VERSION
#define FRINGE_VERSION "0.1.0"
#endif

namespace fringe::ui {

QString WithFilterExtension(const QString& path, const QString& filter) {
  if (!QFileInfo(path).suffix().isEmpty()) return path;
  const int star = filter.indexOf("*.");
  if (star < 0) return path;
  return path + "." + filter.mid(star + 2, filter.indexOf(')', star) - star - 2);
}

void MainWindow::BuildMenus() {
  QMenu* file = menuBar()->addMenu("&File");
  file->addAction("&Open project…", QKeySequence::Open, this, [this] {
    const QString dir = QFileDialog::getExistingDirectory(this, "Open project folder");
    if (!dir.isEmpty()) openProject(dir);
  });
  file->addAction("&Save project…", QKeySequence::Save, this, [this] {
    const QString dir = QFileDialog::getExistingDirectory(this, "Save project into folder", session_.project_dir);
    if (!dir.isEmpty()) saveProject(dir);
  });
  recent_menu_ = file->addMenu("Recent projects");
  file->addSeparator();
  auto export_dialog = [this](bool cloud) {
    const int r = scan_list_->currentRow();
    if (r < 0) return ShowError("Export", "Select a scan in the Scans list first.");
    QString filter;
    const QString path = QFileDialog::getSaveFileName(this, cloud ? "Export point cloud" : "Export mesh",
                                                      scan_list_->entry(r).name + ".ply",
                                                      "PLY binary (*.ply);;PLY ASCII (*.ply);;OBJ (*.obj)", &filter);
    if (path.isEmpty()) return;
    exportScan(r, WithFilterExtension(path, filter), !filter.startsWith("PLY ASCII"), export_colors_->isChecked(),
               export_normals_->isChecked(), cloud);
  };
  file->addAction("&Export mesh…", QKeySequence("Ctrl+E"), this, [export_dialog] { export_dialog(false); });
  file->addAction("Export point &cloud…", QKeySequence("Ctrl+Shift+E"), this, [export_dialog] { export_dialog(true); });
  export_colors_ = file->addAction("Export colours");
  export_colors_->setCheckable(true);
  export_colors_->setChecked(true);
  export_normals_ = file->addAction("Export normals");
  export_normals_->setCheckable(true);
  export_normals_->setChecked(true);
  file->addAction("&Import mesh or cloud…", this, [this] {
    const QString path = QFileDialog::getOpenFileName(this, "Import", {}, "Meshes and clouds (*.ply *.obj)");
    if (!path.isEmpty()) importMesh(path);
  });
  file->addSeparator();
  file->addAction("&Quit", QKeySequence::Quit, this, &QWidget::close);

  QMenu* view = menuBar()->addMenu("&View");
  const std::pair<const char*, viz::StandardView> views[] = {
      {"Front", viz::StandardView::kFront}, {"Back", viz::StandardView::kBack},
      {"Left", viz::StandardView::kLeft},   {"Right", viz::StandardView::kRight},
      {"Top", viz::StandardView::kTop},     {"Bottom", viz::StandardView::kBottom},
      {"Isometric", viz::StandardView::kIsometric}};
  int key = 1;
  for (const auto& [name, v] : views) {
    view->addAction(name, QKeySequence(QString("Ctrl+%1").arg(key++)), this, [this, v = v] {
      view3d()->scene().SetStandardView(v);
      tabs_->setCurrentIndex(tabs_->count() - 1);
      view3d()->update();
    });
  }
  QMenu* calibrate = menuBar()->addMenu("&Calibrate");
  calibrate->addAction("Camera…", this, [this] { openCalibrationWizard(false); });
  calibrate->addAction("Camera + projector…", this, [this] { openCalibrationWizard(true); });
  calibrate->addSeparator();
  calibrate->addAction("Load calibration…", this, [this] {
    const QString path = QFileDialog::getOpenFileName(this, "Rig calibration", {}, "OpenCV YAML (*.yaml *.yml *.xml)");
    if (!path.isEmpty()) loadCalibration(path);
  });
  calibrate->addAction("Save calibration…", this, [this] {
    const QString path = QFileDialog::getSaveFileName(this, "Save calibration", "calibration.yaml", "OpenCV YAML (*.yaml)");
    if (!path.isEmpty()) saveCalibration(path);
  });
  calibrate->addAction("Load two-camera calibration…", this, [this] {
    const QString path = QFileDialog::getOpenFileName(this, "Two-camera calibration (fringe calibrate stereo)", {},
                                                      "OpenCV YAML (*.yaml *.yml *.xml)");
    if (!path.isEmpty()) loadStereoCalibration(path);
  });
  calibrate->addAction("Use the device's own calibration", this, [this] { clearActiveCalibration(); });
  calibrate->addSeparator();
  calibrate->addAction("Load gamma LUT…", this, [this] {
    const QString path = QFileDialog::getOpenFileName(this, "Gamma LUT (fringe calibrate gamma)", {}, "YAML (*.yaml *.yml)");
    if (!path.isEmpty()) loadGammaLut(path);
  });
  calibrate->addAction("Load colour calibration…", this, [this] {
    const QString path =
        QFileDialog::getOpenFileName(this, "Colour calibration (fringe calibrate colour)", {}, "YAML (*.yaml *.yml)");
    if (!path.isEmpty()) loadColourCalibration(path);
  });
  calibrate->addAction("No gamma LUT or colour calibration", this, [this] {
    loadGammaLut({});
    loadColourCalibration({});
  });
  QMenu* scan = menuBar()->addMenu("&Scan");
  scan->addAction(live_action_);
  scan->addAction(scan_action_);
  scan->addAction(cancel_action_);
  QMenu* help = menuBar()->addMenu("&Help");
  help->addAction("&About Fringe Studio", this, [this] {
    QMessageBox::about(this, "About Fringe Studio",
                       QString("<b>Fringe Studio %1</b><p>Structured-light 3D scanning: phase-shifting fringe "
                               "projection, calibration wizards, a virtual scanner.</p><p>Qt %2</p>")
                           .arg(FRINGE_VERSION, qVersion()));
  });
}

bool MainWindow::RunJobAndWait(std::function<base::Status(base::JobContext*)> work, base::Status* status) {
  QEventLoop loop;
  bool finished = false;
  if (!jobs_->start(std::move(work), [&](const base::Status& s) {
        *status = s;
        finished = true;
        loop.quit();
      })) {
    *status = base::Status::InvalidArgument("another job is running");
    return false;
  }
  if (!finished) loop.exec();  // the GUI stays live; progress shows after ~150 ms
  return status->ok();
}

bool MainWindow::exportScan(int row, const QString& path, bool binary, bool colors, bool normals, bool cloud) {
  if (row < 0 || row >= scan_list_->entryCount()) return false;
  // Written on the job thread (with progress after ~150 ms; the GUI stays live): the scan is an
  // immutable snapshot the session shares.
  std::shared_ptr<const pipeline::ScanResult> scan = scan_list_->entry(row).result;
  if (!scan) return false;
  mesh::WriteOptions o;
  o.binary = binary;
  o.colors = colors;
  o.normals = normals;
  const std::string p = path.toStdString();
  base::Status s;
  RunJobAndWait([scan, o, p, cloud](base::JobContext* job) -> base::Status {
    job->BeginStage("export", 1, "writing " + p);
    const auto& r = *scan;
    // A scan read back from a project has its mesh only: then its vertices are the cloud.
    const geometry::PointCloud& points = r.cloud.size() > 0 ? r.cloud : r.mesh.vertices;
    FRINGE_RETURN_IF_ERROR(cloud || r.mesh.faces.empty() ? mesh::WritePointCloud(p, points, o) : mesh::WriteMesh(p, r.mesh, o));
    return job->Step("written") ? base::Status::Ok() : base::Status::Cancelled();
  }, &s);
  if (!s.ok()) {
    ShowError("Export failed", QString::fromStdString(s.ToString()));
    return false;
  }
  FRINGE_LOG(kInfo) << "exported " << path.toStdString();
  return true;
}

bool MainWindow::importMesh(const QString& path) {
  // Read (in millimetres, whatever unit the file declares) and converted for the 3D view on the
  // job thread, with progress; the GUI thread only adds the actor.
  struct Imported {
    std::shared_ptr<pipeline::ScanResult> result = std::make_shared<pipeline::ScanResult>();
    vtkSmartPointer<vtkPolyData> poly;
    std::string note;
  };
  auto in = std::make_shared<Imported>();
  const std::string p = path.toStdString();
  base::Status s;
  if (!RunJobAndWait([p, in](base::JobContext* job) -> base::Status {
        job->BeginStage("import", 2, "reading " + p);
        auto m = mesh::ReadMeshInMillimetres(p, &in->note);
        if (!m.ok()) return m.status();
        auto& r = *in->result;
        r.mesh = std::move(m).value();
        if (r.mesh.faces.empty()) std::swap(r.cloud, r.mesh.vertices);
        r.points = r.mesh.faces.empty() ? r.cloud.size() : r.mesh.vertices.size();
        if (!job->Step("read")) return base::Status::Cancelled();
        in->poly = viz::ToPolyData(r.mesh.faces.empty() ? geometry::TriangleMesh{r.cloud, {}, {}} : r.mesh);
        return job->Step("converted") ? base::Status::Ok() : base::Status::Cancelled();
      }, &s)) {
    ShowError("Import failed", QString::fromStdString(s.ToString()));
    return false;
  }
  if (!in->note.empty()) FRINGE_LOG(kInfo) << in->note;
  ScanEntry e;
  e.name = QFileInfo(path).completeBaseName();
  e.color = ScanColor(scan_list_->entryCount());
  e.view_id = view3d()->scene().AddScan(in->poly);
  e.result = in->result;
  e.imported = true;
  scan_list_->addEntry(e);
  view3d()->scene().ResetCamera();
  view3d_panel_->refreshReadout();
  MarkUnsaved(true);  // a project saved now keeps it (as a mesh without captures)
  FRINGE_LOG(kInfo) << "imported " << p << ": " << in->result->points << " points";
  return true;
}

bool MainWindow::saveProject(const QString& dir) {
  std::vector<pipeline::ScanToSave> scans;
  for (int r = 0; r < scan_list_->entryCount(); ++r) {
    const ScanEntry& e = scan_list_->entry(r);
    // An imported mesh (or a merged model) is kept as a mesh alone: it has no captures.
    scans.push_back({e.name.toStdString(), e.stored_in.isEmpty() ? e.result : nullptr, e.stored_in.toStdString(), e.stored,
                     e.imported});
  }
  // Scans of the opened project that could not be opened stay in it as they are stored.
  for (const auto& u : session_.unopened_scans) scans.push_back({u.name, nullptr, session_.project_dir.toStdString(), u});
  if (scans.empty()) {
    ShowError("Save project", "There are no scans to save yet.");
    return false;
  }
  auto project = std::make_shared<pipeline::Project>();
  project->name = QFileInfo(dir).fileName().toStdString();
  project->device = session_.device.toStdString();
  project->source = session_.source.toStdString();
  project->sync = session_.sync;
  const std::string d = dir.toStdString();
  base::Status s;
  if (!RunJobAndWait([d, scans, project](base::JobContext* job) { return pipeline::SaveProject(d, scans, project.get(), job); }, &s)) {
    ShowError("Save project failed", QString::fromStdString(s.ToString()));
    return false;
  }
  // The session's scans are now the project's: a later save into this folder keeps their files.
  for (int r = 0; r < scan_list_->entryCount(); ++r) {
    ScanEntry& e = scan_list_->entry(r);
    e.stored_in = dir;
    e.stored = project->scans[static_cast<size_t>(r)];
  }
  for (size_t k = 0; k < session_.unopened_scans.size(); ++k)
    session_.unopened_scans[k] = project->scans[static_cast<size_t>(scan_list_->entryCount()) + k];
  session_.project_dir = dir;
  MarkUnsaved(false);
  AddRecentProject(dir);
  FRINGE_LOG(kInfo) << "project saved to " << d << ": " << project->scans.size() << " scans";
  return true;
}

bool MainWindow::AskToSaveFirst() {
  if (!session_.unsaved || scan_list_->entryCount() == 0) return true;
  const auto answer = ask_unsaved_();
  if (answer == QMessageBox::Cancel) return false;
  if (answer != QMessageBox::Save) return true;
  const QString dir = session_.project_dir.isEmpty() ? QFileDialog::getExistingDirectory(this, "Save project into folder") : session_.project_dir;
  return !dir.isEmpty() && saveProject(dir);
}

bool MainWindow::openProject(const QString& dir) {
  if (controller_->busy() || !AskToSaveFirst()) return false;
  struct Loaded {
    pipeline::Project project;
    std::vector<std::shared_ptr<pipeline::ScanResult>> scans;  ///< nullptr where a scan could not be opened
    std::vector<vtkSmartPointer<vtkPolyData>> polys;
    std::vector<std::string> failed;  ///< "scan 3: what is wrong"
  };
  auto loaded = std::make_shared<Loaded>();
  const std::string d = dir.toStdString();
  const decode::DecodeOptions decode = scan_panel_->scanOptions().decode;
  base::Status s;
  const bool ok = RunJobAndWait([d, loaded, decode](base::JobContext* job) -> base::Status {
    auto p = pipeline::LoadProject(d);
    if (!p.ok()) return p.status();
    loaded->project = *p;
    job->BeginStage("open", static_cast<int>(p->scans.size()), "opening the project");
    pipeline::LoadScanOptions o;
    o.decode = true;
    o.decode_options = decode;
    for (const auto& ps : p->scans) {
      auto r = pipeline::LoadProjectScan(d, ps, o);
      if (!r.ok()) {  // the others open; this one stays in the project as it is stored
        loaded->failed.push_back(r.status().message());
        loaded->scans.push_back(nullptr);
        loaded->polys.push_back(nullptr);
        if (!job->Step(ps.name)) return base::Status::Cancelled();
        continue;
      }
      auto scan = std::make_shared<pipeline::ScanResult>(std::move(r).value());
      loaded->polys.push_back(viz::ToPolyData(scan->mesh.faces.empty() ? geometry::TriangleMesh{scan->cloud, {}, {}} : scan->mesh));
      loaded->scans.push_back(std::move(scan));
      if (!job->Step(ps.name)) return base::Status::Cancelled();
    }
    return base::Status::Ok();
  }, &s);
  if (!ok) {
    ShowError("Open project failed", QString::fromStdString(s.ToString()));
    return false;
  }
  // The session becomes the project: its scans, its device.
  scan_list_->clearEntries();  // (MarkUnsaved(false) below: the session is the saved project)
  session_.unopened_scans.clear();
  const auto& project = loaded->project;
  for (size_t i = 0; i < project.scans.size(); ++i) {
    if (!loaded->scans[i]) {
      session_.unopened_scans.push_back(project.scans[i]);
      continue;
    }
    ScanEntry e;
    e.name = QString::fromStdString(project.scans[i].name);
    e.color = ScanColor(scan_list_->entryCount());
    e.view_id = view3d()->scene().AddScan(loaded->polys[i]);
    e.result = loaded->scans[i];
    e.stored_in = dir;
    e.stored = project.scans[i];
    e.imported = project.scans[i].imported;
    scan_list_->addEntry(e);
  }
  // The next scan numbers follow the project's (no second "scan 1").
  session_.scan_counter = 0;
  // The rig's measured latency travels with the project.
  session_.sync = project.sync;
  camera_panel_->setLatency(session_.sync, session_.sync ? "from the project" : QString());
  const QString device = QString::fromStdString(project.device), source = QString::fromStdString(project.source);
  if (device != session_.device || source != session_.source) openDevice(device, source);  // a message if it is gone
  // The panel as the last scan was made (its pattern design and method).
  const pipeline::ProjectScan* made = nullptr;  // the last scan made here (not an imported mesh)
  for (const auto& ps : project.scans)
    if (!ps.imported) made = &ps;
  if (made) {
    const auto& last = *made;
    if (auto d = patterns::PatternDesign::Parse(last.pattern); d.ok()) scan_panel_->setDesign(*d);
    if (last.sensor != geometry::SensorKind::kCameraRig)  // two cameras match by phase
      scan_panel_->setMethod(QString::fromStdString(last.method));
    // Every other option as that scan was made (a version 3 project stores them all).
    pipeline::ScanSettings stored;
    if (!last.options.empty() && pipeline::ApplyOptionValues(last.options, &stored).ok())
      options_panel_->setSettings(stored);
  }
  view3d()->scene().ResetCamera();
  view3d_panel_->refreshReadout();
  if (scan_list_->entryCount() > 0) scan_list_->setCurrentRow(0);
  session_.project_dir = dir;
  MarkUnsaved(false);
  AddRecentProject(dir);
  FRINGE_LOG(kInfo) << "opened project " << project.name << " (" << d << "): " << project.scans.size() << " scans";
  if (!loaded->failed.empty()) {
    QString text = QString("Opened %1 of %2 scans. These could not be opened and stay in the project as they are "
                           "stored:")
                       .arg(project.scans.size() - loaded->failed.size())
                       .arg(project.scans.size());
    for (const auto& f : loaded->failed) text += "\n• " + QString::fromStdString(f);
    ShowError("Open project", text);
  }
  return true;
}

void MainWindow::showProjectorOn(int index) {
  const auto screens = QGuiApplication::screens();
  QScreen* screen = index >= 0 && index < screens.size() ? screens[index] : nullptr;
  // With one screen the studio itself lives there: use the preview window.
  if (screen && screens.size() > 1 && screen == this->screen()) screen = nullptr;
  projector_->placeOn(screen);
  const auto seq = currentSequence();
  if (seq.FrameCount() > 0) projector_->showFrame(seq, 0);
  if (!show_patterns_->isChecked()) {
    const QSignalBlocker block(show_patterns_);
    show_patterns_->setChecked(true);
  }
  UpdateStatus();
}

void MainWindow::hideProjector() { projector_->close(); }
bool MainWindow::patternsShown() const { return projector_->isVisible(); }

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

void MainWindow::SaveSettings() const {
  QSettings s;
  s.setValue("window/geometry", saveGeometry());
  s.setValue("window/state", saveState());
  s.setValue("device/backend", session_.device);
  s.setValue("device/source", session_.source);
  view3d_panel_->saveSettings(s);
  // The projector's screen by name (its index changes when screens come and go).
  if (screen_combo_->currentIndex() >= 0) {
    const auto screens = ListScreens();
    if (screen_combo_->currentIndex() < screens.size())
      s.setValue("projector/screen", screens[screen_combo_->currentIndex()].name);
  }
  if (session_.calibration && QFileInfo::exists(session_.calibration->label)) s.setValue("calibration/file", session_.calibration->label);
  else s.remove("calibration/file");
  s.setValue("calibration/gamma_lut", session_.gamma_file);
  s.setValue("calibration/colour", session_.colour_file);
  scan_panel_->saveSettings(s);
  options_panel_->saveSettings(s);
  virtual_panel_->saveSettings(s);
}

void MainWindow::RestoreSettings() {
  QSettings s;
  restoreGeometry(s.value("window/geometry").toByteArray());
  restoreState(s.value("window/state").toByteArray());
  // Back on the screen it is on now, whole: a geometry saved on a larger screen would leave the
  // status bar below a 768-line one.
  if (QScreen* on = screen()) {
    const QRect avail = on->availableGeometry();
    const QRect frame = frameGeometry();
    if (!avail.contains(frame)) {
      const QSize margins = frame.size() - geometry().size();
      const QSize fit = geometry().size().boundedTo(avail.size() - margins).expandedTo(minimumSizeHint());
      resize(fit);
      move(std::clamp(frame.x(), avail.left(), std::max(avail.left(), avail.right() - fit.width() - margins.width())),
           std::clamp(frame.y(), avail.top(), std::max(avail.top(), avail.bottom() - fit.height() - margins.height())));
    }
  }
  if (s.contains("projector/screen")) {
    const QString name = s.value("projector/screen").toString();
    const auto screens = ListScreens();
    for (int i = 0; i < screens.size(); ++i)
      if (screens[i].name == name) screen_combo_->setCurrentIndex(i);
  }
  scan_panel_->restoreSettings(s);
  options_panel_->restoreSettings(s);
  virtual_panel_->restoreSettings(s);
  view3d_panel_->restoreSettings(s);
  if (options_.device_from_settings && s.contains("device/backend")) {
    options_.device = s.value("device/backend").toString();
    options_.source = s.value("device/source").toString();
  }
  const QString calib = s.value("calibration/file").toString();
  if (!calib.isEmpty() && QFileInfo::exists(calib)) loadCalibration(calib);
  for (const auto& [key, load] : {std::pair<const char*, bool (MainWindow::*)(const QString&)>{"calibration/gamma_lut", &MainWindow::loadGammaLut},
                                  {"calibration/colour", &MainWindow::loadColourCalibration}}) {
    const QString file = s.value(key).toString();
    if (!file.isEmpty() && QFileInfo::exists(file)) (this->*load)(file);
  }
  RefreshRecentMenu();
}

}  // namespace fringe::ui
