#include "core/calib/projector_mapping.h"

#include <cmath>
#include <opencv2/calib3d.hpp>

namespace fringe::calib {

using base::Status;

bool ParseHomographyEstimator(const std::string& name, HomographyEstimator* e) {
  if (name == "lsq" || name == "least-squares") *e = HomographyEstimator::kLeastSquares;
  else if (name == "ransac") *e = HomographyEstimator::kRansac;
  else if (name == "lmeds") *e = HomographyEstimator::kLmeds;
  else return false;
  return true;
}

bool CornerMappingOptions::Check(std::string* why) const {
  if (window_px < 2 || window_px > 100) {
    if (why) *why = "window_px must be in [2, 100]";
    return false;
  }
  if (min_pixels < 4) {
    if (why) *why = "min_pixels must be at least 4";
    return false;
  }
  if (!(ransac_threshold_px > 0)) {
    if (why) *why = "ransac_threshold_px must be positive";
    return false;
  }
  return true;
}

base::StatusOr<ViewObservations> MapCornersToProjector(const ViewObservations& camera_view, const cv::Mat& u,
                                                       const cv::Mat& v, const cv::Mat& mask,
                                                       const CornerMappingOptions& options,
                                                       CornerMappingReport* report) {
  std::string why;
  if (!options.Check(&why)) return Status::InvalidArgument("corner mapping: " + why);
  if (u.type() != CV_32F || v.type() != CV_32F || u.size() != v.size())
    return Status::InvalidArgument("corner mapping: u and v must be CV_32F maps of the same size");
  if (!mask.empty() && (mask.type() != CV_8U || mask.size() != u.size()))
    return Status::InvalidArgument("corner mapping: mask must be CV_8U of the maps' size");
  ViewObservations out;
  out.name = camera_view.name;
  CornerMappingReport r;
  const int method = options.estimator == HomographyEstimator::kRansac  ? cv::RANSAC
                     : options.estimator == HomographyEstimator::kLmeds ? cv::LMEDS
                                                                        : 0;
  std::vector<cv::Point2f> cam, proj;
  for (size_t i = 0; i < camera_view.image.size(); ++i) {
    const Eigen::Vector2d& c = camera_view.image[i];
    const int cx = static_cast<int>(std::lround(c.x())), cy = static_cast<int>(std::lround(c.y()));
    cam.clear();
    proj.clear();
    for (int y = std::max(0, cy - options.window_px); y <= std::min(u.rows - 1, cy + options.window_px); ++y) {
      const float* pu = u.ptr<float>(y);
      const float* pv = v.ptr<float>(y);
      const uchar* pm = mask.empty() ? nullptr : mask.ptr<uchar>(y);
      for (int x = std::max(0, cx - options.window_px); x <= std::min(u.cols - 1, cx + options.window_px); ++x) {
        if ((pm && !pm[x]) || !std::isfinite(pu[x]) || !std::isfinite(pv[x])) continue;
        cam.emplace_back(static_cast<float>(x), static_cast<float>(y));
        proj.emplace_back(pu[x], pv[x]);
      }
    }
    if (static_cast<int>(cam.size()) < options.min_pixels) {
      ++r.dropped;
      continue;
    }
    const cv::Mat h = cv::findHomography(cam, proj, method, options.ransac_threshold_px);
    if (h.empty()) {
      ++r.dropped;
      continue;
    }
    const double w = h.at<double>(2, 0) * c.x() + h.at<double>(2, 1) * c.y() + h.at<double>(2, 2);
    const double px = (h.at<double>(0, 0) * c.x() + h.at<double>(0, 1) * c.y() + h.at<double>(0, 2)) / w;
    const double py = (h.at<double>(1, 0) * c.x() + h.at<double>(1, 1) * c.y() + h.at<double>(1, 2)) / w;
    if (!std::isfinite(px) || !std::isfinite(py)) {
      ++r.dropped;
      continue;
    }
    if (options.projector.width > 0 && !InsideImage({px, py}, options.projector.width, options.projector.height)) {
      ++r.dropped;
      ++r.outside;
      continue;
    }
    out.object.push_back(camera_view.object[i]);
    out.image.emplace_back(px, py);
    ++r.mapped;
  }
  if (report) *report = r;
  return out;
}

}  // namespace fringe::calib
