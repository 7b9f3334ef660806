#pragma once
// A grey image scaled to fit, with points (detected corners, green) and optional vectors
// (residuals, red, drawn `vector_scale` times longer) and a caption. With a grid set and every
// point of it present (row by row), the board's rows and columns are drawn through them: the board
// as the lens bends it.
#include <QImage>
#include <QWidget>
#include <Eigen/Core>
#include <functional>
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
  /// While set, a left click calls `handler` with the image point under the mouse (pixel
  /// coordinates, x column, y row); marks (red crosses, numbered) show the clicks so far.
  void setClickHandler(std::function<void(const Eigen::Vector2d&)> handler) { click_ = std::move(handler); }
  void setMarks(std::vector<Eigen::Vector2d> marks);
  /// Widget position of an image point (for tests that click like a user).
  QPointF WidgetPoint(const Eigen::Vector2d& image_point) const;
  QString caption() const { return caption_; }
  void setCaption(QString caption) {
    caption_ = std::move(caption);
    update();
  }

 protected:
  void paintEvent(QPaintEvent*) override;
  void mousePressEvent(QMouseEvent* event) override;

 private:
  QImage image_;
  std::vector<Eigen::Vector2d> points_, vectors_;
  double scale_ = 1;
  int grid_cols_ = 0, grid_rows_ = 0;
  std::function<void(const Eigen::Vector2d&)> click_;
  std::vector<Eigen::Vector2d> marks_;
  QRect ImageRect() const;
  QString caption_;
};

}  // namespace fringe::ui
