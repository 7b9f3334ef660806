#pragma once
// A grey image scaled to fit, with points (detected corners, green) and optional vectors
// (residuals, red, drawn `vector_scale` times longer) and a caption. With a grid set and every
// point of it present (row by row), the board's rows and columns are drawn through them: the board
// as the lens bends it.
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
  /// cols × rows points in row order (a chessboard's corners); 0 = no grid lines.
  void setGrid(int cols, int rows);
  QString caption() const { return caption_; }

 protected:
  void paintEvent(QPaintEvent*) override;

 private:
  QImage image_;
  std::vector<Eigen::Vector2d> points_, vectors_;
  double scale_ = 1;
  int grid_cols_ = 0, grid_rows_ = 0;
  QString caption_;
};

}  // namespace fringe::ui
