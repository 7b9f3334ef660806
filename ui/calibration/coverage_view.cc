#include "ui/calibration/coverage_view.h"

#include <QPainter>
#include <QPainterPath>
#include <algorithm>

namespace fringe::ui {

CoverageView::CoverageView(QWidget* parent) : QWidget(parent) { setMinimumSize(180, 130); }

void CoverageView::set(pipeline::CoverageReport report, std::vector<Eigen::Vector2d> corners) {
  report_ = std::move(report);
  corners_ = std::move(corners);
  update();
}

void CoverageView::paintEvent(QPaintEvent*) {
  QPainter p(this);
  p.fillRect(rect(), palette().window());
  const auto& c = report_;
  if (c.width <= 0 || c.cols <= 0) {
    p.drawText(rect(), Qt::AlignCenter, "no views yet");
    return;
  }
  const QSize s = QSize(c.width, c.height).scaled(size() - QSize(4, 4), Qt::KeepAspectRatio);
  const QRect r(2, 2, s.width(), s.height());
  if (c.polar) {
    // Rings × sectors of the image circle, drawn as annular sectors.
    const double k = static_cast<double>(r.width()) / c.width;
    const QPointF o(r.left() + c.centre_x * k, r.top() + c.centre_y * k);
    p.fillRect(r, QColor(235, 235, 235));
    p.setRenderHint(QPainter::Antialiasing);
    for (int ring = c.rings - 1; ring >= 0; --ring)
      for (int sec = 0; sec < c.sectors; ++sec) {
        const double r0 = c.radius * k * ring / c.rings, r1 = c.radius * k * (ring + 1) / c.rings;
        // Qt's angles run counter-clockwise from 3 o'clock; the report's from 9 o'clock clockwise (image y down).
        const double a0 = 180.0 - 360.0 * sec / c.sectors, span = -360.0 / c.sectors;
        QPainterPath path;
        path.arcMoveTo(QRectF(o.x() - r1, o.y() - r1, 2 * r1, 2 * r1), a0);
        path.arcTo(QRectF(o.x() - r1, o.y() - r1, 2 * r1, 2 * r1), a0, span);
        path.arcTo(QRectF(o.x() - r0, o.y() - r0, 2 * r0, 2 * r0), a0 + span, -span);
        path.closeSubpath();
        const int n = c.counts[static_cast<size_t>(ring) * c.sectors + sec];
        const int shade = std::min(255, 4 * n);
        p.fillPath(path, n == 0 ? QColor(255, 200, 200) : QColor(255 - shade / 2, 255, 255 - shade / 2));
        p.setPen(QColor(150, 150, 150));
        p.drawPath(path);
      }
    p.setPen(QColor(0, 90, 200));
    for (const auto& q : corners_) p.drawPoint(QPointF(r.left() + q.x() * k, r.top() + q.y() * k));
    p.setPen(Qt::black);
    p.drawRect(r.adjusted(0, 0, -1, -1));
    return;
  }
  for (int y = 0; y < c.rows; ++y)
    for (int x = 0; x < c.cols; ++x) {
      const QRect cell(r.left() + x * r.width() / c.cols, r.top() + y * r.height() / c.rows, r.width() / c.cols,
                       r.height() / c.rows);
      const int n = c.counts[static_cast<size_t>(y) * c.cols + x];
      const int shade = std::min(255, 4 * n);
      p.fillRect(cell, n == 0 ? QColor(255, 225, 225) : QColor(255 - shade / 2, 255, 255 - shade / 2));
    }
  p.setPen(QColor(0, 90, 200));
  const double k = static_cast<double>(r.width()) / c.width;
  for (const auto& q : corners_) p.drawPoint(QPointF(r.left() + q.x() * k, r.top() + q.y() * k));
  p.setPen(Qt::black);
  p.drawRect(r.adjusted(0, 0, -1, -1));
}

}  // namespace fringe::ui
