#include "ui/screenshots.h"

#include <QCoreApplication>
#include <QDir>
#include <QCheckBox>
#include <QComboBox>
#include <QDockWidget>
#include <QFile>
#include <QListWidget>
#include <QElapsedTimer>
#include <QTabWidget>
#include <QTemporaryDir>
#include <QTimer>

#include "core/mesh/mesh_io.h"
#include "core/pipeline/scan.h"
#include "core/pipeline/virtual_calibration.h"
#include "core/sim/presets.h"
#include "core/sim/renderer.h"
#include "ui/calibration_wizard.h"
#include "ui/main_window.h"
#include "ui/map_view.h"
#include "ui/registration_panel.h"
#include "ui/scan_list.h"
#include "ui/scan_panel.h"
#include "ui/viz/scene_view.h"
#include "ui/vtk_view.h"

namespace fringe::ui {

namespace {

QString Slug(QString s) {
  s = s.toLower();
  s.replace(QString::fromUtf8("γ"), "gamma");
  for (QChar& c : s)
    if (!c.isLetterOrNumber()) c = '_';
  return s;
}

// The rig wizard on a virtual calibration set whose folders have neutral, relative names
// ("poses/view_00"), so the pictures in the docs show no temporary paths.
void TakeWizardScreenshots(MainWindow* w, const QString& dir, std::function<void(int)> done) {
  auto tmp = std::make_shared<QTemporaryDir>();
  const QString previous = QDir::currentPath();
  pipeline::VirtualCalibrationSet set;
  set.views = 4;
  if (!tmp->isValid() || !QDir::setCurrent(tmp->path()) || !pipeline::WriteVirtualCalibrationSet("poses", set).ok()) {
    QDir::setCurrent(previous);
    done(1);
    return;
  }
  CalibrationWizard* wizard = w->openCalibrationWizard(true);
  wizard->setDiscardPrompt([] { return true; });
  wizard->resize(1100, 720);
  auto finish = [wizard, tmp, previous, done](int code) {
    QDir::setCurrent(previous);
    wizard->close();
    done(code);
  };
  auto shot = [wizard, dir](const char* name) {
    return wizard->grab().save(dir + "/" + name + ".png");
  };
  QObject::connect(wizard, &CalibrationWizard::failed, wizard, [finish](const QString&) { finish(1); });
  QObject::connect(wizard, &CalibrationWizard::solved, wizard, [wizard, shot, finish] {
    QTimer::singleShot(300, wizard, [wizard, shot, finish] {
      if (!shot("wizard_rig_solve")) return finish(1);
      wizard->next();
      QTimer::singleShot(300, wizard, [shot, finish] { finish(shot("wizard_rig_summary") ? 0 : 1); });
    });
  });
  auto loaded = std::make_shared<QMetaObject::Connection>();
  *loaded = QObject::connect(wizard, &CalibrationWizard::viewsChanged, wizard, [wizard, shot, finish, loaded] {
    if (wizard->viewCount() < 4) return;
    QObject::disconnect(*loaded);
    QTimer::singleShot(300, wizard, [wizard, shot, finish] {
      if (!shot("wizard_rig_views")) return finish(1);
      wizard->next();
      wizard->solve();
    });
  });
  wizard->next();
  wizard->useFolders({"poses/view_00", "poses/view_01", "poses/view_02", "poses/view_03"});
  wizard->next();  // the views page loads the folders
}

// A Gray-code scan of the step (Gray code alone, the MRF) with its confident-bits map, then `done`.
// Three views of the relief (views-relief, half-resolution cameras) imported as scans, registered by
// phase in the registration panel, each view in its own colour.
// A two-camera scan of the relief with the preset's 3-image visibility-modulated pattern, matched
// by phase + γ, in the 3D view with the scan settings showing Two cameras; then `done`.
void TakeStereoScreenshot(MainWindow* w, const QString& dir, std::function<void(int)> done) {
  if (!w->openDevice("virtual", "stereo-relief-vm")) return done(1);
  for (int r = 0; r < w->scanList()->entryCount(); ++r) w->view3d()->scene().SetVisible(w->scanList()->entry(r).view_id, false);
  auto* stereo = w->scanPanel()->findChild<QCheckBox*>("stereo");
  auto* own = w->scanPanel()->findChild<QCheckBox*>("ownPattern");
  if (!stereo || !own || !stereo->isEnabled()) return done(1);
  stereo->setChecked(true);
  own->setChecked(true);
  if (auto* dock = w->findChild<QDockWidget*>("scan_dock")) dock->raise();
  if (auto* dock = w->findChild<QDockWidget*>("scans_dock")) dock->raise();
  auto added = std::make_shared<QMetaObject::Connection>();
  *added = QObject::connect(w, &MainWindow::scanAdded, w, [w, dir, done, added](int) {
    QObject::disconnect(*added);
    w->tabs()->setCurrentIndex(w->tabs()->count() - 1);
    // By depth: the relief's shape (its texture shows the visibility modulation).
    if (auto* colour = w->findChild<QComboBox*>("colorBy")) colour->setCurrentIndex(colour->findText("depth"));
    w->view3d()->scene().ResetCamera();
    w->view3d()->update();
    QTimer::singleShot(1000, w, [w, dir, done] { done(w->grab().save(dir + "/studio_two_cameras.png") ? 0 : 1); });
  });
  if (!w->startScan()) done(1);
}

void TakeRegistrationScreenshot(MainWindow* w, const QString& dir, std::function<void(int)> done) {
  auto mv = sim::MakeMultiViewPreset("views-relief", 3, 0.5);
  if (!mv.ok()) return done(1);
  for (int r = 0; r < w->scanList()->entryCount(); ++r) w->view3d()->scene().SetVisible(w->scanList()->entry(r).view_id, false);
  for (size_t i = 0; i < mv->views.size(); ++i) {
    const sim::Scenario& s = mv->views[i];
    std::vector<cv::Mat> frames;
    if (!sim::VirtualRig(s.rig, s.scene, s.render).RenderSequence(s.sequence, &frames).ok()) return done(1);
    pipeline::ScanOptions opt;
    opt.make_mesh = false;
    pipeline::ScanResult r;
    if (!pipeline::ProcessCaptures(frames, s.sequence, s.rig, opt, nullptr, &r).ok()) return done(1);
    const QString path = dir + "/" + QString::fromStdString(mv->view_names[i]) + ".ply";
    if (!mesh::WritePointCloud(path.toStdString(), r.cloud).ok() || !w->importMesh(path)) return done(1);
    QFile::remove(path);
  }
  if (auto* dock = w->findChild<QDockWidget*>("registration_dock")) dock->raise();
  RegistrationPanel* panel = w->registrationPanel();
  panel->refreshScans();
  for (int i = 0; i < panel->scanChoice()->count(); ++i)  // only the three views
    panel->scanChoice()->item(i)->setCheckState(i + 3 >= panel->scanChoice()->count() ? Qt::Checked : Qt::Unchecked);
  auto got = std::make_shared<QMetaObject::Connection>();
  *got = QObject::connect(panel, &RegistrationPanel::registered, w, [w, dir, done, got](bool ok) {
    QObject::disconnect(*got);
    if (!ok) return done(1);
    QTimer::singleShot(1000, w, [w, dir, done] {
      if (!w->grab().save(dir + "/studio_registration.png")) return done(1);
      TakeStereoScreenshot(w, dir, done);
    });
  });
  if (!panel->registerScans()) done(1);
}

void TakeGrayCodeScreenshot(MainWindow* w, const QString& dir, std::function<void(int)> done) {
  if (!w->openDevice("virtual", "step")) return done(1);
  auto design = patterns::PatternDesign::Parse("graycode:dirs=v");
  if (!design.ok()) return done(1);
  w->scanPanel()->setDesign(*design);
  auto added = std::make_shared<QMetaObject::Connection>();
  *added = QObject::connect(w, &MainWindow::scanAdded, w, [w, dir, done, added](int) {
    QObject::disconnect(*added);
    for (int i = 0; i < w->tabs()->count(); ++i)
      if (w->tabs()->tabText(i) == "Confident bits") w->tabs()->setCurrentIndex(i);
    QTimer::singleShot(1000, w, [w, dir, done] {
      if (!w->grab().save(dir + "/studio_gray_code.png")) return done(1);
      TakeRegistrationScreenshot(w, dir, done);
    });
  });
  if (!w->startScan()) done(1);
}

// A 3-image scan (step-markers: spatial unwrapping, absolute by the markers) in the 3D view, then
// Live 3D on the moving sphere, then the Gray-code scan, then `done`.
void TakeThreeImageAndLive3dScreenshots(MainWindow* w, const QString& dir, std::function<void(int)> done) {
  if (!w->openDevice("virtual", "step-markers")) return done(1);
  auto design = patterns::PatternDesign::Parse("markers:steps=3:periods=16:dirs=v");
  if (!design.ok()) return done(1);
  w->scanPanel()->setDesign(*design);
  auto added = std::make_shared<QMetaObject::Connection>();
  *added = QObject::connect(w, &MainWindow::scanAdded, w, [w, dir, done, added](int) {
    QObject::disconnect(*added);
    w->tabs()->setCurrentIndex(w->tabs()->count() - 1);
    w->view3d()->update();
    QTimer::singleShot(1000, w, [w, dir, done] {
      if (!w->grab().save(dir + "/studio_3image_scan.png")) return done(1);
      // The marker search window over the γ map of that scan.
      w->tabs()->setCurrentIndex(4);
      const QRect window(80, 60, 1120, 900);
      if (MapView* g = w->mapView(w->tabs()->tabText(4))) g->setSearchWindow(window);
      w->scanPanel()->setSearchWindow(window);
      QCoreApplication::processEvents();
      if (!w->grab().save(dir + "/studio_search_window.png")) return done(1);
      w->scanPanel()->setSearchWindow({});
      if (MapView* g = w->mapView(w->tabs()->tabText(4))) g->setSearchWindow({});
      w->tabs()->setCurrentIndex(w->tabs()->count() - 1);
      // Only the live cloud in the view.
      for (int r = 0; r < w->scanList()->entryCount(); ++r) w->view3d()->scene().SetVisible(w->scanList()->entry(r).view_id, false);
      if (!w->openDevice("virtual", "sphere-moving") || !w->setLive3d(true)) return done(1);
      // Pre-rendering the moving scene, then a few seconds of frames.
      auto poll = std::make_shared<QTimer>();
      poll->setInterval(500);
      auto started = std::make_shared<QElapsedTimer>();
      started->start();
      QObject::connect(poll.get(), &QTimer::timeout, w, [w, dir, done, poll, started] {
        // Enough frames, and the status bar (refreshed every 500 ms) showing their rate.
        if ((w->live3d()->frames() < 60 || w->live3d()->fps() <= 0 || w->statusText().contains("Live 3D 0 fps")) &&
            started->elapsed() < 120000)
          return;
        poll->stop();
        const bool ok = w->live3d()->frames() >= 60 && w->grab().save(dir + "/studio_live3d.png");
        w->setLive3d(false);
        if (!ok) return done(1);
        TakeGrayCodeScreenshot(w, dir, done);
      });
      poll->start();
    });
  });
  QTimer::singleShot(500, w, [w, done] {
    if (!w->startScan()) done(1);
  });
}

}  // namespace

void TakeScreenshots(MainWindow* w, const QString& dir, std::function<void(int)> done) {
  QDir().mkpath(dir);
  // 1. scan (the map tabs then show the scan's maps); 2. save each map tab with a probe in the
  // middle; 3. save the 3D view.
  w->setLivePreview(false);
  auto next = std::make_shared<std::function<void(int)>>();
  *next = [w, dir, done, next](int tab) {
    w->tabs()->setCurrentIndex(tab);
    const bool last = tab == w->tabs()->count() - 1;
    if (last) w->view3d()->update();
    QTimer::singleShot(last ? 1000 : 500, w, [w, dir, done, next, tab, last] {
      MapView* v = w->mapView(w->tabs()->tabText(tab));
      if (v && !v->map().empty()) v->probe(v->map().cols / 2, v->map().rows / 2);
      const QString file = dir + "/studio_" + Slug(w->tabs()->tabText(tab)) + ".png";
      if (!w->grab().save(file)) {
        done(1);
        return;
      }
      if (last) {
        TakeWizardScreenshots(w, dir, [w, dir, done](int code) {
          if (code != 0) return done(code);
          TakeThreeImageAndLive3dScreenshots(w, dir, done);
        });
      }
      else (*next)(tab + 1);
    });
  };
  auto first_scan = std::make_shared<QMetaObject::Connection>();
  *first_scan = QObject::connect(w, &MainWindow::scanAdded, w, [next, first_scan](int) {
    QObject::disconnect(*first_scan);  // later scans (the 3-image one) have their own handler
    (*next)(0);
  });
  QTimer::singleShot(1500, w, [w, done] {
    if (!w->startScan()) done(1);
  });
}

}  // namespace fringe::ui
