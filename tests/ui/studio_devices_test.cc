// The studio with a real GenICam camera, driven like a user would (QTest on real widgets, under
// Xvfb): Aravis's fake GigE camera on the loopback network (ctest runs this inside `unshare -n`,
// tests/devices/in_netns.sh) whose sensor sees the virtual scene lit by what the studio's
// projector window presented (each presented frame is recorded on a timeline the fake reads,
// late by an injected projector delay).
#include <QApplication>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QLabel>
#include <QMessageBox>
#include <QPointer>
#include <QPushButton>
#include <QRegularExpression>
#include <QSignalSpy>
#include <QTest>

#include <QDir>
#include <QFileInfo>
#include <filesystem>
#include <map>
#include <mutex>
#include <random>
#include <unistd.h>

#include "core/devices/aravis_camera.h"
#include "core/devices/aravis_fake.h"
#include "core/devices/virtual_devices.h"
#include "core/pipeline/calibrate.h"
#include "core/pipeline/evaluate.h"
#include "core/pipeline/virtual_calibration.h"
#include "core/pipeline/project.h"
#include "core/pipeline/scan.h"
#include "tests/support/small_scenario.h"
#include "tests/ui/messages.h"
#include "tests/ui/platform.h"
#include "ui/calibration_wizard.h"
#include "ui/camera_panel.h"
#include "ui/main_window.h"
#include "ui/projector_window.h"
#include "ui/scan_list.h"
#include "ui/scan_panel.h"

using namespace fringe;
using fringe::ui::MainWindow;

namespace {
namespace fs = std::filesystem;

ui::StudioOptions TestOptions() {
  ui::StudioOptions o;
  o.live = false;
  o.use_settings = false;
  o.show_result_in_3d = false;
  o.watch_cameras_ms = 300;
  return o;
}

using fringe::test::TakeMessages;

// The fake camera and what its sensor sees.
struct Fake {
  sim::Scenario sc = testing_support::SmallScenario("plane500");
  std::shared_ptr<devices::ShownTimeline> timeline;
  std::unique_ptr<devices::VirtualSceneFeed> feed;
  std::unique_ptr<devices::FakeGigECamera> camera;
  Fake(int delay_ms, const std::string& serial) {
    timeline = std::make_shared<devices::ShownTimeline>(std::chrono::milliseconds(delay_ms));
    feed = std::make_unique<devices::VirtualSceneFeed>(sc, timeline);
    auto f = devices::FakeGigECamera::Start(serial, feed->width(), feed->height(), feed->Source());
    if (f.ok()) camera = std::move(f).value();
    else qWarning("%s", f.status().ToString().c_str());
  }
  QString id() const { return "aravis:" + QString::fromStdString(camera->id()); }
};

// A calibration board in front of a fake camera, moved by the test as a user moves it: the sensor
// sees it lit by what the projector window presented (black before anything was shown).
struct BoardFake {
  geometry::RigCalibration rig = testing_support::SmallScenario("plane500").rig;
  calib::BoardSpec board = *calib::BoardSpec::Parse("chessboard:8x6:20mm");
  std::shared_ptr<devices::ShownTimeline> timeline = std::make_shared<devices::ShownTimeline>(std::chrono::milliseconds(0));
  std::mutex mutex;
  std::shared_ptr<const sim::VirtualRig> scene;
  std::map<std::pair<std::string, int>, cv::Mat> cache;
  std::unique_ptr<devices::FakeGigECamera> camera;  // last: stops before the rest goes

  explicit BoardFake(const std::string& serial) {
    auto f = devices::FakeGigECamera::Start(serial, rig.camera.width, rig.camera.height,
                                            [this](std::chrono::steady_clock::time_point t) { return See(t); });
    if (f.ok()) camera = std::move(f).value();
    else qWarning("%s", f.status().ToString().c_str());
  }
  QString id() const { return "aravis:" + QString::fromStdString(camera->id()); }
  bool Move(const geometry::Rigid3& camera_from_board) {
    auto s = pipeline::BoardScene(board, camera_from_board, board.square_mm);
    if (!s.ok()) return false;
    auto r = std::make_shared<const sim::VirtualRig>(rig, *s, sim::RenderOptions{});
    std::lock_guard<std::mutex> lock(mutex);
    scene = std::move(r);
    cache.clear();
    return true;
  }
  cv::Mat See(std::chrono::steady_clock::time_point t) {
    const auto e = timeline->VisibleAt(t);
    std::shared_ptr<const sim::VirtualRig> r;
    {
      std::lock_guard<std::mutex> lock(mutex);
      r = scene;
    }
    if (!r) return cv::Mat::zeros(rig.camera.height, rig.camera.width, CV_8UC1);
    if (!e.sequence || e.index < 0) return r->RenderUniform(0.0, 0);
    const auto key = std::make_pair(e.sequence->ToJson(), e.index);
    {
      std::lock_guard<std::mutex> lock(mutex);
      auto it = cache.find(key);
      if (it != cache.end() && r == scene) return it->second;
    }
    cv::Mat img = r->RenderFrame(*e.sequence, e.index);
    std::lock_guard<std::mutex> lock(mutex);
    if (r == scene) cache[key] = img;
    return img;
  }
};

// Whatever the projector window presents is what the fake's sensor sees (after its delay).
void FeedTheWindowTo(MainWindow& w, std::shared_ptr<devices::ShownTimeline> timeline) {
  ui::ProjectorWindow* window = w.projectorWindow();
  QObject::connect(window, &ui::ProjectorWindow::framePresented, window, [window, timeline](int i) {
    timeline->Record(window->shownSequence(), i);
  });
}

bool ChooseCamera(MainWindow& w, const QString& id) {
  auto* list = w.cameraPanel()->findChild<QComboBox*>("cameraList");
  const int i = list->findData(id);
  if (i < 0) return false;
  list->setCurrentIndex(i);
  emit list->activated(i);  // what a click on the entry does
  return true;
}

// Shows the studio, lets the fake see its projector window, waits until the camera list shows
// the fake (hot-plug polling) and chooses it.
bool OpenOn(MainWindow& w, std::shared_ptr<devices::ShownTimeline> timeline, const QString& id) {
  w.show();
  if (!QTest::qWaitForWindowExposed(&w)) return false;
  FeedTheWindowTo(w, std::move(timeline));
  auto* list = w.cameraPanel()->findChild<QComboBox*>("cameraList");
  if (!QTest::qWaitFor([&] { return list->findData(id) >= 0; }, 20000)) return false;
  return ChooseCamera(w, id);
}
bool OpenOnTheFake(MainWindow& w, Fake& fake) { return OpenOn(w, fake.timeline, fake.id()); }

double RmsToTruth(const sim::Scenario& sc, const geometry::PointCloud& cloud) {
  sim::VirtualRig rig(sc.rig, sc.scene, sc.render);
  auto ev = pipeline::EvaluateAgainstTruth(cloud, rig.Truth(), sc.rig.camera, {});
  return ev.ok() ? ev->rms_mm : 1e9;
}

}  // namespace

class StudioDevicesTest : public QObject {
  Q_OBJECT

 private slots:
  void initTestCase() {
    if (!devices::AravisAvailable()) QSKIP("this build has no Aravis");
    dir_ = fs::temp_directory_path() / ("fringe_ui_devices_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
    qputenv("XDG_DATA_HOME", QByteArray::fromStdString((dir_ / "data").string()));
  }
  void cleanupTestCase() { fs::remove_all(dir_); }

  void hotPlugListsACameraWhenItAppearsAndDropsItWhenItGoes() {
    MainWindow w(TestOptions());
    w.show();
    QVERIFY(QTest::qWaitForWindowExposed(&w));
    auto* list = w.cameraPanel()->findChild<QComboBox*>("cameraList");
    QCOMPARE(list->itemData(0).toString(), QString("virtual"));
    auto fake = std::make_unique<Fake>(0, "HP01");
    QVERIFY(fake->camera);
    const QString id = fake->id();
    QTRY_VERIFY_WITH_TIMEOUT(list->findData(id) >= 0, 20000);  // plugged in
    fake.reset();
    QTRY_VERIFY_WITH_TIMEOUT(list->findData(id) < 0, 20000);   // unplugged
  }

  void scanThroughTheCameraWithTheProjectorWindowMatchesTheVirtualDevice() {
    Fake fake(30, "SC01");  // the projector shows each pattern 30 ms late
    QVERIFY(fake.camera);
    MainWindow w(TestOptions());
    QVERIFY(OpenOnTheFake(w, fake));
    QVERIFY2(w.realCamera(), qPrintable(TakeMessages(&w).join("; ")));
    QVERIFY(w.patternsShown());  // the projector window opened for the camera
    QCOMPARE(w.projectorWindow()->presentationMode(), QString("frame swaps"));

    // Settings: an exposure out of range is clamped and said so; software trigger.
    auto* exposure = w.cameraPanel()->findChild<QDoubleSpinBox*>("exposure");
    auto* trigger = w.cameraPanel()->findChild<QComboBox*>("trigger");
    auto* apply = w.cameraPanel()->findChild<QPushButton*>("applyCameraSettings");
    auto* notes = w.cameraPanel()->findChild<QLabel*>("settingsNotes");
    QVERIFY(exposure->isEnabled() && apply->isEnabled());
    const double max_us = w.camera()->Controls().exposure_max_us;
    exposure->setValue(max_us * 10);
    QTest::mouseClick(apply, Qt::LeftButton);
    QVERIFY2(notes->text().contains("above the maximum"), qPrintable(notes->text()));
    QCOMPARE(exposure->value(), std::round(max_us));  // read back from the camera
    exposure->setValue(10000);
    QVERIFY(trigger->findText("software") >= 0);
    trigger->setCurrentText("software");
    QTest::mouseClick(apply, Qt::LeftButton);
    QCOMPARE(QString::fromStdString(w.camera()->Controls().trigger), QString("software"));
    // The exposure spans whole refresh periods of the projector screen.
    const double hz = w.projectorWindow()->screen()->refreshRate();
    qInfo("projector screen refresh: %.1f Hz; notes: %s", hz, qPrintable(notes->text()));
    QVERIFY(hz > 0);
    QVERIFY2(notes->text().contains("rounded up to 1 refresh period of the"), qPrintable(notes->text()));
    const double read_back = w.camera()->Controls().exposure_us, whole = devices::WholeRefreshExposureUs(10000, hz);
    QVERIFY2(std::abs(read_back - whole) <= 1.0, qPrintable(QString("%1 µs, expected %2").arg(read_back).arg(whole)));
    w.grab().save(FRINGE_TEST_OUTPUT_DIR "/studio_real_camera.png");  // looked at, kept in docs/screenshots

    // Latency calibration from the studio: the injected 30 ms is found.
    w.setActiveCalibration(fake.sc.rig, "the fake camera's exact rig", "");
    QVERIFY2(w.measureLatency(), qPrintable(TakeMessages(&w).join("; ")));
    QVERIFY(w.sync().has_value());
    // The studio waits the latency plus two steps (4 ms), stored as `fringe latency --project`
    // stores it: the measured delay in latency_ms, the margin in settle_ms. The fake answers a
    // trigger within about a millisecond, so a delay below 26 ms would show the previous pattern.
    // Above, trigger delays on a loaded machine add steps (30 ms unloaded, 32-34 ms under ASan or
    // a parallel build).
    qInfo("latency measured through the projector window: %.1f ms + %.1f ms (injected 30 ms)", w.sync()->latency_ms,
          w.sync()->settle_ms);
    QVERIFY(w.sync()->latency_ms >= 26 && w.sync()->latency_ms <= 56);
    QCOMPARE(w.sync()->settle_ms, 4.0);
    QVERIFY(w.cameraPanel()->findChild<QLabel*>("latency")->text().contains("latency"));

    // The scan: one frame per pattern, each of the right pattern, and the virtual device's accuracy.
    fake.feed->ClearLog();
    const int sent_before = fake.camera->frames_sent();
    const quint64 presented_before = w.projectorWindow()->presentedCount();
    QSignalSpy added(&w, &MainWindow::scanAdded);
    QSignalSpy ended(&w, &MainWindow::scanEnded);
    QVERIFY(w.startScan());
    QVERIFY(ended.wait(120000));
    QVERIFY2(added.count() == 1, qPrintable(TakeMessages(&w).join("; ")));
    const auto& r = *w.scanList()->entry(0).result;
    const int n = r.setup.sequence.FrameCount();
    std::vector<int> expected(n);
    for (int i = 0; i < n; ++i) expected[i] = i;
    expected.push_back(0);  // the frame check's confirmation of the first frame (pipeline/capture.h)
    // One frame per capture the check counted: with the measured wait one per pattern and the
    // confirmation, unless the load delayed one (then it was retaken, and said so).
    QVERIFY(r.capture.checked);
    QCOMPARE(fake.camera->frames_sent() - sent_before, r.capture.captures);
    if (r.capture.captures == n + 1) QCOMPARE(fake.feed->Log(), expected);
    QVERIFY2(r.capture.captures <= n + 3 && !r.capture.sequence_retaken, r.capture.Describe().c_str());
    QVERIFY(w.projectorWindow()->presentedCount() - presented_before >= static_cast<quint64>(n));
    auto virt = devices::MakeVirtualDevices(fake.sc);
    pipeline::ScanResult direct;
    QVERIFY(pipeline::RunScan(virt, r.setup.sequence, fake.sc.rig, {}, nullptr, &direct).ok());
    const double rms_camera = RmsToTruth(fake.sc, r.cloud), rms_virtual = RmsToTruth(fake.sc, direct.cloud);
    qInfo("RMS to the truth: %.4f mm through the camera, %.4f mm on the virtual device", rms_camera, rms_virtual);
    QVERIFY(std::abs(rms_camera - rms_virtual) <= 0.1 * rms_virtual);

    // The latency travels with the project.
    const QString project = QString::fromStdString((dir_ / "project").string());
    QVERIFY(w.saveProject(project));
    auto p = pipeline::LoadProject(project.toStdString());
    QVERIFY(p.ok() && p->sync.has_value());
    QCOMPARE(p->sync->latency_ms, w.sync()->latency_ms);
    QVERIFY2(w.measureLatency(), qPrintable(TakeMessages(&w).join("; ")));  // measured again with the project open: stored in it at once
    p = pipeline::LoadProject(project.toStdString());
    QVERIFY(p.ok() && p->sync.has_value());
    QCOMPARE(p->sync->latency_ms, w.sync()->latency_ms);
    QVERIFY(w.cameraPanel()->findChild<QLabel*>("latency")->text().contains("stored in the project"));
  }

  void cameraLostMidScanKeepsItsFramesAndTheStudioStaysUsable() {
    auto fake = std::make_unique<Fake>(0, "LO01");
    QVERIFY(fake->camera);
    MainWindow w(TestOptions());
    QVERIFY(OpenOnTheFake(w, *fake));
    QVERIFY(w.realCamera());
    w.setActiveCalibration(fake->sc.rig, "the fake camera's exact rig", "");
    // The camera is unplugged when the projector has shown three patterns.
    int presented = -1;  // counts from the scan's start
    QObject::connect(w.projectorWindow(), &ui::ProjectorWindow::framePresented, &w, [&] {
      if (presented >= 0 && ++presented == 3) fake.reset();
    });
    QSignalSpy ended(&w, &MainWindow::scanEnded);
    presented = 0;
    QVERIFY(w.startScan());
    QVERIFY(ended.wait(120000));
    QCOMPARE(w.scanList()->entryCount(), 0);
    const QString message = TakeMessages(&w).join("; ");
    QVERIFY2(message.contains("frames captured so far are in"), qPrintable(message));
    const auto match = QRegularExpression("(\\d+) frames captured so far are in (/[^ ]*[^ ):;,.])").match(message);
    QVERIFY2(match.hasMatch(), qPrintable(message));
    const int captured = match.captured(1).toInt();
    const QString kept = match.captured(2);
    int pngs = 0;
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(kept.toStdString(), ec)) pngs += e.path().extension() == ".png";
    QVERIFY2(captured >= 1 && pngs == captured, qPrintable(message));
    // The studio goes on: the virtual scanner scans (with its own calibration).
    QVERIFY(ChooseCamera(w, "virtual"));
    w.clearActiveCalibration();
    QVERIFY(!w.realCamera());
    QSignalSpy added(&w, &MainWindow::scanAdded);
    QVERIFY(w.startScan());
    QVERIFY2(added.wait(120000), qPrintable(TakeMessages(&w).join("; ")));
  }

  // Camera + projector calibrated from the studio like a user does it: the open camera is the
  // wizard's source, the live image shows the board under the projector window's white, each
  // Capture projects the fringes through the window and captures them through Aravis, the poses
  // are kept as capture folders, and the result is the fake rig's.
  void rigCalibratedThroughTheCameraAndTheProjectorWindow() {
    BoardFake fake("CB01");
    QVERIFY(fake.camera);
    std::mt19937 rng(3);
    const auto poses = pipeline::RandomBoardPoses(fake.board, fake.rig, 6, {}, &rng);
    QCOMPARE(poses.size(), size_t{6});
    QVERIFY(fake.Move(poses[0]));
    MainWindow w(TestOptions());
    QVERIFY(OpenOn(w, fake.timeline, fake.id()));
    QVERIFY2(w.realCamera(), qPrintable(TakeMessages(&w).join("; ")));
    w.setActiveCalibration(fake.rig, "the fake camera's exact rig", "");  // the projector window's size
    w.setLivePreview(true);
    QTRY_VERIFY_WITH_TIMEOUT(w.livePreview()->running(), 10000);
    QPointer<ui::CalibrationWizard> wizard = w.openCalibrationWizard(true);
    QVERIFY(!w.livePreview()->running());  // the wizard has the camera now
    wizard->setDiscardPrompt([] { return true; });
    QVERIFY(wizard->model()->deviceSource());
    QVERIFY(wizard->setBoardSpec(QString::fromStdString(fake.board.ToString())));
    wizard->next();
    QVERIFY(wizard->currentPage()->isComplete());  // the camera opened
    wizard->next();
    QCOMPARE(wizard->currentId(), static_cast<int>(ui::CalibrationWizard::kViewsPage));
    QTRY_VERIFY_WITH_TIMEOUT(wizard->previewHasBoard(), 30000);  // under the window's white
    auto* capture = wizard->findChild<QPushButton*>("capture");
    QVERIFY(capture && capture->isVisible());
    for (size_t k = 0; k < poses.size(); ++k) {
      QVERIFY(fake.Move(poses[k]));
      const int before = wizard->viewCount();
      QTest::mouseClick(capture, Qt::LeftButton);
      QVERIFY(QTest::qWaitFor([&] { return !wizard->busy() && (wizard->viewCount() > before || !wizard->lastError().isEmpty()); },
                              120000));
      QVERIFY2(wizard->viewCount() == before + 1, qPrintable(QString("pose %1: %2").arg(k).arg(wizard->lastError())));
    }
    wizard->grab().save(FRINGE_TEST_OUTPUT_DIR "/studio_wizard_rig_live.png");
    // Each pose is a capture folder: its frames and sequence.json.
    QStringList folders;
    for (size_t k = 0; k < poses.size(); ++k) {
      const QString f = QDir(wizard->model()->keepDir()).filePath(QString::asprintf("view_%02d", int(k + 1)));
      QVERIFY2(QFileInfo::exists(f + "/sequence.json"), qPrintable(f));
      folders << f;
    }
    wizard->next();
    QSignalSpy solved(wizard, &ui::CalibrationWizard::solved);
    wizard->solve();
    QVERIFY(solved.wait(120000));
    const auto& r = *wizard->rigResult();
    const auto& truth = fake.rig;
    const Eigen::Vector3d dt = r.rig.projector_from_camera.translation - truth.projector_from_camera.translation;
    qInfo("rig through Aravis and the projector window: RMS %.3f px; camera fx %.2f (truth %.2f), projector fx %.2f "
          "(truth %.2f), translation off by %.2f mm of %.1f",
          r.stereo.rms_px, r.rig.camera.fx, truth.camera.fx, r.rig.projector.fx, truth.projector.fx, dt.norm(),
          truth.projector_from_camera.translation.norm());
    // The same poses rendered straight into the view set (no camera, no window): the frames that
    // came through Aravis are these, pixel for pixel, so the result is the same.
    pipeline::CalibrationViewSet direct(pipeline::CalibrationViewSet::Kind::kRig, fake.board,
                                        wizard->model()->views().options());
    const auto seq = pipeline::CalibrationSequence(truth.projector.width, truth.projector.height);
    for (const auto& pose : poses) {
      auto scene = pipeline::BoardScene(fake.board, pose, fake.board.square_mm);
      QVERIFY(scene.ok());
      const sim::VirtualRig vr(truth, *scene, sim::RenderOptions{});
      std::vector<cv::Mat> frames;
      for (int i = 0; i < seq.FrameCount(); ++i) frames.push_back(vr.RenderFrame(seq, i));
      QVERIFY(direct.AddRigCapture("direct", frames, seq).ok());
    }
    auto expected = direct.SolveRig();
    QVERIFY2(expected.ok(), expected.status().ToString().c_str());
    qInfo("the same poses rendered directly: RMS %.3f px, camera fx %.2f, projector fx %.2f", expected->stereo.rms_px,
          expected->rig.camera.fx, expected->rig.projector.fx);
    QVERIFY(std::abs(r.stereo.rms_px - expected->stereo.rms_px) < 1e-9);
    QVERIFY(std::abs(r.rig.projector.fx - expected->rig.projector.fx) < 1e-6);
    QVERIFY(std::abs(r.rig.camera.fx / truth.camera.fx - 1) < 0.01);
    QVERIFY(std::abs(r.rig.projector.fx / truth.projector.fx - 1) < 0.01);
    QVERIFY(dt.norm() < 0.02 * truth.projector_from_camera.translation.norm());
    // The kept folders calibrate the same from files (what `fringe calibrate projector` reads).
    std::vector<std::string> dirs;
    for (const auto& f : folders) dirs.push_back(f.toStdString());
    auto again = pipeline::CalibrateRigFromFolders(dirs, fake.board, wizard->model()->views().options());
    QVERIFY2(again.ok(), again.status().ToString().c_str());
    QVERIFY(std::abs(again->stereo.rms_px - r.stereo.rms_px) < 1e-6);
    // The studio switches to the virtual scanner: the wizard lets go of the camera (it opens
    // again at once), keeps its views and result, and says why it cannot capture.
    QVERIFY(ChooseCamera(w, "virtual"));
    QVERIFY2(wizard->model()->sourceProblem().contains("switched to the virtual scanner"),
             qPrintable(wizard->model()->sourceProblem()));
    QCOMPARE(wizard->viewCount(), 6);
    QVERIFY(wizard->rigResult().has_value());
    QVERIFY(ChooseCamera(w, fake.id()));
    QVERIFY2(w.realCamera(), qPrintable(TakeMessages(&w).join("; ")));
    // Closed, the wizard gives the camera back to the studio's live image.
    wizard->close();
    QTRY_VERIFY_WITH_TIMEOUT(wizard.isNull(), 10000);
    QTRY_VERIFY_WITH_TIMEOUT(w.livePreview()->running(), 10000);
  }

  void aCameraInUseElsewhereGivesAClearMessageAndKeepsTheDevice() {
    Fake fake(0, "IU01");
    QVERIFY(fake.camera);
    auto other = devices::AravisCamera::Open(fake.camera->id());  // "another studio" holds it
    QVERIFY(other.ok());
    MainWindow w(TestOptions());
    w.show();
    QVERIFY(QTest::qWaitForWindowExposed(&w));
    auto* list = w.cameraPanel()->findChild<QComboBox*>("cameraList");
    QTRY_VERIFY_WITH_TIMEOUT(list->findData(fake.id()) >= 0, 20000);
    QVERIFY(ChooseCamera(w, fake.id()));
    QVERIFY(!w.realCamera());
    QCOMPARE(w.device(), QString("virtual"));
    const QString message = TakeMessages(&w).join("; ");
    QVERIFY2(message.contains("in use"), qPrintable(message));
    QCOMPARE(list->currentData().toString(), QString("virtual"));
  }

  void closingTheProjectorWindowAbortsTheScanWithAMessage() {
    Fake fake(0, "PW01");
    QVERIFY(fake.camera);
    MainWindow w(TestOptions());
    QVERIFY(OpenOnTheFake(w, fake));
    w.setActiveCalibration(fake.sc.rig, "the fake camera's exact rig", "");
    int presented = 0;
    QObject::connect(w.projectorWindow(), &ui::ProjectorWindow::framePresented, &w, [&] {
      if (++presented == 2) QTest::keyClick(w.projectorWindow(), Qt::Key_Escape);  // the operator closes it
    });
    QSignalSpy ended(&w, &MainWindow::scanEnded);
    QVERIFY(w.startScan());
    QVERIFY(ended.wait(60000));
    QCOMPARE(w.scanList()->entryCount(), 0);
    const QString message = TakeMessages(&w).join("; ");
    QVERIFY2(message.contains("projector window"), qPrintable(message));
  }

 private:
  fs::path dir_;
};

int main(int argc, char** argv) {
  fringe::test::UseQtPlatform("xcb");  // OpenGL: the projector window counts frame swaps
  QApplication app(argc, argv);
  StudioDevicesTest t;
  return QTest::qExec(&t, argc, argv);
}
#include "studio_devices_test.moc"
