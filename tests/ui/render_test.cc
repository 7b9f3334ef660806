// Rendering baselines: a known mesh in the studio's 3D view (the Qt host) and in the VTK scene
// rendered offscreen, compared with committed images. Threshold: mean absolute difference below
// 2 DN and under 1% of pixels off by more than 48 DN (Mesa versions differ in rasterisation
// details at edges). On mismatch the actual image is written next to the test output
// (<build>/tests/<name>.actual.png) for inspection; FRINGE_UPDATE_BASELINES=1 rewrites baselines.
#include <QApplication>

#include "tests/ui/platform.h"
#include <QSurfaceFormat>
#include <QTest>
#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <cstring>

#include "core/mesh/mesh_io.h"
#include "core/sim/presets.h"
#include "ui/vtk_view.h"

using namespace fringe;

namespace {

geometry::TriangleMesh Relief() {
  auto m = mesh::ReadPly(sim::ResourceDir() + "/meshes/relief.ply");
  return m.ok() ? *m : geometry::TriangleMesh{};
}

QString CompareWithBaseline(const cv::Mat& rgb, const std::string& name) {
  const std::string baseline = std::string(FRINGE_BASELINE_DIR) + "/" + name + ".png";
  const std::string actual = std::string(FRINGE_TEST_OUTPUT_DIR) + "/" + name + ".actual.png";
  cv::Mat bgr;
  cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
  if (qEnvironmentVariableIsSet("FRINGE_UPDATE_BASELINES")) cv::imwrite(baseline, bgr);
  const cv::Mat ref = cv::imread(baseline, cv::IMREAD_COLOR);
  if (ref.empty() || ref.size() != bgr.size()) {
    cv::imwrite(actual, bgr);
    return QString("baseline %1 missing or of another size; actual written to %2")
        .arg(QString::fromStdString(baseline), QString::fromStdString(actual));
  }
  cv::Mat diff;
  cv::absdiff(ref, bgr, diff);
  const double mean = cv::mean(diff.reshape(1))[0];
  cv::Mat grey;
  cv::cvtColor(diff, grey, cv::COLOR_BGR2GRAY);
  const double big = cv::countNonZero(grey > 48) / static_cast<double>(grey.total());
  if (mean >= 2.0 || big >= 0.01) {
    cv::imwrite(actual, bgr);
    return QString("%1 differs from its baseline: mean %2 DN, %3% pixels > 48 DN; actual written to %4")
        .arg(QString::fromStdString(name)).arg(mean).arg(100 * big).arg(QString::fromStdString(actual));
  }
  return {};
}

}  // namespace

class RenderTest : public QObject {
  Q_OBJECT
 private slots:
  void qtHostRendersTheReliefLikeTheBaseline() {
    const auto mesh = Relief();
    QVERIFY(!mesh.faces.empty());
    ui::VtkView view;
    view.resize(640, 480);
    view.scene().SetShowAxes(true);
    view.scene().AddScan(mesh);
    view.scene().SetStandardView(viz::StandardView::kIsometric);
    view.show();
    QVERIFY(QTest::qWaitForWindowExposed(&view));
    const QImage img = view.grabView().convertToFormat(QImage::Format_RGB888);
    QCOMPARE(img.size(), QSize(640, 480));
    cv::Mat rgb(img.height(), img.width(), CV_8UC3);
    for (int y = 0; y < img.height(); ++y) std::memcpy(rgb.ptr(y), img.constScanLine(y), 640 * 3);
    const QString why = CompareWithBaseline(rgb, "view_relief_iso");
    // Not blank: the relief covers a good part of the view.
    cv::Mat grey;
    cv::cvtColor(rgb, grey, cv::COLOR_RGB2GRAY);
    cv::Scalar mean, stddev;
    cv::meanStdDev(grey, mean, stddev);
    QVERIFY2(stddev[0] > 10, "the view looks blank");
    QVERIFY2(why.isEmpty(), qPrintable(why));
  }

  void offscreenSceneMatchesItsBaselineAndPicks() {
    viz::SceneView scene;
    const int id = scene.AddScan(Relief());
    scene.SetColorMode(id, viz::ColorMode::kDepth);
    scene.SetShowGrid(true);
    scene.SetStandardView(viz::StandardView::kFront);
    const cv::Mat rgb = scene.RenderImage(640, 480);
    QCOMPARE(rgb.cols, 640);
    const QString why = CompareWithBaseline(rgb, "scene_relief_front_depth");
    QVERIFY2(why.isEmpty(), qPrintable(why));
    QVERIFY(scene.BoundsReadout().find("bbox 180.0 x 135.0") == 0);
    // Picking the centre of a front view hits the relief; two picks measure a distance.
    const viz::PickResult p = scene.Pick(320, 240);
    QCOMPARE(p.scan, id);
    QVERIFY(std::abs(p.position[0]) < 10 && std::abs(p.position[1]) < 10);
    QVERIFY(!scene.AddMeasurePoint({0, 0, 0}).has_value());
    const auto d = scene.AddMeasurePoint({3, 4, 0});
    QVERIFY(d.has_value());
    QCOMPARE(*d, 5.0);
    QCOMPARE(scene.MarkerCount(), 2);  // both ends are marked
    // Hiding the scan: its colour bar goes, the bounds readout empties.
    QVERIFY(scene.ColorBar().has_value());
    QCOMPARE(scene.ColorBar()->title, std::string("Z mm"));
    scene.ClearMeasurement();
    QCOMPARE(scene.MarkerCount(), 0);
    scene.SetVisible(id, false);
    QVERIFY(!scene.ColorBar().has_value());
    QCOMPARE(scene.BoundsReadout(), std::string());
    scene.SetVisible(id, true);
    scene.SetColorMode(id, viz::ColorMode::kSolid);
    QVERIFY(!scene.ColorBar().has_value());
  }

  // Points and wireframe draw the same mesh with less ink than the surface, and still draw it.
  void representationsDrawTheMeshDifferently() {
    viz::SceneView scene;
    const int id = scene.AddScan(Relief());
    scene.SetColorMode(id, viz::ColorMode::kSolid);
    scene.SetShowAxes(false);
    scene.SetStandardView(viz::StandardView::kFront);
    auto covered = [&](viz::Representation r) {
      scene.SetRepresentation(r);
      cv::Mat grey;
      cv::cvtColor(scene.RenderImage(320, 240), grey, cv::COLOR_RGB2GRAY);
      // The background is a dark gradient (< 110); the solid colour is light grey.
      return cv::countNonZero(grey > 120) / static_cast<double>(grey.total());
    };
    const double surface = covered(viz::Representation::kSurface);
    const double points = covered(viz::Representation::kPoints);
    const double wire = covered(viz::Representation::kWireframe);
    qInfo("covered: surface %.3f, points %.3f, wireframe %.3f", surface, points, wire);
    QVERIFY2(surface > 0.2, qPrintable(QString::number(surface)));
    QVERIFY2(points > 0.01 && points < surface, qPrintable(QString("%1 vs %2").arg(points).arg(surface)));
    QVERIFY2(wire > 0.01 && wire <= surface, qPrintable(QString("%1 vs %2").arg(wire).arg(surface)));
    QCOMPARE(scene.GetRepresentation(), viz::Representation::kWireframe);
  }
};

int main(int argc, char** argv) {
  fringe::test::UseQtPlatform("xcb");
  QSurfaceFormat f;
  f.setVersion(3, 2);
  f.setProfile(QSurfaceFormat::CoreProfile);
  f.setDepthBufferSize(24);
  f.setStencilBufferSize(8);
  QSurfaceFormat::setDefaultFormat(f);
  QApplication app(argc, argv);
  RenderTest t;
  return QTest::qExec(&t, argc, argv);
}

#include "render_test.moc"
