#pragma once
// A false-colour view of one per-pixel map (phase, modulation, γ, quality) or a grey camera
// image, with a labelled colour bar, a pixel probe (value under the cursor) and a row profile
// plot of the probed row.

#include <QWidget>
#include <opencv2/core.hpp>

#include <optional>

namespace fringe::ui {

class ProfilePlot : public QWidget {
  Q_OBJECT
 public:
  explicit ProfilePlot(QWidget* parent = nullptr);
  /// Values along one image row (NaN = no data), with a title and the value range of the map.
  void setProfile(std::vector<float> values, const QString& title, double lo, double hi);
  const std::vector<float>& values() const { return values_; }

 protected:
  void paintEvent(QPaintEvent*) override;

 private:
  std::vector<float> values_;
  QString title_;
  double lo_ = 0, hi_ = 1;
};

class MapView : public QWidget {
  Q_OBJECT
 public:
  enum class Style { kFalseColor, kGrey };
  explicit MapView(const QString& title, const QString& unit, Style style, QWidget* parent = nullptr);

  /// Shows `map` (CV_32F, NaN = invalid; or CV_8U/CV_16U for grey). lo = hi = 0: finite min/max.
  /// A float or 8/16-bit map; a BGR capture is shown (and probed) as its grey.
  void setMap(const cv::Mat& map, double lo = 0, double hi = 0);
  /// What an empty map says (default: "no data yet: start the live preview or run a scan").
  void setEmptyText(const QString& text);
  /// The unit of the values (the colour bar's and the probe's label).
  void setUnit(const QString& unit);
  const QString& unit() const { return unit_; }
  const cv::Mat& map() const { return map_; }
  /// Map value at image pixel (x, y), nullopt outside or NaN.
  std::optional<double> valueAt(int x, int y) const;
  /// Image pixel under a widget position, nullopt outside the image.
  std::optional<QPoint> pixelAt(const QPoint& widget_pos) const;
  /// Probes a pixel as hovering there would (updates the readout and the profile).
  void probe(int x, int y);
  QString probeText() const { return probe_text_; }
  double rangeLow() const { return lo_; }
  double rangeHigh() const { return hi_; }
  ProfilePlot* profile() const { return profile_; }
  /// The profile plot follows the probed pixel's row (default) or its column.
  void setProfileColumn(bool column);
  bool profileColumn() const { return profile_column_; }
  /// A map on which a rectangle can be dragged (the marker search window over γ): press, drag,
  /// release selects it; a right-click clears it. Drawn dashed over the map.
  void setWindowSelectable(bool on) { selectable_ = on; }
  void setSearchWindow(const QRect& image_rect);
  QRect searchWindow() const { return window_; }

 signals:
  void probed(int x, int y, double value);
  /// A rectangle was dragged (image pixels) or cleared (empty).
  void searchWindowSelected(const QRect& image_rect);

 protected:
  void paintEvent(QPaintEvent*) override;
  void mouseMoveEvent(QMouseEvent* e) override;
  void mousePressEvent(QMouseEvent* e) override;
  void mouseReleaseEvent(QMouseEvent* e) override;
  void resizeEvent(QResizeEvent* e) override;

 private:
  QRect ImageRect() const;
  void RebuildImage();
  QString empty_text_ = "no data yet: start the live preview or run a scan";
  QString title_, unit_;
  Style style_;
  cv::Mat map_;
  QImage image_;
  double lo_ = 0, hi_ = 1;
  QString probe_text_;
  ProfilePlot* profile_;
  bool profile_column_ = false;
  QPoint last_probe_{-1, -1};
  bool selectable_ = false;
  std::optional<QPoint> drag_from_;  ///< image pixel where a drag started
  QRect window_;                     ///< image pixels
};

/// A map view with its profile plot below, for a tab.
QWidget* MakeMapTab(MapView* view, QWidget* parent = nullptr);

}  // namespace fringe::ui
