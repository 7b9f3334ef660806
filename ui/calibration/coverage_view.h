#pragma once
// Where board corners have been seen: the image frame split into the cells of a
// pipeline::CoverageReport (shaded by count, empty cells red-tinted), every corner as a dot; a
// polar report (an omni or fisheye lens) as rings × sectors of the image circle.
#include <QWidget>
#include <Eigen/Core>
#include <vector>

#include "core/pipeline/calibration_views.h"

namespace fringe::ui {

class CoverageView : public QWidget {
 public:
  explicit CoverageView(QWidget* parent = nullptr);
  void set(pipeline::CoverageReport report, std::vector<Eigen::Vector2d> corners);
  const pipeline::CoverageReport& report() const { return report_; }

 protected:
  void paintEvent(QPaintEvent*) override;

 private:
  pipeline::CoverageReport report_;
  std::vector<Eigen::Vector2d> corners_;
};

}  // namespace fringe::ui
