// The calibration wizard driven like a user: pages, the virtual board moved and captured, folder
// mode on rendered and (when present) real captures, solve, drop a view, save.
#include <QApplication>

#include "tests/ui/platform.h"
#include <QAbstractButton>
#include <QComboBox>
#include <QLineEdit>
#include <QRadioButton>
#include <QPushButton>
#include <QElapsedTimer>
#include <QSignalSpy>
#include <QTest>
#include <clocale>
#include <QDoubleSpinBox>
#include <filesystem>
#include <mutex>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <unistd.h>

#include "core/geometry/calibration_io.h"
#include "core/geometry/omni_io.h"
#include "core/pipeline/virtual_calibration.h"
#include "core/calib/omni_synthetic.h"
#include "ui/calibration/calibration_model.h"
#include "ui/calibration/image_overlay_view.h"
#include "ui/calibration_wizard.h"

using namespace fringe;
using ui::CalibrationWizard;
namespace fs = std::filesystem;

namespace {

// A camera in front of which the test moves a board, as a user does: a frame shows the board at
// its current pose through `model` (calib::RenderBoardImage, a frame per pose). Like a real camera
// it can fail (a cable pulled). Capture is called from the wizard's worker threads.
class MovingBoardCamera : public devices::Camera {
 public:
  MovingBoardCamera(std::shared_ptr<const geometry::CameraModel> model, calib::BoardSpec board)
      : model_(std::move(model)), board_(std::move(board)) {}
  void MoveBoard(const geometry::Rigid3& camera_from_board) {
    std::lock_guard<std::mutex> lock(mutex_);
    pose_ = camera_from_board;
    frame_ = cv::Mat();
    ++seed_;
  }
  void SetFailing(bool on) {
    std::lock_guard<std::mutex> lock(mutex_);
    failing_ = on;
  }
  int captures() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return captures_;
  }
  devices::CameraInfo Info() const override {
    return {"moving board", model_->ImageSize().width, model_->ImageSize().height, 8};
  }
  base::Status Capture(cv::Mat* frame) override {
    std::lock_guard<std::mutex> lock(mutex_);
    if (failing_) return base::Status::IoError("no frame within 1000 ms (is the cable plugged in?)");
    if (frame_.empty()) {
      calib::BoardImageOptions o;
      o.supersampling = 2;
      o.seed = seed_;
      auto img = calib::RenderBoardImage(*model_, board_, pose_, o);
      if (!img.ok()) return img.status();
      frame_ = *img;
    }
    *frame = frame_.clone();
    ++captures_;
    return base::Status::Ok();
  }

 private:
  std::shared_ptr<const geometry::CameraModel> model_;
  calib::BoardSpec board_;
  mutable std::mutex mutex_;
  geometry::Rigid3 pose_;
  cv::Mat frame_;
  uint64_t seed_ = 1;
  bool failing_ = false;
  int captures_ = 0;
};

}  // namespace

class CalibrationWizardTest : public QObject {
  Q_OBJECT

 private slots:
  void initTestCase() {
    dir_ = fs::temp_directory_path() / ("fringe_wizard_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void cleanupTestCase() { fs::remove_all(dir_); }

  // Decimals typed into the board's mm fields are kept, under a desktop language whose decimal
  // separator is a comma too (a 1.5 % scale error otherwise: 32.5 became 32).
  void boardSizesKeepTheirDecimalsInAnyLocale() {
    const QLocale before;
    QLocale::setDefault(QLocale(QLocale::German, QLocale::Germany));
    std::setlocale(LC_NUMERIC, "de_DE.UTF-8");  // where the machine has it: strtod would read 32
    CalibrationWizard w(CalibrationWizard::Kind::kCamera);
    w.show();
    QVERIFY(QTest::qWaitForWindowExposed(&w));
    auto* square = w.findChild<QDoubleSpinBox*>("squareMm");
    QVERIFY(square);
    square->setFocus();
    square->selectAll();
    QTest::keyClicks(square, "32.5");
    QTest::keyClick(square, Qt::Key_Tab);
    QCOMPARE(square->value(), 32.5);
    QCOMPARE(w.board().square_mm, 32.5);
    QVERIFY(QString::fromStdString(w.board().ToString()).contains("32.5mm"));
    std::setlocale(LC_NUMERIC, "C");
    QLocale::setDefault(before);
  }

  void cameraOnTheVirtualBoard() {
    CalibrationWizard w(CalibrationWizard::Kind::kCamera);
    w.model()->setVirtualCameraSize(640, 512);  // the standard lens at half the size: the same views
    w.show();
    QVERIFY(QTest::qWaitForWindowExposed(&w));
    // Page 1: an invalid board is refused with a message; a valid one is taken.
    QVERIFY(!w.setBoardSpec("chessboard:7x7:20mm"));
    QVERIFY(w.setBoardSpec("chessboard:9x6:25mm"));
    w.next();
    w.useVirtualScanner();
    w.next();
    QCOMPARE(w.currentId(), static_cast<int>(CalibrationWizard::kViewsPage));
    QSignalSpy preview(&w, &CalibrationWizard::previewUpdated);
    QVERIFY(preview.wait(30000));
    QTRY_VERIFY_WITH_TIMEOUT(w.previewHasBoard(), 30000);  // live detection of the default pose
    const QString first_hint = w.hintText();
    // Poses a user would choose: tilted every way, the board in different parts of the image.
    // (The projector lights x of about -350..150 mm at 740 mm: the board stays in its light.)
    const double poses[][6] = {{-40, 0, 700, 25, 0, 0},    {-40, 0, 720, -25, 0, 5},   {-60, 40, 680, 0, 25, -5},
                               {-20, -40, 740, 0, -25, 0}, {-80, 30, 660, 20, 20, 10}, {-40, -30, 800, -20, -20, -10},
                               {-40, 0, 640, 10, -10, 30}};
    QSignalSpy changed(&w, &CalibrationWizard::viewsChanged);
    for (const auto& p : poses) {
      w.setVirtualPose(p[0], p[1], p[2], p[3], p[4], p[5]);
      const int before = w.viewCount();
      w.captureView();
      QVERIFY(changed.wait(60000));
      if (w.viewCount() != before + 1) Shot(w, "wizard_camera_capture_failed");
      QVERIFY2(w.viewCount() == before + 1, qPrintable(QString("pose %1: %2").arg(before).arg(w.lastError())));
    }
    QVERIFY(w.hintText() != first_hint);
    w.next();
    QCOMPARE(w.currentId(), static_cast<int>(CalibrationWizard::kSolvePage));
    QSignalSpy solved(&w, &CalibrationWizard::solved);
    w.solve();
    QVERIFY(solved.wait(60000));
    const auto& c = *w.cameraResult();
    qInfo("camera: fx %.2f ± %.2f, RMS %.4f px over %zu views", c.camera.fx, c.std.fx, c.rms_px, c.view_rms_px.size());
    QVERIFY(c.rms_px < 0.3);
    QVERIFY(std::abs(c.camera.fx / w.virtualRig().camera.fx - 1) < 0.005);
    // Drop a view and solve again.
    w.removeView(0);
    QCOMPARE(w.viewCount(), 6);
    w.solve();
    QVERIFY(solved.wait(60000));
    QCOMPARE(static_cast<int>(w.cameraResult()->view_rms_px.size()), 6);
    w.next();
    QVERIFY(w.summaryText().contains("±"));
    const QString path = QString::fromStdString((dir_ / "camera.yaml").string());
    QVERIFY(w.saveTo(path));
    auto back = geometry::ReadCameraCalibration(path.toStdString());
    QVERIFY2(back.ok(), back.status().ToString().c_str());
    QCOMPARE(back->width, 640);
    Shot(w, "wizard_camera_summary");
  }

  void rigFromCaptureFoldersWithProblemsReported() {
    pipeline::VirtualCalibrationSet set;
    set.views = 4;
    set.rig.camera = set.rig.camera.ScaledTo(640, 512);  // the standard lens at half the size
    const fs::path cal = dir_ / "cal";
    QVERIFY(pipeline::WriteVirtualCalibrationSet(cal.string(), set).ok());
    // One more folder with a missing frame: it is skipped with the file named.
    fs::copy(cal / "view_01", dir_ / "broken", fs::copy_options::recursive);
    fs::remove(dir_ / "broken" / "frame_004.png");
    QStringList folders;
    for (int i = 0; i < 4; ++i) folders << QString::fromStdString((cal / cv::format("view_%02d", i)).string());
    folders << QString::fromStdString((dir_ / "broken").string());
    CalibrationWizard w(CalibrationWizard::Kind::kRig);
    w.show();
    QVERIFY(QTest::qWaitForWindowExposed(&w));
    w.next();
    w.useFolders(folders);
    QSignalSpy changed(&w, &CalibrationWizard::viewsChanged);
    w.next();  // the views page loads the folders
    QVERIFY(changed.wait(120000));
    QCOMPARE(w.viewCount(), 4);
    QCOMPARE(w.skippedSources().size(), 1);
    QVERIFY2(w.skippedSources()[0].contains("frame_004.png"), qPrintable(w.skippedSources()[0]));
    Shot(w, "wizard_rig_views");
    w.next();
    QSignalSpy solved(&w, &CalibrationWizard::solved);
    w.solve();
    QVERIFY(solved.wait(60000));
    const auto& r = *w.rigResult();
    const double dt = (r.rig.projector_from_camera.translation - set.rig.projector_from_camera.translation).norm();
    qInfo("rig: camera %.4f, projector %.4f, stereo %.4f px; translation error %.3f mm", r.camera.rms_px,
          r.projector.rms_px, r.stereo.rms_px, dt);
    QVERIFY(r.stereo.rms_px < 0.3);
    QVERIFY(dt < 1.5);
    Shot(w, "wizard_rig_solve");
    // Too few views: a clear message, the wizard stays usable.
    w.removeView(0);
    w.removeView(0);
    QSignalSpy failed(&w, &CalibrationWizard::failed);
    w.solve();
    QCOMPARE(failed.count(), 1);
    QVERIFY(w.lastError().contains("too few views"));
  }

  // Real captures (SLStudio) in folder mode, with the OpenCV re-run's models: no worse than it.
  void rigOnRealCapturesWhenPresent() {
    const char* env = std::getenv("FRINGE_DATA_DIR");
    const fs::path data = fs::path(env ? env : FRINGE_SHARED_DATA_DIR) / "procam_slstudio";
    if (!fs::exists(data / "calseq1" / "frameSeq_00.png")) QSKIP("real data not found (set FRINGE_DATA_DIR)");
    QStringList folders;
    for (int s : {1, 4, 5}) {
      const fs::path src = data / ("calseq" + std::to_string(s));
      auto files = [&](int a, int b) {
        nlohmann::json f = nlohmann::json::array();
        for (int i = a; i < b; ++i) f.push_back((src / cv::format("frameSeq_%02d.png", i)).string());
        return f;
      };
      const nlohmann::json shifts = {0.0, -2 * M_PI / 3, -4 * M_PI / 3};
      auto group = [&](const char* dir, double pitch, int a) {
        return nlohmann::json{{"type", "phase_shift"}, {"direction", dir}, {"pitch_px", pitch}, {"steps", 3},
                              {"shifts_rad", shifts}, {"files", files(a, a + 3)}};
      };
      const nlohmann::json seq = {{"projector", {{"width", 1824}, {"height", 1140}}},
                                  {"groups", {group("vertical", 114, 0), group("vertical", 1824, 3),
                                              group("horizontal", 71.25, 6), group("horizontal", 1140, 9)}}};
      const fs::path d = dir_ / ("calseq" + std::to_string(s));
      fs::create_directories(d);
      std::ofstream(d / "sequence.json") << seq.dump();
      folders << QString::fromStdString(d.string());
    }
    std::ifstream in(data / "opencv_recomputed_reference.json");
    const auto ref = nlohmann::json::parse(in)["subset_saved_here_calseq_1_4_5"];
    CalibrationWizard w(CalibrationWizard::Kind::kRig);
    w.show();
    QVERIFY(w.setBoardSpec("chessboard:13x9:10mm"));
    w.next();
    w.useFolders(folders);
    QSignalSpy changed(&w, &CalibrationWizard::viewsChanged);
    w.next();
    QVERIFY(changed.wait(120000));
    QCOMPARE(w.viewCount(), 3);
    w.next();
    w.setModels(calib::DistortionModel::kK1, true, true, calib::DistortionModel::kK1K2P1P2, true, false);
    QSignalSpy solved(&w, &CalibrationWizard::solved);
    w.solve();
    QVERIFY(solved.wait(60000));
    const auto& r = *w.rigResult();
    qInfo("real captures: camera %.4f (OpenCV %.4f), projector %.4f (%.4f), stereo %.4f (%.4f) px", r.camera.rms_px,
          ref["cam_error"].get<double>(), r.projector.rms_px, ref["proj_error"].get<double>(), r.stereo.rms_px,
          ref["stereo_error"].get<double>());
    QVERIFY(r.camera.rms_px <= ref["cam_error"].get<double>() + 5e-4);
    QVERIFY(r.projector.rms_px <= ref["proj_error"].get<double>() + 5e-4);
    QVERIFY(r.stereo.rms_px <= ref["stereo_error"].get<double>() + 5e-4);
  }

  // The omnidirectional model through the wizard, as a user does it: the lens chosen on the Source
  // page, the real mirror-camera images (../shared/data/omni_catadioptric_vmr), the Taylor degree on
  // the Solve page, the result saved as an omni YAML.
  // The omni lens on the virtual scanner: the camera becomes the virtual 185° fisheye. A user
  // places the board around the image circle out to its rim (the pose's z goes below 20 mm), the
  // board is found bent, the Taylor model solves, and the summary compares its rays with the lens.
  void omniCameraOnTheVirtualFisheye() {
    CalibrationWizard w(CalibrationWizard::Kind::kCamera);
    w.resize(1100, 760);
    w.show();
    QVERIFY(QTest::qWaitForWindowExposed(&w));
    QVERIFY(w.setBoardSpec("chessboard:9x6:25mm"));
    w.next();
    w.useVirtualScanner();
    w.findChild<QComboBox*>("lens")->setCurrentIndex(1);
    QCOMPARE(w.model()->virtualPose(), ui::CalibrationModel::DefaultPose(ui::CalibrationModel::Lens::kOmni));
    w.next();
    QCOMPARE(w.currentId(), static_cast<int>(CalibrationWizard::kViewsPage));
    QTRY_VERIFY_WITH_TIMEOUT(w.previewHasBoard(), 30000);
    QSignalSpy changed(&w, &CalibrationWizard::viewsChanged);
    // Board centres θ off the axis at azimuth φ, 280 mm away, facing the camera and then tilted.
    auto place = [&](double theta_deg, double azimuth_deg, double tilt_deg) {
      const double t = theta_deg * M_PI / 180, f = azimuth_deg * M_PI / 180, d = 280;
      const Eigen::Vector3d c(d * std::sin(t) * std::cos(f), d * std::sin(t) * std::sin(f), d * std::cos(t));
      const double yaw = std::atan2(c.x(), c.z()) * 180 / M_PI, pitch = -std::asin(c.y() / d) * 180 / M_PI;
      w.setVirtualPose(c.x(), c.y(), c.z(), yaw + tilt_deg, pitch + 0.5 * tilt_deg, 10);
    };
    // A board cut by the image circle's rim is refused, with what to do (its corners there could
    // be the rim's edge: a grid shifted by a column).
    place(82, 300, 0);
    w.captureView();
    QVERIFY(changed.wait(60000));
    QCOMPARE(w.viewCount(), 0);
    QVERIFY2(w.lastError().contains("rim") || w.lastError().contains("hidden"), qPrintable(w.lastError()));
    const double views[][3] = {{12, 0, 25},   {35, 30, -20},  {40, 150, 20}, {45, 260, -20}, {58, 80, 20},
                               {60, 200, -15}, {62, 330, 15}, {64, 120, -10}, {62, 20, 10},  {60, 245, -10}};
    for (const auto& v : views) {
      place(v[0], v[1], v[2]);
      const int before = w.viewCount();
      w.captureView();
      QVERIFY(changed.wait(60000));
      QVERIFY2(w.viewCount() == before + 1, qPrintable(QString("view %1: %2").arg(before).arg(w.lastError())));
    }
    const auto polar = w.model()->views().PolarCoverage();
    qInfo("virtual fisheye coverage: %.0f%% of the rings x sectors", 100 * polar.covered_fraction);
    Shot(w, "wizard_fisheye_views");
    w.next();
    w.findChild<QComboBox*>("omniDegree")->setCurrentText("4");
    QSignalSpy solved(&w, &CalibrationWizard::solved);
    w.solve();
    QVERIFY(solved.wait(120000));
    const auto& o = *w.model()->omniResult();
    const geometry::EquidistantFisheye lens = pipeline::VirtualFisheye();
    const geometry::RayAgreement a = geometry::CompareRays(o.camera, lens, lens.xc, lens.yc, 0, 0.97 * lens.k * lens.max_theta);
    qInfo("wizard fisheye: RMS %.4f px over %d views, centre (%.2f, %.2f) vs (%.2f, %.2f); rays to 90 deg: mean %.4f, "
          "worst %.4f deg", o.rms_px, o.ViewsUsed(), o.camera.xc, o.camera.yc, lens.xc, lens.yc, a.mean_deg, a.worst_deg);
    // Measured: RMS 0.102 px, the centre 0.09 px off, rays 0.028° on average and 0.078° at worst
    // out to 90° (corners about 0.1 px from the truth: 2×2 samples per pixel, 1 DN of noise).
    QCOMPARE(o.ViewsUsed(), 10);
    QVERIFY(o.rms_px < 0.2);
    QVERIFY(std::hypot(o.camera.xc - lens.xc, o.camera.yc - lens.yc) < 0.5);
    QVERIFY(a.worst_deg < 0.15);
    w.next();
    QVERIFY(w.model()->summaryText().contains("the exact lens: equidistant 185"));
    Shot(w, "wizard_fisheye_summary");
    w.setDiscardPrompt([] { return true; });
  }

  // The omni lens with a live camera (the 185° fisheye as a camera the board is moved in front
  // of): the live image follows the board while the Views page shows, each Capture keeps its
  // frame as a file, a board out of view is kept among the skipped images, a camera that fails
  // says so and keeps the views, and the views calibrate the lens.
  void omniCameraCapturedLive() {
    const calib::BoardSpec board = *calib::BoardSpec::Parse("chessboard:9x6:25mm");
    const auto lens = std::make_shared<const geometry::EquidistantFisheye>(pipeline::VirtualFisheye());
    auto camera = std::make_shared<MovingBoardCamera>(lens, board);
    // Board centres θ off the axis at azimuth φ, 280 mm away, facing the camera and then tilted.
    auto place = [&](double theta_deg, double azimuth_deg, double tilt_deg) {
      const double t = theta_deg * M_PI / 180, f = azimuth_deg * M_PI / 180, d = 280;
      const Eigen::Vector3d c(d * std::sin(t) * std::cos(f), d * std::sin(t) * std::sin(f), d * std::cos(t));
      const double yaw = std::atan2(c.x(), c.z()) * 180 / M_PI, pitch = -std::asin(c.y() / d) * 180 / M_PI;
      camera->MoveBoard(ui::CalibrationModel::BoardFromPose(board, {c.x(), c.y(), c.z(), yaw + tilt_deg, pitch + 0.5 * tilt_deg, 10}));
    };
    place(12, 0, 25);
    const fs::path keep = dir_ / "live";
    CalibrationWizard w(CalibrationWizard::Kind::kCamera);
    w.resize(1100, 760);
    w.show();
    QVERIFY(QTest::qWaitForWindowExposed(&w));
    QVERIFY(w.setBoardSpec("chessboard:9x6:25mm"));
    ui::CalibrationModel::LiveDevice device;
    device.description = "test camera (185° fisheye)";
    device.keep_dir = QString::fromStdString(keep.string());
    device.open = [camera]() -> base::StatusOr<devices::DeviceSet> {
      devices::DeviceSet set;
      set.camera = camera;
      return set;
    };
    w.offerDevice(device);
    w.next();
    // The Source page offers the camera; the user picks it and the omni lens.
    auto* source = w.findChild<QRadioButton*>("deviceSource");
    QVERIFY(source && source->isVisible());
    QVERIFY(source->text().contains("test camera"));
    QTest::mouseClick(source, Qt::LeftButton, {}, QPoint(8, source->height() / 2));  // on its indicator
    QVERIFY(w.model()->deviceSource());
    QCOMPARE(w.findChild<QLineEdit*>("keepDir")->text(), device.keep_dir);
    w.findChild<QComboBox*>("lens")->setCurrentIndex(1);
    Shot(w, "wizard_live_source");
    w.next();
    QCOMPARE(w.currentId(), static_cast<int>(CalibrationWizard::kViewsPage));
    // Live: frame after frame while the page shows, the board found in them.
    QSignalSpy preview(&w, &CalibrationWizard::previewUpdated);
    QTRY_VERIFY_WITH_TIMEOUT(preview.count() >= 3 && w.previewHasBoard(), 30000);
    QVERIFY(w.model()->previewCaption().startsWith("live: board found"));
    auto* capture = w.findChild<QPushButton*>("capture");
    QVERIFY(capture && capture->isVisible());
    QSignalSpy changed(&w, &CalibrationWizard::viewsChanged);
    auto capture_and_wait = [&] {
      const int before = changed.count();
      QTest::mouseClick(capture, Qt::LeftButton);
      return QTest::qWaitFor([&] { return changed.count() > before && !w.busy(); }, 60000);
    };
    const double views[][3] = {{12, 0, 25},   {35, 30, -20},  {40, 150, 20}, {45, 260, -20}, {58, 80, 20},
                               {60, 200, -15}, {62, 330, 15}, {64, 120, -10}};
    for (const auto& v : views) {
      place(v[0], v[1], v[2]);
      const int before = w.viewCount();
      QVERIFY(capture_and_wait());
      QVERIFY2(w.viewCount() == before + 1, qPrintable(QString("view %1: %2").arg(before).arg(w.lastError())));
    }
    // Each view is kept as the frame the camera gave.
    for (int i = 1; i <= 8; ++i) {
      const fs::path f = keep / cv::format("view_%02d.png", i);
      QVERIFY2(fs::exists(f), f.c_str());
      QCOMPARE(cv::imread(f.string(), cv::IMREAD_UNCHANGED).size(), cv::Size(lens->width, lens->height));
    }
    QCOMPARE(QString::fromStdString(w.view(0).name), QString::fromStdString((keep / "view_01.png").string()));
    // The board out of the camera's view: kept, among the images to fix by hand or drop.
    camera->MoveBoard(geometry::Rigid3(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0, 0, -3000)));
    QVERIFY(capture_and_wait());
    QCOMPARE(w.viewCount(), 8);
    QCOMPARE(w.model()->skippedImages(), QStringList{QString::fromStdString((keep / "view_09.png").string())});
    QVERIFY(fs::exists(keep / "view_09.png"));
    QVERIFY(w.findChild<QPushButton*>("fixByHand")->isVisible());
    // The camera fails: said so, the views stay, nothing is written; the live image says it too
    // and comes back with the camera.
    camera->SetFailing(true);
    QVERIFY(capture_and_wait());
    QVERIFY2(w.lastError().contains("not captured: camera: no frame"), qPrintable(w.lastError()));
    QCOMPARE(w.viewCount(), 8);
    QVERIFY(!fs::exists(keep / "view_10.png"));
    QTRY_VERIFY_WITH_TIMEOUT(w.model()->previewCaption().startsWith("camera: no frame"), 10000);
    place(62, 20, 10);
    camera->SetFailing(false);
    QTRY_VERIFY_WITH_TIMEOUT(w.previewHasBoard(), 30000);
    QVERIFY(capture_and_wait());
    QCOMPARE(w.viewCount(), 9);
    Shot(w, "wizard_live_camera");
    // Leaving the page stops the live image: once the capture in flight has ended, no other
    // comes for three of the loop's periods (it would re-capture within one).
    w.next();
    QCOMPARE(w.currentId(), static_cast<int>(CalibrationWizard::kSolvePage));
    QVERIFY(!w.model()->live());
    QTRY_VERIFY_WITH_TIMEOUT(!w.model()->previewBusy(), 10000);
    const int captured = camera->captures();
    QTest::qWait(3 * w.model()->live_interval_ms);
    QCOMPARE(camera->captures(), captured);
    w.findChild<QComboBox*>("omniDegree")->setCurrentText("4");
    QSignalSpy solved(&w, &CalibrationWizard::solved);
    w.solve();
    QVERIFY(solved.wait(120000));
    const auto& o = *w.model()->omniResult();
    const geometry::RayAgreement a = geometry::CompareRays(o.camera, *lens, lens->xc, lens->yc, 0, 0.97 * lens->k * lens->max_theta);
    qInfo("live fisheye: RMS %.4f px over %d views, centre (%.3f, %.3f) vs (%.3f, %.3f); rays to 90 deg: mean %.4f, "
          "worst %.4f deg", o.rms_px, o.ViewsUsed(), o.camera.xc, o.camera.yc, lens->xc, lens->yc, a.mean_deg, a.worst_deg);
    QCOMPARE(o.ViewsUsed(), 9);
    QVERIFY(o.rms_px < 0.2);
    QVERIFY(std::hypot(o.camera.xc - lens->xc, o.camera.yc - lens->yc) < 0.5);
    QVERIFY(a.worst_deg < 0.15);
    w.setDiscardPrompt([] { return true; });
  }

  // A board the finder misses (glare on a glossy board) among board images: the views
  // page offers to fix it by hand; four clicks on its outer corners, as a user makes them on the
  // shown image, add it with every corner where the truth has it.
  void omniSkippedImageFixedByHand() {
    const geometry::EquidistantFisheye lens = pipeline::VirtualFisheye();  // the lens of the camera the images came from
    const auto board = *calib::BoardSpec::Parse("chessboard:8x6:30mm");
    const auto object = board.ObjectPoints();
    const fs::path folder = dir_ / "fisheye_fix";
    fs::create_directories(folder);
    auto pose_at = [](double off_deg, double azimuth, double turn_deg, double distance) {
      const Eigen::Vector3d dir(std::sin(off_deg * M_PI / 180) * std::cos(azimuth), std::sin(off_deg * M_PI / 180) * std::sin(azimuth),
                                std::cos(off_deg * M_PI / 180));
      const Eigen::Vector3d z = dir, x = Eigen::Vector3d::UnitY().cross(z).normalized(), y = z.cross(x);
      Eigen::Matrix3d R;
      R << x, y, z;
      R = R * Eigen::AngleAxisd(turn_deg * M_PI / 180, Eigen::Vector3d::UnitY()).toRotationMatrix();
      return geometry::Rigid3(R, distance * dir - R * Eigen::Vector3d(3.5 * 30, 2.5 * 30, 0));
    };
    QStringList images;
    const geometry::Rigid3 poses[] = {pose_at(20, 0.3, 25, 260), pose_at(45, 2.4, -20, 240), pose_at(50, 4.2, 20, 230),
                                      pose_at(40, 0.6, 20, 200)};
    for (int i = 0; i < 4; ++i) {
      calib::BoardImageOptions bo;
      bo.supersampling = 2;
      bo.seed = 10 + i;
      if (i == 3) {  // the one the finder misses: glare over the middle of the board
        Eigen::Vector2d p, q;
        QVERIFY(lens.ProjectPoint(poses[i] * object[board.cols + 1], &p));
        QVERIFY(lens.ProjectPoint(poses[i] * object[board.cols * board.rows - board.cols - 2], &q));
        bo.glare_dn = 400, bo.glare_at = 0.5 * (p + q);
      }
      auto img = calib::RenderBoardImage(lens, board, poses[i], bo);
      QVERIFY(img.ok());
      const std::string path = (folder / ("board_" + std::to_string(i) + ".png")).string();
      QVERIFY(cv::imwrite(path, *img));
      images << QString::fromStdString(path);
    }
    CalibrationWizard w(CalibrationWizard::Kind::kCamera);
    w.resize(1100, 760);
    w.show();
    QVERIFY(QTest::qWaitForWindowExposed(&w));
    QVERIFY(w.setBoardSpec("chessboard:8x6:30mm"));
    w.next();
    w.findChild<QComboBox*>("lens")->setCurrentIndex(1);
    w.useFolders(images);
    QSignalSpy changed(&w, &CalibrationWizard::viewsChanged);
    w.next();
    QTRY_COMPARE_WITH_TIMEOUT(w.viewCount(), 3, 60000);
    QCOMPARE(w.model()->skippedImages(), QStringList{images[3]});
    auto* fix = w.findChild<QPushButton*>("fixByHand");
    QVERIFY(fix && fix->isVisible());
    QTest::mouseClick(fix, Qt::LeftButton);
    auto* live = w.findChild<ui::ImageOverlayView*>("liveView");
    QVERIFY(live && live->caption().contains("click the board's first corner"));
    std::vector<Eigen::Vector2d> truth(object.size());
    for (size_t i = 0; i < object.size(); ++i) QVERIFY(lens.ProjectPoint(poses[3] * object[i], &truth[i]));
    const int c = board.cols, r = board.rows;
    const Eigen::Vector2d outer[4] = {truth[0], truth[c - 1], truth[c * r - 1], truth[(r - 1) * c]};
    changed.clear();
    for (int k = 0; k < 4; ++k) {
      if (k == 3) Shot(w, "wizard_fix_by_hand");
      QTest::mouseClick(live, Qt::LeftButton, {}, live->WidgetPoint(outer[k]).toPoint());
    }
    QVERIFY(changed.wait(30000));
    QTRY_COMPARE_WITH_TIMEOUT(w.viewCount(), 4, 30000);
    QVERIFY(w.model()->skippedImages().isEmpty());
    QVERIFY(!fix->isVisible());
    const auto& v = w.model()->views().views().back();
    QCOMPARE(v.name, images[3].toStdString());
    QVERIFY(v.note.find("4 clicks") != std::string::npos);
    QVERIFY(v.camera.image.size() + 4 >= object.size());  // the glare's flat corners left out
    double worst = 0;
    // Numbered from the first click: each corner is where the truth has that board point.
    for (size_t i = 0; i < v.camera.image.size(); ++i) {
      Eigen::Vector2d t;
      QVERIFY(lens.ProjectPoint(poses[3] * v.camera.object[i], &t));
      worst = std::max(worst, (v.camera.image[i] - t).norm());
    }
    qInfo("fixed by hand: %zu corners, worst %.3f px from the truth (%s)", v.camera.image.size(), worst, v.note.c_str());
    QVERIFY(worst < 0.7);  // the corners under the glare
    w.setDiscardPrompt([] { return true; });
  }

  void omniCameraFromRealMirrorImages() {
    const char* env = std::getenv("FRINGE_DATA_DIR");
    const fs::path data = fs::path(env ? env : FRINGE_SHARED_DATA_DIR) / "omni_catadioptric_vmr";
    if (!fs::exists(data / "VMRImage0.jpg")) QSKIP("no omni_catadioptric_vmr data");
    CalibrationWizard w(CalibrationWizard::Kind::kCamera);
    w.resize(1100, 760);
    w.show();
    QVERIFY(QTest::qWaitForWindowExposed(&w));
    QVERIFY(w.setBoardSpec("chessboard:6x7:30mm"));
    w.next();
    auto* lens = w.findChild<QComboBox*>("lens");
    QVERIFY(lens && lens->isVisible());
    lens->setCurrentIndex(1);
    QCOMPARE(w.model()->lens(), ui::CalibrationModel::Lens::kOmni);
    QStringList images;
    for (int i = 0; i < 10; ++i) images << QString::fromStdString((data / ("VMRImage" + std::to_string(i) + ".jpg")).string());
    w.useFolders(images);
    QSignalSpy changed(&w, &CalibrationWizard::viewsChanged);
    w.next();
    QVERIFY(changed.wait(120000));
    QTRY_COMPARE_WITH_TIMEOUT(w.viewCount(), 10, 60000);
    // The coverage is over the image circle (rings x sectors around the mirror's centre).
    const auto polar = w.model()->views().PolarCoverage();
    QVERIFY(polar.polar && polar.rings == 3 && polar.sectors == 8);
    QVERIFY(std::hypot(polar.centre_x - 515.3, polar.centre_y - 382.3) < 25);
    qInfo("omni coverage: %.0f%% of the rings x sectors, empty: %zu", 100 * polar.covered_fraction, polar.empty.size());
    // The hint names the image circle's empty cells, and no pinhole tilt advice.
    QVERIFY(w.hintText().contains("image circle's"));
    QVERIFY(!w.hintText().contains("edge turned towards"));
    Shot(w, "wizard_omni_views");
    w.next();
    QCOMPARE(w.currentId(), static_cast<int>(CalibrationWizard::kSolvePage));
    auto* degree = w.findChild<QComboBox*>("omniDegree");
    QVERIFY(degree && degree->isVisible());
    QCOMPARE(degree->currentText(), QString("4"));
    // The automatic degree (held-out views): its chart appears beside the per-view errors.
    degree->setCurrentIndex(0);
    QSignalSpy solved(&w, &CalibrationWizard::solved);
    w.solve();
    QVERIFY(solved.wait(180000));
    const auto& o = *w.model()->omniResult();
    qInfo("wizard omni: degree %d, RMS %.4f px over %d views, centre (%.2f, %.2f)", o.camera.Degree(), o.rms_px, o.ViewsUsed(),
          o.camera.xc, o.camera.yc);
    QVERIFY(o.rms_px <= 0.5);
    QCOMPARE(o.ViewsUsed(), 10);
    QVERIFY(std::hypot(o.camera.xc - 515.323794, o.camera.yc - 382.294245) < 2.0);
    QVERIFY(o.degrees.size() >= 3);
    QVERIFY(w.findChild<QWidget*>("degreeChart")->isVisible());
    Shot(w, "wizard_omni_degrees");
    w.next();
    QVERIFY(w.model()->summaryText().contains("omni (Taylor"));
    const QString out = QString::fromStdString((dir_ / "omni_wizard.yaml").string());
    QVERIFY(w.model()->saveTo(out));
    auto back = geometry::ReadOmniCalibration(out.toStdString());
    QVERIFY(back.ok());
    QCOMPARE(back->Degree(), w.model()->omniResult()->camera.Degree());
    w.setDiscardPrompt([] { return true; });
  }

  // Next is enabled only when a page's work is done; an empty or wrong source says so and never
  // falls back to the virtual scanner.
  void nextWaitsForEachPagesWork() {
    CalibrationWizard w(CalibrationWizard::Kind::kCamera);
    w.show();
    QVERIFY(QTest::qWaitForWindowExposed(&w));
    auto* next = w.button(QWizard::NextButton);
    QVERIFY(!w.setBoardSpec("chessboard:7x7:20mm"));
    QVERIFY(!next->isEnabled());
    QVERIFY(w.setBoardSpec("chessboard:9x6:25mm"));
    QVERIFY(next->isEnabled());
    w.next();
    QCOMPARE(w.currentId(), static_cast<int>(CalibrationWizard::kSourcePage));
    w.useFolders({});
    QVERIFY(!next->isEnabled());
    QVERIFY(w.model()->sourceProblem().contains("Choose board images"));
    w.useFolders({"/nonexistent/board.png"});
    QVERIFY(!next->isEnabled());
    QVERIFY(w.model()->sourceProblem().contains("/nonexistent/board.png"));
    QVERIFY(!w.previewHasBoard());  // no stale virtual board shown as found
    w.useVirtualScanner();
    QVERIFY(next->isEnabled());
    w.next();
    QCOMPARE(w.currentId(), static_cast<int>(CalibrationWizard::kViewsPage));
    QVERIFY(!next->isEnabled());  // no views yet
    w.next();
    QCOMPARE(w.currentId(), static_cast<int>(CalibrationWizard::kViewsPage));
    QSignalSpy changed(&w, &CalibrationWizard::viewsChanged);
    const double poses[][6] = {{-40, 0, 700, 25, 0, 0}, {-40, 0, 720, -25, 0, 5}, {-60, 40, 680, 0, 25, -5}};
    for (const auto& p : poses) {
      w.setVirtualPose(p[0], p[1], p[2], p[3], p[4], p[5]);
      w.captureView();
      QVERIFY(changed.wait(60000));
      QVERIFY(next->isEnabled() == (w.viewCount() >= 3));
    }
    QCOMPARE(w.viewCount(), 3);
    QTRY_VERIFY(next->isEnabled());
    w.next();
    QCOMPARE(w.currentId(), static_cast<int>(CalibrationWizard::kSolvePage));
    QVERIFY(!next->isEnabled());  // not solved yet
    QSignalSpy solved(&w, &CalibrationWizard::solved);
    w.solve();
    QVERIFY(solved.wait(60000));
    QTRY_VERIFY(next->isEnabled());
    // Cancel with captured views asks first; "no" keeps the wizard open.
    int asked = 0;
    w.setDiscardPrompt([&] { ++asked; return false; });
    w.reject();
    QCOMPARE(asked, 1);
    QVERIFY(w.isVisible());
    w.setDiscardPrompt([&] { ++asked; return true; });
    w.reject();
    QCOMPARE(asked, 2);
    QVERIFY(!w.isVisible());
  }

  // Cancel during a solve stops it: no result, a clear message, and the wizard usable again.
  void cancelStopsARunningSolve() {
    pipeline::VirtualCalibrationSet set;
    set.views = 4;
    set.rig.camera = set.rig.camera.ScaledTo(640, 512);  // the standard lens at half the size
    const fs::path cal = dir_ / "cancel_cal";
    QVERIFY(pipeline::WriteVirtualCalibrationSet(cal.string(), set).ok());
    QStringList folders;
    for (int i = 0; i < 4; ++i) folders << QString::fromStdString((cal / cv::format("view_%02d", i)).string());
    CalibrationWizard w(CalibrationWizard::Kind::kRig);
    w.show();
    w.next();
    w.useFolders(folders);
    QSignalSpy changed(&w, &CalibrationWizard::viewsChanged);
    w.next();
    QVERIFY(changed.wait(120000));
    QTRY_VERIFY(!w.busy());
    w.next();
    w.setModels(calib::DistortionModel::kFull, false, false, calib::DistortionModel::kFull, false, false);
    QSignalSpy failed(&w, &CalibrationWizard::failed);
    QSignalSpy solved(&w, &CalibrationWizard::solved);
    QElapsedTimer t;
    w.solve();
    QVERIFY(w.busy());
    t.start();
    w.cancelSolve();
    QVERIFY(failed.wait(60000));
    qInfo("solve stopped %lld ms after Cancel", t.elapsed());  // reported, not asserted (machine load)
    QCOMPARE(solved.count(), 0);
    QVERIFY(w.lastError().contains("cancelled"));
    QVERIFY(!w.rigResult().has_value());
    QVERIFY(!w.button(QWizard::NextButton)->isEnabled());
    w.solve();  // and it solves afterwards
    QVERIFY(solved.wait(60000));
    w.setDiscardPrompt([] { return true; });
  }

 private:
  // Screenshots for a person to look at (build/tests/<name>.png).
  void Shot(QWidget& w, const char* name) {
    QCoreApplication::processEvents();  // what is pending is drawn first
    w.grab().save(QString(FRINGE_TEST_OUTPUT_DIR) + "/" + name + ".png");
  }
  fs::path dir_;
};

int main(int argc, char** argv) {
  fringe::test::UseQtPlatform("offscreen");
  QApplication app(argc, argv);
  CalibrationWizardTest t;
  return QTest::qExec(&t, argc, argv);
}

#include "calibration_wizard_test.moc"
