// The studio driven like a user would, on real widgets (QTest, under Xvfb).
#include <QApplication>

#include "tests/ui/messages.h"
#include "tests/ui/platform.h"
#include <QComboBox>
#include <QElapsedTimer>
#include <QMenu>
#include <QMenuBar>
#include <QMessageBox>
#include <QSignalSpy>
#include <QSurfaceFormat>
#include <QTabBar>
#include <QTabWidget>
#include <QTest>
#include <QTimer>
#include <cmath>
#include <filesystem>
#include <unistd.h>
#include <thread>
#include <atomic>

#include "core/base/memory.h"
#include "core/devices/virtual_devices.h"
#include "core/mesh/mesh_io.h"
#include "core/pipeline/colour_calibration.h"
#include "core/pipeline/scan.h"
#include "ui/live_preview.h"
#include "ui/calibration_wizard.h"
#include "ui/main_window.h"
#include "ui/map_view.h"
#include "ui/registration_panel.h"
#include "ui/scan_list.h"
#include "ui/vtk_view.h"
#include "ui/worker.h"
#include "ui/projector_window.h"
#include "ui/options_panel.h"
#include "ui/scan_panel.h"
#include "ui/view3d_panel.h"
#include "ui/virtual_panel.h"
#include "core/calib/board.h"
#include "core/pipeline/calibrate.h"
#include "core/pipeline/evaluate.h"
#include "core/pipeline/project.h"
#include "core/pipeline/virtual_calibration.h"
#include "core/registration/registration.h"
#include "core/sim/presets.h"
#include "core/sim/renderer.h"
#include "tests/support/run_fringe.h"
#include "tests/support/small_scenario.h"
#include <QCheckBox>
#include <QDockWidget>
#include <QDoubleSpinBox>
#include <QLabel>
#include <QLineEdit>
#include <QListWidget>
#include <QTableWidget>
#include <QPushButton>
#include <QSettings>
#include <QSpinBox>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

using namespace fringe;
using fringe::ui::MainWindow;

namespace {
namespace fs = std::filesystem;

// The studio's virtual camera in these tests: 320 x 256 where full size proves nothing (a test
// that measures at full size asks for it).
constexpr int kTestCameraWidth = 320, kTestCameraHeight = 256;

ui::StudioOptions TestOptions(bool live = false, bool full_size = false) {
  ui::StudioOptions o;
  o.live = live;
  o.use_settings = false;
  if (!full_size) {
    o.virtual_camera_width = kTestCameraWidth;
    o.virtual_camera_height = kTestCameraHeight;
  }
  return o;
}

// The same scan the studio runs, straight through the core, for the expected point count.
size_t ExpectedPoints() {
  auto sc = sim::MakePreset("plane500");
  if (sc.ok()) sc->rig.camera = sc->rig.camera.ScaledTo(kTestCameraWidth, kTestCameraHeight);
  auto dev = devices::MakeVirtualDevices(*sc);
  pipeline::ScanResult r;
  auto s = pipeline::RunScan(dev, sc->sequence, sc->rig, {}, nullptr, &r);
  return s.ok() ? r.points : 0;
}

using fringe::test::TakeMessages;

}  // namespace

class StudioTest : public QObject {
  Q_OBJECT

 private slots:
  void initTestCase() { dir_ = fs::temp_directory_path() / ("fringe_ui_" + std::to_string(::getpid())); fs::create_directories(dir_); }
  void cleanupTestCase() { fs::remove_all(dir_); }

  // Live 3D: the moving sphere through the three-stage pipeline, each new cloud replacing the
  // last in the 3D view, fps and latency in the status bar; live frames are not scans.
  void live3dModeUpdatesTheViewWithEveryFrame() {
    MainWindow w(TestOptions());
    w.show();
    QVERIFY(QTest::qWaitForWindowExposed(&w));
    QVERIFY(w.openDevice("virtual", "sphere-moving"));
    QVERIFY(w.setLive3d(true));
    QCOMPARE(w.tabs()->currentIndex(), w.tabs()->count() - 1);
    QTRY_VERIFY_WITH_TIMEOUT(w.live3d()->frames() >= 3 && w.live3dViewId() >= 0, 90000);
    const int first = w.live3dViewId();
    QTRY_VERIFY_WITH_TIMEOUT(w.live3dViewId() != first, 20000);  // the next frame replaced it
    QTRY_VERIFY_WITH_TIMEOUT(w.statusText().contains("Live 3D") && w.statusText().contains("latency"), 20000);
    QVERIFY(w.live3d()->latencyMs() > 0);
    QCOMPARE(w.scanList()->entryCount(), 0);
    QVERIFY(w.setLive3d(false));
    QVERIFY(!w.live3d()->running());
    QCOMPARE(w.live3dViewId(), -1);
    // On a folder device it says where Live 3D runs instead.
    const std::string folder = (dir_ / "live_folder").string();
    QVERIFY(sim::WriteScenario(*sim::MakePreset("step-phase-jump"), folder).ok());
    QVERIFY(w.openDevice("folder", QString::fromStdString(folder)));
    QVERIFY(!w.setLive3d(true));
    QVERIFY2(TakeMessages(&w).join(" ").contains("fringe stream"), qPrintable(w.lastError()));
  }

  // The one worker: a restart cancels the running job (its cancel hooks run, e.g. a projector's
  // Interrupt), returns at once, and runs the new job after the old one ended; a LatestSlot
  // keeps only the newest value and says once that one is there.
  void workerRestartsWithoutWaitingAndTheSlotKeepsTheNewest() {
    ui::Worker worker;
    std::atomic<int> first_polls{0};
    std::atomic<bool> interrupted{false}, released{false}, waited_for_release{false};
    std::vector<QString> order;
    QVERIFY(worker.start(
        [&](base::JobContext* job) {
          worker.onCancel([&] { interrupted = true; });
          while (!job->Cancelled()) {
            ++first_polls;
            std::this_thread::sleep_for(std::chrono::milliseconds(2));
          }
          // Cancelled: the job still runs until the GUI thread is past restart(). A restart that
          // waited for the job would never return; the guard only keeps that from hanging.
          for (int i = 0; i < 30000 && !released; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(1));
          waited_for_release = released.load();
          return base::Status::Ok();
        },
        [&](const base::Status& st) { order.push_back("first " + QString::fromStdString(st.ToString())); }));
    QTRY_VERIFY(first_polls > 3);
    QVERIFY(!worker.start([](base::JobContext*) { return base::Status::Ok(); }));  // busy: refused
    worker.restart([](base::JobContext*) { return base::Status::Ok(); },
                   [&](const base::Status& st) { order.push_back(st.ok() ? "second ok" : "second failed"); });
    QVERIFY(worker.busy());  // restart() returned while the first job still runs
    released = true;
    QVERIFY(interrupted.load());
    QTRY_COMPARE(order.size(), size_t{2});
    QVERIFY2(order[0].startsWith("first") && order[0].contains("ancel"), qPrintable(order[0]));
    QCOMPARE(order[1], QString("second ok"));
    QVERIFY(waited_for_release.load());  // the first job ended after restart() had returned
    // The slot: three values published before the GUI looked, one notification, the newest kept.
    QObject receiver;
    int ready = 0;
    ui::LatestSlot<int> slot(&receiver, [&] { ++ready; });
    worker.join();
    QVERIFY(worker.start([&](base::JobContext*) {
      for (int v : {1, 2, 3}) slot.publish(v);
      return base::Status::Ok();
    }));
    QTRY_COMPARE(ready, 1);
    QCOMPARE(slot.take().value_or(-1), 3);
    QCOMPARE(slot.dropped(), 2L);
    QVERIFY(!slot.take());
  }

  // A colour capture (a folder of colour shots, a colour camera) shows as its grey.
  void colourCapturesShowAsGrey() {
    ui::MapView v("Camera", "DN", ui::MapView::Style::kGrey);
    v.resize(400, 300);
    cv::Mat bgr(64, 80, CV_8UC3, cv::Scalar(10, 100, 200));
    v.setMap(bgr, 0, 255);
    QCOMPARE(v.map().channels(), 1);
    const auto g = v.valueAt(40, 30);
    QVERIFY(g);
    QVERIFY(std::abs(*g - (0.114 * 10 + 0.587 * 100 + 0.299 * 200)) < 1e-3);
  }

  // The virtual colour camera: the scan's mesh carries the sphere's orange (the camera's
  // mixing makes it yellower; only the order of the channels is checked).
  void colourCameraScanIsColoured() {
    MainWindow w(TestOptions(false, /*full_size=*/true));
    w.show();
    QVERIFY(QTest::qWaitForWindowExposed(&w));
    QVERIFY(w.openDevice("virtual", "sphere-colour"));
    QSignalSpy added(&w, &MainWindow::scanAdded);
    QVERIFY(w.startScan());
    QVERIFY(added.wait(120000));
    const auto& r = w.scanList()->entry(0).result;
    QVERIFY(r && !r->decoded().colour_texture.empty());
    const cv::Vec3f centre = r->decoded().colour_texture.at<cv::Vec3f>(500, 700);  // B, G, R
    QVERIFY2(centre[2] > centre[0] + 20, qPrintable(QString("%1 %2 %3").arg(centre[0]).arg(centre[1]).arg(centre[2])));
    QVERIFY(!r->mesh.vertices.colors.empty());
    w.setUnsavedPrompt([] { return QMessageBox::Discard; });
  }

  // Gray code as a scan method: chosen in the pattern panel, scanned, decoded alone (the MRF),
  // and its decode-quality map (confident bits per pixel) among the map tabs.
  void grayCodeScanShowsConfidentBits() {
    MainWindow w(TestOptions(false, /*full_size=*/true));
    w.show();
    QVERIFY(QTest::qWaitForWindowExposed(&w));
    QVERIFY(w.openDevice("virtual", "plane500"));
    auto* combo = w.scanPanel()->findChild<QComboBox*>("pattern");
    QVERIFY(combo);
    const int at = combo->findData("graycode");
    QVERIFY(at >= 0);
    combo->setCurrentIndex(at);  // as a user picks it
    QCOMPARE(w.scanPanel()->design().cue, patterns::UnwrapCue::kGrayOnly);
    QSignalSpy added(&w, &MainWindow::scanAdded);
    QVERIFY(w.startScan());
    QVERIFY(added.wait(120000));
    const auto& r = w.scanList()->entry(0).result;
    QVERIFY(r);
    QCOMPARE(static_cast<int>(r->captures().size()), 20);  // 10 bits and their inverses
    QVERIFY(r->decoded().vertical.gray.used);
    QCOMPARE(r->decoded().vertical.gray.labeling, decode::GrayLabeling::kM1);
    QVERIFY(r->points > 1000000);
    // The projector column at the centre, against the simulation's truth (refined by the edges).
    auto sc = sim::MakePreset("plane500");
    const sim::GroundTruth truth = sim::VirtualRig(sc->rig, sc->scene, sc->render).Truth();
    const double u = r->decoded().vertical.coordinate.at<float>(512, 640);
    QVERIFY2(std::abs(u - truth.projector.at<cv::Vec2f>(512, 640)[0]) < 0.5, qPrintable(QString::number(u)));
    // The confident-bits tab: every bit confident on the lit board.
    const int tab = [&] {
      for (int i = 0; i < w.tabs()->count(); ++i)
        if (w.tabs()->tabText(i) == "Confident bits") return i;
      return -1;
    }();
    QVERIFY(tab >= 0);
    w.tabs()->setCurrentIndex(tab);
    ui::MapView* v = w.mapView("Confident bits");
    QVERIFY(v);
    QTRY_VERIFY_WITH_TIMEOUT(!v->map().empty(), 30000);
    QVERIFY(v->valueAt(640, 512).has_value());
    // Every bit is confident but where the camera pixel straddles a stripe edge (one bit there).
    QVERIFY(*v->valueAt(640, 512) >= 9.0 && *v->valueAt(640, 512) <= 10.0);
    const double mean = cv::mean(v->map()(cv::Rect(620, 492, 41, 41)))[0];
    QVERIFY2(mean > 9.5, qPrintable(QString::number(mean)));
    // A Gray code alone has no phase: the unwrapped tab shows projector columns, labelled so.
    w.tabs()->setCurrentIndex(2);
    ui::MapView* unwrapped = w.mapView("Unwrapped phase");
    QVERIFY(unwrapped);
    QTRY_VERIFY_WITH_TIMEOUT(!unwrapped->map().empty(), 30000);
    QCOMPARE(unwrapped->unit(), QString("projector px"));
    w.setUnsavedPrompt([] { return QMessageBox::Discard; });
  }

  // The search window for markers and reference lines: dragged on the γ map, shown there and in
  // the scan settings, part of the plan a scan runs; a right-click clears it.
  void searchWindowIsDraggedOnTheGammaMap() {
    MainWindow w(TestOptions());
    w.show();
    QVERIFY(QTest::qWaitForWindowExposed(&w));
    w.tabs()->setCurrentIndex(4);
    ui::MapView* v = w.mapView("Data modulation γ");
    v->setMap(cv::Mat(1024, 1280, CV_32F, cv::Scalar(0.5)), 0, 1);
    const QPoint a = v->rect().center() - QPoint(60, 40), b = v->rect().center() + QPoint(60, 40);
    QTRY_VERIFY(v->pixelAt(a).has_value() && v->pixelAt(b).has_value());  // laid out and drawn
    const auto pa = v->pixelAt(a), pb = v->pixelAt(b);
    QVERIFY(pa && pb);
    QTest::mousePress(v, Qt::LeftButton, Qt::NoModifier, a);
    QTest::mouseMove(v, b);
    QTest::mouseRelease(v, Qt::LeftButton, Qt::NoModifier, b);
    const cv::Rect got = w.currentPlan().options.decode.references.search_window;
    QCOMPARE(got.x, pa->x());
    QCOMPARE(got.y, pa->y());
    QCOMPARE(got.x + got.width, pb->x() + 1);  // both end pixels inside
    QCOMPARE(got.y + got.height, pb->y() + 1);
    QVERIFY(w.scanPanel()->findChild<QLabel*>("searchWindow")->text().contains("×"));
    QCOMPARE(v->searchWindow(), QRect(*pa, *pb).normalized());
    QTest::mouseClick(v, Qt::RightButton, Qt::NoModifier, v->rect().center());
    QVERIFY(w.currentPlan().options.decode.references.search_window.empty());
    QVERIFY(v->searchWindow().isEmpty());
  }

  // Three views of the relief (half-resolution cameras), imported as scans, registered in the
  // registration panel by phase: the poses against the truth, each view in its own colour or by
  // its residual, the merged model exported, undo back to the camera frames; too few scans ticked
  // is refused with a message.
  void registrationPanelRegistersImportedViews() {
    auto mv = sim::MakeMultiViewPreset("views-relief", 3, 0.5);
    QVERIFY(mv.ok());
    MainWindow w(TestOptions());
    w.show();
    QVERIFY(QTest::qWaitForWindowExposed(&w));
    for (size_t i = 0; i < mv->views.size(); ++i) {
      const sim::Scenario& s = mv->views[i];
      std::vector<cv::Mat> frames;
      QVERIFY(sim::VirtualRig(s.rig, s.scene, s.render).RenderSequence(s.sequence, &frames).ok());
      pipeline::ScanOptions opt;
      opt.make_mesh = false;
      pipeline::ScanResult r;
      QVERIFY(pipeline::ProcessCaptures(frames, s.sequence, s.rig, opt, nullptr, &r).ok());
      const std::string path = (dir_ / (mv->view_names[i] + ".ply")).string();
      QVERIFY(mesh::WritePointCloud(path, r.cloud).ok());
      QVERIFY(w.importMesh(QString::fromStdString(path)));
    }
    ui::RegistrationPanel* panel = w.registrationPanel();
    QVERIFY(panel);
    auto* dock = w.findChild<QDockWidget*>("registration_dock");
    QVERIFY(dock);
    dock->raise();  // its tab beside the scan list, as the user opens it
    QTRY_VERIFY(panel->isVisible());
    QCOMPARE(panel->scanChoice()->count(), 3);
    // One scan ticked: refused with a message, nothing runs.
    panel->scanChoice()->item(1)->setCheckState(Qt::Unchecked);
    panel->scanChoice()->item(2)->setCheckState(Qt::Unchecked);
    QVERIFY(!panel->registerScans());
    QVERIFY(TakeMessages(&w).join(" ").contains("at least two"));
    for (int i = 0; i < 3; ++i) panel->scanChoice()->item(i)->setCheckState(Qt::Checked);
    panel->methodBox()->setCurrentIndex(panel->methodBox()->findData("phase"));
    QSignalSpy done(panel, &ui::RegistrationPanel::registered);
    auto* button = panel->findChild<QPushButton*>("registerButton");
    QVERIFY(button);
    QTest::mouseClick(button, Qt::LeftButton);
    QVERIFY(done.wait(60000));
    QCOMPARE(done.first().first().toBool(), true);
    const registration::RegistrationResult* r = panel->result();
    QVERIFY(r);
    for (size_t i = 0; i < 3; ++i) {
      QVERIFY(r->views[i].registered);
      const double dt = (r->views[i].world_from_view.translation - mv->world_from_view[i].translation).norm();
      QVERIFY2(dt < 0.1, qPrintable(QString::number(dt)));
    }
    QCOMPARE(panel->table()->rowCount(), 3);
    QVERIFY(panel->table()->item(1, 3)->text().toDouble() < 0.5);  // RMS (mm)
    // The 3D view shows the three views (each its own actor), then coloured by residual.
    QCOMPARE(w.view3d()->scene().ScanCount(), 3);
    // The 3D view's "Colour by" box says what the views show: their list colours, then residuals.
    QCOMPARE(w.view3dPanel()->colorMode(), static_cast<int>(viz::ColorMode::kSolid));
    auto* residuals = panel->findChild<QCheckBox*>("registrationResiduals");
    QVERIFY(residuals);
    QTest::mouseClick(residuals, Qt::LeftButton, {}, QPoint(8, residuals->height() / 2));  // on its box
    QVERIFY(panel->showingResiduals());
    QCOMPARE(w.view3dPanel()->colorMode(), static_cast<int>(viz::ColorMode::kQuality));
    const std::string merged = (dir_ / "merged.ply").string();
    QVERIFY(panel->exportMerged(QString::fromStdString(merged)));
    auto m = mesh::ReadMesh(merged);
    QVERIFY(m.ok());
    QVERIFY(m->vertices.size() > 20000);
    // Exporting where nothing can be written: a message, not a crash.
    QVERIFY(!panel->exportMerged(QString::fromStdString((dir_ / "no_such_folder" / "m.ply").string())));
    QVERIFY(!TakeMessages(&w).isEmpty());
    panel->undo();
    QCOMPARE(w.view3d()->scene().ScanCount(), 3);
  }

  void scanAddsAnEntryWithTheExpectedPointCount() {
    MainWindow w(TestOptions());
    w.show();
    QVERIFY(QTest::qWaitForWindowExposed(&w));
    QSignalSpy added(&w, &MainWindow::scanAdded);
    QVERIFY(w.startScan());
    QVERIFY(!w.startScan());  // one at a time
    QVERIFY(added.wait(120000));
    QCOMPARE(w.scanList()->entryCount(), 1);
    const double points = static_cast<double>(w.scanList()->entry(0).result->points);
    const double expected = static_cast<double>(ExpectedPoints());
    QVERIFY2(std::abs(points - expected) <= 0.01 * expected,
             qPrintable(QString("%1 points, expected %2 ± 1%").arg(points).arg(expected)));
    QVERIFY(w.statusText().contains("last scan"));
    QCOMPARE(w.tabs()->currentIndex(), w.tabs()->count() - 1);  // the result is shown in 3D
    QTRY_VERIFY(w.view3d()->lastFrameMs() > 0);
    qInfo("3D view frame with %zu faces: %.0f ms", w.scanList()->entry(0).result->mesh.faces.size(),
          w.view3d()->lastFrameMs());
    double worst_next = 0;
    for (int i = 0; i < 3; ++i) {
      w.view3d()->grabView();
      worst_next = std::max(worst_next, w.view3d()->lastFrameMs());
    }
    // A figure to read, not a pass/fail criterion: frame times depend on the machine's load.
    qInfo("following 3D frames: up to %.0f ms", worst_next);

    // Export PLY (binary and ASCII) and OBJ, and read them back with the core readers.
    const auto& mesh = w.scanList()->entry(0).result->mesh;
    for (const auto& [name, binary] : {std::pair{"scan.ply", true}, {"scan_ascii.ply", false}, {"scan.obj", true}}) {
      const QString path = QString::fromStdString((dir_ / name).string());
      QVERIFY(w.exportScan(0, path, binary, true, true));
      auto back = mesh::ReadMesh(path.toStdString());
      QVERIFY2(back.ok(), back.status().ToString().c_str());
      QCOMPARE(back->faces.size(), mesh.faces.size());
      QCOMPARE(back->vertices.size(), mesh.vertices.size());
      QVERIFY(!back->vertices.colors.empty());
    }
    const QString bare = QString::fromStdString((dir_ / "bare.ply").string());
    QVERIFY(w.exportScan(0, bare, true, false, false));
    QVERIFY(mesh::ReadMesh(bare.toStdString())->vertices.normals.empty());
    // A failing export shows a message and writes nothing.
    QVERIFY(!w.exportScan(0, "/nonexistent/dir/x.ply", true, true, true));
    QVERIFY(TakeMessages(&w).join(" ").contains("x.ply"));

    // Project round trip.
    const QString proj = QString::fromStdString((dir_ / "project").string());
    QVERIFY(w.hasUnsavedChanges());
    QVERIFY(w.saveProject(proj));
    QVERIFY(!w.hasUnsavedChanges());
    MainWindow w2(TestOptions());
    QVERIFY(w2.openProject(proj));
    QCOMPARE(w2.scanList()->entryCount(), 1);
    QCOMPARE(w2.scanList()->entry(0).result->mesh.faces.size(), mesh.faces.size());

    // Scan list: rename, recolour, hide, delete.
    w.scanList()->rename(0, "front board");
    QCOMPARE(w.scanList()->entry(0).name, QString("front board"));
    QVERIFY(w.hasUnsavedChanges());
    w.scanList()->setColor(0, Qt::red);
    w.scanList()->item(0)->setCheckState(Qt::Unchecked);
    QVERIFY(!w.scanList()->entry(0).visible);
    w.scanList()->removeRow(0);
    QCOMPARE(w.scanList()->entryCount(), 0);
    w.setUnsavedPrompt([] { return QMessageBox::Discard; });
  }

  void mapTabsShowTheSimulatedValues() {
    MainWindow w(TestOptions(true, /*full_size=*/true));
    w.show();
    QVERIFY(QTest::qWaitForWindowExposed(&w));
    auto sc = sim::MakePreset("plane500");
    const sim::GroundTruth truth = sim::VirtualRig(sc->rig, sc->scene, sc->render).Truth();
    const int x = 640, y = 512;
    const double u = truth.projector.at<cv::Vec2f>(y, x)[0];
    const double phi = 2 * M_PI * u / 64.0;  // 16 periods over 1024 px
    for (int tab = 0; tab < 6; ++tab) {
      w.tabs()->setCurrentIndex(tab);
      ui::MapView* v = w.mapView(w.tabs()->tabText(tab));
      QVERIFY(v);
      QTRY_VERIFY_WITH_TIMEOUT(!v->map().empty(), 30000);
      v->probe(x, y);
      QVERIFY(v->probeText().contains("(640, 512)"));
      QVERIFY2(v->valueAt(x, y).has_value(), qPrintable(w.tabs()->tabText(tab)));
      const double value = *v->valueAt(x, y);
      // σ = 1 DN: phase noise ≈ 0.008 rad; allow 6σ.
      if (tab == 1) QVERIFY2(std::abs(std::remainder(value - phi, 2 * M_PI)) < 0.05, qPrintable(QString::number(value)));
      if (tab == 2) QVERIFY2(std::abs(value - phi) < 0.05, qPrintable(QString("%1 vs %2").arg(value).arg(phi)));
      if (tab == 4 || tab == 5) QVERIFY(value > 0.5 && value <= 1.0);
      QCOMPARE(v->profile()->values().size(), static_cast<size_t>(1280));
    }
    // The profile follows the column when asked to, through the tab's combo box.
    {
      w.tabs()->setCurrentIndex(2);
      auto* combo = w.tabs()->currentWidget()->findChild<QComboBox*>("profileDirection");
      QVERIFY(combo);
      ui::MapView* v = w.mapView("Unwrapped phase");
      v->probe(x, y);
      combo->setCurrentIndex(1);
      QCOMPARE(v->profile()->values().size(), static_cast<size_t>(1024));
      combo->setCurrentIndex(0);
      QCOMPARE(v->profile()->values().size(), static_cast<size_t>(1280));
    }
    // Hovering probes too.
    w.tabs()->setCurrentIndex(2);
    ui::MapView* v = w.mapView("Unwrapped phase");
    QTest::mouseMove(v, v->rect().center());
    QVERIFY(v->pixelAt(v->rect().center()).has_value());
    QVERIFY(v->probeText().contains("rad"));
    QTRY_VERIFY_WITH_TIMEOUT(w.previewFps() > 0, 10000);
    QVERIFY(w.statusText().contains("fps"));
    w.setLivePreview(false);
  }

  // The live preview decodes with the calibration a scan would use: a marker pattern, whose
  // markers are searched along the rig's epipolar curves, previews as absolute phase, as it scans.
  void livePreviewOfAMarkerPatternIsAbsoluteAsItsScan() {
    MainWindow w(TestOptions(true));
    w.show();
    QVERIFY(QTest::qWaitForWindowExposed(&w));
    QVERIFY(w.openDevice("virtual", "step-markers"));
    auto* own = w.scanPanel()->findChild<QCheckBox*>("ownPattern");
    QVERIFY(own && own->isEnabled());
    own->setChecked(true);  // the preset's own sequence: one set with 20 embedded markers
    w.tabs()->setCurrentIndex(2);
    w.setLivePreview(true);
    QTRY_VERIFY_WITH_TIMEOUT(w.shownPreview() && !w.shownPreview()->unwrapped.empty(), 60000);
    const auto f = w.shownPreview();
    w.setLivePreview(false);
    QVERIFY2(!f->relative, "the preview's phase is relative: it did not get the calibration");
    QVERIFY(f->valid_fraction > 0.5);
  }

  // Preview and scan only: the user stays on a map tab. The one-off first render of a new scan in
  // the 3D view (VBO upload on software OpenGL, ~0.2 s) is a separate, user-visible step whose
  // duration scanAddsAnEntryWithTheExpectedPointCount reports.
  void guiThreadNeverStallsDuringPreviewAndScan() {
    ui::StudioOptions o = TestOptions(true);
    o.show_result_in_3d = false;
    MainWindow w(o);
    w.show();
    QVERIFY(QTest::qWaitForWindowExposed(&w));
    w.tabs()->setCurrentIndex(1);
    QTRY_VERIFY_WITH_TIMEOUT(!w.mapView("Wrapped phase")->map().empty(), 30000);
    qint64 worst = 0;
    long ticks = 0, ticks_in_scan = 0;
    bool scanning = false;
    QElapsedTimer clock;
    clock.start();
    qint64 last = clock.elapsed();
    QTimer tick;
    connect(&tick, &QTimer::timeout, [&] {
      const qint64 now = clock.elapsed();
      worst = std::max(worst, now - last);
      if (now - last > 40) qInfo("gap %lld ms ending at t = %lld ms", now - last, now);
      last = now;
      ++ticks;
      ticks_in_scan += scanning;
    });
    tick.start(5);
    // The live preview goes on (five more frames reach the window) with the GUI thread ticking.
    QSignalSpy previewed(w.livePreview(), &ui::LivePreview::frameReady);
    QTRY_VERIFY_WITH_TIMEOUT(previewed.count() >= 5, 60000);
    QVERIFY(ticks > 0);
    QSignalSpy ended(&w, &MainWindow::scanEnded);
    qInfo("scan starts at t = %lld ms", clock.elapsed());
    scanning = true;
    QVERIFY(w.startScan());
    QVERIFY(ended.wait(120000));
    scanning = false;
    qInfo("scan ended at t = %lld ms", clock.elapsed());
    // The event loop ran while the scan worked (the scan is off the GUI thread), and the preview
    // comes back after it.
    QVERIFY2(ticks_in_scan > 0, "the GUI thread processed no event during the scan");
    w.tabs()->setCurrentIndex(1);
    previewed.clear();
    QTRY_VERIFY_WITH_TIMEOUT(previewed.count() >= 2, 60000);
    tick.stop();
    // The gaps themselves are reported, not asserted: wall-clock times depend on the machine's
    // load (fringe bench times the live-preview frame).
    qInfo("longest GUI-thread gap: %lld ms (preview %.1f fps)", worst, w.previewFps());
    w.setUnsavedPrompt([] { return QMessageBox::Discard; });
  }

  void cancelMidwayAddsNothing() {
    MainWindow w(TestOptions(false, /*full_size=*/true));
    w.show();
    QSignalSpy ended(&w, &MainWindow::scanEnded);
    QSignalSpy added(&w, &MainWindow::scanAdded);
    QSignalSpy cancelled(&w, &MainWindow::scanCancelled);
    QSignalSpy progress(w.scanController(), &ui::ScanController::progress);
    QVERIFY(w.startScan());
    QVERIFY(progress.wait(60000));  // capturing: the scan is under way
    w.cancelScan();
    QVERIFY(ended.wait(60000));
    QCOMPARE(cancelled.count(), 1);  // it ended because it was cancelled, not because it failed
    QVERIFY(TakeMessages(&w).isEmpty());
    QCOMPARE(added.count(), 0);
    QCOMPARE(w.scanList()->entryCount(), 0);
    QVERIFY(!w.scanController()->busy());
  }

  void closingDuringAScanCancelsCleanly() {
    auto* w = new MainWindow(TestOptions(false, /*full_size=*/true));
    w->show();
    QSignalSpy progress(w->scanController(), &ui::ScanController::progress);
    QVERIFY(w->startScan());
    QVERIFY(progress.wait(60000));  // under way
    QElapsedTimer t;
    t.start();
    QVERIFY(w->close());
    qInfo("close during a scan took %lld ms", t.elapsed());
    // Results already queued are delivered now: none may add a scan after close.
    QCoreApplication::sendPostedEvents();
    QCoreApplication::processEvents();
    QCOMPARE(w->scanList()->entryCount(), 0);
    QVERIFY(w->findChildren<QMessageBox*>().isEmpty());  // cancelling is not an error
    delete w;
  }

  void unsavedScansPromptOnQuit() {
    MainWindow w(TestOptions());
    w.show();
    QSignalSpy added(&w, &MainWindow::scanAdded);
    QVERIFY(w.startScan());
    QVERIFY(added.wait(120000));
    int asked = 0;
    w.setUnsavedPrompt([&] { ++asked; return QMessageBox::Cancel; });
    QVERIFY(!w.close());  // cancelled: stays open
    QCOMPARE(asked, 1);
    w.setUnsavedPrompt([&] { ++asked; return QMessageBox::Discard; });
    QVERIFY(w.close());
    QCOMPARE(asked, 2);
  }

  // The Calibrate menu opens the wizard of each kind on the studio's device.
  void calibrateMenuOpensTheWizards() {
    MainWindow w(TestOptions());
    w.show();
    QVERIFY(QTest::qWaitForWindowExposed(&w));
    QMenu* menu = nullptr;
    for (auto* m : w.menuBar()->findChildren<QMenu*>())
      if (m->title() == "&Calibrate") menu = m;
    QVERIFY(menu);
    QVERIFY(menu->actions().size() >= 2);  // the two wizards first, then loading/saving calibrations
    for (int i = 0; i < 2; ++i) {
      menu->actions()[i]->trigger();
      auto* wizard = w.findChild<ui::CalibrationWizard*>();
      QVERIFY(wizard);
      QVERIFY(wizard->isVisible());
      QCOMPARE(wizard->kind(), i == 0 ? ui::CalibrationWizard::Kind::kCamera : ui::CalibrationWizard::Kind::kRig);
      wizard->close();
      QTRY_VERIFY(w.findChild<ui::CalibrationWizard*>() == nullptr);  // deleted on close
    }
    w.setUnsavedPrompt([] { return QMessageBox::Discard; });
  }

  // Two cameras: a device with two (the virtual stereo preset, a stereo capture folder) enables the
  // scan panel's "Two cameras" box; ticked, a scan captures both cameras and matches them by phase
  // with their own calibration (the status bar names it), and the project keeps both cameras'
  // frames. Without a two-camera calibration the scan says how to load one.
  void stereoScanModeMatchesTwoCamerasAndKeepsBothInTheProject() {
    const sim::StereoScenario st = testing_support::SmallStereoScenario("stereo-plane");
    const fs::path folder = dir_ / "stereo_folder";
    QVERIFY(sim::WriteStereoScenario(st, folder.string()).ok());
    MainWindow w(TestOptions());
    w.show();
    QVERIFY(QTest::qWaitForWindowExposed(&w));
    auto* box = w.scanPanel()->findChild<QCheckBox*>("stereo");
    auto* own = w.scanPanel()->findChild<QCheckBox*>("ownPattern");
    auto* method = w.scanPanel()->findChild<QComboBox*>("triangulation");
    QVERIFY(box && own && method);
    QVERIFY(w.openDevice("virtual", "plane500"));
    QVERIFY(!box->isEnabled());
    QVERIFY(own->isEnabled());  // every preset has its own pattern
    QVERIFY(w.openDevice("virtual", "stereo-plane"));
    QVERIFY(box->isEnabled());
    QVERIFY(w.openDevice("folder", QString::fromStdString(folder.string())));
    QVERIFY(box->isEnabled());
    QVERIFY(!own->isEnabled());  // a recording replays its own sequence
    w.findChild<QDockWidget*>("scan_dock")->raise();
    QTest::mouseClick(box, Qt::LeftButton, {}, QPoint(8, box->height() / 2));
    QVERIFY(box->isChecked());
    QVERIFY(!method->isEnabled());  // matched by phase: no triangulation method
    // The uncompensated gamma (2.2) needs more unwrapping tolerance; the epipolar band catches a
    // wrong fringe order.
    auto* residual = w.scanPanel()->findChild<QDoubleSpinBox*>("maxUnwrapResidual");
    QVERIFY(residual);
    residual->setValue(2.0);
    QTRY_VERIFY(w.statusText().contains("stereo.yaml"));
    QSignalSpy added(&w, &MainWindow::scanAdded);
    QVERIFY(w.startScan());
    QVERIFY(added.wait(120000));
    const auto r = w.scanList()->entry(0).result;
    QVERIFY(r && r->setup.sensor.kind == geometry::SensorKind::kCameraRig);
    QCOMPARE(static_cast<int>(r->cameras.at(1).captures.size()), 18);
    const sim::GroundTruth truth = sim::VirtualRig(st.left.rig, st.left.scene, st.left.render).Truth();
    auto ev = pipeline::EvaluateAgainstTruth(r->cloud, truth, st.left.rig.camera, {});
    QVERIFY(ev.ok());
    // One camera gives 4.5 mm on these frames (pipeline_test); two cameras 0.27 mm on 98 % of the image.
    QVERIFY2(ev->rms_mm < 0.5 && ev->valid_fraction > 0.9,
             qPrintable(QString("%1 mm on %2").arg(ev->rms_mm).arg(ev->valid_fraction)));
    // Saved and reopened: both cameras' frames, decoded again.
    const QString project = QString::fromStdString((dir_ / "stereo_project").string());
    QVERIFY(w.saveProject(project));
    MainWindow w2(TestOptions());
    QVERIFY(w2.openProject(project));
    const auto back = w2.scanList()->entry(0).result;
    QVERIFY(back && back->setup.sensor.kind == geometry::SensorKind::kCameraRig);
    QCOMPARE(static_cast<int>(back->cameras.at(1).captures.size()), 18);
    QVERIFY(back->cameras.at(1).decoded.vertical.present);
    // No two-camera calibration: the scan says where to load one; loading one scans again.
    fs::rename(folder / "stereo.yaml", dir_ / "stereo_moved.yaml");
    QVERIFY(w.openDevice("folder", QString::fromStdString(folder.string())));
    QSignalSpy ended(&w, &MainWindow::scanEnded);
    if (w.startScan()) QVERIFY(ended.wait(60000));
    QVERIFY2(TakeMessages(&w).join(" ").contains("Calibrate > Load calibration"), qPrintable(w.lastError()));
    QCOMPARE(w.scanList()->entryCount(), 1);
    QVERIFY(w.loadStereoCalibration(QString::fromStdString((dir_ / "stereo_moved.yaml").string())));
    QVERIFY(w.statusText().contains("stereo_moved.yaml"));
    QVERIFY(w.startScan());
    QVERIFY(added.wait(120000));
    QCOMPARE(w.scanList()->entryCount(), 2);
    w.setUnsavedPrompt([] { return QMessageBox::Discard; });
    w2.setUnsavedPrompt([] { return QMessageBox::Discard; });
  }

  void failingDeviceShowsAMessageAndStaysUsable() {
    MainWindow w(TestOptions());
    w.show();
    QVERIFY(!w.openDevice("folder", "/nonexistent/captures"));
    const QStringList messages = TakeMessages(&w);
    QVERIFY2(messages.join(" ").contains("/nonexistent/captures"), qPrintable(messages.join(" | ")));
    QVERIFY(w.statusText().contains("virtual scanner"));  // still on the previous device
    // A capture folder whose frame disappears: the scan fails with the file named.
    auto sc = sim::MakePreset("plane500");
    const std::string folder = (dir_ / "caps").string();
    QVERIFY(sim::WriteScenario(*sc, folder).ok());
    QVERIFY(w.openDevice("folder", QString::fromStdString(folder)));
    fs::remove(fs::path(folder) / "frame_003.png");
    QSignalSpy ended(&w, &MainWindow::scanEnded);
    QVERIFY(w.startScan());
    QVERIFY(ended.wait(60000));
    QCOMPARE(w.scanList()->entryCount(), 0);
    QVERIFY2(TakeMessages(&w).join(" ").contains("frame_003.png"), qPrintable(w.lastError()));
    QVERIFY(w.openDevice("virtual", "sphere"));  // and the studio carries on
  }

  // Two scans with different panel settings, the panel changed, saved, reopened into a session with
  // other scans: exactly the project's scans, each with its own captures and sequence.
  void projectsKeepEachScansCapturesAndReopenExactly() {
    MainWindow w(TestOptions());
    w.show();
    QVERIFY(QTest::qWaitForWindowExposed(&w));
    QSignalSpy added(&w, &MainWindow::scanAdded);
    QVERIFY(w.startScan());  // plane500, 3 steps, 16 periods
    QVERIFY(added.wait(120000));
    QVERIFY(w.openDevice("virtual", "sphere"));
    patterns::PatternDesign d;
    d.steps = 4;
    d.periods = 8;
    w.scanPanel()->setDesign(d);
    QVERIFY(w.startScan());
    QVERIFY(added.wait(120000));
    QCOMPARE(w.scanList()->entryCount(), 2);
    w.scanPanel()->setDesign(patterns::PatternDesign{});  // back to 3/16: must not matter
    const QString proj = QString::fromStdString((dir_ / "two").string());
    QVERIFY2(w.saveProject(proj), qPrintable(w.lastError()));
    QVERIFY(!w.hasUnsavedChanges());
    QVERIFY(w.windowTitle().startsWith("two"));
    auto project = pipeline::LoadProject(proj.toStdString());
    QVERIFY(project.ok());
    QCOMPARE(project->scans.size(), size_t{2});
    const int steps[2] = {3, 4};
    for (int i = 0; i < 2; ++i) {
      auto r = pipeline::LoadProjectScan(proj.toStdString(), project->scans[i]);
      QVERIFY2(r.ok(), r.status().ToString().c_str());
      QCOMPARE(r->setup.sequence.groups[0].steps, steps[i]);
      QCOMPARE(static_cast<int>(r->captures().size()), w.scanList()->entry(i).result->setup.sequence.FrameCount());
      pipeline::ScanResult replay;
      QVERIFY(pipeline::ProcessCaptures(r->captures(), r->setup.sequence, *r->setup.sensor.CameraProjector(), {}, nullptr, &replay).ok());
      const double expected = static_cast<double>(w.scanList()->entry(i).result->points);
      QVERIFY2(std::abs(replay.points - expected) <= 0.005 * expected, qPrintable(QString::number(replay.points)));
    }
    // Another session with a scan of its own: opening asks, then holds exactly the project's scans.
    MainWindow w2(TestOptions());
    w2.show();
    QSignalSpy added2(&w2, &MainWindow::scanAdded);
    QVERIFY(w2.startScan());
    QVERIFY(added2.wait(120000));
    int asked = 0;
    w2.setUnsavedPrompt([&] { ++asked; return QMessageBox::Discard; });
    QVERIFY2(w2.openProject(proj), qPrintable(w2.lastError()));
    QCOMPARE(asked, 1);
    QCOMPARE(w2.scanList()->entryCount(), 2);
    QCOMPARE(w2.scanList()->entry(1).name, w.scanList()->entry(1).name);
    QCOMPARE(w2.scanList()->entry(1).result->mesh.faces.size(), w.scanList()->entry(1).result->mesh.faces.size());
    QCOMPARE(w2.source(), QString("sphere"));  // the session's device comes back
    QCOMPARE(QString::fromStdString(w2.scanPanel()->design().ToString()), QString("cue:steps=4:periods=8:dirs=v"));
    // The map tabs show the selected scan's maps.
    w2.scanList()->setCurrentRow(1);
    w2.tabs()->setCurrentIndex(2);
    ui::MapView* v = w2.mapView("Unwrapped phase");
    QTRY_VERIFY(!v->map().empty());
    // Saved again (as opened) into the same folder, the captures stay as they were.
    const auto stamp = fs::last_write_time(fs::path(proj.toStdString()) / project->scans[0].file);
    QVERIFY(w2.saveProject(proj));
    QCOMPARE(fs::last_write_time(fs::path(proj.toStdString()) / project->scans[0].file), stamp);
    // An imported mesh marks the session unsaved and is kept in the project, as a mesh alone.
    const QString exported = QString::fromStdString((dir_ / "exported_sphere.ply").string());
    QVERIFY(w2.exportScan(1, exported, true, true, true, false));
    QVERIFY(w2.importMesh(exported));
    QVERIFY(w2.hasUnsavedChanges());
    QVERIFY(w2.saveProject(proj));
    auto with_mesh = pipeline::LoadProject(proj.toStdString());
    QVERIFY(with_mesh.ok());
    QCOMPARE(with_mesh->scans.size(), size_t{3});
    QVERIFY(with_mesh->scans[2].imported);
    // A scan folder gone: the rest opens, the message names it, and it stays in the project.
    fs::rename(fs::path(proj.toStdString()) / "scans" / with_mesh->scans[0].folder, dir_ / "moved_scan_folder");
    MainWindow w3(TestOptions());
    w3.show();
    QVERIFY(w3.openProject(proj));  // opens: the message is a warning, not a refusal
    QCOMPARE(w3.scanList()->entryCount(), 2);
    QVERIFY(w3.scanList()->entry(1).imported);
    const QString said = TakeMessages(&w3).join(" ");
    QVERIFY2(said.contains("Opened 2 of 3 scans") && said.contains(QString::fromStdString(with_mesh->scans[0].name)),
             qPrintable(said));
    // The next scan's name follows the project's (no second "scan 2").
    QSignalSpy added3(&w3, &MainWindow::scanAdded);
    QVERIFY(w3.startScan());
    QVERIFY(added3.wait(120000));
    QCOMPARE(w3.scanList()->entry(2).name, QString("scan 3"));
    QVERIFY(w3.saveProject(proj));
    auto kept = pipeline::LoadProject(proj.toStdString());
    QVERIFY(kept.ok());
    QCOMPARE(kept->scans.size(), size_t{4});  // the unopened one kept, as stored
    fs::rename(dir_ / "moved_scan_folder", fs::path(proj.toStdString()) / "scans" / with_mesh->scans[0].folder);
    w.setUnsavedPrompt([] { return QMessageBox::Discard; });
    w2.setUnsavedPrompt([] { return QMessageBox::Discard; });
    w3.setUnsavedPrompt([] { return QMessageBox::Discard; });
  }

  // A studio scan with a non-default pattern is the CLI's `fringe scan --pattern` with the design
  // the panel shows, point for point.
  void studioPatternIsReproducedByTheCli() {
    MainWindow w(TestOptions());
    w.show();
    patterns::PatternDesign d;
    d.cue = patterns::UnwrapCue::kGrayCode;
    d.steps = 4;
    d.periods = 32;
    w.scanPanel()->setDesign(d);
    const QString shown = w.scanPanel()->findChild<QLineEdit*>("designText")->text();
    QCOMPARE(shown, QString("gray:steps=4:periods=32:dirs=v"));
    QSignalSpy added(&w, &MainWindow::scanAdded);
    QVERIFY(w.startScan());
    QVERIFY(added.wait(120000));
    const auto& studio = *w.scanList()->entry(0).result;
    const fs::path out = dir_ / "cli_gray.ply";
    const auto cli = fringe::testing_support::RunFringe({"scan", "--preset", "plane500", "--pattern", shown.toStdString(), "--noise", "1",
                                "--projector-gamma", "1", "--no-mesh", "--no-filter", "--camera-size", "320x256",
                                "--out", out.string(), "--json"});
    QVERIFY2(cli.code == 0, cli.err.c_str());
    auto cloud = mesh::ReadMesh(out.string());
    QVERIFY(cloud.ok());
    // The studio's cloud before filtering: the valid points of its organized cloud plus the
    // outliers its filter removed.
    QCOMPARE(cloud->vertices.size(), studio.points + studio.outliers_removed);
    QCOMPARE(cli.Json()["frames"].get<int>(), static_cast<int>(studio.setup.sequence.FrameCount()));
    size_t k = 0, same = 0;
    for (const auto& p : studio.cloud.points) {
      if (!geometry::PointCloud::IsValid(p)) continue;
      while (k < cloud->vertices.points.size() && (cloud->vertices.points[k] - p).norm() > 1e-4f) ++k;
      if (k < cloud->vertices.points.size()) ++same;
    }
    QCOMPARE(same, studio.points);
    w.setUnsavedPrompt([] { return QMessageBox::Discard; });
  }

  // Real captures (SLStudio) through the folder device, with a calibration chosen separately.
  void folderDeviceWithAChosenCalibrationScansRealCaptures() {
    const char* env = std::getenv("FRINGE_DATA_DIR");
    const fs::path data = fs::path(env ? env : FRINGE_SHARED_DATA_DIR) / "procam_slstudio";
    if (!fs::exists(data / "calseq1" / "frameSeq_00.png")) QSKIP("real data not found (set FRINGE_DATA_DIR)");
    std::vector<std::string> folders;
    for (int s : {1, 4, 5}) folders.push_back(WriteSlStudioSequence(data / ("calseq" + std::to_string(s)), dir_ / ("real" + std::to_string(s))));
    pipeline::RigSessionOptions o;
    calib::ParseDistortionModel("k1", &o.camera.model);
    auto rig = pipeline::CalibrateRigFromFolders(folders, *calib::BoardSpec::Parse("chessboard:13x9:10mm"), o);
    QVERIFY2(rig.ok(), rig.status().ToString().c_str());
    const std::string calib = (dir_ / "slstudio_rig.yaml").string();
    QVERIFY(pipeline::WriteRigCalibrationReport(calib, *rig, *calib::BoardSpec::Parse("chessboard:13x9:10mm")).ok());
    MainWindow w(TestOptions());
    w.show();
    QVERIFY(w.openDevice("folder", QString::fromStdString(folders[0])));
    QVERIFY(w.calibrationText().contains("none"));
    QVERIFY(!w.virtualPanel()->parentWidget()->isEnabled());          // no scene to move
    QVERIFY(!w.scanPanel()->findChild<QSpinBox*>("steps")->isEnabled());  // the recording's sequence
    QSignalSpy ended(&w, &MainWindow::scanEnded);
    QVERIFY(w.startScan());
    QVERIFY(ended.wait(60000));
    QVERIFY2(TakeMessages(&w).join(" ").contains("no calibration"), qPrintable(w.lastError()));
    QVERIFY(w.loadCalibration(QString::fromStdString(calib)));
    QVERIFY(w.statusText().contains("slstudio_rig.yaml"));
    QVERIFY(w.statusText().contains("RMS"));
    QSignalSpy added(&w, &MainWindow::scanAdded);
    QVERIFY(w.startScan());
    QVERIFY(added.wait(120000));
    const auto& r = *w.scanList()->entry(0).result;
    QCOMPARE(QString::fromStdString(r.setup.calibration), QString::fromStdString(calib));
    // The lit scene fills much of the 1688x1352 image, in front of the camera at a desk distance;
    // `fringe scan` with the same folder and calibration gives the same scan.
    qInfo("real captures: %zu points", r.points);
    QVERIFY(r.points > 200000);
    std::vector<float> z;
    for (const auto& p : r.cloud.points)
      if (geometry::PointCloud::IsValid(p)) z.push_back(p.z());
    std::nth_element(z.begin(), z.begin() + z.size() / 2, z.end());
    qInfo("median depth %.1f mm", z[z.size() / 2]);
    QVERIFY(z[z.size() / 2] > 200 && z[z.size() / 2] < 2000);
    const auto cli = fringe::testing_support::RunFringe({"scan", "--device", "folder", "--source", folders[0], "--calib", calib,
                                                         "--out", (dir_ / "real.ply").string(), "--json"});
    QVERIFY2(cli.code == 0, cli.err.c_str());
    QCOMPARE(cli.Json()["points"].get<size_t>(), r.points);
    w.setUnsavedPrompt([] { return QMessageBox::Discard; });
  }

  // The rig wizard's result, accepted at Finish, is what the next scan uses.
  void wizardResultAppliedAtFinishIsUsedByTheNextScan() {
    pipeline::VirtualCalibrationSet set;
    set.views = 4;
    set.rig.camera = set.rig.camera.ScaledTo(640, 512);  // the standard lens at half the size
    const fs::path cal = dir_ / "wizard_cal";
    QVERIFY(pipeline::WriteVirtualCalibrationSet(cal.string(), set).ok());
    ui::StudioOptions options = TestOptions();
    options.virtual_camera_width = 640;  // the calibrated camera's size
    options.virtual_camera_height = 512;
    MainWindow w(options);
    w.show();
    w.setUseCalibrationPrompt([] { return true; });
    ui::CalibrationWizard* wizard = w.openCalibrationWizard(true);
    QStringList folders;
    for (int i = 0; i < 4; ++i) folders << QString::fromStdString((cal / cv::format("view_%02d", i)).string());
    wizard->next();
    wizard->useFolders(folders);
    QSignalSpy changed(wizard, &ui::CalibrationWizard::viewsChanged);
    wizard->next();
    QVERIFY(changed.wait(120000));
    wizard->next();
    QSignalSpy solved(wizard, &ui::CalibrationWizard::solved);
    wizard->solve();
    QVERIFY(solved.wait(60000));
    const Eigen::Vector3d t = wizard->rigResult()->rig.projector_from_camera.translation;
    wizard->next();
    wizard->accept();  // Finish
    QVERIFY(w.activeCalibration().has_value());
    QVERIFY(w.statusText().contains("calibration wizard"));
    QSignalSpy added(&w, &MainWindow::scanAdded);
    QVERIFY(w.startScan());
    QVERIFY(added.wait(120000));
    const auto& r = *w.scanList()->entry(0).result;
    QCOMPARE(QString::fromStdString(r.setup.calibration), QString("calibration wizard"));
    QVERIFY((r.setup.sensor.projector_from_reference.translation - t).norm() < 1e-9);
    w.setUnsavedPrompt([] { return QMessageBox::Discard; });
  }

  // Every option of the core's schema reaches the studio: the Options panel (generated from the
  // schema) or the scan panel shows it, and what the user types there reaches the next scan's plan.
  void everySchemaOptionReachesTheStudio() {
    MainWindow w(TestOptions());
    w.show();
    QVERIFY(QTest::qWaitForWindowExposed(&w));
    ui::OptionsPanel* panel = w.optionsPanel();
    QVERIFY(panel);
    const auto shown = panel->optionNames();
    const auto owned = ui::ScanPanel::OwnedOptions();
    for (const auto& o : pipeline::ScanOptionSchema()) {
      const bool here = std::find(shown.begin(), shown.end(), o.name) != shown.end();
      const bool there = std::find(owned.begin(), owned.end(), o.name) != owned.end() || o.name == "sync.latency_ms";
      QVERIFY2(here != there, qPrintable(QString::fromStdString(o.name + (here ? " is shown twice" : " is not shown"))));
      if (here) QVERIFY(panel->editor(o.name) && panel->editor(o.name)->objectName() == QString::fromStdString(o.name));
    }
    // Typed as a user types (the Options tab raised): an int, a double with decimals, a choice and a bool.
    auto* dock = w.findChild<QDockWidget*>("options_dock");
    QVERIFY(dock);
    dock->raise();
    QTRY_VERIFY(panel->isVisible());
    auto* erosion = qobject_cast<QSpinBox*>(panel->editor("decode.edge_erosion_px"));
    auto* xi = qobject_cast<QDoubleSpinBox*>(panel->editor("decode.gray.xi"));
    auto* labeling = qobject_cast<QComboBox*>(panel->editor("decode.gray.labeling"));
    auto* filter = qobject_cast<QCheckBox*>(panel->editor("filter.enabled"));
    QVERIFY(erosion && xi && labeling && filter);
    erosion->setFocus();
    erosion->selectAll();
    QTest::keyClicks(erosion, "3");
    QTest::keyClick(erosion, Qt::Key_Enter);
    xi->setFocus();
    xi->selectAll();
    QTest::keyClicks(xi, "0.625");
    QTest::keyClick(xi, Qt::Key_Enter);
    labeling->setCurrentText("m2");
    QTest::mouseClick(filter, Qt::LeftButton, {}, QPoint(4, filter->height() / 2));
    const pipeline::ScanPlan plan = w.currentPlan();
    QCOMPARE(plan.options.decode.edge_erosion_px, 3);
    QCOMPARE(plan.options.decode.gray.xi, 0.625);
    QCOMPARE(plan.options.decode.gray.labeling, decode::GrayLabeling::kM2);
    QCOMPARE(plan.options.filter_outliers, false);
    // The scan panel's own fields still win for the options it shows.
    QCOMPARE(plan.options.decode.min_modulation, w.scanPanel()->scanOptions().decode.min_modulation);
    // A reopened scan's options are shown again.
    pipeline::ScanSettings s;
    QVERIFY(pipeline::SetOption("decode.edge_erosion_px", "5", &s).ok());
    panel->setSettings(s);
    QCOMPARE(erosion->value(), 5);
    QCOMPARE(w.currentPlan().options.decode.edge_erosion_px, 5);
    w.setUnsavedPrompt([] { return QMessageBox::Discard; });
  }

  // The gamma LUT and the colour calibration are applied from the studio too (they were CLI-only):
  // loaded from the Calibrate menu, shown in the status bar, projected and decoded with, and kept
  // with the scan; a bad file is refused naming it.
  void gammaLutAndColourCalibrationReachTheScan() {
    const std::string gamma = (dir_ / "gamma.yaml").string(), colour = (dir_ / "colour.yaml").string();
    std::ofstream(gamma) << "%YAML:1.0\n---\nlut: [ 0., 0.2, 0.45, 0.7, 1. ]\n";
    pipeline::ColourCalibration c;
    c.compensation.mixing = cv::Matx33d(1, 0.1, 0, 0.05, 1, 0.1, 0, 0.1, 1);
    QVERIFY(pipeline::WriteColourCalibration(colour, c).ok());
    MainWindow w(TestOptions());
    w.show();
    QVERIFY(w.loadGammaLut(QString::fromStdString(gamma)));
    QVERIFY(w.loadColourCalibration(QString::fromStdString(colour)));
    QVERIFY(w.statusText().contains("gamma LUT gamma.yaml") && w.statusText().contains("colour colour.yaml"));
    QCOMPARE(w.currentSequence().precompensation.size(), size_t{5});
    QCOMPARE(w.currentPlan().gamma_lut.size(), size_t{5});
    QSignalSpy added(&w, &MainWindow::scanAdded);
    QVERIFY(w.startScan());
    QVERIFY(added.wait(120000));
    const auto& r = *w.scanList()->entry(0).result;
    QCOMPARE(r.setup.sequence.precompensation.size(), size_t{5});
    QVERIFY(r.setup.options.decode.colour.has_value());
    QCOMPARE(r.setup.options.decode.colour->mixing(0, 1), 0.1);
    // A file that is not a gamma calibration: refused, the loaded one stays.
    const std::string bad = (dir_ / "not_gamma.yaml").string();
    std::ofstream(bad) << "%YAML:1.0\n---\ngamma: 2.2\n";
    QVERIFY(!w.loadGammaLut(QString::fromStdString(bad)));
    QVERIFY(TakeMessages(&w).join(" ").contains("not_gamma.yaml"));
    QCOMPARE(w.gammaLutFile(), QString::fromStdString(gamma));
    QVERIFY(w.loadGammaLut({}) && w.loadColourCalibration({}));
    QVERIFY(w.currentSequence().precompensation.empty());
    w.setUnsavedPrompt([] { return QMessageBox::Discard; });
  }

  // The virtual scanner's scene list offers every preset it opens as a device, two-camera ones too.
  void sceneListOffersEveryPresetTheScannerOpens() {
    MainWindow w(TestOptions());
    auto* scene = w.findChild<QComboBox*>("scene");
    QVERIFY(scene);
    QStringList listed;
    for (int i = 0; i < scene->count(); ++i) listed << scene->itemData(i).toString();
    int openable = 0;
    for (const auto& info : sim::ListPresets()) {
      devices::DeviceOptions o;
      o.source = info.name;
      if (!devices::DescribeDevice(o).ok()) continue;
      ++openable;
      QVERIFY2(listed.contains(QString::fromStdString(info.name)), info.name.c_str());
    }
    QCOMPARE(scene->count(), openable);
    QVERIFY(listed.contains("stereo-relief-vm") && listed.contains("planes-gray") && listed.contains("plane500-rgb"));
  }

  // A 1366x768 laptop screen holds the window and the wizards, even with long readouts.
  void windowsFitALaptopScreen() {
    MainWindow w(TestOptions());
    w.show();
    const QSize before = w.minimumSizeHint();
    w.view3dPanel()->findChild<QLabel*>("readout")->setText(QString(300, 'x'));
    QVERIFY2(w.minimumSizeHint().width() <= 1366 && w.minimumSizeHint().height() <= 768,
             qPrintable(QString("%1x%2").arg(w.minimumSizeHint().width()).arg(w.minimumSizeHint().height())));
    QCOMPARE(w.minimumSizeHint(), before);
    // At 1366x768 with the default docks, the 3D view's tools are on screen (not behind an
    // overflow) and every tab of the map tab bar can be seen and clicked, the 3D view's too.
    for (const QSize screen : {QSize(1366, 768), QSize(1280, 720)}) {
      w.resize(screen);
      w.tabs()->setCurrentIndex(w.tabs()->count() - 1);
      QApplication::processEvents();
      for (const char* tool : {"pickMode", "fit", "colorBy"}) {
        QWidget* t = w.view3dPanel()->findChild<QWidget*>(tool);
        QVERIFY2(t && t->isVisible(), tool);
        const QRect in_panel(t->mapTo(w.view3dPanel(), QPoint(0, 0)), t->size());
        QVERIFY2(w.view3dPanel()->rect().contains(in_panel),
                 qPrintable(QString("%1 at %2,%3 %4x%5 in a %6 px wide panel").arg(tool).arg(in_panel.x()).arg(in_panel.y())
                                .arg(in_panel.width()).arg(in_panel.height()).arg(w.view3dPanel()->width())));
      }
      QTabBar* bar = w.tabs()->tabBar();
      for (int i = 0; i < bar->count(); ++i)
        QVERIFY2(bar->rect().contains(bar->tabRect(i)),
                 qPrintable(QString("tab %1 (%2) off the bar at %3 px").arg(i).arg(bar->tabText(i)).arg(screen.width())));
    }
    for (auto kind : {ui::CalibrationWizard::Kind::kCamera, ui::CalibrationWizard::Kind::kRig}) {
      ui::CalibrationWizard wizard(kind);
      wizard.show();
      for (int page = 0; page < 5; ++page) {
        QVERIFY2(wizard.minimumSizeHint().width() <= 1366 && wizard.minimumSizeHint().height() <= 768,
                 qPrintable(QString("page %1: %2x%3").arg(page).arg(wizard.minimumSizeHint().width()).arg(wizard.minimumSizeHint().height())));
        wizard.next();
      }
    }
    QCOMPARE(ui::WithFilterExtension("/tmp/scan", "OBJ (*.obj)"), QString("/tmp/scan.obj"));
    QCOMPARE(ui::WithFilterExtension("/tmp/scan.ply", "OBJ (*.obj)"), QString("/tmp/scan.ply"));
  }

  // Every panel setting, the device and the dock layout come back in the next session.
  void settingsAreRemembered() {
    QSettings::setPath(QSettings::NativeFormat, QSettings::UserScope, QString::fromStdString((dir_ / "settings").string()));
    ui::StudioOptions o = TestOptions();
    o.use_settings = true;
    {
      MainWindow w(o);
      patterns::PatternDesign d;
      d.cue = patterns::UnwrapCue::kThreeFrequency;
      d.steps = 5;
      d.periods = 25;
      d.horizontal = true;
      w.scanPanel()->setDesign(d);
      w.scanPanel()->setMethod("iterative");
      w.scanPanel()->findChild<QDoubleSpinBox*>("minGamma")->setValue(0.12);
      QVERIFY(w.openDevice("virtual", "step"));
      w.virtualPanel()->findChild<QDoubleSpinBox*>("objectYaw")->setValue(15);
      w.view3dPanel()->findChild<QComboBox*>("representation")->setCurrentIndex(2);
      w.view3dPanel()->findChild<QCheckBox*>("grid")->setChecked(true);
      w.show();
      w.findChild<QDockWidget*>("log_dock")->hide();  // the dock layout
      QVERIFY(w.close());
    }
    MainWindow w(o);
    QCOMPARE(QString::fromStdString(w.scanPanel()->design().ToString()), QString("three:steps=5:periods=25:dirs=vh"));
    QCOMPARE(w.scanPanel()->methodName(), QString("iterative"));
    QCOMPARE(w.scanPanel()->findChild<QDoubleSpinBox*>("minGamma")->value(), 0.12);
    QCOMPARE(w.source(), QString("step"));
    QCOMPARE(w.virtualPanel()->deviceOptions().object_yaw_deg, 15.0);
    QCOMPARE(w.view3dPanel()->findChild<QComboBox*>("representation")->currentIndex(), 2);
    QCOMPARE(w.view3d()->scene().GetRepresentation(), viz::Representation::kWireframe);
    QVERIFY(w.view3dPanel()->findChild<QCheckBox*>("grid")->isChecked());
    w.show();
    QVERIFY(!w.findChild<QDockWidget*>("log_dock")->isVisible());
    QVERIFY(w.close());
  }

  // The user's own design is remembered, not the directions a method adds to it: with the
  // eight-image method (both directions) a vertical-only design stays vertical-only next time.
  void theUsersOwnDesignIsRememberedNotTheMethods() {
    QSettings::setPath(QSettings::NativeFormat, QSettings::UserScope, QString::fromStdString((dir_ / "settings_own").string()));
    ui::StudioOptions o = TestOptions();
    o.use_settings = true;
    o.device_from_settings = false;
    {
      MainWindow w(o);
      patterns::PatternDesign d;  // cue, vertical only
      w.scanPanel()->setDesign(d);
      w.scanPanel()->setMethod("eight-image");
      QVERIFY(w.scanPanel()->design().horizontal);  // what the scan projects
      QVERIFY(w.close());
    }
    MainWindow w(o);
    QCOMPARE(w.scanPanel()->methodName(), QString("eight-image"));
    QVERIFY(!w.scanPanel()->ownDesign().horizontal);
    auto* horizontal = w.scanPanel()->findChild<QCheckBox*>("horizontal");
    QVERIFY(horizontal);
    QVERIFY(!horizontal->isChecked());
    w.scanPanel()->setMethod("nonlinear");
    QCOMPARE(QString::fromStdString(w.scanPanel()->design().ToString()), QString("cue:steps=3:periods=16:dirs=v"));
    QVERIFY(w.close());
  }

  // The projector window is a toggle; Esc closes it and the studio shows it is off.
  void projectorWindowToggles() {
    MainWindow w(TestOptions());
    w.show();
    auto* button = w.findChild<QPushButton*>("showPatterns");
    QVERIFY(button);
    button->click();
    QVERIFY(w.patternsShown());
    QVERIFY(w.statusText().contains("patterns on"));
    QTest::keyClick(static_cast<QWidget*>(w.projectorWindow()), Qt::Key_Escape);
    QTRY_VERIFY(!w.patternsShown());
    QVERIFY(!button->isChecked());
    button->click();
    QVERIFY(w.patternsShown());
    button->click();
    QVERIFY(!w.patternsShown());
  }

 private:
  // A sequence.json for one SLStudio pose (2x3 phase shift in both directions on 1824x1140).
  static std::string WriteSlStudioSequence(const fs::path& src, const fs::path& dir) {
    auto files = [&](int a) {
      nlohmann::json f = nlohmann::json::array();
      for (int i = a; i < a + 3; ++i) f.push_back((src / cv::format("frameSeq_%02d.png", i)).string());
      return f;
    };
    const nlohmann::json shifts = {0.0, -2 * M_PI / 3, -4 * M_PI / 3};
    auto group = [&](const char* d, double pitch, int a) {
      return nlohmann::json{{"type", "phase_shift"}, {"direction", d}, {"pitch_px", pitch}, {"steps", 3},
                            {"shifts_rad", shifts}, {"files", files(a)}};
    };
    const nlohmann::json seq = {{"projector", {{"width", 1824}, {"height", 1140}}},
                                {"groups", {group("vertical", 114, 0), group("vertical", 1824, 3),
                                            group("horizontal", 71.25, 6), group("horizontal", 1140, 9)}}};
    fs::create_directories(dir);
    std::ofstream(dir / "sequence.json") << seq.dump();
    return dir.string();
  }
  fs::path dir_;
};

int main(int argc, char** argv) {
  fringe::test::UseQtPlatform("xcb");
  base::TuneAllocatorForLargeImages();  // as fringe-studio's main does
  QSurfaceFormat f;
  f.setVersion(3, 2);
  f.setProfile(QSurfaceFormat::CoreProfile);
  f.setDepthBufferSize(24);
  f.setStencilBufferSize(8);
  QSurfaceFormat::setDefaultFormat(f);
  QApplication app(argc, argv);
  StudioTest t;
  return QTest::qExec(&t, argc, argv);
}

#include "studio_test.moc"
