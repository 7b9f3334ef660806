// Projector window placement and pixel exactness on two screens, with Qt's offscreen platform
// and a screens file: a 1600x1000 desk monitor and a 1024x768 projector to its right (run with
// QT_QPA_PLATFORM=offscreen:configfile=tests/ui/two_screens.json).
#include <QApplication>
#include <QScreen>
#include <QSignalSpy>
#include <QApplication>
#include <QTest>

#include "tests/ui/platform.h"

#include "core/patterns/sequence.h"
#include "ui/projector_window.h"

using namespace fringe;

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
