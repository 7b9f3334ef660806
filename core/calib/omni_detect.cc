#include "core/calib/omni_detect.h"

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>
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

namespace {

// The coarse circle (from an image shrunk to 400 px) to a fraction of a pixel: along 720 rays from
// its centre, the steepest fall of brightness within ±reach of its radius (parabola-refined), then
// a least-squares circle through those edge points, twice dropping those 1.5 px off it. Rays where
// the fall is weak (a dark square at the rim) give no point. Kept as it was with < 90 points.
void RefineImageCircle(const cv::Mat& grey, double reach, cv::Point2d* centre, double* radius) {
  cv::Mat g;
  grey.convertTo(g, CV_32F);
  auto at = [&](double x, double y) {
    const int x0 = static_cast<int>(std::floor(x)), y0 = static_cast<int>(std::floor(y));
    if (x0 < 0 || y0 < 0 || x0 + 1 >= g.cols || y0 + 1 >= g.rows) return std::numeric_limits<float>::quiet_NaN();
    const float fx = static_cast<float>(x - x0), fy = static_cast<float>(y - y0);
    const float* r0 = g.ptr<float>(y0);
    const float* r1 = g.ptr<float>(y0 + 1);
    return (1 - fy) * ((1 - fx) * r0[x0] + fx * r0[x0 + 1]) + fy * ((1 - fx) * r1[x0] + fx * r1[x0 + 1]);
  };
  std::vector<Eigen::Vector2d> edge;
  constexpr double kStep = 0.5;
  for (int k = 0; k < 720; ++k) {
    const double a = 2 * M_PI * k / 720, cx = std::cos(a), cy = std::sin(a);
    std::vector<float> v;
    for (double t = *radius - reach; t <= *radius + reach; t += kStep) v.push_back(at(centre->x + t * cx, centre->y + t * cy));
    int best = -1;
    float drop = 8;  // DN over one step: weaker is no rim
    for (size_t i = 1; i + 1 < v.size(); ++i) {
      const float d = v[i - 1] - v[i + 1];
      if (d > drop) drop = d, best = static_cast<int>(i);
    }
    if (best < 2 || best + 2 >= static_cast<int>(v.size())) continue;
    const float dm = v[best - 2] - v[best], dp = v[best] - v[best + 2];
    const float den = dm - 2 * drop + dp;
    const double shift = den < 0 ? std::clamp(0.5 * (dm - dp) / den, -0.5, 0.5) : 0.0;
    const double t = *radius - reach + (best + shift) * kStep;
    edge.emplace_back(centre->x + t * cx, centre->y + t * cy);
  }
  Eigen::Vector2d c(centre->x, centre->y);
  double r = *radius;
  for (int round = 0; round < 3; ++round) {
    // x² + y² = 2 a x + 2 b y + (r² − a² − b²): linear in (a, b, c) (Kåsa).
    Eigen::MatrixXd A(edge.size(), 3);
    Eigen::VectorXd rhs(edge.size());
    for (size_t i = 0; i < edge.size(); ++i) {
      A.row(i) << 2 * edge[i].x(), 2 * edge[i].y(), 1;
      rhs(i) = edge[i].squaredNorm();
    }
    if (edge.size() < 90) return;
    const Eigen::Vector3d sol = A.colPivHouseholderQr().solve(rhs);
    c = sol.head<2>();
    r = std::sqrt(std::max(0.0, sol(2) + c.squaredNorm()));
    std::vector<Eigen::Vector2d> kept;
    for (const auto& e : edge)
      if (std::abs((e - c).norm() - r) < 1.5) kept.push_back(e);
    edge.swap(kept);
  }
  if (edge.size() < 90 || !(std::abs(r - *radius) < reach)) return;
  *centre = cv::Point2d(c.x(), c.y());
  *radius = r;
}

}  // namespace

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
  if (!(best > 0 && *radius < 0.5 * std::hypot(grey.cols, grey.rows) * 0.98 && best < 0.97 * small.total())) return false;
  RefineImageCircle(grey, 3 / f, centre, radius);
  return true;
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
  // Refine in the image itself: a window a third of the smallest corner spacing there, along
  // either grid direction (a board turned away is foreshortened along one: its rows may crowd
  // while its columns do not).
  double spacing = 1e9;
  for (size_t i = 0; i < pts.size(); ++i)
    for (size_t j = i + 1; j < pts.size(); ++j)
      spacing = std::min(spacing, static_cast<double>(std::hypot(pts[j].x - pts[i].x, pts[j].y - pts[i].y)));
  const int win = std::clamp(static_cast<int>(spacing / 3), 2, det.subpixel_window);
  if (det.refine_corners)
    cv::cornerSubPix(grey, pts, cv::Size(win, win), cv::Size(-1, -1),
                     cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 40, 0.01));
  for (const auto& p : pts) b.image_points.emplace_back(p.x, p.y);
  *out = std::move(b);
  *centroid_ray = sum.normalized();
  return true;
}

// A board that runs past the rim of the image circle: the detector extrapolates its grid into the
// black beyond it, or takes the rim's edge for a column of corners and shifts every index by one
// (both seen on the virtual 185° fisheye). Neither can be told from a true detection, so such a
// detection is refused: every corner's refinement window (a third of its nearest neighbour's
// distance) must fit inside the circle, found by FindImageCircle to a fraction of a pixel (an
// image without a circle, as from a full-frame lens, has no rim to check). On the virtual fisheye
// the boards this refuses had corners about 3 px from the rim; boards whose outer squares alone
// are cut (their corners ≥ 9 px inside) are kept, and they are right.
bool InsideTheRim(const cv::Mat& grey, const BoardDetection& b) {
  cv::Point2d c;
  double r = 0;
  if (!FindImageCircle(grey, &c, &r)) return true;
  auto inside = [&](const Eigen::Vector2d& p, double margin) { return std::hypot(p.x() - c.x, p.y() - c.y) + margin <= r; };
  for (size_t i = 0; i < b.image_points.size(); ++i) {
    double spacing = 1e9;
    for (size_t j = 0; j < b.image_points.size(); ++j)
      if (i != j) spacing = std::min(spacing, (b.image_points[i] - b.image_points[j]).norm());
    if (!inside(b.image_points[i], std::max(2.0, spacing / 3))) return false;
  }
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
    if (direct.ok()) {
      if (InsideTheRim(grey, *direct)) return OmniDetection{*direct, "direct"};
      direct = Status::NoSignal("the board runs past the image circle's rim (its corners there cannot be told from the rim)");
    }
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
  bool past_rim = false;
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
      if (!InsideTheRim(grey, b)) {
        past_rim = true;
        continue;
      }
      char how[96];
      std::snprintf(how, sizeof how, "rectified view %.0f deg off the axis", std::acos(std::clamp(centroid.z(), -1.0, 1.0)) * 180 / M_PI);
      return OmniDetection{std::move(b), how};
    }
  }
  if (past_rim)
    return Status::NoSignal("the board runs past the image circle's rim (its corners there cannot be told from the rim): "
                            "move it inwards");
  return Status::NoSignal(direct.status().message() + "; not in rectified views either (" +
                          (o.model ? std::string("through the given model") :
                                     "through an equidistant " + std::to_string(static_cast<int>(o.fov_deg)) + "-degree guess") +
                          ")");
}

}  // namespace fringe::calib
