#include "core/reconstruct/stereo_phase.h"

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <mutex>

#include "core/base/parallel.h"

namespace fringe::reconstruct {

using base::Status;

bool StereoPhaseOptions::Check(std::string* why) const {
  auto fail = [&](const char* m) {
    if (why) *why = m;
    return false;
  };
  if (!(epipolar_band_px > 0 && epipolar_band_px <= 50)) return fail("epipolar_band_px: must be in (0, 50]");
  if (!(consistency_px > 0 && consistency_px <= 20)) return fail("consistency_px: must be in (0, 20]");
  if (!(max_ray_gap_mm > 0)) return fail("max_ray_gap_mm: must be > 0");
  std::string inner;
  if (!inverse.Check(&inner)) {
    if (why) *why = "inverse: " + inner;
    return false;
  }
  return true;
}

// The 2×2 normal equations of min |a d1 − b d2 − c2|².
bool ClosestOnRays(const Eigen::Vector3d& d1, const Eigen::Vector3d& d2, const Eigen::Vector3d& c2, Eigen::Vector2d* ab) {
  const double a11 = d1.dot(d1), a12 = -d1.dot(d2), a22 = d2.dot(d2);
  const double b1 = d1.dot(c2), b2 = -d2.dot(c2);
  const double det = a11 * a22 - a12 * a12;
  if (!(std::abs(det) > 1e-12 * a11 * a22)) return false;
  *ab = Eigen::Vector2d((b1 * a22 - a12 * b2) / det, (a11 * b2 - a12 * b1) / det);
  return true;
}

// Bilinear sample of a CV_32F map at (x, y); false when a needed neighbour is NaN or outside.
bool SampleMap(const cv::Mat& m, double x, double y, double* out) {
  const int x0 = static_cast<int>(std::floor(x)), y0 = static_cast<int>(std::floor(y));
  if (x0 < 0 || y0 < 0 || x0 + 1 >= m.cols || y0 + 1 >= m.rows) return false;
  const double fx = x - x0, fy = y - y0;
  const float a = m.at<float>(y0, x0), b = m.at<float>(y0, x0 + 1), c = m.at<float>(y0 + 1, x0),
              d = m.at<float>(y0 + 1, x0 + 1);
  if (!std::isfinite(a) || !std::isfinite(b) || !std::isfinite(c) || !std::isfinite(d)) return false;
  *out = (1 - fy) * ((1 - fx) * a + fx * b) + fy * ((1 - fx) * c + fx * d);
  return true;
}

namespace {
// SampleMap of two maps of one size at one position (the weights computed once).
bool SampleMaps(const cv::Mat& m1, const cv::Mat& m2, double x, double y, double* out1, double* out2) {
  const int x0 = static_cast<int>(std::floor(x)), y0 = static_cast<int>(std::floor(y));
  if (x0 < 0 || y0 < 0 || x0 + 1 >= m1.cols || y0 + 1 >= m1.rows) return false;
  const double fx = x - x0, fy = y - y0;
  const float* a0 = m1.ptr<float>(y0) + x0;
  const float* a1 = m1.ptr<float>(y0 + 1) + x0;
  const float* b0 = m2.ptr<float>(y0) + x0;
  const float* b1 = m2.ptr<float>(y0 + 1) + x0;
  if (!std::isfinite(a0[0] + a0[1] + a1[0] + a1[1] + b0[0] + b0[1] + b1[0] + b1[1])) return false;
  const double w00 = (1 - fx) * (1 - fy), w01 = fx * (1 - fy), w10 = (1 - fx) * fy, w11 = fx * fy;
  *out1 = w00 * a0[0] + w01 * a0[1] + w10 * a1[0] + w11 * a1[1];
  *out2 = w00 * b0[0] + w01 * b0[1] + w10 * b1[0] + w11 * b1[1];
  return true;
}
}  // namespace

namespace {
// Each camera's ray map alone (what TriangulateStereoPhase needs).
StereoRays MakeRays(const geometry::StereoPair& stereo) {
  StereoRays r;
  auto make = [](const geometry::PinholeCamera& c) {
    cv::Mat m(c.height, c.width, CV_32FC2);
    base::ParallelForRows(c.height, [&](int y0, int y1) {
      for (int y = y0; y < y1; ++y)
        for (int x = 0; x < c.width; ++x) {
          Eigen::Vector2d n;
          m.at<cv::Vec2f>(y, x) = c.PixelToNormalized(Eigen::Vector2d(x, y), &n) ? cv::Vec2f(n.x(), n.y()) : cv::Vec2f(NAN, NAN);
        }
    });
    return m;
  };
  r.left = make(stereo.left);
  r.right = make(stereo.right);
  return r;
}

// The rectification (Bouguet's frame: x along the baseline, z between the two optical axes).
StereoRectification MakeRectification(const geometry::StereoPair& stereo, const StereoRays& rays) {
  StereoRectification rect;
  const Eigen::Matrix3d& R = stereo.right_from_left.rotation;
  const Eigen::Vector3d c2 = -R.transpose() * stereo.right_from_left.translation;
  if (!(c2.norm() > 0)) return rect;
  Eigen::Vector3d e1 = c2.normalized();
  if (e1.x() < 0) e1 = -e1;  // rectified x runs as the left camera's x
  const Eigen::Vector3d axis = (Eigen::Vector3d::UnitZ() + R.transpose() * Eigen::Vector3d::UnitZ()).normalized();
  const Eigen::Vector3d cross = axis.cross(e1);
  if (!(cross.norm() > 1e-6)) return rect;  // a baseline along the optical axes: no rectification
  const Eigen::Vector3d e2 = cross.normalized(), e3 = e1.cross(e2);
  rect.rect_from_left.row(0) = e1;
  rect.rect_from_left.row(1) = e2;
  rect.rect_from_left.row(2) = e3;
  const geometry::PinholeCamera* cams[2] = {&stereo.left, &stereo.right};
  const cv::Mat* maps[2] = {&rays.left, &rays.right};
  // Each camera's rotation into the rectified frame.
  const Eigen::Matrix3d rot[2] = {rect.rect_from_left, rect.rect_from_left * R.transpose()};
  rect.f = 0.25 * (cams[0]->fx + cams[0]->fy + cams[1]->fx + cams[1]->fy);
  // The extent of each view: its border's rays in rectified coordinates (x per view, y shared),
  // at most twice the camera's own size around its centre (a strongly verged pair).
  double xmin[2], xmax[2], ymin = INFINITY, ymax = -INFINITY;
  for (int k = 0; k < 2; ++k) {
    xmin[k] = INFINITY, xmax[k] = -INFINITY;
    const cv::Mat& m = *maps[k];
    auto add = [&](int x, int y) {
      const cv::Vec2f h = m.at<cv::Vec2f>(y, x);
      if (!std::isfinite(h[0])) return;
      const Eigen::Vector3d v = rot[k] * Eigen::Vector3d(h[0], h[1], 1);
      if (!(v.z() > 1e-3)) return;
      xmin[k] = std::min(xmin[k], v.x() / v.z()), xmax[k] = std::max(xmax[k], v.x() / v.z());
      ymin = std::min(ymin, v.y() / v.z()), ymax = std::max(ymax, v.y() / v.z());
    };
    for (int x = 0; x < m.cols; x += 4) add(x, 0), add(x, m.rows - 1);
    for (int y = 0; y < m.rows; y += 4) add(0, y), add(m.cols - 1, y);
    add(m.cols - 1, m.rows - 1);
    if (!(xmax[k] > xmin[k])) return StereoRectification{};
  }
  if (!(ymax > ymin)) return StereoRectification{};
  auto clamp_extent = [&](double* lo, double* hi, int pixels) {
    const double mid = 0.5 * (*lo + *hi), half = std::min(0.5 * (*hi - *lo), pixels / rect.f);
    *lo = mid - half, *hi = mid + half;
  };
  clamp_extent(&ymin, &ymax, std::max(cams[0]->height, cams[1]->height));
  const int height = static_cast<int>(std::ceil((ymax - ymin) * rect.f)) + 3;
  rect.cy = -ymin * rect.f + 1;
  int width[2];
  for (int k = 0; k < 2; ++k) {
    clamp_extent(&xmin[k], &xmax[k], cams[k]->width);
    width[k] = static_cast<int>(std::ceil((xmax[k] - xmin[k]) * rect.f)) + 3;
    (k == 0 ? rect.cx_left : rect.cx_right) = -xmin[k] * rect.f + 1;
  }
  // Which original pixel each rectified pixel sees: its ray projected through the camera's model,
  // kept where the model's ray at that pixel comes back to it (a polynomial distortion folds rays
  // from beyond its reach into the image).
  for (int k = 0; k < 2; ++k) {
    cv::Mat& out = k == 0 ? rect.left_from_rect : rect.right_from_rect;
    out.create(height, width[k], CV_32FC2);
    const double cx = k == 0 ? rect.cx_left : rect.cx_right;
    const Eigen::Matrix3d cam_from_rect = rot[k].transpose();
    const geometry::PinholeCamera& cam = *cams[k];
    const cv::Mat& m = *maps[k];
    base::ParallelForRows(height, [&](int y0, int y1) {
      for (int y = y0; y < y1; ++y) {
        cv::Vec2f* o = out.ptr<cv::Vec2f>(y);
        for (int x = 0; x < width[k]; ++x) {
          o[x] = cv::Vec2f(NAN, NAN);
          const Eigen::Vector3d v = cam_from_rect * Eigen::Vector3d((x - cx) / rect.f, (y - rect.cy) / rect.f, 1);
          Eigen::Vector2d px;
          if (!cam.Project(v, &px) || !(px.x() >= 0 && px.y() >= 0 && px.x() <= cam.width - 1 && px.y() <= cam.height - 1)) continue;
          const cv::Vec2f h = m.at<cv::Vec2f>(static_cast<int>(std::lround(px.y())), static_cast<int>(std::lround(px.x())));
          const double ex = h[0] - v.x() / v.z(), ey = h[1] - v.y() / v.z();
          if (!(std::hypot(ex, ey) * rect.f < 2.0)) continue;
          o[x] = cv::Vec2f(static_cast<float>(px.x()), static_cast<float>(px.y()));
        }
      }
    });
  }
  rect.left_to_rect.create(rays.left.size(), CV_32FC2);
  base::ParallelForRows(rays.left.rows, [&](int y0, int y1) {
    for (int y = y0; y < y1; ++y)
      for (int x = 0; x < rays.left.cols; ++x) {
        const cv::Vec2f h = rays.left.at<cv::Vec2f>(y, x);
        const Eigen::Vector3d v = rot[0] * Eigen::Vector3d(h[0], h[1], 1);
        rect.left_to_rect.at<cv::Vec2f>(y, x) =
            std::isfinite(h[0]) && v.z() > 1e-3
                ? cv::Vec2f(static_cast<float>(rect.f * v.x() / v.z() + rect.cx_left), static_cast<float>(rect.f * v.y() / v.z() + rect.cy))
                : cv::Vec2f(NAN, NAN);
      }
  });
  return rect;
}
}  // namespace

StereoRays MakeStereoRays(const geometry::StereoPair& stereo) {
  StereoRays r = MakeRays(stereo);
  r.rect = MakeRectification(stereo, r);
  return r;
}

bool RayAt(const cv::Mat& rays, double x, double y, Eigen::Vector2d* ray) {
  const int x0 = static_cast<int>(std::floor(x)), y0 = static_cast<int>(std::floor(y));
  if (x0 < 0 || y0 < 0 || x0 + 1 >= rays.cols || y0 + 1 >= rays.rows) return false;
  const float fx = static_cast<float>(x - x0), fy = static_cast<float>(y - y0);
  const cv::Vec2f a = rays.at<cv::Vec2f>(y0, x0), b = rays.at<cv::Vec2f>(y0, x0 + 1), c = rays.at<cv::Vec2f>(y0 + 1, x0),
                  d = rays.at<cv::Vec2f>(y0 + 1, x0 + 1);
  const cv::Vec2f v = (1 - fy) * ((1 - fx) * a + fx * b) + fy * ((1 - fx) * c + fx * d);
  if (!std::isfinite(v[0]) || !std::isfinite(v[1])) return false;
  *ray = Eigen::Vector2d(v[0], v[1]);
  return true;
}

namespace stereo_output {

void Prepare(cv::Size left, geometry::PointCloud* cloud) {
  cloud->width = left.width;
  cloud->height = left.height;
  const size_t n = static_cast<size_t>(left.area());
  cloud->points.resize(n);
  cloud->colors.resize(n);
  cloud->quality.resize(n);
  cloud->projector.resize(n);
  cloud->normals.clear();
}

void ResetRow(int y, geometry::PointCloud* cloud) {
  const size_t row0 = static_cast<size_t>(y) * cloud->width;
  std::fill_n(cloud->points.begin() + row0, cloud->width, Eigen::Vector3f(NAN, NAN, NAN));
  std::fill_n(cloud->colors.begin() + row0, cloud->width, std::array<uint8_t, 3>{0, 0, 0});
  std::fill_n(cloud->quality.begin() + row0, cloud->width, 0.0f);
  std::fill_n(cloud->projector.begin() + row0, cloud->width, Eigen::Vector2f::Constant(NAN));
}

bool Midpoint(const Eigen::Vector3d& d1, const Eigen::Vector3d& d2, const Eigen::Vector3d& c2, double max_gap_mm,
              Eigen::Vector3d* point) {
  Eigen::Vector2d ab;
  if (!ClosestOnRays(d1, d2, c2, &ab)) return false;
  const Eigen::Vector3d p1 = ab(0) * d1, p2 = c2 + ab(1) * d2;
  if (!(ab(0) > 0 && ab(1) > 0) || (p1 - p2).norm() > max_gap_mm) return false;
  *point = 0.5 * (p1 + p2);
  return true;
}

void Set(size_t i, int x, int y, const Eigen::Vector3f& point, const Eigen::Vector2f& projector,
         const decode::DecodeResult& left, float tex_scale, geometry::PointCloud* cloud) {
  cloud->points[i] = point;
  const float g = left.texture.empty() ? 128.f : std::clamp(left.texture.at<float>(y, x) * tex_scale, 0.f, 255.f);
  const auto gb = static_cast<uint8_t>(g);
  cloud->colors[i] = {gb, gb, gb};
  cloud->quality[i] = left.quality.empty() ? 1.0f : left.quality.at<float>(y, x);
  cloud->projector[i] = projector;
}

void Tally::Add(const Tally& t) {
  candidates += t.candidates, no_match += t.no_match, off_epipolar += t.off_epipolar;
  inconsistent += t.inconsistent, ray_gap += t.ray_gap, matched += t.matched, epipolar_ss += t.epipolar_ss;
}

Status Tally::Finish(const std::string& what, StereoPhaseReport* report) const {
  report->candidates = candidates;
  report->no_match = no_match;
  report->off_epipolar = off_epipolar;
  report->inconsistent = inconsistent;
  report->ray_gap = ray_gap;
  report->matched = matched;
  report->epipolar_rms_px = matched > 0 ? std::sqrt(epipolar_ss / matched) : 0;
  if (matched == 0)
    return Status::NoSignal("stereo: no left pixel found its match in the right camera (" + std::to_string(candidates) +
                            " candidates" + what + "): do the two cameras see the same projected fringes, and is the "
                            "stereo calibration theirs?");
  return Status::Ok();
}

}  // namespace stereo_output

Status TriangulateStereoPhase(const decode::DecodeResult& left, const decode::DecodeResult& right,
                              const geometry::StereoPair& stereo, cv::Size projector,
                              const StereoPhaseOptions& options, geometry::PointCloud* cloud,
                              StereoPhaseReport* report, const StereoRays* given_rays) {
  std::string why;
  if (!options.Check(&why)) return Status::InvalidArgument("stereo options: " + why);
  for (const auto* d : {&left, &right}) {
    const char* which = d == &left ? "left" : "right";
    if (!d->vertical.present || !d->horizontal.present || d->vertical.coordinate.empty() ||
        d->horizontal.coordinate.empty())
      return Status::BadInput(std::string("stereo: the ") + which +
                              " captures need fringes in both directions (vertical and horizontal), each with an "
                              "absolute phase");
    if (d->vertical.relative || d->horizontal.relative)
      return Status::BadInput(std::string("stereo: the ") + which + " phase is relative: the sets need a cue or a reference");
  }
  const cv::Size ls = left.mask.size(), rs = right.mask.size();
  if (ls.width != stereo.left.width || ls.height != stereo.left.height)
    return Status::BadInput("stereo: the left captures are " + std::to_string(ls.width) + "x" + std::to_string(ls.height) +
                            " but the calibration's left camera is " + std::to_string(stereo.left.width) + "x" +
                            std::to_string(stereo.left.height));
  if (rs.width != stereo.right.width || rs.height != stereo.right.height)
    return Status::BadInput("stereo: the right captures are " + std::to_string(rs.width) + "x" + std::to_string(rs.height) +
                            " but the calibration's right camera is " + std::to_string(stereo.right.width) + "x" +
                            std::to_string(stereo.right.height));
  if (projector.width < 2 || projector.height < 2) return Status::InvalidArgument("stereo: projector size");
  *report = StereoPhaseReport{};
  // Projector coordinates, NaN outside each decode's mask.
  auto coords = [](const decode::DecodeResult& d, cv::Mat* u, cv::Mat* v) {
    const cv::Mat& cu = d.vertical.coordinate;
    const cv::Mat& cv_ = d.horizontal.coordinate;
    u->create(cu.size(), CV_32F);
    v->create(cu.size(), CV_32F);
    base::ParallelForRows(cu.rows, [&](int r0, int r1) {
      for (int y = r0; y < r1; ++y) {
        const float* a = cu.ptr<float>(y);
        const float* b = cv_.ptr<float>(y);
        const uint8_t* k = d.mask.ptr<uint8_t>(y);
        float* ou = u->ptr<float>(y);
        float* ov = v->ptr<float>(y);
        for (int x = 0; x < cu.cols; ++x) {
          ou[x] = k[x] ? a[x] : NAN;
          ov[x] = k[x] ? b[x] : NAN;
        }
      }
    });
  };
  cv::Mat lu, lv, ru, rv;
  coords(left, &lu, &lv);
  coords(right, &ru, &rv);
  // The two inverse maps at once, one per thread (each alone on its thread needs no partial maps
  // merged); on one core they are built one after the other.
  cv::Mat right_inverse, left_inverse;
  decode::InverseMapReport ir[2];
  Status built[2];
  decode::InverseMapOptions one = options.inverse;
  if (one.threads == 0) one.threads = cv::getNumThreads() >= 2 ? 1 : 0;
  cv::parallel_for_(cv::Range(0, 2), [&](const cv::Range& r) {
    for (int k = r.start; k < r.end; ++k)
      built[k] = k == 0 ? decode::InverseProjectorMap(ru, rv, projector, one, &right_inverse, &ir[0])
                        : decode::InverseProjectorMap(lu, lv, projector, one, &left_inverse, &ir[1]);
  });
  FRINGE_RETURN_IF_ERROR(built[0]);
  FRINGE_RETURN_IF_ERROR(built[1]);

  StereoRays own;
  if (!given_rays || cv::Size(given_rays->left.cols, given_rays->left.rows) != ls ||
                      cv::Size(given_rays->right.cols, given_rays->right.rows) != rs) own = MakeRays(stereo);
  const StereoRays& rays = (given_rays && cv::Size(given_rays->left.cols, given_rays->left.rows) == ls &&
                                 cv::Size(given_rays->right.cols, given_rays->right.rows) == rs) ? *given_rays : own;
  const Eigen::Matrix3d R = stereo.right_from_left.rotation;
  const Eigen::Vector3d t = stereo.right_from_left.translation;
  const Eigen::Vector3d c2 = -R.transpose() * t;  // the right camera's centre in the left frame
  Eigen::Matrix3d tx;
  tx << 0, -t.z(), t.y(), t.z(), 0, -t.x(), -t.y(), t.x(), 0;
  const Eigen::Matrix3d E = tx * R;  // x_rᵀ E x_l = 0 in normalized coordinates
  const double f_right = 0.5 * (stereo.right.fx + stereo.right.fy);
  const double half_band = 0.5 * options.epipolar_band_px;

  // Sized here, each row's entries reset by its own thread below (one pass over the memory).
  stereo_output::Prepare(ls, cloud);
  stereo_output::Tally total;
  std::mutex mutex;
  const float tex_scale = static_cast<float>(255.0 / std::max(1.0, left.full_scale));
  base::ParallelForRows(ls.height, [&](int r0, int r1) {
    stereo_output::Tally t;
    for (int y = r0; y < r1; ++y) {
      const float* lu_row = lu.ptr<float>(y);
      const float* lv_row = lv.ptr<float>(y);
      stereo_output::ResetRow(y, cloud);
      for (int x = 0; x < ls.width; ++x) {
        const float pu = lu_row[x], pv = lv_row[x];
        if (!std::isfinite(pu) || !std::isfinite(pv)) continue;
        ++t.candidates;
        cv::Point2f m;
        if (!decode::LookupInverseMap(right_inverse, pu, pv, &m, false)) {
          ++t.no_match;
          continue;
        }
        const cv::Vec2f rl = rays.left.at<cv::Vec2f>(y, x);
        Eigen::Vector2d xr;
        if (!std::isfinite(rl[0]) || !RayAt(rays.right, m.x, m.y, &xr)) {
          ++t.no_match;
          continue;
        }
        const Eigen::Vector3d hl(rl[0], rl[1], 1), hr(xr.x(), xr.y(), 1);
        const Eigen::Vector3d line = E * hl;
        const double dist = std::fabs(hr.dot(line)) / std::max(1e-12, std::sqrt(line.x() * line.x() + line.y() * line.y())) * f_right;
        if (dist > half_band) {
          ++t.off_epipolar;
          continue;
        }
        // Left–right: the right position's phases lead back to this pixel.
        double qu, qv;
        cv::Point2f back;
        if (!SampleMaps(ru, rv, m.x, m.y, &qu, &qv) ||
            !decode::LookupInverseMap(left_inverse, qu, qv, &back, false) ||
            (back.x - x) * (back.x - x) + (back.y - y) * (back.y - y) > options.consistency_px * options.consistency_px) {
          ++t.inconsistent;
          continue;
        }
        // Midpoint of the rays X = a·hl (left) and R X + t = b·hr (right), in the left frame.
        Eigen::Vector3d mid;
        if (!stereo_output::Midpoint(hl, R.transpose() * hr, c2, options.max_ray_gap_mm, &mid)) {
          ++t.ray_gap;
          continue;
        }
        stereo_output::Set(static_cast<size_t>(y) * ls.width + x, x, y, mid.cast<float>(), Eigen::Vector2f(pu, pv), left,
                           tex_scale, cloud);
        t.epipolar_ss += dist * dist;
        ++t.matched;
      }
    }
    std::lock_guard<std::mutex> lock(mutex);
    total.Add(t);
  });
  return total.Finish(", " + std::to_string(total.off_epipolar) + " off the epipolar band", report);
}

}  // namespace fringe::reconstruct
