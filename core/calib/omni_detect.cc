#include "core/calib/omni_detect.h"

#include <Eigen/Geometry>
#include <cmath>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "core/calib/omni_synthetic.h"

namespace fringe::calib {
using base::Status;

bool OmniDetectionOptions::Check(std::string* why) const {
  auto fail = [&](const char* m) {
    if (why) *why = m;
    return false;
  };
  if (!(fov_deg > 60 && fov_deg <= 360)) return fail("fov_deg: must be in (60, 360]");
  if (!(view_fov_deg > 20 && view_fov_deg < 160)) return fail("view_fov_deg: must be in (20, 160)");
  if (view_size < 100 || view_size > 4096) return fail("view_size: must be in [100, 4096]");
  return true;
}

bool FindImageCircle(const cv::Mat& grey, cv::Point2d* centre, double* radius) {
  cv::Mat small, mask;
  const double f = std::min(1.0, 400.0 / std::max(grey.cols, grey.rows));
  cv::resize(grey, small, cv::Size(), f, f, cv::INTER_AREA);
  cv::threshold(small, mask, 12, 255, cv::THRESH_BINARY);
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(mask, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
  double best = 0;
  for (const auto& c : contours) {
    const double a = cv::contourArea(c);
    if (a <= best) continue;
    cv::Point2f p;
    float r;
    cv::minEnclosingCircle(c, p, r);
    best = a;
    *centre = cv::Point2d(p.x / f, p.y / f);
    *radius = r / f;
  }
  // A circle that the image frame cuts or that fills the frame is not an image circle.
  return best > 0 && *radius < 0.5 * std::hypot(grey.cols, grey.rows) * 0.98 && best < 0.97 * small.total();
}

namespace {

cv::Mat Grey(const cv::Mat& image) {
  cv::Mat g;
  if (image.channels() == 3) cv::cvtColor(image, g, cv::COLOR_BGR2GRAY);
  else if (image.channels() == 4) cv::cvtColor(image, g, cv::COLOR_BGRA2GRAY);
  else g = image;
  if (g.depth() != CV_8U) g.convertTo(g, CV_8U, g.depth() == CV_16U ? 1.0 / 257 : 1.0);
  return g;
}

// A perspective view through `model` looking along R·z, and the mapping of its pixels back.
struct View {
  Eigen::Matrix3d R;
  double f = 0, c = 0;
  cv::Mat map_x, map_y;
};

void MakeView(const geometry::CameraModel& model, const Eigen::Matrix3d& R, int size, double fov_deg, View* v) {
  v->R = R;
  v->f = 0.5 * size / std::tan(0.5 * fov_deg * M_PI / 180);
  v->c = 0.5 * (size - 1);
  v->map_x.create(size, size, CV_32F);
  v->map_y.create(size, size, CV_32F);
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) {
      Eigen::Vector2d px;
      const bool ok = model.ProjectPoint(R * Eigen::Vector3d(x - v->c, y - v->c, v->f), &px);
      v->map_x.at<float>(y, x) = ok ? static_cast<float>(px.x()) : -1.f;
      v->map_y.at<float>(y, x) = ok ? static_cast<float>(px.y()) : -1.f;
    }
}

// Detects in the view and maps the corners back into the image; refines them there.
bool DetectInView(const cv::Mat& grey, const geometry::CameraModel& model, const View& v, const BoardSpec& spec,
                  const DetectionOptions& det, BoardDetection* out, Eigen::Vector3d* centroid_ray) {
  cv::Mat view;
  cv::remap(grey, view, v.map_x, v.map_y, cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar(0));
  // A chessboard's quick test first (milliseconds; the full detector takes a tenth of a second
  // on a view without the board, and most views have none).
  if (spec.type == BoardType::kChessboard && !cv::checkChessboard(view, cv::Size(spec.cols, spec.rows))) return false;
  DetectionOptions d = det;
  auto found = DetectBoard(view, spec, d);
  if (!found.ok()) return false;
  BoardDetection b;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  std::vector<cv::Point2f> pts;
  for (size_t i = 0; i < found->ids.size(); ++i) {
    const Eigen::Vector2d& q = found->image_points[i];
    const Eigen::Vector3d ray = v.R * Eigen::Vector3d(q.x() - v.c, q.y() - v.c, v.f);
    Eigen::Vector2d px;
    if (!model.ProjectPoint(ray, &px) || px.x() < 2 || px.y() < 2 || px.x() > grey.cols - 3 || px.y() > grey.rows - 3)
      return false;
    sum += ray.normalized();
    b.ids.push_back(found->ids[i]);
    pts.emplace_back(static_cast<float>(px.x()), static_cast<float>(px.y()));
  }
  // Refine in the image itself: a window a third of the smallest corner spacing there.
  double spacing = 1e9;
  for (size_t i = 0; i + 1 < pts.size(); ++i) spacing = std::min(spacing, static_cast<double>(std::hypot(pts[i + 1].x - pts[i].x, pts[i + 1].y - pts[i].y)));
  const int win = std::clamp(static_cast<int>(spacing / 3), 2, det.subpixel_window);
  if (det.refine_corners)
    cv::cornerSubPix(grey, pts, cv::Size(win, win), cv::Size(-1, -1),
                     cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 40, 0.01));
  for (const auto& p : pts) b.image_points.emplace_back(p.x, p.y);
  *out = std::move(b);
  *centroid_ray = sum.normalized();
  return true;
}

}  // namespace

base::StatusOr<OmniDetection> DetectBoardOmni(const cv::Mat& image, const BoardSpec& spec, const OmniDetectionOptions& o) {
  std::string why;
  if (!o.Check(&why)) return Status::InvalidArgument("omni board detection: " + why);
  if (image.empty()) return Status::BadInput("omni board detection: the image is empty");
  const cv::Mat grey = Grey(image);
  base::StatusOr<BoardDetection> direct = Status::NoSignal("the plain detector was not tried");
  if (o.try_direct) {
    direct = DetectBoard(grey, spec, o.detection);
    if (direct.ok()) return OmniDetection{*direct, "direct"};
  }
  // A first model to rectify with.
  geometry::EquidistantFisheye guess;
  const geometry::CameraModel* model = o.model;
  if (!model) {
    cv::Point2d c(0.5 * (grey.cols - 1), 0.5 * (grey.rows - 1));
    double r = 0.5 * std::hypot(grey.cols, grey.rows);
    FindImageCircle(grey, &c, &r);
    guess.width = grey.cols, guess.height = grey.rows;
    guess.xc = c.x, guess.yc = c.y;
    guess.max_theta = 0.5 * o.fov_deg * M_PI / 180;
    guess.k = r / guess.max_theta;
    model = &guess;
  }
  const double reach = std::min(0.5 * o.fov_deg, 100.0);
  for (double off = 0; off <= reach + 1e-9; off += 30) {
    const int steps = off == 0 ? 1 : static_cast<int>(std::ceil(2 * M_PI * std::sin(std::min(off, 90.0) * M_PI / 180) / 0.6));
    for (int k = 0; k < steps; ++k) {
      const double az = 2 * M_PI * k / steps;
      // Direction at `off` degrees from the axis, azimuth az: yaw/pitch of that direction.
      const Eigen::Vector3d dir(std::sin(off * M_PI / 180) * std::cos(az), std::sin(off * M_PI / 180) * std::sin(az),
                                std::cos(off * M_PI / 180));
      const Eigen::Matrix3d R = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), dir).toRotationMatrix();
      View v;
      MakeView(*model, R, o.view_size, o.view_fov_deg, &v);
      BoardDetection b;
      Eigen::Vector3d centroid;
      if (!DetectInView(grey, *model, v, spec, o.detection, &b, &centroid)) continue;
      // Once more with the view centred on the board (least stretched).
      View centred;
      MakeView(*model, Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), centroid).toRotationMatrix(), o.view_size,
               o.view_fov_deg, &centred);
      BoardDetection b2;
      Eigen::Vector3d c2;
      if (DetectInView(grey, *model, centred, spec, o.detection, &b2, &c2)) b = std::move(b2);
      char how[96];
      std::snprintf(how, sizeof how, "rectified view %.0f deg off the axis", std::acos(std::clamp(centroid.z(), -1.0, 1.0)) * 180 / M_PI);
      return OmniDetection{std::move(b), how};
    }
  }
  return Status::NoSignal(direct.status().message() + "; not in rectified views either (" +
                          (o.model ? std::string("through the given model") :
                                     "through an equidistant " + std::to_string(static_cast<int>(o.fov_deg)) + "-degree guess") +
                          ")");
}

}  // namespace fringe::calib
