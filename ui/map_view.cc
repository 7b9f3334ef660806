#include "ui/map_view.h"

#include <QComboBox>
#include <QHBoxLayout>
#include <QMouseEvent>
#include <QPainter>
#include <QPainterPath>
#include <QVBoxLayout>
#include <cmath>
#include <opencv2/imgproc.hpp>

namespace fringe::ui {

namespace {

constexpr int kBarWidth = 18;
constexpr int kBarLabels = 64;  // room for the labels right of the bar

QColor Turbo(double t) {
  static const std::vector<QColor> table = [] {
    cv::Mat ramp(1, 256, CV_8U);
    for (int i = 0; i < 256; ++i) ramp.at<uint8_t>(i) = static_cast<uint8_t>(i);
    cv::Mat bgr;
    cv::applyColorMap(ramp, bgr, cv::COLORMAP_TURBO);
    std::vector<QColor> t;
    for (int i = 0; i < 256; ++i) {
      const cv::Vec3b c = bgr.at<cv::Vec3b>(i);
      t.emplace_back(c[2], c[1], c[0]);
    }
    return t;
  }();
  return table[std::clamp(static_cast<int>(std::lround(t * 255)), 0, 255)];
}

QString Format(double v) { return QString::number(v, 'g', 5); }

}  // namespace

ProfilePlot::ProfilePlot(QWidget* parent) : QWidget(parent) {
  setMinimumHeight(110);
  setSizePolicy(QSizePolicy::Expanding, QSizePolicy::Fixed);
}

void ProfilePlot::setProfile(std::vector<float> values, const QString& title, double lo, double hi) {
  values_ = std::move(values);
  title_ = title;
  lo_ = lo;
  hi_ = hi > lo ? hi : lo + 1;
  update();
}

void ProfilePlot::paintEvent(QPaintEvent*) {
  QPainter p(this);
  p.fillRect(rect(), palette().base());
  const QRect plot = rect().adjusted(56, 18, -12, -18);
  p.setPen(palette().text().color());
  p.drawText(rect().adjusted(56, 2, 0, 0), Qt::AlignLeft | Qt::AlignTop, title_);
  p.drawText(QRect(0, plot.top() - 8, 52, 16), Qt::AlignRight | Qt::AlignVCenter, Format(hi_));
  p.drawText(QRect(0, plot.bottom() - 8, 52, 16), Qt::AlignRight | Qt::AlignVCenter, Format(lo_));
  p.drawRect(plot);
  if (values_.empty()) {
    p.drawText(plot, Qt::AlignCenter | Qt::TextWordWrap,
               "Move the mouse over the map (or click a pixel) to plot its row here; the box above the map "
               "switches to its column.");
    return;
  }
  p.drawText(QRect(plot.left(), plot.bottom() + 2, 60, 16), Qt::AlignLeft, "x = 0");
  p.drawText(QRect(plot.right() - 80, plot.bottom() + 2, 80, 16), Qt::AlignRight,
             QString("x = %1").arg(values_.size() - 1));
  p.setPen(QPen(QColor(40, 130, 230), 1.2));
  QPainterPath path;
  bool pen_down = false;
  const double sx = plot.width() / std::max<double>(1.0, values_.size() - 1);
  for (size_t i = 0; i < values_.size(); ++i) {
    const float v = values_[i];
    if (!std::isfinite(v)) {
      pen_down = false;
      continue;
    }
    const QPointF pt(plot.left() + i * sx,
                     plot.bottom() - (std::clamp<double>(v, lo_, hi_) - lo_) / (hi_ - lo_) * plot.height());
    if (pen_down) path.lineTo(pt); else path.moveTo(pt);
    pen_down = true;
  }
  p.drawPath(path);
}

MapView::MapView(const QString& title, const QString& unit, Style style, QWidget* parent)
    : QWidget(parent), title_(title), unit_(unit), style_(style), profile_(new ProfilePlot) {
  setMouseTracking(true);
  setMinimumSize(320, 240);
  setSizePolicy(QSizePolicy::Expanding, QSizePolicy::Expanding);
}

void MapView::setMap(const cv::Mat& map, double lo, double hi) {
  if (map.channels() == 3 && (map.depth() == CV_8U || map.depth() == CV_16U)) {
    // A colour capture (BGR) is shown and probed as its grey, the image the decoder works on.
    // A plain loop: cv::cvtColor could let the GUI thread join OpenCV's thread pool.
    cv::Mat grey(map.size(), CV_32F);
    for (int y = 0; y < map.rows; ++y) {
      float* g = grey.ptr<float>(y);
      for (int x = 0; x < map.cols; ++x) {
        const cv::Vec3d c = map.depth() == CV_8U ? cv::Vec3d(map.ptr<cv::Vec3b>(y)[x]) : cv::Vec3d(map.ptr<cv::Vec3w>(y)[x]);
        g[x] = static_cast<float>(0.114 * c[0] + 0.587 * c[1] + 0.299 * c[2]);
      }
    }
    map_ = grey;
  } else {
    map_ = map;
  }
  if (map_.empty()) {
    image_ = QImage();
    update();
    return;
  }
  if (lo == hi) {
    double mn = 1e300, mx = -1e300;
    cv::Mat f;
    map_.convertTo(f, CV_32F);
    for (int y = 0; y < f.rows; y += 2) {  // every other row is plenty for a colour range
      const float* r = f.ptr<float>(y);
      for (int x = 0; x < f.cols; ++x)
        if (std::isfinite(r[x])) {
          mn = std::min<double>(mn, r[x]);
          mx = std::max<double>(mx, r[x]);
        }
    }
    lo = mn <= mx ? mn : 0;
    hi = mx > mn ? mx : lo + 1;
  }
  lo_ = lo;
  hi_ = hi;
  RebuildImage();
}

void MapView::resizeEvent(QResizeEvent*) { RebuildImage(); }

void MapView::RebuildImage() {
  if (map_.empty()) return;
  // Colour only what the screen shows: the map shrunk (nearest neighbour, so NaN stays NaN and
  // values stay real values) to the displayed size. Probing reads the full-resolution map.
  const QRect area = rect().adjusted(4, 22, -(kBarWidth + kBarLabels + 8), -4);
  QSize target = QSize(map_.cols, map_.rows).scaled(area.size().expandedTo(QSize(1, 1)), Qt::KeepAspectRatio);
  target = target.boundedTo(QSize(map_.cols, map_.rows));
  // A plain loop, not cv::resize: OpenCV's parallel_for_ would let the GUI thread join its thread
  // pool and run the preview worker's tasks (a stall of tens of milliseconds).
  cv::Mat full = map_;
  if (full.type() != CV_32F) map_.convertTo(full, CV_32F);
  cv::Mat f(std::max(1, target.height()), std::max(1, target.width()), CV_32F);
  std::vector<int> cols(f.cols);
  for (int x = 0; x < f.cols; ++x) cols[x] = std::min(full.cols - 1, static_cast<int>((x + 0.5) * full.cols / f.cols));
  for (int y = 0; y < f.rows; ++y) {
    const float* src = full.ptr<float>(std::min(full.rows - 1, static_cast<int>((y + 0.5) * full.rows / f.rows)));
    float* dst = f.ptr<float>(y);
    for (int x = 0; x < f.cols; ++x) dst[x] = src[cols[x]];
  }
  image_ = QImage(f.cols, f.rows, QImage::Format_RGB32);
  const double s = 1.0 / (hi_ - lo_);
  for (int y = 0; y < f.rows; ++y) {
    const float* r = f.ptr<float>(y);
    auto* out = reinterpret_cast<QRgb*>(image_.scanLine(y));
    for (int x = 0; x < f.cols; ++x) {
      if (!std::isfinite(r[x])) {
        out[x] = qRgb(0, 0, 0);
      } else if (style_ == Style::kGrey) {
        const int g = std::clamp(static_cast<int>(std::lround((r[x] - lo_) * s * 255)), 0, 255);
        out[x] = qRgb(g, g, g);
      } else {
        out[x] = Turbo((r[x] - lo_) * s).rgb();
      }
    }
  }
  update();
}

std::optional<double> MapView::valueAt(int x, int y) const {
  if (map_.empty() || x < 0 || y < 0 || x >= map_.cols || y >= map_.rows) return std::nullopt;
  double v = 0;
  switch (map_.depth()) {
    case CV_32F: v = map_.at<float>(y, x); break;
    case CV_8U: v = map_.at<uint8_t>(y, x); break;
    case CV_16U: v = map_.at<uint16_t>(y, x); break;
    default: return std::nullopt;
  }
  if (!std::isfinite(v)) return std::nullopt;
  return v;
}

QRect MapView::ImageRect() const {
  const QRect area = rect().adjusted(4, 22, -(kBarWidth + kBarLabels + 8), -4);
  if (map_.empty() || area.width() <= 0 || area.height() <= 0) return {};
  const QSize s = QSize(map_.cols, map_.rows).scaled(area.size(), Qt::KeepAspectRatio);
  return QRect(area.left() + (area.width() - s.width()) / 2, area.top() + (area.height() - s.height()) / 2,
               s.width(), s.height());
}

std::optional<QPoint> MapView::pixelAt(const QPoint& pos) const {
  const QRect r = ImageRect();
  if (r.isEmpty() || !r.contains(pos)) return std::nullopt;
  const int x = static_cast<int>((pos.x() - r.left()) * static_cast<double>(map_.cols) / r.width());
  const int y = static_cast<int>((pos.y() - r.top()) * static_cast<double>(map_.rows) / r.height());
  return QPoint(std::min(x, map_.cols - 1), std::min(y, map_.rows - 1));
}

void MapView::probe(int x, int y) {
  const auto v = valueAt(x, y);
  probe_text_ = v ? QString("(%1, %2): %3 %4").arg(x).arg(y).arg(Format(*v)).arg(unit_)
                  : QString("(%1, %2): no data").arg(x).arg(y);
  last_probe_ = QPoint(x, y);
  if (!map_.empty() && y >= 0 && y < map_.rows && x >= 0 && x < map_.cols) {
    cv::Mat line;
    if (profile_column_) map_.col(x).convertTo(line, CV_32F);
    else map_.row(y).convertTo(line, CV_32F);
    std::vector<float> values(line.begin<float>(), line.end<float>());
    profile_->setProfile(std::move(values),
                         profile_column_ ? QString("%1, column %2").arg(title_).arg(x)
                                         : QString("%1, row %2").arg(title_).arg(y),
                         lo_, hi_);
  }
  update();
  emit probed(x, y, v ? *v : NAN);
}

void MapView::setProfileColumn(bool column) {
  profile_column_ = column;
  if (last_probe_.x() >= 0) probe(last_probe_.x(), last_probe_.y());
}

void MapView::mouseMoveEvent(QMouseEvent* e) {
  if (auto p = pixelAt(e->pos())) {
    probe(p->x(), p->y());
    if (drag_from_) {
      window_ = QRect(*drag_from_, *p).normalized();
      update();
    }
  }
}

void MapView::mousePressEvent(QMouseEvent* e) {
  if (!selectable_) return QWidget::mousePressEvent(e);
  if (e->button() == Qt::RightButton) {
    setSearchWindow({});
    emit searchWindowSelected({});
    return;
  }
  if (e->button() == Qt::LeftButton) drag_from_ = pixelAt(e->pos());
}

void MapView::mouseReleaseEvent(QMouseEvent* e) {
  if (!selectable_ || !drag_from_ || e->button() != Qt::LeftButton) return QWidget::mouseReleaseEvent(e);
  const std::optional<QPoint> to = pixelAt(e->pos());
  if (to) window_ = QRect(*drag_from_, *to).normalized();
  drag_from_.reset();
  update();
  if (window_.width() > 2 && window_.height() > 2) emit searchWindowSelected(window_);
}

void MapView::setSearchWindow(const QRect& r) {
  window_ = r.normalized();
  update();
}

void MapView::setUnit(const QString& unit) {
  if (unit == unit_) return;
  unit_ = unit;
  update();
}

void MapView::setEmptyText(const QString& text) {
  empty_text_ = text;
  update();
}

void MapView::paintEvent(QPaintEvent*) {
  QPainter p(this);
  p.fillRect(rect(), palette().window());
  p.setPen(palette().text().color());
  QString header = title_;
  if (!probe_text_.isEmpty()) header += "    " + probe_text_;
  p.drawText(rect().adjusted(6, 2, -6, 0), Qt::AlignLeft | Qt::AlignTop, header);
  const QRect r = ImageRect();
  if (r.isEmpty()) {
    p.drawText(rect(), Qt::AlignCenter, empty_text_);
    return;
  }
  p.drawImage(r, image_);  // already at (about) the displayed size
  if (!window_.isEmpty() && map_.cols > 0 && map_.rows > 0) {
    const double sx = static_cast<double>(r.width()) / map_.cols, sy = static_cast<double>(r.height()) / map_.rows;
    const QRectF w(r.left() + window_.x() * sx, r.top() + window_.y() * sy, window_.width() * sx, window_.height() * sy);
    p.setPen(QPen(QColor(255, 255, 255), 2, Qt::DashLine));
    p.drawRect(w);
    p.drawText(w.adjusted(4, 2, 0, 0), Qt::AlignLeft | Qt::AlignTop, "search window");
  }
  // Colour bar with labelled ends and middle.
  const QRect bar(r.right() + 10, r.top(), kBarWidth, r.height());
  for (int y = 0; y < bar.height(); ++y) {
    const double t = 1.0 - static_cast<double>(y) / std::max(1, bar.height() - 1);
    p.setPen(style_ == Style::kGrey ? QColor::fromRgbF(t, t, t) : Turbo(t));
    p.drawLine(bar.left(), bar.top() + y, bar.right(), bar.top() + y);
  }
  p.setPen(palette().text().color());
  p.drawRect(bar);
  const int lx = bar.right() + 4;
  p.drawText(QRect(lx, bar.top() - 2, kBarLabels, 16), Qt::AlignLeft | Qt::AlignTop, Format(hi_));
  p.drawText(QRect(lx, bar.center().y() - 8, kBarLabels, 16), Qt::AlignLeft | Qt::AlignVCenter,
             Format(0.5 * (lo_ + hi_)));
  p.drawText(QRect(lx, bar.bottom() - 14, kBarLabels, 16), Qt::AlignLeft | Qt::AlignBottom, Format(lo_));
  if (!unit_.isEmpty())
    p.drawText(QRect(lx, bar.center().y() + 10, kBarLabels, 16), Qt::AlignLeft | Qt::AlignTop, unit_);
}

QWidget* MakeMapTab(MapView* view, QWidget* parent) {
  auto* w = new QWidget(parent);
  auto* layout = new QVBoxLayout(w);
  layout->setContentsMargins(2, 2, 2, 2);
  layout->addWidget(view, 1);
  auto* row = new QHBoxLayout;
  row->addWidget(view->profile(), 1);
  auto* direction = new QComboBox;
  direction->setObjectName("profileDirection");
  direction->addItems({"Row profile", "Column profile"});
  direction->setToolTip("Plot the probed pixel's row or column");
  QObject::connect(direction, QOverload<int>::of(&QComboBox::currentIndexChanged), view,
                   [view](int i) { view->setProfileColumn(i == 1); });
  row->addWidget(direction, 0, Qt::AlignTop);
  layout->addLayout(row);
  return w;
}

}  // namespace fringe::ui
