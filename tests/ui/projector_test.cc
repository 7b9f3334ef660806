// Projector window placement and pixel exactness on two screens, with Qt's offscreen platform
// and a screens file: a 1600x1000 desk monitor and a 1024x768 projector to its right (run with
// QT_QPA_PLATFORM=offscreen:configfile=tests/ui/two_screens.json).
#include <QApplication>
#include <QScreen>
#include <QSignalSpy>
#include <QTest>

#include <thread>

#include "tests/ui/platform.h"

#include "core/devices/device.h"
#include "core/patterns/sequence.h"
#include "ui/live_preview.h"
#include "ui/projector_window.h"

using namespace fringe;

namespace {

// A camera that sees black (the projector's content does not matter here).
class BlackCamera : public devices::Camera {
 public:
  devices::CameraInfo Info() const override { return {"black", 64, 48, 8}; }
  base::Status Capture(cv::Mat* frame) override {
    *frame = cv::Mat(48, 64, CV_8UC1, cv::Scalar(0));
    return base::Status::Ok();
  }
};

// Long enough that only an interrupt can end a wait within a test's run.
constexpr int kNoTimeoutMs = 600000;

}  // namespace

class ProjectorTest : public QObject {
  Q_OBJECT
 private slots:
  void listsEveryScreenWithResolutionAndPosition() {
    const auto screens = ui::ListScreens();
    QCOMPARE(screens.size(), 2);
    QCOMPARE(screens[1].device_size, QSize(1024, 768));
    QCOMPARE(screens[1].geometry.topLeft(), QPoint(1600, 0));
    QVERIFY(screens[1].Label().contains("1024x768 at (1600, 0)"));
  }

  void fullScreenOnTheProjectorDrawsThePatternExactly() {
    ui::ProjectorWindow w;
    QScreen* projector = QGuiApplication::screens().at(1);
    w.placeOn(projector);
    QVERIFY(!w.isPreview());
    QVERIFY(w.windowFlags() & Qt::FramelessWindowHint);
    QCOMPARE(w.cursor().shape(), Qt::BlankCursor);
    QCOMPARE(w.geometry(), projector->geometry());
    auto seq = patterns::PatternSequence::MultiFrequency(1024, 768, patterns::Direction::kVertical, {64, 1024}, 3);
    seq.AddGrayCodeForPitch(patterns::Direction::kHorizontal, 48);
    QSignalSpy presented(&w, &ui::ProjectorWindow::framePresented);
    for (int frame : {0, 4, 7}) {
      w.showFrame(seq, frame);
      QVERIFY(presented.wait(5000));
      QCOMPARE(presented.takeLast().at(0).toInt(), frame);
      const QImage shown = w.grab().toImage().convertToFormat(QImage::Format_Grayscale8);
      QCOMPARE(shown.size(), QSize(1024, 768));
      const cv::Mat expected = seq.Render(frame, 8);
      int wrong = 0;
      for (int y = 0; y < 768; ++y) {
        const uchar* row = shown.constScanLine(y);
        for (int x = 0; x < 1024; ++x) wrong += row[x] != expected.at<uint8_t>(y, x);
      }
      QCOMPARE(wrong, 0);
    }
  }

  // The GUI thread waiting for the thread that shows (here: a join) cannot present the frame that
  // thread waits for; Interrupt() must end that wait, not the projector's timeout.
  void anInterruptedShowReturnsWhileTheGuiThreadWaitsForIt() {
    ui::ProjectorWindow w;
    w.placeOn(QGuiApplication::screens().at(1));
    QVERIFY(QTest::qWaitForWindowExposed(&w));
    const auto seq = patterns::PatternSequence::MultiFrequency(1024, 768, patterns::Direction::kVertical, {64}, 3);
    auto projector = ui::MakeWindowProjector(&w, 1024, 768, nullptr, kNoTimeoutMs);
    base::Status shown;
    std::thread worker([&] { shown = projector->Show(seq, 0); });
    std::this_thread::sleep_for(std::chrono::milliseconds(100));  // usually waiting by now; either way it must end
    projector->Interrupt();
    worker.join();  // no events processed meanwhile: the frame was never presented
    QCOMPARE(shown.code(), base::StatusCode::kCancelled);
    QCOMPARE(projector->Show(seq, 1).code(), base::StatusCode::kCancelled);  // and stays so
    QCOMPARE(w.presentedCount(), quint64(0));
  }

  // The studio stops the preview of a real camera (to measure latency or open another camera)
  // while its worker waits for the projector window: stop() returns without a failure.
  void stoppingThePreviewInterruptsAWorkerWaitingForTheWindow() {
    ui::ProjectorWindow w;
    w.placeOn(QGuiApplication::screens().at(1));
    QVERIFY(QTest::qWaitForWindowExposed(&w));
    QPointer<ui::ProjectorWindow> window(&w);
    ui::LivePreview preview;
    QSignalSpy failed(&preview, &ui::LivePreview::failed);
    preview.start([window]() -> base::StatusOr<devices::DeviceSet> {
      devices::DeviceSet set;
      set.camera = std::make_shared<BlackCamera>();
      set.projector = ui::MakeWindowProjector(window, 1024, 768, nullptr, kNoTimeoutMs);
      return set;
    }, patterns::PatternSequence::MultiFrequency(1024, 768, patterns::Direction::kVertical, {64}, 3), {});
    QVERIFY(QTest::qWaitFor([&] { return w.presentedCount() >= 2; }, 10000));  // the preview runs
    preview.stop();  // from the GUI thread, without returning to the event loop
    QVERIFY(!preview.running());
    QTest::qWait(50);
    QCOMPARE(failed.count(), 0);
  }

  void withOneScreenItIsAPreview() {
    ui::ProjectorWindow w;
    w.placeOn(nullptr);
    QVERIFY(w.isPreview());
    QVERIFY(!(w.windowFlags() & Qt::FramelessWindowHint));
  }
};

int main(int argc, char** argv) {
  // Two offscreen screens, whatever the environment says.
  fringe::test::UseQtPlatform("offscreen:configfile=" FRINGE_TEST_SOURCE_DIR "/ui/two_screens.json");
  QApplication app(argc, argv);
  ProjectorTest t;
  return QTest::qExec(&t, argc, argv);
}
#include "projector_test.moc"
