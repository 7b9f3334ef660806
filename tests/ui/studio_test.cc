// The studio driven like a user would, on real widgets (QTest, under Xvfb).
#include <QApplication>
#include <QComboBox>
#include <QElapsedTimer>
#include <QMenu>
#include <QMenuBar>
#include <QMessageBox>
#include <QSignalSpy>
#include <QSurfaceFormat>
#include <QTabWidget>
#include <QTest>
#include <QTimer>
#include <cmath>
#include <filesystem>
#include <unistd.h>

#include "core/base/memory.h"
#include "core/devices/virtual_devices.h"
#include "core/mesh/mesh_io.h"
#include "core/pipeline/scan.h"
#include "ui/live_preview.h"
#include "ui/calibration_wizard.h"
#include "ui/main_window.h"
#include "ui/map_view.h"
#include "ui/scan_list.h"
#include "ui/vtk_view.h"

using namespace fringe;
using fringe::ui::MainWindow;

namespace {
namespace fs = std::filesystem;

ui::StudioOptions TestOptions(bool live = false) {
  ui::StudioOptions o;
  o.live = live;
  o.use_settings = false;
  return o;
}

// The same scan the studio runs, straight through the core, for the expected point count.
size_t ExpectedPoints() {
  auto sc = sim::MakePreset("plane500");
  auto dev = devices::MakeVirtualDevices(*sc);
  pipeline::ScanResult r;
  auto s = pipeline::RunScan(dev, sc->sequence, sc->rig, {}, nullptr, &r);
  return s.ok() ? r.points : 0;
}

// Closes any non-modal message boxes (errors) and returns their texts.
QStringList TakeMessages(QWidget* w) {
  QStringList texts;
  for (auto* box : w->findChildren<QMessageBox*>()) {
    texts << box->text();
    box->close();
  }
  return texts;
}

}  // namespace

class StudioTest : public QObject {
  Q_OBJECT

 private slots:
  void initTestCase() { dir_ = fs::temp_directory_path() / ("fringe_ui_" + std::to_string(::getpid())); fs::create_directories(dir_); }
  void cleanupTestCase() { fs::remove_all(dir_); }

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
    MainWindow w(TestOptions(true));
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
    QElapsedTimer clock;
    clock.start();
    qint64 last = clock.elapsed();
    QTimer tick;
    connect(&tick, &QTimer::timeout, [&] {
      const qint64 now = clock.elapsed();
      worst = std::max(worst, now - last);
      if (now - last > 40) qInfo("gap %lld ms ending at t = %lld ms", now - last, now);
      last = now;
    });
    tick.start(5);
    QTest::qWait(2000);  // live preview
    QSignalSpy ended(&w, &MainWindow::scanEnded);
    qInfo("scan starts at t = %lld ms", clock.elapsed());
    QVERIFY(w.startScan());
    QVERIFY(ended.wait(120000));
    qInfo("scan ended at t = %lld ms", clock.elapsed());
    w.tabs()->setCurrentIndex(1);
    QTest::qWait(1500);  // preview resumed
    tick.stop();
    qInfo("longest GUI-thread gap: %lld ms (preview %.1f fps)", worst, w.previewFps());
    QVERIFY2(worst < 100, qPrintable(QString("GUI thread stalled %1 ms").arg(worst)));
    w.setUnsavedPrompt([] { return QMessageBox::Discard; });
  }

  void cancelMidwayAddsNothing() {
    MainWindow w(TestOptions());
    w.show();
    QSignalSpy ended(&w, &MainWindow::scanEnded);
    QSignalSpy added(&w, &MainWindow::scanAdded);
    QVERIFY(w.startScan());
    QTest::qWait(300);
    w.cancelScan();
    QVERIFY(ended.wait(60000));
    QCOMPARE(added.count(), 0);
    QCOMPARE(w.scanList()->entryCount(), 0);
    QVERIFY(!w.scanController()->busy());
  }

  void closingDuringAScanCancelsCleanly() {
    auto* w = new MainWindow(TestOptions());
    w->show();
    QVERIFY(w->startScan());
    QTest::qWait(200);
    QElapsedTimer t;
    t.start();
    QVERIFY(w->close());
    QVERIFY2(t.elapsed() < 5000, "close waited too long for the scan");
    QTest::qWait(100);  // let queued results arrive: none may add a scan after close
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
    QCOMPARE(menu->actions().size(), 2);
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

 private:
  fs::path dir_;
};

int main(int argc, char** argv) {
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
