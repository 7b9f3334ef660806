#include "core/calib/camera_calibration.h"

#include <ceres/ceres.h>
#include <ceres/covariance.h>
#include <ceres/manifold.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <opencv2/calib3d.hpp>

#include "core/calib/cost_functions.h"

namespace fringe::calib {
namespace {

using base::Status;
using geometry::PinholeCamera;
using geometry::Rigid3;

std::array<double, kPoseSize> ToPose(const Rigid3& r) {
  std::array<double, kPoseSize> p{};
  const Eigen::Matrix3d m = r.rotation;  // column-major, as ceres expects
  ceres::RotationMatrixToAngleAxis(m.data(), p.data());
  for (int i = 0; i < 3; ++i) p[3 + i] = r.translation(i);
  return p;
}

Rigid3 FromPose(const double* p) {
  Rigid3 r;
  ceres::AngleAxisToRotationMatrix(p, r.rotation.data());
  r.translation = Eigen::Vector3d(p[3], p[4], p[5]);
  return r;
}

std::array<double, kIntrinsicsSize> ToIntrinsics(const PinholeCamera& c) {
  return {c.fx, c.fy / c.fx, c.cx, c.cy, c.distortion[0], c.distortion[1], c.distortion[2], c.distortion[3],
          c.distortion[4]};
}

void FromIntrinsics(const double* in, PinholeCamera* c) {
  c->fx = in[0];
  c->fy = in[0] * in[1];
  c->cx = in[2];
  c->cy = in[3];
  c->skew = 0;
  for (int i = 0; i < 5; ++i) c->distortion[i] = in[4 + i];
}

/// Indices of the intrinsics block that stay constant.
std::vector<int> FixedIntrinsics(DistortionModel model, bool fix_aspect, bool fix_pp) {
  std::vector<int> fixed;
  if (fix_aspect) fixed.push_back(1);
  if (fix_pp) {
    fixed.push_back(2);
    fixed.push_back(3);
  }
  const auto free = FreeDistortion(model);
  for (int i = 0; i < 5; ++i)
    if (!free[i]) fixed.push_back(4 + i);
  return fixed;
}

void SetIntrinsicsManifold(ceres::Problem* problem, double* intr, const std::vector<int>& fixed) {
  if (!fixed.empty()) problem->SetManifold(intr, new ceres::SubsetManifold(kIntrinsicsSize, fixed));
}

class JobCallback : public ceres::IterationCallback {
 public:
  explicit JobCallback(base::JobContext* job) : job_(job) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary& s) override {
    if (!job_) return ceres::SOLVER_CONTINUE;
    return job_->Step("iteration " + std::to_string(s.iteration) + ", cost " + std::to_string(s.cost))
               ? ceres::SOLVER_CONTINUE
               : ceres::SOLVER_ABORT;
  }

 private:
  base::JobContext* job_;
};

ceres::Solver::Options SolverOptions(int max_iterations, int parameters) {
  ceres::Solver::Options o;
  o.linear_solver_type = parameters < 400 ? ceres::DENSE_SCHUR : ceres::SPARSE_SCHUR;
  o.max_num_iterations = max_iterations;
  o.function_tolerance = 1e-12;
  o.gradient_tolerance = 1e-12;
  o.parameter_tolerance = 1e-12;
  o.num_threads = 1;
  o.logging_type = ceres::SILENT;
  return o;
}

/// Runs the solver as a stage of `job` (one step per iteration; Cancel aborts it).
Status Solve(ceres::Problem* problem, int max_iterations, int parameters, const std::string& stage,
             const std::string& message, base::JobContext* job) {
  ceres::Solver::Options so = SolverOptions(max_iterations, parameters);
  JobCallback callback(job);
  so.callbacks.push_back(&callback);
  if (job) job->BeginStage(stage, max_iterations, message);
  ceres::Solver::Summary summary;
  ceres::Solve(so, problem, &summary);
  if (summary.termination_type == ceres::USER_FAILURE || (job && job->Cancelled())) return Status::Cancelled();
  if (!summary.IsSolutionUsable()) return Status::BadInput(stage + " failed: " + summary.message);
  return Status::Ok();
}

/// Covariance blocks of `blocks` (pairs of the same block), scaled by sigma².
bool Covariances(ceres::Problem* problem, const std::vector<const double*>& blocks, int parameters, double sigma2,
                 std::vector<std::vector<double>>* out, const std::vector<int>& sizes) {
  ceres::Covariance::Options co;
  co.algorithm_type = parameters < 600 ? ceres::DENSE_SVD : ceres::SPARSE_QR;
  // No gauge freedom (the board fixes the frame): a rank-deficient system means parameters the
  // views do not determine, and the computation fails rather than hide it.
  co.null_space_rank = 0;
  co.min_reciprocal_condition_number = 1e-14;
  ceres::Covariance cov(co);
  std::vector<std::pair<const double*, const double*>> pairs;
  for (const double* b : blocks) pairs.emplace_back(b, b);
  if (!cov.Compute(pairs, problem)) return false;
  out->clear();
  for (size_t i = 0; i < blocks.size(); ++i) {
    std::vector<double> c(sizes[i] * sizes[i]);
    cov.GetCovarianceBlock(blocks[i], blocks[i], c.data());
    for (double& v : c) v *= sigma2;
    out->push_back(std::move(c));
  }
  return true;
}

/// sin(tilt) of a view, an upper bound that needs no intrinsics: for H = K[r1 r2 t] normalized by
/// h33, (h31, h32) = (r1z, r2z) / tz and sin(tilt)² = r1z² + r2z²; tz ≤ f_max · L_mm / L_px with the
/// largest plausible focal length f_max = 20 · image size.
double TiltUpperBoundSin(const ViewObservations& v, int width, int height) {
  const auto persp = BoardPerspective(v);
  if (!persp) return 1;
  const double h31 = persp->x(), h32 = persp->y();
  double l_mm = 0, l_px = 0;
  for (size_t i = 1; i < v.object.size(); ++i) {
    const double d_mm = (v.object[i] - v.object[0]).norm();
    if (d_mm > l_mm) {
      l_mm = d_mm;
      l_px = (v.image[i] - v.image[0]).norm();
    }
  }
  if (!(l_px > 0)) return 1;
  const double f_max = 20.0 * std::max(width, height);
  return std::min(1.0, f_max * l_mm / l_px * std::hypot(h31, h32));
}

}  // namespace

bool InsideImage(const Eigen::Vector2d& p, int width, int height) {
  return p.x() >= -0.5 && p.y() >= -0.5 && p.x() <= width - 0.5 && p.y() <= height - 0.5;
}

namespace {

Status CheckViews(const std::vector<ViewObservations>& views, int width, int height, int min_views) {
  if (width <= 0 || height <= 0) return Status::InvalidArgument("image size must be positive");
  if (static_cast<int>(views.size()) < min_views) {
    return Status::BadInput("too few views: " + std::to_string(views.size()) + " usable, at least " +
                            std::to_string(min_views) + " needed (capture the board in more poses)");
  }
  for (const auto& v : views) {
    const std::string name = v.name.empty() ? "a view" : v.name;
    if (v.object.size() != v.image.size()) return Status::InvalidArgument(name + ": object/image point counts differ");
    if (v.object.size() < 6) {
      return Status::BadInput(name + ": " + std::to_string(v.object.size()) + " board points, at least 6 needed");
    }
    for (size_t i = 0; i < v.object.size(); ++i) {
      if (v.object[i].z() != 0) return Status::InvalidArgument(name + ": object points must lie on z = 0");
      const Eigen::Vector2d& p = v.image[i];
      if (!InsideImage(p, width, height)) {
        return Status::BadInput(name + ": point " + std::to_string(i) + " at (" + std::to_string(p.x()) + ", " +
                                std::to_string(p.y()) + ") lies outside the " + std::to_string(width) + "x" +
                                std::to_string(height) + " image (wrong image size?)");
      }
    }
  }
  return Status::Ok();
}

}  // namespace

bool ParseDistortionModel(const std::string& name, DistortionModel* model) {
  static const std::map<std::string, DistortionModel> names = {
      {"none", DistortionModel::kNone},          {"k1", DistortionModel::kK1},
      {"k1k2", DistortionModel::kK1K2},          {"k1k2p1p2", DistortionModel::kK1K2P1P2},
      {"full", DistortionModel::kFull},          {"k1k2p1p2k3", DistortionModel::kFull}};
  auto it = names.find(name);
  if (it == names.end()) return false;
  *model = it->second;
  return true;
}

const char* DistortionModelName(DistortionModel model) {
  switch (model) {
    case DistortionModel::kNone: return "none";
    case DistortionModel::kK1: return "k1";
    case DistortionModel::kK1K2: return "k1k2";
    case DistortionModel::kK1K2P1P2: return "k1k2p1p2";
    case DistortionModel::kFull: return "full";
  }
  return "?";
}

std::array<bool, 5> FreeDistortion(DistortionModel model) {
  switch (model) {
    case DistortionModel::kNone: return {false, false, false, false, false};
    case DistortionModel::kK1: return {true, false, false, false, false};
    case DistortionModel::kK1K2: return {true, true, false, false, false};
    case DistortionModel::kK1K2P1P2: return {true, true, true, true, false};
    case DistortionModel::kFull: return {true, true, true, true, true};
  }
  return {};
}

bool CameraCalibrationOptions::Check(std::string* why) const {
  if (max_iterations < 1) {
    if (why) *why = "max_iterations must be at least 1";
    return false;
  }
  if (min_views < 1) {
    if (why) *why = "min_views must be at least 1";
    return false;
  }
  if (!(min_tilt_deg >= 0 && min_tilt_deg < 45)) {
    if (why) *why = "min_tilt_deg must be in [0, 45)";
    return false;
  }
  return true;
}

std::optional<Eigen::Vector2d> BoardPerspective(const ViewObservations& v) {
  if (v.object.size() < 4 || v.object.size() != v.image.size()) return std::nullopt;
  std::vector<cv::Point2f> obj, img;
  for (size_t i = 0; i < v.object.size(); ++i) {
    obj.emplace_back(static_cast<float>(v.object[i].x()), static_cast<float>(v.object[i].y()));
    img.emplace_back(static_cast<float>(v.image[i].x()), static_cast<float>(v.image[i].y()));
  }
  const cv::Mat h = cv::findHomography(obj, img, 0);
  if (h.empty() || std::abs(h.at<double>(2, 2)) < 1e-300) return std::nullopt;
  return Eigen::Vector2d(h.at<double>(2, 0) / h.at<double>(2, 2), h.at<double>(2, 1) / h.at<double>(2, 2));
}

ViewObservations ObservationsFromDetection(const std::string& name, const BoardSpec& board,
                                           const BoardDetection& detection) {
  const auto object = board.ObjectPoints();
  ViewObservations v;
  v.name = name;
  for (size_t i = 0; i < detection.ids.size(); ++i) {
    v.object.push_back(object[detection.ids[i]]);
    v.image.push_back(detection.image_points[i]);
  }
  return v;
}

std::vector<ViewObservations> WithoutViews(const std::vector<ViewObservations>& views, const std::vector<int>& drop) {
  std::vector<ViewObservations> out;
  for (int i = 0; i < static_cast<int>(views.size()); ++i)
    if (std::find(drop.begin(), drop.end(), i) == drop.end()) out.push_back(views[i]);
  return out;
}

std::vector<int> RepeatedViews(const std::vector<ViewObservations>& views, double tolerance_px) {
  std::vector<int> repeats(views.size(), -1);
  std::vector<size_t> distinct;
  for (size_t i = 0; i < views.size(); ++i) {
    for (size_t d : distinct) {
      const auto& a = views[i].image;
      const auto& b = views[d].image;
      if (a.size() != b.size() || a.empty()) continue;
      double sum = 0;
      for (size_t k = 0; k < a.size(); ++k) sum += (a[k] - b[k]).norm();
      if (sum / a.size() < tolerance_px) {
        repeats[i] = static_cast<int>(d);
        break;
      }
    }
    if (repeats[i] < 0) distinct.push_back(i);
  }
  return repeats;
}

base::StatusOr<CameraCalibration> CalibrateCamera(const std::vector<ViewObservations>& views, int width, int height,
                                                  const CameraCalibrationOptions& options, base::JobContext* job) {
  std::string why;
  if (!options.Check(&why)) return Status::InvalidArgument("calibration options: " + why);
  FRINGE_RETURN_IF_ERROR(CheckViews(views, width, height, std::max(options.min_views, 1)));
  // The same pose many times is one view: it constrains nothing more and hides a bad set.
  {
    const auto repeats = RepeatedViews(views);
    int distinct = 0, first_repeat = -1;
    for (size_t i = 0; i < repeats.size(); ++i) {
      if (repeats[i] < 0) ++distinct;
      else if (first_repeat < 0) first_repeat = static_cast<int>(i);
    }
    if (distinct < std::max(options.min_views, 3))
      return Status::BadInput("degenerate views: only " + std::to_string(distinct) + " distinct board poses among " +
                              std::to_string(views.size()) + " views (" + views[first_repeat].name + " repeats " +
                              views[repeats[first_repeat]].name + "); move the board between views");
  }

  // Degenerate poses: the focal length needs views that are not all fronto-parallel.
  double best_tilt = 0;
  for (const auto& v : views) best_tilt = std::max(best_tilt, TiltUpperBoundSin(v, width, height));
  if (std::asin(best_tilt) * 180 / M_PI < options.min_tilt_deg) {
    return Status::BadInput("degenerate poses: all " + std::to_string(views.size()) +
                            " views are fronto-parallel (tilt below " + std::to_string(options.min_tilt_deg) +
                            "°), so the focal length cannot be determined; tilt the board by 20–45° in some views");
  }

  // 1. OpenCV's planar method for the start.
  std::vector<std::vector<cv::Point3f>> obj(views.size());
  std::vector<std::vector<cv::Point2f>> img(views.size());
  for (size_t v = 0; v < views.size(); ++v) {
    for (size_t i = 0; i < views[v].object.size(); ++i) {
      obj[v].emplace_back(static_cast<float>(views[v].object[i].x()), static_cast<float>(views[v].object[i].y()), 0.f);
      img[v].emplace_back(static_cast<float>(views[v].image[i].x()), static_cast<float>(views[v].image[i].y()));
    }
  }
  int flags = 0;
  const auto free = FreeDistortion(options.model);
  if (!free[0]) flags |= cv::CALIB_FIX_K1;
  if (!free[1]) flags |= cv::CALIB_FIX_K2;
  if (!free[2] || !free[3]) flags |= cv::CALIB_ZERO_TANGENT_DIST;
  if (!free[4]) flags |= cv::CALIB_FIX_K3;
  if (options.fix_aspect_ratio) flags |= cv::CALIB_FIX_ASPECT_RATIO;
  if (options.fix_principal_point) flags |= cv::CALIB_FIX_PRINCIPAL_POINT;
  cv::Mat k = cv::Mat::eye(3, 3, CV_64F), d = cv::Mat::zeros(1, 5, CV_64F);
  std::vector<cv::Mat> rvecs, tvecs;
  try {
    cv::calibrateCamera(obj, img, cv::Size(width, height), k, d, rvecs, tvecs, flags,
                        cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 30, 1e-9));
  } catch (const cv::Exception& e) {
    return Status::BadInput(std::string("the planar initialisation failed (degenerate views?): ") + e.err);
  }
  PinholeCamera cam;
  cam.width = width;
  cam.height = height;
  cam.fx = k.at<double>(0, 0);
  cam.fy = k.at<double>(1, 1);
  cam.cx = k.at<double>(0, 2);
  cam.cy = k.at<double>(1, 2);
  for (int i = 0; i < 5; ++i) cam.distortion[i] = d.at<double>(i);
  if (!(cam.fx > 0 && cam.fy > 0 && std::isfinite(cam.fx) && std::isfinite(cam.fy))) {
    return Status::BadInput("the planar initialisation gave no valid focal length (degenerate views?)");
  }

  // 2. Bundle adjustment.
  auto intr = ToIntrinsics(cam);
  std::vector<std::array<double, kPoseSize>> poses(views.size());
  ceres::Problem problem;
  int n_points = 0;
  for (size_t v = 0; v < views.size(); ++v) {
    cv::Mat r;
    cv::Rodrigues(rvecs[v], r);
    Rigid3 pose;
    for (int i = 0; i < 3; ++i) {
      pose.translation(i) = tvecs[v].at<double>(i);
      for (int j = 0; j < 3; ++j) pose.rotation(i, j) = r.at<double>(i, j);
    }
    poses[v] = ToPose(pose);
    for (size_t i = 0; i < views[v].object.size(); ++i) {
      problem.AddResidualBlock(ReprojectionCost::Create(views[v].object[i], views[v].image[i]), nullptr, intr.data(),
                               poses[v].data());
      ++n_points;
    }
  }
  const std::vector<int> fixed = FixedIntrinsics(options.model, options.fix_aspect_ratio, options.fix_principal_point);
  SetIntrinsicsManifold(&problem, intr.data(), fixed);
  const int free_params = kIntrinsicsSize - static_cast<int>(fixed.size()) + kPoseSize * static_cast<int>(views.size());
  FRINGE_RETURN_IF_ERROR(Solve(&problem, options.max_iterations, free_params, "bundle adjustment",
                               "refining intrinsics and poses", job));

  CameraCalibration out;
  out.model = options.model;
  out.fixed_aspect_ratio = options.fix_aspect_ratio;
  out.fixed_principal_point = options.fix_principal_point;
  out.camera = cam;
  FromIntrinsics(intr.data(), &out.camera);
  out.observations = n_points;
  double ssr = 0;
  for (size_t v = 0; v < views.size(); ++v) {
    out.camera_from_board.push_back(FromPose(poses[v].data()));
    out.view_names.push_back(views[v].name);
    std::vector<Eigen::Vector2d> res;
    double view_ssr = 0;
    for (size_t i = 0; i < views[v].object.size(); ++i) {
      Eigen::Vector2d r;
      ReprojectionCost(views[v].object[i], views[v].image[i])(intr.data(), poses[v].data(), r.data());
      res.push_back(r);
      view_ssr += r.squaredNorm();
    }
    ssr += view_ssr;
    out.view_rms_px.push_back(std::sqrt(view_ssr / res.size()));
    out.residuals.push_back(std::move(res));
  }
  out.rms_px = std::sqrt(ssr / n_points);
  const int dof = 2 * n_points - free_params;
  out.sigma_px = dof > 0 ? std::sqrt(ssr / dof) : 0;

  // Degenerate poses: no view tilted (the focal length trades against the distance exactly).
  double max_tilt = 0;
  for (const auto& p : out.camera_from_board)
    max_tilt = std::max(max_tilt, std::acos(std::clamp(std::abs(p.rotation(2, 2)), 0.0, 1.0)) * 180 / M_PI);
  if (max_tilt < options.min_tilt_deg) {
    return Status::BadInput("degenerate poses: all " + std::to_string(views.size()) + " views are fronto-parallel (" +
                            "largest tilt " + std::to_string(max_tilt) + "°), so the focal length cannot be " +
                            "determined; tilt the board by 20–45° in some views");
  }

  // 3. Uncertainty of the intrinsics.
  std::vector<std::vector<double>> cov;
  if (dof > 0 && !Covariances(&problem, {intr.data()}, free_params, out.sigma_px * out.sigma_px, &cov, {kIntrinsicsSize})) {
    return Status::BadInput("degenerate poses: these views do not determine every intrinsic parameter (singular "
                            "normal equations); add tilted views and views near the image corners, or fix parameters");
  }
  if (!cov.empty()) {
    const auto& c = cov[0];
    auto var = [&](int i) { return std::max(0.0, c[i * kIntrinsicsSize + i]); };
    out.std.fx = std::sqrt(var(0));
    // fy = fx · aspect: first-order propagation with the fx–aspect covariance.
    const double a = intr[1], f = intr[0];
    out.std.fy = std::sqrt(std::max(0.0, a * a * var(0) + f * f * var(1) + 2 * a * f * c[0 * kIntrinsicsSize + 1]));
    out.std.cx = std::sqrt(var(2));
    out.std.cy = std::sqrt(var(3));
    for (int i = 0; i < 5; ++i) out.std.distortion[i] = std::sqrt(var(4 + i));
  }
  if (out.std.fx > 0.1 * out.camera.fx) {
    return Status::BadInput("degenerate poses: the focal length is not determined (std " + std::to_string(out.std.fx) +
                            " px of " + std::to_string(out.camera.fx) + "); add views with more tilt");
  }
  return out;
}

base::StatusOr<std::vector<ModelComparison>> CompareDistortionModels(const std::vector<ViewObservations>& views,
                                                                      int width, int height,
                                                                      CameraCalibrationOptions options,
                                                                      DistortionModel* recommended) {
  std::vector<ModelComparison> out;
  for (auto m : {DistortionModel::kNone, DistortionModel::kK1, DistortionModel::kK1K2, DistortionModel::kK1K2P1P2,
                 DistortionModel::kFull}) {
    options.model = m;
    auto c = CalibrateCamera(views, width, height, options);
    if (!c.ok()) return c.status();
    ModelComparison mc;
    mc.model = m;
    mc.rms_px = c->rms_px;
    mc.distortion = c->camera.distortion;
    mc.distortion_std = c->std.distortion;
    const auto free = FreeDistortion(m);
    for (int i = 0; i < 5; ++i)
      if (free[i])
        mc.worst_relative_std = std::max(mc.worst_relative_std, mc.distortion_std[i] / std::max(1e-12, std::abs(mc.distortion[i])));
    out.push_back(mc);
  }
  if (recommended) {
    double best = 1e300;
    for (const auto& m : out) best = std::min(best, m.rms_px);
    *recommended = out.back().model;
    for (const auto& m : out) {
      if (m.rms_px <= 1.05 * best && m.worst_relative_std < 0.5) {
        *recommended = m.model;
        break;
      }
    }
  }
  return out;
}

bool StereoCalibrationOptions::Check(std::string* why) const {
  if (max_iterations < 1 || max_iterations > 100000) {
    if (why) *why = "max_iterations: must be in [1, 100000]";
    return false;
  }
  return true;
}

base::StatusOr<StereoCalibration> CalibrateStereo(const CameraCalibration& a, const std::vector<ViewObservations>& views_a,
                                                  const CameraCalibration& b, const std::vector<ViewObservations>& views_b,
                                                  const StereoCalibrationOptions& options, base::JobContext* job) {
  if (std::string why; !options.Check(&why)) return Status::InvalidArgument("stereo options: " + why);
  if (views_a.size() != views_b.size())
    return Status::InvalidArgument("stereo: the two devices have different view counts");
  if (views_a.size() != a.camera_from_board.size() || views_b.size() != b.camera_from_board.size())
    return Status::InvalidArgument("stereo: the calibrations were made from other views");
  if (views_a.empty()) return Status::BadInput("stereo: no views");
  auto intr_a = ToIntrinsics(a.camera), intr_b = ToIntrinsics(b.camera);
  // Start: the median-translation view's relative pose.
  std::vector<Rigid3> rel;
  for (size_t v = 0; v < views_a.size(); ++v) rel.push_back(b.camera_from_board[v] * a.camera_from_board[v].Inverse());
  std::vector<size_t> order(rel.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](size_t i, size_t j) { return rel[i].translation.x() < rel[j].translation.x(); });
  auto b_from_a = ToPose(rel[order[order.size() / 2]]);
  std::vector<std::array<double, kPoseSize>> poses;
  for (const auto& p : a.camera_from_board) poses.push_back(ToPose(p));

  ceres::Problem problem;
  int n = 0;
  struct Match {
    size_t view, ia, ib;
  };
  std::vector<Match> matches;
  for (size_t v = 0; v < views_a.size(); ++v) {
    std::map<std::pair<double, double>, size_t> in_b;
    for (size_t i = 0; i < views_b[v].object.size(); ++i) in_b[{views_b[v].object[i].x(), views_b[v].object[i].y()}] = i;
    for (size_t i = 0; i < views_a[v].object.size(); ++i) {
      auto it = in_b.find({views_a[v].object[i].x(), views_a[v].object[i].y()});
      if (it == in_b.end()) continue;
      matches.push_back({v, i, it->second});
      problem.AddResidualBlock(ReprojectionCost::Create(views_a[v].object[i], views_a[v].image[i]), nullptr,
                               intr_a.data(), poses[v].data());
      problem.AddResidualBlock(StereoReprojectionCost::Create(views_a[v].object[i], views_b[v].image[it->second]),
                               nullptr, intr_b.data(), b_from_a.data(), poses[v].data());
      ++n;
    }
  }
  if (n < 6) return Status::BadInput("stereo: only " + std::to_string(n) + " board points seen by both devices");
  int free_params = kPoseSize * (1 + static_cast<int>(poses.size()));
  if (options.fix_intrinsics) {
    problem.SetParameterBlockConstant(intr_a.data());
    problem.SetParameterBlockConstant(intr_b.data());
  } else {
    // The devices' own models and fixed parameters stay as they were calibrated.
    auto fixed_of = [](const CameraCalibration& c) {
      return FixedIntrinsics(c.model, c.fixed_aspect_ratio, c.fixed_principal_point);
    };
    const auto fa = fixed_of(a), fb = fixed_of(b);
    SetIntrinsicsManifold(&problem, intr_a.data(), fa);
    SetIntrinsicsManifold(&problem, intr_b.data(), fb);
    free_params += 2 * kIntrinsicsSize - static_cast<int>(fa.size() + fb.size());
  }
  FRINGE_RETURN_IF_ERROR(Solve(&problem, options.max_iterations, free_params, "stereo bundle adjustment",
                               "refining the relative pose", job));

  StereoCalibration out;
  out.b_from_a = FromPose(b_from_a.data());
  out.a = a.camera;
  out.b = b.camera;
  FromIntrinsics(intr_a.data(), &out.a);
  FromIntrinsics(intr_b.data(), &out.b);
  std::vector<double> view_ssr(views_a.size(), 0);
  std::vector<int> view_n(views_a.size(), 0);
  double ssr = 0;
  for (const auto& m : matches) {
    Eigen::Vector2d ra, rb;
    ReprojectionCost(views_a[m.view].object[m.ia], views_a[m.view].image[m.ia])(intr_a.data(), poses[m.view].data(), ra.data());
    StereoReprojectionCost(views_a[m.view].object[m.ia], views_b[m.view].image[m.ib])(intr_b.data(), b_from_a.data(),
                                                                                      poses[m.view].data(), rb.data());
    view_ssr[m.view] += ra.squaredNorm() + rb.squaredNorm();
    view_n[m.view] += 2;
    ssr += ra.squaredNorm() + rb.squaredNorm();
  }
  out.rms_px = std::sqrt(ssr / (2.0 * n));
  for (size_t v = 0; v < views_a.size(); ++v) {
    out.view_rms_px.push_back(view_n[v] ? std::sqrt(view_ssr[v] / view_n[v]) : 0);
    out.a_from_board.push_back(FromPose(poses[v].data()));
  }
  // The pose's uncertainty includes the intrinsics' own: with fixed intrinsics the covariance is
  // taken as if they were estimated jointly (otherwise it claims the intrinsics exact).
  int cov_params = free_params;
  if (options.fix_intrinsics) {
    problem.SetParameterBlockVariable(intr_a.data());
    problem.SetParameterBlockVariable(intr_b.data());
    const auto fa = FixedIntrinsics(a.model, a.fixed_aspect_ratio, a.fixed_principal_point);
    const auto fb = FixedIntrinsics(b.model, b.fixed_aspect_ratio, b.fixed_principal_point);
    SetIntrinsicsManifold(&problem, intr_a.data(), fa);
    SetIntrinsicsManifold(&problem, intr_b.data(), fb);
    cov_params += 2 * kIntrinsicsSize - static_cast<int>(fa.size() + fb.size());
  }
  const int dof = 4 * n - cov_params;
  std::vector<std::vector<double>> cov;
  if (dof > 0 && Covariances(&problem, {b_from_a.data()}, cov_params, ssr / dof, &cov, {kPoseSize})) {
    for (int i = 0; i < 3; ++i) {
      out.rotation_std_deg(i) = std::sqrt(std::max(0.0, cov[0][i * kPoseSize + i])) * 180 / M_PI;
      out.translation_std(i) = std::sqrt(std::max(0.0, cov[0][(3 + i) * kPoseSize + 3 + i]));
    }
  }
  return out;
}

}  // namespace fringe::calib
