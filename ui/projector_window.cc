#include "ui/projector_window.h"

#include <QKeyEvent>

#include <QGuiApplication>
#include <QPainter>
#include <QScreen>
#include <QTimer>
#include <QWindow>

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

ProjectorWindow::ProjectorWindow(QWidget* parent) : QWidget(parent, Qt::Window) {
  setWindowTitle("Fringe Studio — projector");
  setAttribute(Qt::WA_OpaquePaintEvent);
  setAutoFillBackground(false);
  resize(512, 384);
}

void ProjectorWindow::placeOn(QScreen* screen) {
  const bool several = QGuiApplication::screens().size() > 1;
  preview_ = !(screen && several);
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

void ProjectorWindow::showFrame(const patterns::PatternSequence& sequence, int index) {
  const cv::Mat img = sequence.Render(index, 8);
  QImage q(img.cols, img.rows, QImage::Format_Grayscale8);
  for (int y = 0; y < img.rows; ++y) std::memcpy(q.scanLine(y), img.ptr(y), static_cast<size_t>(img.cols));
  frame_ = q;
  index_ = index;
  pending_present_ = true;
  update();
}

void ProjectorWindow::paintEvent(QPaintEvent*) {
  QPainter p(this);
  p.fillRect(rect(), Qt::black);
  if (!frame_.isNull()) {
    if (preview_) {
      // Preview: scaled to the window, for the operator's eyes only.
      p.setRenderHint(QPainter::SmoothPixmapTransform, false);
      const QSize s = frame_.size().scaled(size(), Qt::KeepAspectRatio);
      p.drawImage(QRect(QPoint((width() - s.width()) / 2, (height() - s.height()) / 2), s), frame_);
    } else {
      // Full screen: one pattern pixel per device pixel, top-left aligned.
      QImage device = frame_;
      device.setDevicePixelRatio(devicePixelRatioF());
      p.setRenderHint(QPainter::SmoothPixmapTransform, false);
      p.drawImage(QPointF(0, 0), device);
    }
  }
  if (pending_present_) {
    pending_present_ = false;
    const int index = index_;
    // The backing store is flushed after paintEvent returns; report on the next event-loop turn.
    QTimer::singleShot(0, this, [this, index] { emit framePresented(index); });
  }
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

 private:
  std::shared_ptr<devices::Projector> inner_;
  QPointer<ProjectorWindow> window_;
};

}  // namespace

std::shared_ptr<devices::Projector> MakeMirroringProjector(std::shared_ptr<devices::Projector> inner,
                                                           QPointer<ProjectorWindow> window) {
  return std::make_shared<MirroringProjector>(std::move(inner), std::move(window));
}

}  // namespace fringe::ui
