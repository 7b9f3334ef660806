#pragma once
// The 3D view: a QOpenGLWidget that hosts a vtkGenericOpenGLRenderWindow (Debian's VTK Qt module
// is built against Qt5, so the project hosts VTK itself). Mouse and keyboard go to a
// vtkGenericRenderWindowInteractor with a trackball-camera style; rendering happens only in
// paintGL, inside Qt's context.

#include <QOpenGLWidget>
#include <vtkSmartPointer.h>

#include <optional>

#include "ui/viz/scene_view.h"

class vtkGenericOpenGLRenderWindow;
class vtkGenericRenderWindowInteractor;

namespace fringe::ui {

class VtkView : public QOpenGLWidget {
  Q_OBJECT

 public:
  enum class PickMode { kNone, kPoint, kMeasure };

  explicit VtkView(QWidget* parent = nullptr);
  ~VtkView() override;

  viz::SceneView& scene() { return scene_; }
  void setPickMode(PickMode mode) { pick_mode_ = mode; }
  PickMode pickMode() const { return pick_mode_; }
  /// Picks at a widget position (logical pixels, origin top left) as a click would.
  viz::PickResult pickAt(const QPoint& pos);
  /// The frame as the user sees it (renders if needed).
  QImage grabView() { return grabFramebuffer(); }
  /// Creates the OpenGL context and compiles VTK's shaders for scan-like data (a tiny mesh and
  /// cloud, drawn once and removed): Mesa's llvmpipe JIT-compiles each shader variant in
  /// 0.1–0.2 s, which would otherwise stall the GUI thread when the first scan appears.
  void warmUp();
  /// Duration of the last render in milliseconds.
  double lastFrameMs() const { return last_frame_ms_; }

 signals:
  void pointPicked(double x, double y, double z, int scan);
  void distanceMeasured(double mm);

 protected:
  void initializeGL() override;
  void resizeGL(int w, int h) override;
  void paintGL() override;
  void mousePressEvent(QMouseEvent* e) override;
  void mouseReleaseEvent(QMouseEvent* e) override;
  void mouseMoveEvent(QMouseEvent* e) override;
  void wheelEvent(QWheelEvent* e) override;

 private:
  void Forward(unsigned long event, QMouseEvent* e);

  viz::SceneView scene_;
  vtkSmartPointer<vtkGenericOpenGLRenderWindow> window_;
  vtkSmartPointer<vtkGenericRenderWindowInteractor> interactor_;
  PickMode pick_mode_ = PickMode::kNone;
  QPoint press_pos_;
  double last_frame_ms_ = 0;
};

}  // namespace fringe::ui
