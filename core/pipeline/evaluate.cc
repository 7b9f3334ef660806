#include "core/pipeline/evaluate.h"
#include "core/base/atomic_file.h"
#include "core/pipeline/maps_io.h"

#include <Eigen/Geometry>
#include <cmath>
#include <opencv2/imgproc.hpp>

namespace fringe::pipeline {

using base::Status;

base::StatusOr<TruthEvaluation> EvaluateAgainstTruth(const geometry::PointCloud& cloud,
                                                     const sim::GroundTruth& truth,
                                                     const geometry::PinholeCamera& cam,
                                                     const TruthEvaluationOptions& opt) {
  if (truth.depth.cols != cam.width || truth.depth.rows != cam.height)
    return Status::BadInput("ground truth is " + std::to_string(truth.depth.cols) + "x" +
                            std::to_string(truth.depth.rows) + " but the camera is " +
                            std::to_string(cam.width) + "x" + std::to_string(cam.height));
  const int w = cam.width, h = cam.height;
  // Considered truth pixels: in the mask, away from edges and jumps.
  cv::Mat edge(h, w, CV_8U, cv::Scalar(0));
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const float z = truth.depth.at<float>(y, x);
      bool e = truth.mask.at<uint8_t>(y, x) == 0 || !std::isfinite(z);
      const int nx[4] = {x - 1, x + 1, x, x}, ny[4] = {y, y, y - 1, y + 1};
      for (int k = 0; k < 4 && !e; ++k) {
        if (nx[k] < 0 || ny[k] < 0 || nx[k] >= w || ny[k] >= h) continue;
        const float zn = truth.depth.at<float>(ny[k], nx[k]);
        if (truth.mask.at<uint8_t>(ny[k], nx[k]) == 0 || !(std::abs(zn - z) <= opt.jump_mm)) e = true;
      }
      edge.at<uint8_t>(y, x) = e ? 255 : 0;
    }
  }
  // Considered: the truth mask, less (with a margin) everything within the margin of an edge.
  cv::Mat considered = truth.mask.clone();
  if (opt.edge_margin_px > 0) {
    const int k = 2 * opt.edge_margin_px + 1;
    cv::Mat excluded;
    cv::dilate(edge, excluded, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(k, k)));
    considered.setTo(0, excluded);
  }

  TruthEvaluation ev;
  ev.truth_pixels = static_cast<size_t>(cv::countNonZero(considered));
  // True surface points per pixel, for the local surface normal.
  cv::Mat rays = cam.NormalizedRayMap();
  auto truth_point = [&](int x, int y, Eigen::Vector3d* p) {
    if (x < 0 || y < 0 || x >= w || y >= h || !truth.mask.at<uint8_t>(y, x)) return false;
    const float z = truth.depth.at<float>(y, x);
    const cv::Vec2f r = rays.at<cv::Vec2f>(y, x);
    if (!std::isfinite(z) || !std::isfinite(r[0])) return false;
    *p = z * Eigen::Vector3d(r[0], r[1], 1.0);
    return true;
  };
  // One-sided or central difference along one image axis, not across a jump.
  auto tangent = [&](int x, int y, int dx, int dy, const Eigen::Vector3d& c, Eigen::Vector3d* t) {
    Eigen::Vector3d a, b;
    const bool ha = truth_point(x - dx, y - dy, &a) && std::abs(a.z() - c.z()) <= opt.jump_mm;
    const bool hb = truth_point(x + dx, y + dy, &b) && std::abs(b.z() - c.z()) <= opt.jump_mm;
    if (ha && hb) *t = b - a;
    else if (hb) *t = b - c;
    else if (ha) *t = c - a;
    else return false;
    return true;
  };
  cv::Mat hit(h, w, CV_8U, cv::Scalar(0));
  ev.error_map.create(h, w, CV_32F);
  ev.error_map.setTo(NAN);
  double sum = 0, sum2 = 0, maxabs = 0, sum2_ray = 0;
  for (const auto& p : cloud.points) {
    if (!geometry::PointCloud::IsValid(p)) continue;
    Eigen::Vector2d px;
    if (!cam.Project(p.cast<double>(), &px)) {
      ++ev.outside;
      continue;
    }
    const int x = static_cast<int>(std::lround(px.x())), y = static_cast<int>(std::lround(px.y()));
    if (x < 0 || y < 0 || x >= w || y >= h || !considered.at<uint8_t>(y, x)) {
      ++ev.outside;
      continue;
    }
    Eigen::Vector3d c;
    if (!truth_point(x, y, &c)) continue;
    const Eigen::Vector3d ray = c.normalized();
    const double e_ray = p.cast<double>().norm() - c.norm();
    // Distance to the true surface ≈ the along-ray error times |cos| of the ray to the normal.
    double cosine = 1.0;
    Eigen::Vector3d tu, tv;
    if (tangent(x, y, 1, 0, c, &tu) && tangent(x, y, 0, 1, c, &tv)) {
      const Eigen::Vector3d n = tu.cross(tv);
      if (n.norm() > 0) cosine = std::abs(n.normalized().dot(ray));
    }
    const double e = e_ray * cosine;
    sum += e;
    sum2 += e * e;
    sum2_ray += e_ray * e_ray;
    maxabs = std::max(maxabs, std::abs(e));
    if (std::abs(e) > opt.outlier_mm) ++ev.outliers;
    ++ev.points;
    hit.at<uint8_t>(y, x) = 255;
    ev.error_map.at<float>(y, x) = static_cast<float>(e);
  }
  if (ev.points == 0) return Status::BadInput("no point of the cloud falls on the ground truth");
  ev.mean_mm = sum / ev.points;
  ev.rms_mm = std::sqrt(sum2 / ev.points);
  ev.max_mm = maxabs;
  ev.outlier_fraction = static_cast<double>(ev.outliers) / ev.points;
  ev.rms_along_ray_mm = std::sqrt(sum2_ray / ev.points);
  ev.valid_fraction = ev.truth_pixels ? static_cast<double>(cv::countNonZero(hit)) / ev.truth_pixels : 0;
  return ev;
}

base::StatusOr<PlaneEvaluation> EvaluatePlane(const geometry::PointCloud& cloud) {
  std::vector<Eigen::Vector3d> pts;
  pts.reserve(cloud.size());
  for (const auto& p : cloud.points)
    if (geometry::PointCloud::IsValid(p)) pts.push_back(p.cast<double>());
  PlaneEvaluation ev;
  if (!geometry::FitPlane(pts, &ev.plane, &ev.rms_mm))
    return Status::BadInput("plane fit needs at least 3 non-collinear points, the cloud has " +
                            std::to_string(pts.size()));
  double lo = 1e300, hi = -1e300, sa = 0;
  for (const auto& p : pts) {
    const double d = ev.plane.SignedDistance(p);
    lo = std::min(lo, d);
    hi = std::max(hi, d);
    sa += std::abs(d);
  }
  ev.points = pts.size();
  ev.peak_to_peak_mm = hi - lo;
  ev.mean_abs_mm = sa / pts.size();
  return ev;
}

base::StatusOr<FlatBoardReport> EvaluateFlatBoard(const geometry::PointCloud& cloud, int map_width, int profile_row) {
  if (map_width < 16 || map_width > 8192) return Status::InvalidArgument("flat board: map width must be in [16, 8192]");
  auto fit = EvaluatePlane(cloud);
  if (!fit.ok()) return fit.status();
  FlatBoardReport r;
  r.fit = *fit;
  // In-plane axes: the camera's x axis projected onto the plane, and n × e1.
  const Eigen::Vector3d n = r.fit.plane.normal.normalized();
  Eigen::Vector3d e1 = Eigen::Vector3d::UnitX() - n.x() * n;
  if (e1.norm() < 1e-6) e1 = Eigen::Vector3d::UnitY() - n.y() * n;
  e1.normalize();
  const Eigen::Vector3d e2 = n.cross(e1).normalized();
  double lo1 = 1e300, hi1 = -1e300, lo2 = 1e300, hi2 = -1e300;
  for (const auto& p : cloud.points) {
    if (!geometry::PointCloud::IsValid(p)) continue;
    const Eigen::Vector3d q = p.cast<double>();
    lo1 = std::min(lo1, q.dot(e1));
    hi1 = std::max(hi1, q.dot(e1));
    lo2 = std::min(lo2, q.dot(e2));
    hi2 = std::max(hi2, q.dot(e2));
  }
  r.cell_mm = std::max(hi1 - lo1, hi2 - lo2) / map_width;
  if (!(r.cell_mm > 0)) return Status::BadInput("flat board: the points span no area");
  const int w = std::max(1, static_cast<int>(std::ceil((hi1 - lo1) / r.cell_mm)));
  const int h = std::max(1, static_cast<int>(std::ceil((hi2 - lo2) / r.cell_mm)));
  cv::Mat sum(h, w, CV_64F, cv::Scalar(0)), count(h, w, CV_32S, cv::Scalar(0));
  for (const auto& p : cloud.points) {
    if (!geometry::PointCloud::IsValid(p)) continue;
    const Eigen::Vector3d q = p.cast<double>();
    const int x = std::min(w - 1, static_cast<int>((q.dot(e1) - lo1) / r.cell_mm));
    const int y = std::min(h - 1, static_cast<int>((q.dot(e2) - lo2) / r.cell_mm));
    sum.at<double>(y, x) += r.fit.plane.SignedDistance(q);
    ++count.at<int>(y, x);
  }
  r.error_map.create(h, w, CV_32F);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const int c = count.at<int>(y, x);
      r.error_map.at<float>(y, x) = c ? static_cast<float>(sum.at<double>(y, x) / c) : NAN;
    }
  r.profile_row = profile_row < 0 ? h / 2 : std::min(profile_row, h - 1);
  const float* row = r.error_map.ptr<float>(r.profile_row);
  r.row_profile.assign(row, row + w);
  return r;
}

cv::Mat ErrorMapImage(const cv::Mat& error_mm, double range_mm) {
  CV_Assert(error_mm.type() == CV_32F);
  const double range = range_mm > 0 ? range_mm : 1.0;
  cv::Mat scaled(error_mm.size(), CV_8U), invalid(error_mm.size(), CV_8U);
  for (int y = 0; y < error_mm.rows; ++y)
    for (int x = 0; x < error_mm.cols; ++x) {
      const float e = error_mm.at<float>(y, x);
      invalid.at<uchar>(y, x) = std::isfinite(e) ? 0 : 255;
      const double t = std::isfinite(e) ? std::clamp(0.5 + 0.5 * e / range, 0.0, 1.0) : 0.0;
      scaled.at<uchar>(y, x) = static_cast<uchar>(std::lround(255 * t));
    }
  cv::Mat colour;
  cv::applyColorMap(scaled, colour, cv::COLORMAP_TURBO);
  colour.setTo(cv::Scalar(60, 60, 60), invalid);
  // A colour bar with labels on the right.
  const int bar_w = 24, label_w = 110, pad = 10;
  const int h = std::max(colour.rows, 200);
  cv::Mat out(h, colour.cols + pad + bar_w + label_w, CV_8UC3, cv::Scalar(255, 255, 255));
  colour.copyTo(out(cv::Rect(0, 0, colour.cols, colour.rows)));
  cv::Mat ramp(h - 20, 1, CV_8U);
  for (int y = 0; y < ramp.rows; ++y) ramp.at<uchar>(y) = static_cast<uchar>(255 - 255 * y / std::max(1, ramp.rows - 1));
  cv::Mat ramp_colour;
  cv::applyColorMap(ramp, ramp_colour, cv::COLORMAP_TURBO);
  cv::resize(ramp_colour, ramp_colour, cv::Size(bar_w, ramp.rows), 0, 0, cv::INTER_NEAREST);
  const int bx = colour.cols + pad;
  ramp_colour.copyTo(out(cv::Rect(bx, 10, bar_w, ramp.rows)));
  auto label = [&](double v, int y) {
    cv::putText(out, cv::format("%+.3f mm", v), cv::Point(bx + bar_w + 6, y), cv::FONT_HERSHEY_SIMPLEX, 0.45,
                cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  };
  label(range, 22);
  label(0, 10 + ramp.rows / 2 + 4);
  label(-range, 10 + ramp.rows);
  return out;
}

base::Status WriteFlatBoardMaps(const FlatBoardReport& report, const std::string& stem, double range_mm) {
  const double range = range_mm > 0 ? range_mm : 3 * report.fit.rms_mm;
  FRINGE_RETURN_IF_ERROR(WriteImageAtomically(stem + "_error.png", ErrorMapImage(report.error_map, range)));
  FRINGE_RETURN_IF_ERROR(WriteImageAtomically(stem + "_error.tiff", report.error_map));
  std::string csv = "position_mm,error_mm\n";
  for (size_t i = 0; i < report.row_profile.size(); ++i)
    if (std::isfinite(report.row_profile[i]))
      csv += cv::format("%.3f,%.5f\n", (i + 0.5) * report.cell_mm, report.row_profile[i]);
  return base::WriteTextFileAtomically(stem + "_profile.csv", csv);
}

FlatBoardsSummary CombineFlatBoards(const std::vector<FlatBoardReport>& boards) {
  FlatBoardsSummary s;
  double ss = 0;
  for (const auto& b : boards) {
    ss += b.fit.rms_mm * b.fit.rms_mm * b.fit.points;
    s.points += b.fit.points;
    s.peak_to_peak_mm = std::max(s.peak_to_peak_mm, b.fit.peak_to_peak_mm);
  }
  s.rms_mm = std::sqrt(ss / std::max<size_t>(s.points, 1));
  return s;
}

}  // namespace fringe::pipeline
