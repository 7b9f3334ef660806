#include "core/geometry/omni_warp.h"

#include <Eigen/Geometry>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "core/base/memory.h"
#include "core/base/parallel.h"

namespace fringe::geometry {
using base::Status;

bool PerspectiveViewOptions::Check(std::string* why) const {
  auto fail = [&](const char* m) {
    if (why) *why = m;
    return false;
  };
  if (size.width < 0 || size.height < 0 || size.width > kMaxImageSide || size.height > kMaxImageSide)
    return fail("size: each side in [1, 16384] (or empty for the camera's)");
  if (!(scale > 0 && scale < 1000)) return fail("scale: must be in (0, 1000)");
  if (!(fov_deg >= 0 && fov_deg < 179)) return fail("fov: must be in (0, 179) degrees (0: use the scale)");
  if (!std::isfinite(yaw_deg) || !std::isfinite(pitch_deg)) return fail("yaw, pitch: must be finite");
  return true;
}

bool PanoramaOptions::Check(std::string* why) const {
  auto fail = [&](const char* m) {
    if (why) *why = m;
    return false;
  };
  if (width < 1 || height < 1 || width > kMaxImageSide || height > kMaxImageSide) return fail("size: each side in [1, 16384]");
  if (!(r_min >= 0 && r_max > r_min && r_max < 1e5)) return fail("radii: need 0 <= r_min < r_max");
  return true;
}

Status PerspectiveViewMaps(const TaylorOmniCamera& camera, const PerspectiveViewOptions& o, cv::Mat* map_x, cv::Mat* map_y,
                           PinholeCamera* view, Eigen::Matrix3d* camera_from_view) {
  std::string why;
  if (!o.Check(&why)) return Status::InvalidArgument("perspective view: " + why);
  if (!camera.Check(&why)) return Status::BadInput("perspective view: the omni model: " + why);
  const cv::Size size = o.size.area() > 0 ? o.size : cv::Size(camera.width, camera.height);
  const double f = o.fov_deg > 0 ? 0.5 * size.width / std::tan(0.5 * o.fov_deg * M_PI / 180) : size.width / o.scale;
  const Eigen::Matrix3d R = (Eigen::AngleAxisd(o.yaw_deg * M_PI / 180, Eigen::Vector3d::UnitY()) *
                             Eigen::AngleAxisd(-o.pitch_deg * M_PI / 180, Eigen::Vector3d::UnitX()))
                                .toRotationMatrix();
  map_x->create(size, CV_32F);
  map_y->create(size, CV_32F);
  const double cx = size.width / 2.0, cy = size.height / 2.0;
  base::ParallelForRows(size.height, [&](int y0, int y1) {
    for (int y = y0; y < y1; ++y)
      for (int x = 0; x < size.width; ++x) {
        Eigen::Vector2d px;
        const bool ok = camera.ProjectPointFast(R * Eigen::Vector3d(x - cx, y - cy, f), &px);
        map_x->at<float>(y, x) = ok ? static_cast<float>(px.x()) : -1.f;
        map_y->at<float>(y, x) = ok ? static_cast<float>(px.y()) : -1.f;
      }
  });
  if (view) {
    *view = PinholeCamera{};
    view->width = size.width, view->height = size.height;
    view->fx = view->fy = f;
    view->cx = cx, view->cy = cy;
  }
  if (camera_from_view) *camera_from_view = R;
  return Status::Ok();
}

Status PanoramaMaps(const TaylorOmniCamera& camera, const PanoramaOptions& o, cv::Mat* map_x, cv::Mat* map_y) {
  std::string why;
  if (!o.Check(&why)) return Status::InvalidArgument("panorama: " + why);
  if (!camera.Check(&why)) return Status::BadInput("panorama: the omni model: " + why);
  map_x->create(o.height, o.width, CV_32F);
  map_y->create(o.height, o.width, CV_32F);
  for (int i = 0; i < o.height; ++i)
    for (int j = 0; j < o.width; ++j) {
      const double theta = -2 * M_PI * j / o.width;
      const double rho = o.r_max - (o.r_max - o.r_min) / o.height * i;
      map_x->at<float>(i, j) = static_cast<float>(camera.xc + rho * std::sin(theta));
      map_y->at<float>(i, j) = static_cast<float>(camera.yc + rho * std::cos(theta));
    }
  return Status::Ok();
}

namespace {
// The maps (two floats a pixel) and the output image of a WxH view, against the memory budget.
Status FitsTheBudget(const char* what, const cv::Size& size, const cv::Mat& image) {
  const uint64_t need = static_cast<uint64_t>(size.width) * static_cast<uint64_t>(size.height) *
                        (2 * sizeof(float) + static_cast<uint64_t>(image.elemSize()));
  const uint64_t budget = base::MemoryBudgetBytes();
  if (need > budget)
    return Status::BadInput(std::string(what) + ": " + std::to_string(size.width) + "x" + std::to_string(size.height) +
                            " needs " + std::to_string(need >> 20) + " MiB (its maps and image), more than the " +
                            std::to_string(budget >> 20) + " MiB budget (half of this machine's memory or ulimit -v)");
  return Status::Ok();
}

Status SameSize(const cv::Mat& image, const TaylorOmniCamera& camera) {
  if (image.empty()) return Status::BadInput("the image is empty");
  if (image.cols != camera.width || image.rows != camera.height)
    return Status::BadInput("the image is " + std::to_string(image.cols) + "x" + std::to_string(image.rows) +
                            " but the calibration is for " + std::to_string(camera.width) + "x" + std::to_string(camera.height));
  return Status::Ok();
}
}  // namespace

base::StatusOr<cv::Mat> RenderPerspectiveView(const cv::Mat& image, const TaylorOmniCamera& camera,
                                              const PerspectiveViewOptions& options) {
  FRINGE_RETURN_IF_ERROR(SameSize(image, camera));
  FRINGE_RETURN_IF_ERROR(FitsTheBudget("perspective view",
                                       options.size.area() > 0 ? options.size : cv::Size(camera.width, camera.height), image));
  cv::Mat mx, my, out;
  FRINGE_RETURN_IF_ERROR(PerspectiveViewMaps(camera, options, &mx, &my));
  cv::remap(image, out, mx, my, cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar::all(0));
  return out;
}

base::StatusOr<cv::Mat> RenderPanorama(const cv::Mat& image, const TaylorOmniCamera& camera, const PanoramaOptions& options) {
  FRINGE_RETURN_IF_ERROR(SameSize(image, camera));
  FRINGE_RETURN_IF_ERROR(FitsTheBudget("panorama", cv::Size(options.width, options.height), image));
  cv::Mat mx, my, out;
  FRINGE_RETURN_IF_ERROR(PanoramaMaps(camera, options, &mx, &my));
  cv::remap(image, out, mx, my, cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar::all(0));
  return out;
}

}  // namespace fringe::geometry
