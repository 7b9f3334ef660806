#include "ui/vtk_view.h"

#include <QElapsedTimer>
#include <QMouseEvent>
#include <QOpenGLContext>
#include <QWheelEvent>
#include <vtkCallbackCommand.h>
#include <vtkCommand.h>
#include <vtkGenericOpenGLRenderWindow.h>
#include <vtkGenericRenderWindowInteractor.h>
#include <vtkInteractorStyleTrackballCamera.h>
#include <vtkOpenGLState.h>
#include <vtkRenderer.h>

namespace fringe::ui {

namespace {

// VTK asks the host to make its context current / whether it is current.
// QOpenGLWidget::makeCurrent() also rebinds the widget's framebuffer, which would pull the rug
// from under VTK in the middle of a render: only make the context current when it is not.
void OnMakeCurrent(vtkObject*, unsigned long, void* client, void*) {
  auto* view = static_cast<VtkView*>(client);
  if (QOpenGLContext::currentContext() != view->context()) view->makeCurrent();
}
void OnIsCurrent(vtkObject*, unsigned long, void* client, void* call) {
  auto* view = static_cast<VtkView*>(client);
  *static_cast<bool*>(call) = QOpenGLContext::currentContext() == view->context();
}
void OnSupportsOpenGL(vtkObject*, unsigned long, void*, void* call) {
  *static_cast<int*>(call) = 1;
}

}  // namespace

VtkView::VtkView(QWidget* parent) : QOpenGLWidget(parent) {
  setFocusPolicy(Qt::StrongFocus);
  setMouseTracking(false);
  setMinimumSize(320, 240);
  window_ = vtkSmartPointer<vtkGenericOpenGLRenderWindow>::New();
  interactor_ = vtkSmartPointer<vtkGenericRenderWindowInteractor>::New();
  interactor_->SetRenderWindow(window_);
  interactor_->EnableRenderOff();  // renders happen in paintGL only
  vtkNew<vtkInteractorStyleTrackballCamera> style;
  interactor_->SetInteractorStyle(style);
  scene_.AttachTo(window_);
  auto observe = [&](unsigned long event, void (*fn)(vtkObject*, unsigned long, void*, void*)) {
    vtkNew<vtkCallbackCommand> cb;
    cb->SetCallback(fn);
    cb->SetClientData(this);
    window_->AddObserver(event, cb);
  };
  observe(vtkCommand::WindowMakeCurrentEvent, OnMakeCurrent);
  observe(vtkCommand::WindowIsCurrentEvent, OnIsCurrent);
  observe(vtkCommand::WindowSupportsOpenGLEvent, OnSupportsOpenGL);
}

VtkView::~VtkView() {
  makeCurrent();
  window_->Finalize();
  doneCurrent();
}

void VtkView::initializeGL() {
  window_->SetOwnContext(false);
  // VTK renders into its own framebuffer; paintGL blits it into the widget's framebuffer.
  window_->SetFrameBlitModeToBlitToCurrent();
  window_->SetIsCurrent(true);
  window_->SetReadyForRendering(false);
  window_->SetMultiSamples(0);
  const qreal dpr = devicePixelRatioF();
  window_->SetSize(static_cast<int>(width() * dpr), static_cast<int>(height() * dpr));
  window_->OpenGLInitContext();
  interactor_->SetSize(static_cast<int>(width() * dpr), static_cast<int>(height() * dpr));
  interactor_->Initialize();
}

void VtkView::resizeGL(int w, int h) {
  const qreal dpr = devicePixelRatioF();
  window_->SetSize(static_cast<int>(w * dpr), static_cast<int>(h * dpr));
  interactor_->SetSize(static_cast<int>(w * dpr), static_cast<int>(h * dpr));
  interactor_->ConfigureEvent();
}

void VtkView::paintGL() {
  QElapsedTimer timer;
  timer.start();
  // Qt has made the context current and bound the widget's framebuffer; VTK renders into its
  // own framebuffer and, in BlitToCurrent mode, blits the result into the one bound here.
  window_->SetReadyForRendering(true);
  scene_.SyncOverlays();
  scene_.renderer()->ResetCameraClippingRange();
  vtkOpenGLState* state = window_->GetState();
  state->Reset();
  state->Push();
  window_->Render();
  state->Pop();
  window_->SetReadyForRendering(false);
  last_frame_ms_ = timer.nsecsElapsed() / 1e6;
}

void VtkView::Forward(unsigned long event, QMouseEvent* e) {
  const qreal dpr = devicePixelRatioF();
  interactor_->SetEventInformationFlipY(static_cast<int>(e->position().x() * dpr),
                                        static_cast<int>(e->position().y() * dpr),
                                        (e->modifiers() & Qt::ControlModifier) ? 1 : 0,
                                        (e->modifiers() & Qt::ShiftModifier) ? 1 : 0);
  interactor_->InvokeEvent(event, e);
  update();
}

void VtkView::mousePressEvent(QMouseEvent* e) {
  press_pos_ = e->pos();
  switch (e->button()) {
    case Qt::LeftButton: Forward(vtkCommand::LeftButtonPressEvent, e); break;
    case Qt::MiddleButton: Forward(vtkCommand::MiddleButtonPressEvent, e); break;
    case Qt::RightButton: Forward(vtkCommand::RightButtonPressEvent, e); break;
    default: break;
  }
}

void VtkView::mouseReleaseEvent(QMouseEvent* e) {
  switch (e->button()) {
    case Qt::LeftButton: Forward(vtkCommand::LeftButtonReleaseEvent, e); break;
    case Qt::MiddleButton: Forward(vtkCommand::MiddleButtonReleaseEvent, e); break;
    case Qt::RightButton: Forward(vtkCommand::RightButtonReleaseEvent, e); break;
    default: break;
  }
  // A click (not a drag) picks in the pick modes.
  if (e->button() == Qt::LeftButton && pick_mode_ != PickMode::kNone &&
      (e->pos() - press_pos_).manhattanLength() < 4) {
    pickAt(e->pos());
  }
}

void VtkView::mouseMoveEvent(QMouseEvent* e) { Forward(vtkCommand::MouseMoveEvent, e); }

void VtkView::wheelEvent(QWheelEvent* e) {
  const qreal dpr = devicePixelRatioF();
  interactor_->SetEventInformationFlipY(static_cast<int>(e->position().x() * dpr),
                                        static_cast<int>(e->position().y() * dpr));
  interactor_->InvokeEvent(e->angleDelta().y() > 0 ? vtkCommand::MouseWheelForwardEvent
                                                   : vtkCommand::MouseWheelBackwardEvent,
                           e);
  update();
}

viz::PickResult VtkView::pickAt(const QPoint& pos) {
  const qreal dpr = devicePixelRatioF();
  const int x = static_cast<int>(pos.x() * dpr);
  const int y = static_cast<int>((height() - 1 - pos.y()) * dpr);
  viz::PickResult r = scene_.Pick(x, y);
  if (r.scan < 0) return r;
  emit pointPicked(r.position[0], r.position[1], r.position[2], r.scan);
  if (pick_mode_ == PickMode::kMeasure) {
    if (auto d = scene_.AddMeasurePoint(r.position)) emit distanceMeasured(*d);
  } else {
    scene_.ClearMeasurement();  // one marker: the point just picked
    scene_.MarkPoint(r.position);
  }
  update();
  return r;
}

void VtkView::warmUp() {
  geometry::TriangleMesh warm;
  auto& v = warm.vertices;
  for (int i = 0; i < 4; ++i) {
    v.points.emplace_back(static_cast<float>(i % 2), static_cast<float>(i / 2), 500.0f);
    v.normals.emplace_back(0.f, 0.f, -1.f);
    v.colors.push_back({128, 128, 128});
    v.quality.push_back(1.0f);
  }
  v.width = 4;
  v.height = 1;
  warm.faces = {{0, 2, 1}, {1, 2, 3}};
  const int mesh_id = scene().AddScan(warm);
  warm.faces.clear();
  const int cloud_id = scene().AddScan(warm);
  grabView();
  scene().RemoveScan(mesh_id);
  scene().RemoveScan(cloud_id);
  scene().SetStandardView(viz::StandardView::kFront);
}

}  // namespace fringe::ui
