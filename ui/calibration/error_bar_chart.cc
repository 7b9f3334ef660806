#include "ui/calibration/error_bar_chart.h"

#include <QMouseEvent>
#include <QPainter>
#include <algorithm>

namespace fringe::ui {

ErrorBarChart::ErrorBarChart(std::function<void(int)> on_select, QWidget* parent)
    : QWidget(parent), on_select_(std::move(on_select)) {
  setMinimumHeight(150);
}

void ErrorBarChart::set(std::vector<double> a, std::vector<double> b, double overall) {
  a_ = std::move(a);
  b_ = std::move(b);
  overall_ = overall;
  update();
}

void ErrorBarChart::setSelected(int i) {
  selected_ = i;
  update();
}

void ErrorBarChart::paintEvent(QPaintEvent*) {
  QPainter p(this);
  p.fillRect(rect(), Qt::white);
  const QRect plot = rect().adjusted(48, 10, -10, -22);
  p.setPen(Qt::black);
  p.drawRect(plot);
  if (a_.empty()) {
    p.drawText(plot, Qt::AlignCenter, "solve to see the error of each view");
    return;
  }
  double top = overall_;
  for (double v : a_) top = std::max(top, v);
  for (double v : b_) top = std::max(top, v);
  top *= 1.15;
  const int n = static_cast<int>(a_.size());
  const double slot = static_cast<double>(plot.width()) / n;
  for (int i = 0; i < n; ++i) {
    auto bar = [&](double v, double x0, double w, QColor c) {
      const int h = static_cast<int>(plot.height() * v / top);
      p.fillRect(QRectF(plot.left() + x0, plot.bottom() - h, w, h), c);
    };
    const QColor ca = i == selected_ ? QColor(230, 120, 0) : QColor(60, 120, 200);
    if (b_.empty()) {
      bar(a_[i], i * slot + 0.15 * slot, 0.7 * slot, ca);
    } else {
      bar(a_[i], i * slot + 0.1 * slot, 0.4 * slot, ca);
      bar(b_[i], i * slot + 0.5 * slot, 0.4 * slot, i == selected_ ? QColor(230, 170, 60) : QColor(120, 180, 90));
    }
    p.setPen(Qt::black);
    p.drawText(QRectF(plot.left() + i * slot, plot.bottom() + 2, slot, 18), Qt::AlignCenter,
               i < static_cast<int>(labels_.size()) ? labels_[i] : QString::number(i + 1));
  }
  const int y = plot.bottom() - static_cast<int>(plot.height() * overall_ / top);
  p.setPen(QPen(Qt::red, 1, Qt::DashLine));
  p.drawLine(plot.left(), y, plot.right(), y);
  p.setPen(Qt::black);
  p.drawText(QRect(0, plot.top() - 6, 46, 14), Qt::AlignRight, QString::number(top, 'f', 2));
  p.drawText(QRect(0, plot.bottom() - 8, 46, 14), Qt::AlignRight, "0 px");
  p.drawText(QRect(0, y - 7, 46, 14), Qt::AlignRight, QString::number(overall_, 'f', 3));
}

void ErrorBarChart::mousePressEvent(QMouseEvent* e) {
  const QRect plot = rect().adjusted(48, 10, -10, -22);
  if (a_.empty() || !plot.contains(e->pos())) return;
  const int i = static_cast<int>((e->pos().x() - plot.left()) * a_.size() / plot.width());
  if (on_select_) on_select_(i);
}

}  // namespace fringe::ui
