#pragma once
// A grey image scaled to fit, with points (detected corners, green) and optional vectors
// (residuals, red, drawn `vector_scale` times longer) and a caption.
#include <QImage>
#include <QWidget>
#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <vector>

namespace fringe::ui {

class ImageOverlayView : public QWidget {
 public:
  explicit ImageOverlayView(QWidget* parent = nullptr);
  void set(const cv::Mat& grey, std::vector<Eigen::Vector2d> points, std::vector<Eigen::Vector2d> vectors = {},
           double vector_scale = 1, QString caption = {});
  QString caption() const { return caption_; }

 protected:
  void paintEvent(QPaintEvent*) override;

 private:
  QImage image_;
  std::vector<Eigen::Vector2d> points_, vectors_;
  double scale_ = 1;
  QString caption_;
};

}  // namespace fringe::ui
