#include "ui/projector_window.h"

#include <QGuiApplication>
#include <QKeyEvent>
#include <QOpenGLContext>
#include <QOpenGLWidget>
#include <QPainter>
#include <QScreen>
#include <QTimer>
#include <QVBoxLayout>
#include <QWindow>

#include <condition_variable>
#include <mutex>

namespace fringe::ui {

QString ScreenInfo::Label() const {
  return QString("%1  %2x%3 at (%4, %5)")
      .arg(name)
      .arg(device_size.width())
      .arg(device_size.height())
      .arg(geometry.x())
      .arg(geometry.y());
}

QList<ScreenInfo> ListScreens() {
  QList<ScreenInfo> out;
  for (QScreen* s : QGuiApplication::screens()) {
    ScreenInfo i;
    i.name = s->name();
    i.geometry = s->geometry();
    i.device_size = (QSizeF(s->geometry().size()) * s->devicePixelRatio()).toSize();
    out.push_back(i);
  }
  return out;
}

namespace {

// OpenGL windows need a platform that provides contexts (not Qt's offscreen or minimal ones).
bool PlatformHasOpenGL() {
  static const bool has = [] {
    const QString platform = QGuiApplication::platformName();
    if (platform == "offscreen" || platform == "minimal") return false;
    QOpenGLContext context;
    return context.create();
  }();
  return has;
}

}  // namespace

// Draws with QPainter on OpenGL; a frame counts as presented when the swap carrying it returned.
class ProjectorCanvasGl : public QOpenGLWidget {
 public:
  explicit ProjectorCanvasGl(ProjectorWindow* owner) : QOpenGLWidget(owner), owner_(owner) {
    connect(this, &QOpenGLWidget::frameSwapped, this, [this] { owner_->Presented(owner_->painted_serial_); });
  }

 protected:
  void paintGL() override {
    QPainter p(this);
    owner_->Paint(p, size(), devicePixelRatioF());
    owner_->painted_serial_ = owner_->serial_;
  }

 private:
  ProjectorWindow* owner_;
};

// Without OpenGL: presented once painted and the backing store flushed (the next event-loop turn).
class ProjectorCanvasRaster : public QWidget {
 public:
  explicit ProjectorCanvasRaster(ProjectorWindow* owner) : QWidget(owner), owner_(owner) {
    setAttribute(Qt::WA_OpaquePaintEvent);
  }

 protected:
  void paintEvent(QPaintEvent*) override {
    QPainter p(this);
    owner_->Paint(p, size(), devicePixelRatioF());
    const quint64 serial = owner_->painted_serial_ = owner_->serial_;
    QTimer::singleShot(0, this, [this, serial] { owner_->Presented(serial); });
  }

 private:
  ProjectorWindow* owner_;
};

ProjectorWindow::ProjectorWindow(QWidget* parent) : QWidget(parent, Qt::Window) {
  setWindowTitle("Fringe Studio — projector");
  gl_ = PlatformHasOpenGL();
  if (gl_) canvas_ = new ProjectorCanvasGl(this);
  else canvas_ = new ProjectorCanvasRaster(this);
  auto* layout = new QVBoxLayout(this);
  layout->setContentsMargins(0, 0, 0, 0);
  layout->addWidget(canvas_);
  resize(512, 384);
  connect(qApp, &QGuiApplication::screenRemoved, this, [this](QScreen* s) {
    if (s == screen_ || screen_.isNull()) {
      if (isVisible() && !preview_) close();  // patterns must not land on whatever screen is left
    }
  });
}

QString ProjectorWindow::presentationMode() const { return gl_ ? "frame swaps" : "paint events"; }

void ProjectorWindow::placeOn(QScreen* screen) {
  const bool several = QGuiApplication::screens().size() > 1;
  preview_ = !(screen && several);
  screen_ = screen;
  if (preview_) {
    setWindowFlags(Qt::Window);
    unsetCursor();
    if (screen) setScreen(screen);
    showNormal();
    return;
  }
  setWindowFlags(Qt::Window | Qt::FramelessWindowHint | Qt::WindowStaysOnTopHint);
  setCursor(Qt::BlankCursor);
  setScreen(screen);
  setGeometry(screen->geometry());
  showFullScreen();
  if (windowHandle()) windowHandle()->setScreen(screen);
}

quint64 ProjectorWindow::showFrame(const patterns::PatternSequence& sequence, int index) {
  const cv::Mat img = sequence.Render(index, 8);
  QImage q(img.cols, img.rows, QImage::Format_Grayscale8);
  for (int y = 0; y < img.rows; ++y) std::memcpy(q.scanLine(y), img.ptr(y), static_cast<size_t>(img.cols));
  frame_ = q;
  if (!sequence_ || sequence_.get() != &sequence) sequence_ = std::make_shared<patterns::PatternSequence>(sequence);
  index_ = index;
  ++serial_;
  canvas_->update();
  return serial_;
}

void ProjectorWindow::Paint(QPainter& p, const QSize& size, qreal device_pixel_ratio) {
  p.fillRect(QRect(QPoint(0, 0), size), Qt::black);
  if (frame_.isNull()) return;
  p.setRenderHint(QPainter::SmoothPixmapTransform, false);
  if (preview_) {
    // Preview: scaled to the window, for the operator's eyes only.
    const QSize s = frame_.size().scaled(size, Qt::KeepAspectRatio);
    p.drawImage(QRect(QPoint((size.width() - s.width()) / 2, (size.height() - s.height()) / 2), s), frame_);
  } else {
    // Full screen: one pattern pixel per device pixel, top-left aligned.
    QImage device = frame_;
    device.setDevicePixelRatio(device_pixel_ratio);
    p.drawImage(QPointF(0, 0), device);
  }
}

void ProjectorWindow::Presented(quint64 serial) {
  if (serial <= presented_serial_) return;  // a repaint of a frame already presented
  presented_serial_ = serial;
  ++presented_count_;
  emit framePresented(index_);
}

void ProjectorWindow::keyPressEvent(QKeyEvent* e) {
  if (e->key() == Qt::Key_Escape) {
    close();
    return;
  }
  QWidget::keyPressEvent(e);
}

void ProjectorWindow::hideEvent(QHideEvent* e) {
  QWidget::hideEvent(e);
  emit closed();
}

namespace {

class MirroringProjector : public devices::Projector {
 public:
  MirroringProjector(std::shared_ptr<devices::Projector> inner, QPointer<ProjectorWindow> window)
      : inner_(std::move(inner)), window_(std::move(window)) {}
  int Width() const override { return inner_->Width(); }
  int Height() const override { return inner_->Height(); }
  base::Status Show(const patterns::PatternSequence& s, int i) override {
    base::Status st = inner_->Show(s, i);
    if (st.ok() && window_) {
      auto seq = std::make_shared<patterns::PatternSequence>(s);
      QPointer<ProjectorWindow> w = window_;
      QMetaObject::invokeMethod(w.data(), [w, seq, i] {
        if (w && w->isVisible()) w->showFrame(*seq, i);
      }, Qt::QueuedConnection);
    }
    return st;
  }
  void Interrupt() override { inner_->Interrupt(); }
  bool Immediate() const override { return inner_->Immediate(); }

 private:
  std::shared_ptr<devices::Projector> inner_;
  QPointer<ProjectorWindow> window_;
};

// Shared between the worker in Show() and the GUI-thread handlers of the window's signals.
struct PresentState {
  std::mutex mutex;
  std::condition_variable cv;
  quint64 wanted = 0;     ///< serial of the frame Show() waits for (0: not handed over yet)
  quint64 presented = 0;  ///< the window's presented serial
  bool handed = false;    ///< the GUI thread took the frame (or refused it)
  QString refused;        ///< why the window could not show it
  bool closed = false;
  bool interrupted = false;  ///< Interrupt(): Show() returns kCancelled
};

class WindowProjector : public devices::Projector {
 public:
  WindowProjector(QPointer<ProjectorWindow> window, int width, int height, std::shared_ptr<devices::Projector> inner,
                  int timeout_ms)
      : window_(std::move(window)), width_(width), height_(height), inner_(std::move(inner)), timeout_ms_(timeout_ms) {
    if (!window_) return;
    auto state = state_;
    ProjectorWindow* w = window_.data();
    // Connections made from the worker thread; the handlers run on the GUI thread (w's).
    connections_.push_back(QObject::connect(w, &ProjectorWindow::framePresented, w, [state, w] {
      std::lock_guard<std::mutex> lock(state->mutex);
      state->presented = w->presentedSerial();
      state->cv.notify_all();
    }));
    auto closed = [state] {
      std::lock_guard<std::mutex> lock(state->mutex);
      state->closed = true;
      state->cv.notify_all();
    };
    connections_.push_back(QObject::connect(w, &ProjectorWindow::closed, w, closed));
    connections_.push_back(QObject::connect(w, &QObject::destroyed, closed));
  }
  ~WindowProjector() override {
    for (const auto& c : connections_) QObject::disconnect(c);
  }
  int Width() const override { return width_; }
  int Height() const override { return height_; }
  void Interrupt() override {
    std::lock_guard<std::mutex> lock(state_->mutex);
    state_->interrupted = true;
    state_->cv.notify_all();
  }

  base::Status Show(const patterns::PatternSequence& s, int i) override {
    if (!window_) return base::Status::IoError("projector window: gone");
    {
      std::lock_guard<std::mutex> lock(state_->mutex);
      if (state_->interrupted) return base::Status::Cancelled("projector: interrupted");
    }
    auto seq = std::make_shared<patterns::PatternSequence>(s);
    {
      std::lock_guard<std::mutex> lock(state_->mutex);
      state_->handed = false;
      state_->wanted = 0;
      state_->refused.clear();
    }
    auto state = state_;
    QPointer<ProjectorWindow> w = window_;
    QMetaObject::invokeMethod(w.data(), [w, seq, i, state] {
      std::lock_guard<std::mutex> lock(state->mutex);
      state->handed = true;
      if (!w || !w->isVisible() || w->isMinimized()) {
        state->refused = "the projector window is not shown (Show patterns on the projector screen first)";
      } else {
        state->closed = false;
        state->wanted = w->showFrame(*seq, i);
      }
      state->cv.notify_all();
    }, Qt::QueuedConnection);
    std::unique_lock<std::mutex> lock(state_->mutex);
    const bool done = state_->cv.wait_for(lock, std::chrono::milliseconds(timeout_ms_), [&] {
      return (state_->handed && !state_->refused.isEmpty()) || state_->closed || state_->interrupted ||
             (state_->wanted != 0 && state_->presented >= state_->wanted);
    });
    if (state_->interrupted) return base::Status::Cancelled("projector: interrupted");
    if (!state_->refused.isEmpty()) return base::Status::IoError("projector: " + state_->refused.toStdString());
    if (state_->closed)
      return base::Status::IoError("projector: the projector window was closed (Esc, or its screen was removed)");
    if (!done)
      return base::Status::IoError("projector: the window presented no frame in " + std::to_string(timeout_ms_) +
                                   " ms (is it on a connected screen?)");
    lock.unlock();
    return inner_ ? inner_->Show(s, i) : base::Status::Ok();
  }

 private:
  QPointer<ProjectorWindow> window_;
  int width_, height_;
  std::shared_ptr<devices::Projector> inner_;
  int timeout_ms_;
  std::shared_ptr<PresentState> state_ = std::make_shared<PresentState>();
  std::vector<QMetaObject::Connection> connections_;
};

}  // namespace

std::shared_ptr<devices::Projector> MakeMirroringProjector(std::shared_ptr<devices::Projector> inner,
                                                           QPointer<ProjectorWindow> window) {
  return std::make_shared<MirroringProjector>(std::move(inner), std::move(window));
}

std::shared_ptr<devices::Projector> MakeWindowProjector(QPointer<ProjectorWindow> window, int width, int height,
                                                        std::shared_ptr<devices::Projector> inner, int timeout_ms) {
  return std::make_shared<WindowProjector>(std::move(window), width, height, std::move(inner), timeout_ms);
}

}  // namespace fringe::ui
