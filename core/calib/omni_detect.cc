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

// Each point's distance to its nearest neighbour (corner spacing: a board foreshortened along one
// grid direction crowds only there).
inline double Distance(const cv::Point2f& a, const cv::Point2f& b) { return std::hypot(a.x - b.x, a.y - b.y); }
inline double Distance(const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return (a - b).norm(); }

template <typename Point>
std::vector<double> NearestSpacing(const std::vector<Point>& pts) {
  std::vector<double> out(pts.size(), 1e9);
  for (size_t i = 0; i < pts.size(); ++i)
    for (size_t j = i + 1; j < pts.size(); ++j) {
      const double d = Distance(pts[i], pts[j]);
      out[i] = std::min(out[i], d), out[j] = std::min(out[j], d);
    }
  return out;
}

template <typename Point>
double SmallestSpacing(const std::vector<Point>& pts) {
  const std::vector<double> s = NearestSpacing(pts);
  return s.empty() ? 1e9 : *std::min_element(s.begin(), s.end());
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
  const int win = std::clamp(static_cast<int>(SmallestSpacing(pts) / 3), 2, det.subpixel_window);
  if (det.refine_corners)
    cv::cornerSubPix(grey, pts, cv::Size(win, win), cv::Size(-1, -1),
                     cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 40, 0.01));
  for (const auto& p : pts) b.image_points.emplace_back(p.x, p.y);
  *out = std::move(b);
  *centroid_ray = sum.normalized();
  return true;
}

// The image circle, found once per image (FindImageCircle); `found` false: none (a full-frame lens).
struct ImageCircle {
  bool found = false;
  cv::Point2d centre;
  double radius = 0;
  explicit ImageCircle(const cv::Mat& grey) {
    centre = cv::Point2d(0.5 * (grey.cols - 1), 0.5 * (grey.rows - 1));
    radius = 0.5 * std::hypot(grey.cols, grey.rows);
    found = FindImageCircle(grey, &centre, &radius);
  }
};

// The first model to rectify with when none is given: an equidistant lens of `fov_deg` whose image
// circle is the image's (or the circle through the image corners).
geometry::EquidistantFisheye EquidistantGuess(const cv::Mat& grey, const ImageCircle& circle, double fov_deg) {
  geometry::EquidistantFisheye guess;
  guess.width = grey.cols, guess.height = grey.rows;
  guess.xc = circle.centre.x, guess.yc = circle.centre.y;
  guess.max_theta = 0.5 * fov_deg * M_PI / 180;
  guess.k = circle.radius / guess.max_theta;
  return guess;
}

// A board that runs past the rim of the image circle: the detector extrapolates its grid into the
// black beyond it, or takes the rim's edge for a column of corners and shifts every index by one
// (both seen on the virtual 185° fisheye). Neither can be told from a true detection, so such a
// detection is refused: every corner's refinement window (a third of its nearest neighbour's
// distance) must fit inside the circle, found by FindImageCircle to a fraction of a pixel (an
// image without a circle, as from a full-frame lens, has no rim to check). On the virtual fisheye
// the boards this refuses had corners about 3 px from the rim; boards whose outer squares alone
// are cut (their corners ≥ 9 px inside) are kept, and they are right.
bool InsideTheRim(const ImageCircle& circle, const BoardDetection& b) {
  if (!circle.found) return true;
  const std::vector<double> spacing = NearestSpacing(b.image_points);
  for (size_t i = 0; i < b.image_points.size(); ++i) {
    const Eigen::Vector2d& p = b.image_points[i];
    if (std::hypot(p.x() - circle.centre.x, p.y() - circle.centre.y) + std::max(2.0, spacing[i] / 3) > circle.radius)
      return false;
  }
  return true;
}

}  // namespace

base::StatusOr<OmniDetection> DetectBoardOmni(const cv::Mat& image, const BoardSpec& spec, const OmniDetectionOptions& o) {
  std::string why;
  if (!o.Check(&why)) return Status::InvalidArgument("omni board detection: " + why);
  if (image.empty()) return Status::BadInput("omni board detection: the image is empty");
  const cv::Mat grey = Grey(image);
  const ImageCircle circle(grey);
  base::StatusOr<BoardDetection> direct = Status::NoSignal("the plain detector was not tried");
  if (o.try_direct) {
    direct = DetectBoard(grey, spec, o.detection);
    if (direct.ok()) {
      if (InsideTheRim(circle, *direct)) return OmniDetection{*direct, "direct"};
      direct = Status::NoSignal("the board runs past the image circle's rim (its corners there cannot be told from the rim)");
    }
  }
  // A first model to rectify with.
  const geometry::EquidistantFisheye guess = EquidistantGuess(grey, circle, o.fov_deg);
  const geometry::CameraModel* model = o.model ? o.model : &guess;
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
      if (!InsideTheRim(circle, b)) {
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

base::StatusOr<OmniDetection> DetectBoardFromOuterCorners(const cv::Mat& image, const BoardSpec& spec,
                                                          const std::vector<Eigen::Vector2d>& clicks,
                                                          const OmniDetectionOptions& o) {
  std::string why;
  if (!o.Check(&why)) return Status::InvalidArgument("board from corners: " + why);
  if (spec.type != BoardType::kChessboard || spec.cols < 2 || spec.rows < 2)
    return Status::BadInput("board from corners: only a chessboard's outer corners can be clicked");
  if (image.empty()) return Status::BadInput("board from corners: the image is empty");
  if (clicks.size() != 4) return Status::BadInput("board from corners: need the 4 outer corners, got " + std::to_string(clicks.size()));
  const cv::Mat grey = Grey(image);
  for (const auto& c : clicks)
    if (!(c.x() >= 0 && c.y() >= 0 && c.x() <= grey.cols - 1 && c.y() <= grey.rows - 1))
      return Status::BadInput("board from corners: a click lies outside the image");
  // Convex, in either turning direction: the four cross products of consecutive edges share a sign.
  int positive = 0, negative = 0;
  for (int k = 0; k < 4; ++k) {
    const Eigen::Vector2d a = clicks[(k + 1) % 4] - clicks[k], b = clicks[(k + 2) % 4] - clicks[(k + 1) % 4];
    const double cross = a.x() * b.y() - a.y() * b.x();
    positive += cross > 0, negative += cross < 0;
  }
  if (positive != 4 && negative != 4)
    return Status::BadInput("board from corners: the 4 clicks are not a convex quadrilateral (click them in order around the board)");

  // The model the clicks' rays come from: the given one, the guess from the image circle, or
  // without a circle the image plane itself (a pinhole of any focal length).
  const ImageCircle circle(grey);
  const geometry::EquidistantFisheye guess = EquidistantGuess(grey, circle, o.fov_deg);
  const geometry::PinholeModel plain(geometry::PinholeCamera::FromFov(grey.cols, grey.rows, 60));
  const geometry::CameraModel* model = o.model ? o.model : circle.found ? static_cast<const geometry::CameraModel*>(&guess) : &plain;
  Eigen::Vector3d ray[4], mean = Eigen::Vector3d::Zero();
  for (int k = 0; k < 4; ++k) {
    if (!model->PixelToRay(clicks[k], &ray[k])) return Status::BadInput("board from corners: a click has no ray in the model");
    mean += ray[k];
  }
  // The plane facing the mean ray: R's third column is it.
  const Eigen::Matrix3d R = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), mean.normalized()).toRotationMatrix();
  auto to_plane = [&](const Eigen::Vector3d& d, cv::Point2d* q) {
    const Eigen::Vector3d l = R.transpose() * d;
    if (!(l.z() > 1e-6)) return false;
    *q = cv::Point2d(l.x() / l.z(), l.y() / l.z());
    return true;
  };
  std::vector<cv::Point2d> grid = {{0, 0}, {spec.cols - 1.0, 0}, {spec.cols - 1.0, spec.rows - 1.0}, {0, spec.rows - 1.0}}, plane(4);
  for (int k = 0; k < 4; ++k)
    if (!to_plane(ray[k], &plane[k])) return Status::BadInput("board from corners: the corners span more than a half sphere");
  const cv::Mat H = cv::findHomography(grid, plane, 0);  // exact through the 4 points
  auto predict = [&](double col, double row, Eigen::Vector2d* px) {
    std::vector<cv::Point2d> in = {{col, row}}, out;
    cv::perspectiveTransform(in, out, H);
    return model->ProjectPoint(R * Eigen::Vector3d(out[0].x, out[0].y, 1), px) && px->x() >= 2 && px->y() >= 2 &&
           px->x() <= grey.cols - 3 && px->y() <= grey.rows - 3;
  };
  BoardDetection b;
  std::vector<cv::Point2f> pts;
  for (int row = 0; row < spec.rows; ++row)
    for (int col = 0; col < spec.cols; ++col) {
      Eigen::Vector2d px;
      if (!predict(col, row, &px)) return Status::NoSignal("board from corners: a predicted corner falls outside the image");
      b.ids.push_back(row * spec.cols + col);
      pts.emplace_back(static_cast<float>(px.x()), static_cast<float>(px.y()));
    }
  const double spacing = SmallestSpacing(pts);
  if (!(spacing >= 4)) return Status::NoSignal("board from corners: the squares would be under 4 px: click the board's outer corners");
  // The squares alternate: sample each square's centre (predicted), split at the median.
  std::vector<float> level;
  std::vector<int> parity;
  for (int row = -1; row < spec.rows; ++row)
    for (int col = -1; col < spec.cols; ++col) {
      Eigen::Vector2d px;
      if (!predict(col + 0.5, row + 0.5, &px)) continue;
      cv::Mat patch;
      cv::getRectSubPix(grey, cv::Size(3, 3), cv::Point2f(static_cast<float>(px.x()), static_cast<float>(px.y())), patch, CV_32F);
      level.push_back(static_cast<float>(cv::mean(patch)[0]));
      parity.push_back(((row + 1) + (col + 1)) & 1);
    }
  std::vector<float> sorted = level;
  std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
  const float median = sorted[sorted.size() / 2];
  int agree = 0;
  for (size_t i = 0; i < level.size(); ++i) agree += (level[i] > median) == (parity[i] == 1);
  const double fraction = static_cast<double>(std::max<size_t>(agree, level.size() - agree)) / std::max<size_t>(level.size(), 1);
  if (fraction < 0.9) {
    char m[160];
    std::snprintf(m, sizeof m, "board from corners: only %.0f%% of the squares alternate as a %dx%d chessboard's would (the clicks are not its outer corners?)",
                  100 * fraction, spec.cols, spec.rows);
    return Status::NoSignal(m);
  }
  const int win = std::clamp(static_cast<int>(spacing / 3), 2, o.detection.subpixel_window);
  const cv::TermCriteria until(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 40, 0.01);
  cv::cornerSubPix(grey, pts, cv::Size(win, win), cv::Size(-1, -1), until);
  // A corner without structure (glare, a shadow, a smudge) cannot be measured: its smaller
  // structure-tensor eigenvalue is under 15 % of the corners' median. Such corners are left out.
  cv::Mat eig;
  cv::cornerMinEigenVal(grey, eig, 2 * win + 1, 3);
  std::vector<float> strength;
  for (const auto& p : pts)
    strength.push_back(eig.at<float>(std::clamp(cvRound(p.y), 0, eig.rows - 1), std::clamp(cvRound(p.x), 0, eig.cols - 1)));
  std::vector<float> ordered = strength;
  std::nth_element(ordered.begin(), ordered.begin() + ordered.size() / 2, ordered.end());
  const float weak = 0.15f * ordered[ordered.size() / 2];
  // The refined corners lie on one plane: a homography from the grid fits them on the plane facing
  // them (a click off by a square would leave a grid that does not). Fitted twice: the second time
  // from corners predicted by the first fit (all of the board, not just four clicks) and refined again.
  double rms = 0;
  for (int pass = 0; pass < 2; ++pass) {
    std::vector<cv::Point2d> g, q;
    std::vector<int> keep;
    for (size_t i = 0; i < pts.size(); ++i) {
      Eigen::Vector3d d;
      cv::Point2d t;
      if (strength[i] < weak || !model->PixelToRay(Eigen::Vector2d(pts[i].x, pts[i].y), &d) || !to_plane(d, &t)) continue;
      g.emplace_back(b.ids[i] % spec.cols, b.ids[i] / spec.cols);
      q.push_back(t);
      keep.push_back(static_cast<int>(i));
    }
    if (g.size() < 8) return Status::NoSignal("board from corners: fewer than 8 corners could be measured");
    const cv::Mat fit = cv::findHomography(g, q, 0);
    std::vector<cv::Point2d> back;
    cv::perspectiveTransform(g, back, fit);
    // In pixels: the plane's units scale by the clicks' pixels per plane unit.
    const double px_per_unit = spacing / std::max(1e-12, cv::norm(plane[1] - plane[0]) / (spec.cols - 1));
    double ss = 0;
    for (size_t i = 0; i < q.size(); ++i) ss += std::pow(cv::norm(back[i] - q[i]) * px_per_unit, 2);
    rms = std::sqrt(ss / q.size());
    if (pass == 1) {
      BoardDetection kept;
      for (int i : keep) {
        kept.ids.push_back(b.ids[i]);
        kept.image_points.emplace_back(pts[i].x, pts[i].y);
      }
      b = std::move(kept);
      break;
    }
    // Predict every corner from the fit, refine again.
    std::vector<cv::Point2d> all, on_plane;
    for (int row = 0; row < spec.rows; ++row)
      for (int col = 0; col < spec.cols; ++col) all.emplace_back(col, row);
    cv::perspectiveTransform(all, on_plane, fit);
    for (size_t i = 0; i < pts.size(); ++i) {
      Eigen::Vector2d px;
      if (model->ProjectPoint(R * Eigen::Vector3d(on_plane[i].x, on_plane[i].y, 1), &px))
        pts[i] = cv::Point2f(static_cast<float>(px.x()), static_cast<float>(px.y()));
    }
    cv::cornerSubPix(grey, pts, cv::Size(win, win), cv::Size(-1, -1), until);
  }
  // A pinhole has no rim (and a board in a dark room would pass for an image circle).
  if (!dynamic_cast<const geometry::PinholeModel*>(model) && !InsideTheRim(circle, b))
    return Status::NoSignal("board from corners: the board runs past the image circle's rim: its corners there cannot be found");
  char how[96];
  const int left_out = spec.cols * spec.rows - static_cast<int>(b.ids.size());
  if (left_out > 0)
    std::snprintf(how, sizeof how, "corners from 4 clicks (grid fit %.2f px; %d without structure left out)", rms, left_out);
  else
    std::snprintf(how, sizeof how, "corners from 4 clicks (grid fit %.2f px)", rms);
  if (rms > 0.25 * spacing + 1.0) {
    char m[160];
    std::snprintf(m, sizeof m, "board from corners: the refined corners do not form the board's grid (%.1f px off one plane)", rms);
    return Status::NoSignal(m);
  }
  return OmniDetection{std::move(b), how};
}

}  // namespace fringe::calib
