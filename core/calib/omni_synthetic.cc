#include "core/calib/omni_synthetic.h"

#include <Eigen/Geometry>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <random>

#include "core/base/parallel.h"

namespace fringe::calib {
using base::Status;

base::StatusOr<cv::Mat> RenderBoardImage(const geometry::CameraModel& model, const BoardSpec& spec,
                                         const geometry::Rigid3& camera_from_board, const BoardImageOptions& o) {
  std::string why;
  if (!spec.Check(&why)) return Status::InvalidArgument("board: " + why);
  if (o.supersampling < 1 || o.supersampling > 8 || !(o.px_per_mm > 0) || !(o.margin_mm >= 0) || !(o.noise_dn >= 0))
    return Status::InvalidArgument("board image: supersampling 1..8, px_per_mm > 0, margin and noise >= 0");
  cv::Mat to_board;
  const cv::Mat drawing = DrawBoard(spec, o.px_per_mm, o.margin_mm, &to_board);
  // Board mm -> drawing pixel (the inverse of DrawBoard's affine).
  cv::Mat to_pixel;
  cv::invertAffineTransform(to_board, to_pixel);
  const double a00 = to_pixel.at<double>(0, 0), a01 = to_pixel.at<double>(0, 1), a02 = to_pixel.at<double>(0, 2);
  const double a10 = to_pixel.at<double>(1, 0), a11 = to_pixel.at<double>(1, 1), a12 = to_pixel.at<double>(1, 2);
  const cv::Size size = model.ImageSize();
  const Eigen::Matrix3d Rt = camera_from_board.rotation.transpose();
  const Eigen::Vector3d origin = -(Rt * camera_from_board.translation);  // the camera centre, board frame
  cv::Mat out(size, CV_8U, cv::Scalar(0));
  const int ss = o.supersampling;
  base::ParallelForRows(size.height, [&](int y0, int y1) {
    for (int y = y0; y < y1; ++y)
      for (int x = 0; x < size.width; ++x) {
        double sum = 0;
        int rays = 0;
        for (int sy = 0; sy < ss; ++sy)
          for (int sx = 0; sx < ss; ++sx) {
            Eigen::Vector3d ray;
            if (!model.PixelToRay(Eigen::Vector2d(x - 0.5 + (sx + 0.5) / ss, y - 0.5 + (sy + 0.5) / ss), &ray)) continue;
            ++rays;
            const Eigen::Vector3d d = Rt * ray;
            const double t = d.z() != 0 ? -origin.z() / d.z() : -1;
            double v = o.background;
            if (t > 0) {
              const Eigen::Vector3d p = origin + t * d;
              const double u = a00 * p.x() + a01 * p.y() + a02, w = a10 * p.x() + a11 * p.y() + a12;
              const int u0 = static_cast<int>(std::floor(u)), w0 = static_cast<int>(std::floor(w));
              if (u0 >= 0 && w0 >= 0 && u0 + 1 < drawing.cols && w0 + 1 < drawing.rows) {
                const double fu = u - u0, fw = w - w0;
                const uint8_t* r0 = drawing.ptr<uint8_t>(w0) + u0;
                const uint8_t* r1 = drawing.ptr<uint8_t>(w0 + 1) + u0;
                v = (1 - fw) * ((1 - fu) * r0[0] + fu * r0[1]) + fw * ((1 - fu) * r1[0] + fu * r1[1]);
                v = 20 + v * (220.0 / 255);  // paper is not pure white, ink not pure black
              }
            }
            sum += v;
          }
        if (rays == ss * ss) out.at<uint8_t>(y, x) = cv::saturate_cast<uint8_t>(sum / rays);
      }
  });
  if (o.glare_dn > 0) {
    const double k = -0.5 / (o.glare_sigma_px * o.glare_sigma_px);
    for (int y = 0; y < size.height; ++y)
      for (int x = 0; x < size.width; ++x) {
        uint8_t& v = out.at<uint8_t>(y, x);
        const double d2 = (x - o.glare_at.x()) * (x - o.glare_at.x()) + (y - o.glare_at.y()) * (y - o.glare_at.y());
        if (v > 0) v = cv::saturate_cast<uint8_t>(v + o.glare_dn * std::exp(k * d2));
      }
  }
  if (o.noise_dn > 0) {
    cv::Mat n(size, CV_32F);
    cv::RNG rng(o.seed);
    rng.fill(n, cv::RNG::NORMAL, 0, o.noise_dn);
    cv::Mat f;
    out.convertTo(f, CV_32F);
    f += n;
    f.setTo(0, out == 0);
    f.convertTo(out, CV_8U);
  }
  return out;
}

base::StatusOr<SyntheticOmniViews> MakeSyntheticOmniViews(const geometry::CameraModel& model, const SyntheticOmniOptions& o) {
  if (o.views < 1 || o.views > 1000 || o.cols < 2 || o.rows < 2 || !(o.square_mm > 0) ||
      !(o.min_distance_mm > 0 && o.max_distance_mm >= o.min_distance_mm) || !(o.noise_px >= 0))
    return Status::InvalidArgument("synthetic omni views: views 1..1000, cols/rows >= 2, positive sizes and distances");
  std::mt19937_64 rng(o.seed);
  std::uniform_real_distribution<double> uni(0, 1);
  std::normal_distribution<double> noise(0, 1);
  const cv::Size size = model.ImageSize();
  SyntheticOmniViews out;
  const double half_w = 0.5 * (o.cols - 1) * o.square_mm, half_h = 0.5 * (o.rows - 1) * o.square_mm;
  for (int v = 0; v < o.views; ++v) {
    bool placed = false;
    for (int attempt = 0; attempt < 500 && !placed; ++attempt) {
      const double off = (o.min_off_axis_deg + (o.max_off_axis_deg - o.min_off_axis_deg) * uni(rng)) * M_PI / 180;
      // Azimuths spread around the axis (one sector per view), jittered.
      const double az = 2 * M_PI * (v + 0.8 * uni(rng)) / o.views;
      const double dist = o.min_distance_mm + (o.max_distance_mm - o.min_distance_mm) * uni(rng);
      const Eigen::Vector3d dir(std::sin(off) * std::cos(az), std::sin(off) * std::sin(az), std::cos(off));
      // Facing the camera: the board's z axis (into the board) along the viewing direction.
      const Eigen::Vector3d z = dir;
      Eigen::Vector3d x = Eigen::Vector3d::UnitZ().cross(z);
      if (x.norm() < 1e-6) x = Eigen::Vector3d::UnitX();
      x.normalize();
      const Eigen::Vector3d y = z.cross(x);
      Eigen::Matrix3d R;
      R << x, y, z;
      const double tilt = o.tilt_deg * M_PI / 180 * (2 * uni(rng) - 1);
      const double axis_angle = 2 * M_PI * uni(rng);
      const Eigen::Vector3d axis(std::cos(axis_angle), std::sin(axis_angle), 0);
      R = R * Eigen::AngleAxisd(tilt, axis).toRotationMatrix();
      const Eigen::Vector3d centre = dist * dir;
      const Eigen::Vector3d t = centre - R * Eigen::Vector3d(half_w, half_h, 0);
      const geometry::Rigid3 pose(R, t);
      OmniView view;
      view.name = "view" + std::to_string(v);
      bool inside = true;
      for (int r = 0; r < o.rows && inside; ++r)
        for (int c = 0; c < o.cols; ++c) {
          const Eigen::Vector2d b(c * o.square_mm, r * o.square_mm);
          Eigen::Vector2d px;
          if (!model.ProjectPoint(pose * Eigen::Vector3d(b.x(), b.y(), 0), &px) || px.x() < 1 || px.y() < 1 ||
              px.x() > size.width - 2 || px.y() > size.height - 2) {
            inside = false;
            break;
          }
          view.board_points.push_back(b);
          view.image_points.push_back(px + o.noise_px * Eigen::Vector2d(noise(rng), noise(rng)));
        }
      if (!inside) continue;
      out.views.push_back(std::move(view));
      out.camera_from_board.push_back(pose);
      placed = true;
    }
    if (!placed)
      return Status::BadInput("synthetic omni views: no pose of view " + std::to_string(v) +
                              " keeps the board inside the image (is the field of view too small for the off-axis angles?)");
  }
  return out;
}

}  // namespace fringe::calib
