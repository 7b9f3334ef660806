#include "ui/calibration/image_overlay_view.h"

#include <QMouseEvent>
#include <QPainter>

namespace fringe::ui {

ImageOverlayView::ImageOverlayView(QWidget* parent) : QWidget(parent) { setMinimumSize(280, 220); }

void ImageOverlayView::set(const cv::Mat& grey, std::vector<Eigen::Vector2d> points, std::vector<Eigen::Vector2d> vectors,
                           double vector_scale, QString caption) {
  cv::Mat g8 = grey;
  if (!g8.empty() && g8.depth() != CV_8U) g8.convertTo(g8, CV_8U, 255.0 / 65535);
  image_ = g8.empty() ? QImage() : QImage(g8.data, g8.cols, g8.rows, static_cast<int>(g8.step), QImage::Format_Grayscale8).copy();
  points_ = std::move(points);
  vectors_ = std::move(vectors);
  scale_ = vector_scale;
  caption_ = std::move(caption);
  update();
}

void ImageOverlayView::setGrid(int cols, int rows) {
  grid_cols_ = cols;
  grid_rows_ = rows;
  update();
}

void ImageOverlayView::setMarks(std::vector<Eigen::Vector2d> marks) {
  marks_ = std::move(marks);
  update();
}

QRect ImageOverlayView::ImageRect() const {
  if (image_.isNull()) return {};
  const QSize s = image_.size().scaled(size(), Qt::KeepAspectRatio);
  return QRect((width() - s.width()) / 2, (height() - s.height()) / 2, s.width(), s.height());
}

QPointF ImageOverlayView::WidgetPoint(const Eigen::Vector2d& q) const {
  const QRect r = ImageRect();
  if (r.isEmpty()) return {};
  const double k = static_cast<double>(r.width()) / image_.width();
  return QPointF(r.left() + (q.x() + 0.5) * k, r.top() + (q.y() + 0.5) * k);
}

void ImageOverlayView::mousePressEvent(QMouseEvent* event) {
  const QRect r = ImageRect();
  if (!click_ || r.isEmpty() || event->button() != Qt::LeftButton || !r.contains(event->position().toPoint())) {
    QWidget::mousePressEvent(event);
    return;
  }
  const double k = static_cast<double>(r.width()) / image_.width();
  const QPointF w = event->position();
  click_(Eigen::Vector2d((w.x() - r.left()) / k - 0.5, (w.y() - r.top()) / k - 0.5));
}

void ImageOverlayView::paintEvent(QPaintEvent*) {
  QPainter p(this);
  p.fillRect(rect(), QColor(40, 40, 40));
  if (image_.isNull()) {
    p.setPen(Qt::white);
    p.drawText(rect(), Qt::AlignCenter, caption_.isEmpty() ? "no image yet" : caption_);
    return;
  }
  const QRect r = ImageRect();
  p.drawImage(r, image_);
  const double k = static_cast<double>(r.width()) / image_.width();
  auto at = [&](const Eigen::Vector2d& q) { return QPointF(r.left() + (q.x() + 0.5) * k, r.top() + (q.y() + 0.5) * k); };
  p.setRenderHint(QPainter::Antialiasing);
  if (grid_cols_ > 1 && grid_rows_ > 1 && points_.size() == static_cast<size_t>(grid_cols_) * grid_rows_) {
    p.setPen(QPen(QColor(255, 200, 0, 200), 1.2));
    auto point = [&](int c, int r) { return at(points_[static_cast<size_t>(r) * grid_cols_ + c]); };
    for (int r = 0; r < grid_rows_; ++r)
      for (int c = 0; c + 1 < grid_cols_; ++c) p.drawLine(point(c, r), point(c + 1, r));
    for (int c = 0; c < grid_cols_; ++c)
      for (int r = 0; r + 1 < grid_rows_; ++r) p.drawLine(point(c, r), point(c, r + 1));
  }
  p.setPen(QPen(QColor(0, 230, 0), 1.5));
  for (const auto& q : points_) p.drawEllipse(at(q), 3, 3);
  p.setPen(QPen(QColor(255, 60, 60), 1.5));
  for (size_t i = 0; i < vectors_.size() && i < points_.size(); ++i)
    p.drawLine(at(points_[i]), at(points_[i] + scale_ * vectors_[i]));
  p.setPen(QPen(QColor(255, 40, 40), 2));
  for (size_t i = 0; i < marks_.size(); ++i) {
    const QPointF m = at(marks_[i]);
    p.drawLine(m + QPointF(-7, -7), m + QPointF(7, 7));
    p.drawLine(m + QPointF(-7, 7), m + QPointF(7, -7));
    p.drawText(m + QPointF(8, -8), QString::number(i + 1));
  }
  if (!caption_.isEmpty()) {
    p.setPen(Qt::white);
    p.drawText(r.adjusted(6, 4, -6, -4), Qt::AlignLeft | Qt::AlignTop, caption_);
  }
}

}  // namespace fringe::ui
