#pragma once
// Per-view RMS as bars (camera; projector beside it for a rig), the overall RMS as a dashed line;
// a click selects a view.
#include <QString>
#include <QWidget>
#include <functional>
#include <vector>

namespace fringe::ui {

class ErrorBarChart : public QWidget {
 public:
  explicit ErrorBarChart(std::function<void(int)> on_select, QWidget* parent = nullptr);
  void set(std::vector<double> a, std::vector<double> b, double overall);
  void setSelected(int i);
  /// Labels under the bars (default: 1, 2, … — the views).
  void setLabels(std::vector<QString> labels) {
    labels_ = std::move(labels);
    update();
  }

 protected:
  void paintEvent(QPaintEvent*) override;
  void mousePressEvent(QMouseEvent* e) override;

 private:
  std::vector<double> a_, b_;
  std::vector<QString> labels_;
  double overall_ = 0;
  int selected_ = -1;
  std::function<void(int)> on_select_;
};

}  // namespace fringe::ui
