#include "core/calib/omni_calibration.h"

#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <numeric>

namespace fringe::calib {
using base::Status;
using geometry::TaylorOmniCamera;
using Vec2 = Eigen::Vector2d;

bool OmniCalibrationOptions::Check(std::string* why) const {
  auto fail = [&](const char* m) {
    if (why) *why = m;
    return false;
  };
  if (degree != 0 && (degree < 2 || degree > 12)) return fail("degree: 0 (automatic) or 2 to 12");
  if (max_auto_degree < 2 || max_auto_degree > 12) return fail("max_auto_degree: 2 to 12");
  if (center_grid < 2 || center_grid > 50 || center_iterations < 1 || center_iterations > 50)
    return fail("center_grid: 2 to 50, center_iterations: 1 to 50");
  if (!(huber_px >= 0)) return fail("huber_px: must be >= 0");
  if (max_iterations < 1) return fail("max_iterations: must be >= 1");
  if (!(inverse_max_error_px > 0)) return fail("inverse_max_error_px: must be > 0");
  return true;
}

int OmniCalibration::ViewsUsed() const {
  return static_cast<int>(std::count_if(views.begin(), views.end(), [](const OmniViewResult& v) { return v.used; }));
}

namespace {

// A view's pose in the toolbox's frame: P_t = [r1 r2 t]·[X, Y, 1] (r3 = r1 × r2).
struct ToolboxPose {
  Eigen::Vector3d r1, r2, t;
};

// Linear extrinsics of one view from sensor points (u along rows, v along columns): every
// candidate whose points all lie in front of the camera (λ > 0). t3 is left 0.
std::vector<ToolboxPose> LinearExtrinsicCandidates(const std::vector<Vec2>& uv, const std::vector<Vec2>& XY) {
  const int n = static_cast<int>(uv.size());
  Eigen::MatrixXd M(n, 6);
  for (int j = 0; j < n; ++j) {
    const double u = uv[j].x(), v = uv[j].y(), X = XY[j].x(), Y = XY[j].y();
    M.row(j) << -v * X, -v * Y, u * X, u * Y, -v, u;
  }
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(M, Eigen::ComputeThinV);
  const Eigen::VectorXd H = svd.matrixV().col(5);
  const double r11 = H(0), r12 = H(1), r21 = H(2), r22 = H(3), t1 = H(4), t2 = H(5);
  const double AA = std::pow(r11 * r12 + r21 * r22, 2), BB = r11 * r11 + r21 * r21, CC = r12 * r12 + r22 * r22;
  // r32² from r32⁴ + (CC − BB) r32² − AA = 0, the non-negative root.
  const double q = CC - BB;
  const double r32sq = std::max(0.0, 0.5 * (-q + std::sqrt(q * q + 4 * AA)));
  std::vector<std::pair<double, double>> r3;  // (r31, r32)
  for (double sg : {1.0, -1.0}) {
    const double r32 = sg * std::sqrt(r32sq);
    if (std::abs(r32) > 1e-12) {
      r3.push_back({-(r11 * r12 + r21 * r22) / r32, r32});
    } else if (CC - BB >= 0) {
      r3.push_back({sg * std::sqrt(CC - BB), 0.0});
    }
  }
  std::vector<ToolboxPose> out;
  int best_front = -1;
  std::vector<std::pair<int, ToolboxPose>> all;
  for (const auto& [r31, r32] : r3)
    for (double s : {1.0, -1.0}) {
      const double lb = s / std::sqrt(r11 * r11 + r21 * r21 + r31 * r31);
      ToolboxPose p{lb * Eigen::Vector3d(r11, r21, r31), lb * Eigen::Vector3d(r12, r22, r32), lb * Eigen::Vector3d(t1, t2, 0)};
      int front = 0;
      for (int j = 0; j < n; ++j) {
        const double C = p.r1.x() * XY[j].x() + p.r2.x() * XY[j].y() + p.t.x();
        const double A = p.r1.y() * XY[j].x() + p.r2.y() * XY[j].y() + p.t.y();
        front += uv[j].x() * C + uv[j].y() * A > 0;
      }
      best_front = std::max(best_front, front);
      all.push_back({front, p});
    }
  // λ > 0 for every point (noise can flip a point at the very centre: all but 5 %).
  for (const auto& [front, p] : all)
    if (front == best_front && front >= std::max(1, static_cast<int>(std::ceil(0.95 * n)))) out.push_back(p);
  return out;
}

// The per-view quadratic fit (a0, a1, a2, t3) of a candidate; returns a2 (the toolbox keeps a2 ≥ 0).
double QuadraticA2(const ToolboxPose& p, const std::vector<Vec2>& uv, const std::vector<Vec2>& XY) {
  const int n = static_cast<int>(uv.size());
  Eigen::MatrixXd P(2 * n, 4);
  Eigen::VectorXd Q(2 * n);
  for (int j = 0; j < n; ++j) {
    const double u = uv[j].x(), v = uv[j].y(), X = XY[j].x(), Y = XY[j].y(), rho = uv[j].norm();
    const double A = p.r1.y() * X + p.r2.y() * Y + p.t.y(), B = v * (p.r1.z() * X + p.r2.z() * Y);
    const double C = p.r1.x() * X + p.r2.x() * Y + p.t.x(), D = u * (p.r1.z() * X + p.r2.z() * Y);
    P.row(2 * j) << A, A * rho, A * rho * rho, -v;
    P.row(2 * j + 1) << C, C * rho, C * rho * rho, -u;
    Q(2 * j) = B;
    Q(2 * j + 1) = D;
  }
  return P.colPivHouseholderQr().solve(Q)(2);
}

// Steps 1–2 at a given centre (identity affine): the intrinsics, every used view's pose, and the
// reprojection RMS. `views` are indices into `all`; `problems` (optional) gets a reason per view
// left out. Fails when the joint system is rank-deficient (degree too high) or < 2 views remain.
struct Linear {
  TaylorOmniCamera camera;
  std::vector<int> used;            // view indices
  std::vector<ToolboxPose> poses;   // per used view
  double rms = INFINITY;
};

Status LinearCalibrate(const std::vector<OmniView>& all, const std::vector<int>& views, cv::Size size, double xc, double yc,
                       int degree, Linear* out, std::vector<std::string>* problems = nullptr) {
  Linear L;
  L.camera.width = size.width;
  L.camera.height = size.height;
  L.camera.xc = xc;
  L.camera.yc = yc;
  std::vector<std::vector<Vec2>> uvs;
  for (int k : views) {
    const OmniView& v = all[k];
    std::vector<Vec2> uv(v.image_points.size());
    for (size_t j = 0; j < uv.size(); ++j) uv[j] = Vec2(v.image_points[j].y() - yc, v.image_points[j].x() - xc);
    const std::vector<ToolboxPose> cands = LinearExtrinsicCandidates(uv, v.board_points);
    if (cands.empty()) {
      if (problems) (*problems)[k] = "no pose puts all its points in front of the camera (the linear step failed)";
      continue;
    }
    // The toolbox's branch: a2 ≥ 0 (the last such candidate, as OCamCalib's plot_RR).
    int pick = -1;
    for (size_t i = 0; i < cands.size(); ++i)
      if (QuadraticA2(cands[i], uv, v.board_points) >= 0) pick = static_cast<int>(i);
    if (pick < 0) {
      if (problems) (*problems)[k] = "no pose candidate gives a2 >= 0 (the toolbox's branch)";
      continue;
    }
    L.used.push_back(k);
    L.poses.push_back(cands[pick]);
    uvs.push_back(std::move(uv));
  }
  const int V = static_cast<int>(L.used.size());
  if (V < 2) return Status::BadInput("omni calibration: fewer than 2 views with a linear pose (" + std::to_string(V) + ")");
  // Step 2: a0, a2..aN (N unknowns), t3 per view.
  int rows = 0;
  for (const auto& uv : uvs) rows += 2 * static_cast<int>(uv.size());
  const int cols = degree + V;
  if (rows < cols + 2)
    return Status::BadInput("omni calibration: degree " + std::to_string(degree) + " is too high for the data (" +
                            std::to_string(rows / 2) + " points)");
  Eigen::MatrixXd P = Eigen::MatrixXd::Zero(rows, cols);
  Eigen::VectorXd Q(rows);
  int r = 0;
  for (int k = 0; k < V; ++k) {
    const ToolboxPose& p = L.poses[k];
    const OmniView& v = all[L.used[k]];
    for (size_t j = 0; j < uvs[k].size(); ++j) {
      const double u = uvs[k][j].x(), vv = uvs[k][j].y(), X = v.board_points[j].x(), Y = v.board_points[j].y();
      const double rho = uvs[k][j].norm();
      const double A = p.r1.y() * X + p.r2.y() * Y + p.t.y(), B = vv * (p.r1.z() * X + p.r2.z() * Y);
      const double C = p.r1.x() * X + p.r2.x() * Y + p.t.x(), D = u * (p.r1.z() * X + p.r2.z() * Y);
      double pw = 1;
      for (int i = 0; i < degree; ++i) {  // column i: ρ^0, ρ^2, ρ^3, … (a1 = 0)
        const double term = i == 0 ? 1.0 : (pw *= (i == 1 ? rho * rho : rho));
        P(r, i) = A * term;
        P(r + 1, i) = C * term;
      }
      P(r, degree + k) = -vv;
      P(r + 1, degree + k) = -u;
      Q(r) = B;
      Q(r + 1) = D;
      r += 2;
    }
  }
  // Scale the columns (ρ^N reaches 1e11).
  Eigen::VectorXd scale(cols);
  for (int j = 0; j < cols; ++j) {
    scale(j) = P.col(j).norm();
    if (!(scale(j) > 0)) return Status::BadInput("omni calibration: degenerate linear system (a view with all points at the centre?)");
    P.col(j) /= scale(j);
  }
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(P);
  qr.setThreshold(1e-10);
  if (qr.rank() < cols)
    return Status::BadInput("omni calibration: degree " + std::to_string(degree) +
                            " is too high for the data (the linear system has rank " + std::to_string(qr.rank()) + " < " +
                            std::to_string(cols) + "); use a lower --degree or views that reach further out");
  const Eigen::VectorXd x = qr.solve(Q).cwiseQuotient(scale);
  L.camera.poly.assign(degree + 1, 0.0);
  L.camera.poly[0] = x(0);
  for (int i = 2; i <= degree; ++i) L.camera.poly[i] = x(i - 1);
  for (int k = 0; k < V; ++k) L.poses[k].t.z() = x(degree + k);
  // Reprojection RMS.
  double ss = 0;
  long count = 0;
  for (int k = 0; k < V; ++k) {
    const OmniView& v = all[L.used[k]];
    const ToolboxPose& p = L.poses[k];
    for (size_t j = 0; j < v.board_points.size(); ++j) {
      const Eigen::Vector3d pt = p.r1 * v.board_points[j].x() + p.r2 * v.board_points[j].y() + p.t;
      Vec2 px;
      const double e2 = L.camera.ProjectToolboxPoint(pt, &px) ? (px - v.image_points[j]).squaredNorm() : 1e6;
      ss += e2;
      ++count;
    }
  }
  L.rms = std::sqrt(ss / std::max(1L, count));
  *out = std::move(L);
  return Status::Ok();
}

// Step 3.
Status SearchCenter(const std::vector<OmniView>& all, const std::vector<int>& views, cv::Size size, int degree,
                    const OmniCalibrationOptions& o, Vec2 start, Linear* best, base::JobContext* job) {
  double cx = start.x(), cy = start.y();
  double sx = size.width / 4.0, sy = size.height / 4.0;
  Linear current;
  bool any = false;
  Status last = Status::Ok();
  for (int it = 0; it < o.center_iterations; ++it) {
    double bx = cx, by = cy, brms = INFINITY;
    for (int i = 0; i < o.center_grid; ++i)
      for (int j = 0; j < o.center_grid; ++j) {
        const double x = cx - sx + 2 * sx * i / (o.center_grid - 1), y = cy - sy + 2 * sy * j / (o.center_grid - 1);
        if (x < 0 || y < 0 || x > size.width || y > size.height) continue;
        Linear L;
        const Status s = LinearCalibrate(all, views, size, x, y, degree, &L);
        if (!s.ok()) {
          last = s;
          continue;
        }
        if (L.rms < brms) brms = L.rms, bx = x, by = y;
        if (!any || L.rms < current.rms) current = std::move(L), any = true;
      }
    if (job && !job->Step("centre search")) return Status::Cancelled();
    cx = bx, cy = by;
    sx = 2 * sx / (o.center_grid - 1);
    sy = 2 * sy / (o.center_grid - 1);
  }
  if (!any) return last.ok() ? Status::BadInput("omni calibration: no centre gives a linear calibration") : last;
  *best = std::move(current);
  return Status::Ok();
}

// Jets' values.
inline double Value(double x) { return x; }
template <typename T>
double Value(const T& j) {
  return j.a;
}

// Pixel of toolbox-frame point q through the intrinsics `in` = [xc, yc, c, d, e, a0, a2..aN].
template <int N, typename T>
bool ProjectThrough(const T* in, const T* q, T* col, T* row) {
  const T r = ceres::sqrt(q[0] * q[0] + q[1] * q[1]);
  if (!(Value(r) > 1e-12)) return false;
  const T m = q[2] / r;
  std::vector<double> a(N + 1, 0.0);
  a[0] = Value(in[5]);
  for (int i = 2; i <= N; ++i) a[i] = Value(in[4 + i]);
  double rho0 = 0;
  if (!geometry::SmallestPositiveRoot(a, Value(m), 1e7, &rho0)) return false;
  // One Newton step on Jets from the root: ρ's derivatives by implicit differentiation.
  T g = in[5] - m * rho0, dg = -m;
  double p = rho0;  // ρ^(i-1)
  for (int i = 2; i <= N; ++i) {
    dg += T(static_cast<double>(i) * p) * in[4 + i];
    p *= rho0;
    g += in[4 + i] * p;
  }
  const T rho = rho0 - g / dg;
  const T su = q[0] / r * rho, sv = q[1] / r * rho;
  *row = in[2] * su + in[3] * sv + in[1];
  *col = in[4] * su + sv + in[0];
  return true;
}

template <int N>
struct OmniCost {
  Vec2 board, observed;
  template <typename T>
  bool operator()(const T* in, const T* pose, T* res) const {
    const T b[3] = {T(board.x()), T(board.y()), T(0)};
    T q[3];
    ceres::AngleAxisRotatePoint(pose, b, q);
    q[0] += pose[3];
    q[1] += pose[4];
    q[2] += pose[5];
    T col, row;
    if (!ProjectThrough<N>(in, q, &col, &row)) return false;
    res[0] = col - observed.x();
    res[1] = row - observed.y();
    return true;
  }
};

template <int N>
ceres::CostFunction* MakeCostN(const Vec2& board, const Vec2& observed) {
  return new ceres::AutoDiffCostFunction<OmniCost<N>, 2, 5 + N, 6>(new OmniCost<N>{board, observed});
}

ceres::CostFunction* MakeCost(int degree, const Vec2& board, const Vec2& observed) {
  switch (degree) {
    case 1: return MakeCostN<1>(board, observed);
    case 2: return MakeCostN<2>(board, observed);
    case 3: return MakeCostN<3>(board, observed);
    case 4: return MakeCostN<4>(board, observed);
    case 5: return MakeCostN<5>(board, observed);
    case 6: return MakeCostN<6>(board, observed);
    case 7: return MakeCostN<7>(board, observed);
    case 8: return MakeCostN<8>(board, observed);
    case 9: return MakeCostN<9>(board, observed);
    case 10: return MakeCostN<10>(board, observed);
    case 11: return MakeCostN<11>(board, observed);
    default: return MakeCostN<12>(board, observed);
  }
}

std::vector<double> PackIntrinsics(const TaylorOmniCamera& cam) {
  std::vector<double> in = {cam.xc, cam.yc, cam.c, cam.d, cam.e, cam.poly[0]};
  for (int i = 2; i <= cam.Degree(); ++i) in.push_back(cam.poly[i]);
  return in;
}

void UnpackIntrinsics(const std::vector<double>& in, TaylorOmniCamera* cam) {
  cam->xc = in[0], cam->yc = in[1], cam->c = in[2], cam->d = in[3], cam->e = in[4];
  const int degree = static_cast<int>(in.size()) - 5;
  cam->poly.assign(degree + 1, 0.0);
  cam->poly[0] = in[5];
  for (int i = 2; i <= degree; ++i) cam->poly[i] = in[4 + i];
}

// Angle-axis + t of a toolbox pose (r1, r2 projected to a rotation).
std::array<double, 6> PackPose(const ToolboxPose& p) {
  Eigen::Matrix3d R;
  R << p.r1, p.r2, p.r1.cross(p.r2);
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(R, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d Ro = svd.matrixU() * svd.matrixV().transpose();
  if (Ro.determinant() < 0) Ro = -Ro;
  std::array<double, 6> out{};
  const double* rd = Ro.data();
  ceres::RotationMatrixToAngleAxis(ceres::ColumnMajorAdapter3x3(rd), out.data());
  out[3] = p.t.x(), out[4] = p.t.y(), out[5] = p.t.z();
  return out;
}

geometry::Rigid3 CameraFromBoard(const std::array<double, 6>& pose) {
  Eigen::Matrix3d R;
  ceres::AngleAxisToRotationMatrix(pose.data(), ceres::ColumnMajorAdapter3x3(R.data()));
  Eigen::Matrix3d T;  // camera <- toolbox
  T << 0, 1, 0, 1, 0, 0, 0, 0, -1;
  return geometry::Rigid3(T * R, T * Eigen::Vector3d(pose[3], pose[4], pose[5]));
}

// Step 4 over `views` with starting intrinsics and poses; fills the camera, poses and (optional)
// the intrinsics' standard deviations.
struct Refined {
  TaylorOmniCamera camera;
  std::vector<std::array<double, 6>> poses;
  std::vector<double> std_dev;
};

void Refine(const std::vector<OmniView>& all, const Linear& L, const OmniCalibrationOptions& o, bool covariance, Refined* out) {
  std::vector<double> in = PackIntrinsics(L.camera);
  std::vector<std::array<double, 6>> poses;
  for (const ToolboxPose& p : L.poses) poses.push_back(PackPose(p));
  ceres::Problem problem;
  const int degree = L.camera.Degree();
  long residuals = 0;
  for (size_t k = 0; k < L.used.size(); ++k) {
    const OmniView& v = all[L.used[k]];
    for (size_t j = 0; j < v.board_points.size(); ++j) {
      problem.AddResidualBlock(MakeCost(degree, v.board_points[j], v.image_points[j]),
                               o.huber_px > 0 ? new ceres::HuberLoss(o.huber_px) : nullptr, in.data(), poses[k].data());
      residuals += 2;
    }
  }
  if (!o.refine_affine) problem.SetManifold(in.data(), new ceres::SubsetManifold(static_cast<int>(in.size()), {2, 3, 4}));
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::DENSE_SCHUR;
  so.max_num_iterations = o.max_iterations;
  so.num_threads = 2;
  so.function_tolerance = 1e-12;
  so.parameter_tolerance = 1e-12;
  so.gradient_tolerance = 1e-14;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  out->camera = L.camera;
  UnpackIntrinsics(in, &out->camera);
  out->poses = poses;
  out->std_dev.clear();
  if (covariance && summary.IsSolutionUsable()) {
    // The covariance (JᵀJ)⁻¹σ² from the Jacobian at the solution, its columns scaled first: the
    // coefficients' derivatives span 1e-10 (a0) to 1e10 (aN), beyond a plain inversion's range.
    ceres::Problem::EvaluateOptions eo;
    eo.parameter_blocks.push_back(in.data());
    for (auto& pose : poses) eo.parameter_blocks.push_back(pose.data());
    ceres::CRSMatrix crs;
    double cost = 0;
    problem.Evaluate(eo, &cost, nullptr, nullptr, &crs);
    Eigen::MatrixXd J = Eigen::MatrixXd::Zero(crs.num_rows, crs.num_cols);
    for (int r = 0; r < crs.num_rows; ++r)
      for (int k = crs.rows[r]; k < crs.rows[r + 1]; ++k) J(r, crs.cols[k]) = crs.values[k];
    Eigen::VectorXd scale = J.colwise().norm().transpose();
    for (int j = 0; j < J.cols(); ++j) scale(j) = scale(j) > 0 ? scale(j) : 1.0, J.col(j) /= scale(j);
    const Eigen::MatrixXd JtJ = J.transpose() * J;
    Eigen::JacobiSVD<Eigen::MatrixXd> svd(JtJ, Eigen::ComputeThinU | Eigen::ComputeThinV);
    const Eigen::VectorXd sv = svd.singularValues();
    if (sv.size() > 0 && sv(0) > 0) {
      // A pseudo-inverse: the toolbox's affine with the poses has one exact gauge (a turn of the
      // sensor plane, d = −e, is a turn of every pose about the axis), which it leaves out.
      Eigen::VectorXd si(sv.size());
      for (int i = 0; i < sv.size(); ++i) si(i) = sv(i) > 1e-12 * sv(0) ? 1.0 / sv(i) : 0.0;
      const Eigen::MatrixXd inv = svd.matrixV() * si.asDiagonal() * svd.matrixU().transpose();
      const long dof = static_cast<long>(crs.num_rows) - static_cast<long>(crs.num_cols);
      const double sigma2 = dof > 0 ? 2 * cost / dof : 0;
      // Columns: the intrinsics' free entries (c, d, e are not when the affine is fixed), then the poses.
      const int p = static_cast<int>(in.size());
      for (int i = 0, col = 0; i < p; ++i) {
        const bool fixed = !o.refine_affine && i >= 2 && i <= 4;
        out->std_dev.push_back(fixed ? 0.0 : std::sqrt(std::max(0.0, inv(col, col) * sigma2)) / scale(col));
        if (!fixed) ++col;
      }
    }
  }
}

// Reprojection errors of a toolbox pose.
void Errors(const TaylorOmniCamera& cam, const OmniView& v, const std::array<double, 6>& pose, double* rms, double* mean,
            double* sd, double* ss_out = nullptr, std::vector<Vec2>* residuals = nullptr) {
  double ss = 0, s = 0;
  std::vector<double> e;
  Eigen::Matrix3d R;
  ceres::AngleAxisToRotationMatrix(pose.data(), ceres::ColumnMajorAdapter3x3(R.data()));
  for (size_t j = 0; j < v.board_points.size(); ++j) {
    const Eigen::Vector3d q = R * Eigen::Vector3d(v.board_points[j].x(), v.board_points[j].y(), 0) +
                              Eigen::Vector3d(pose[3], pose[4], pose[5]);
    Vec2 px;
    const bool seen = cam.ProjectToolboxPoint(q, &px);
    const double d = seen ? (px - v.image_points[j]).norm() : 1e3;
    if (residuals) residuals->push_back(seen ? Vec2(px - v.image_points[j]) : Vec2(NAN, NAN));
    e.push_back(d);
    ss += d * d;
    s += d;
  }
  const double n = std::max<size_t>(1, e.size());
  *rms = std::sqrt(ss / n);
  *mean = s / n;
  double var = 0;
  for (double d : e) var += (d - *mean) * (d - *mean);
  *sd = std::sqrt(var / n);
  if (ss_out) *ss_out = ss;
}

// The pose (toolbox frame) of a view given the intrinsics.
bool PoseWithIntrinsics(const TaylorOmniCamera& cam, const OmniView& v, std::array<double, 6>* pose) {
  const int n = static_cast<int>(v.image_points.size());
  if (n < 6) return false;
  std::vector<Vec2> uv(n);
  for (int j = 0; j < n; ++j) uv[j] = cam.PixelToSensor(v.image_points[j]);
  std::vector<ToolboxPose> cands = LinearExtrinsicCandidates(uv, v.board_points);
  double best = INFINITY;
  for (ToolboxPose& p : cands) {
    // t3 from the two equations with f known: −v t3 = B − A f(ρ), −u t3 = D − C f(ρ).
    double num = 0, den = 0;
    for (int j = 0; j < n; ++j) {
      const double u = uv[j].x(), vv = uv[j].y(), X = v.board_points[j].x(), Y = v.board_points[j].y(), rho = uv[j].norm();
      double f = 0;
      for (int i = cam.Degree(); i >= 0; --i) f = f * rho + cam.poly[i];
      const double A = p.r1.y() * X + p.r2.y() * Y + p.t.y(), B = vv * (p.r1.z() * X + p.r2.z() * Y);
      const double C = p.r1.x() * X + p.r2.x() * Y + p.t.x(), D = u * (p.r1.z() * X + p.r2.z() * Y);
      num += -vv * (B - A * f) - u * (D - C * f);
      den += vv * vv + u * u;
    }
    p.t.z() = num / den;
    std::array<double, 6> packed = PackPose(p);
    double rms, mean, sd;
    Errors(cam, v, packed, &rms, &mean, &sd);
    if (rms < best) best = rms, *pose = packed;
  }
  if (!std::isfinite(best)) return false;
  std::vector<double> in = PackIntrinsics(cam);
  ceres::Problem problem;
  for (int j = 0; j < n; ++j)
    problem.AddResidualBlock(MakeCost(cam.Degree(), v.board_points[j], v.image_points[j]), nullptr, in.data(), pose->data());
  problem.SetParameterBlockConstant(in.data());
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::DENSE_QR;
  so.max_num_iterations = 100;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  return summary.IsSolutionUsable();
}

}  // namespace

base::StatusOr<OmniCalibration> CalibrateOmni(const std::vector<OmniView>& views, cv::Size size,
                                              const OmniCalibrationOptions& o, base::JobContext* job) {
  std::string why;
  if (!o.Check(&why)) return Status::InvalidArgument("omni calibration: " + why);
  if (size.width <= 0 || size.height <= 0 || size.width > geometry::kMaxImageSide || size.height > geometry::kMaxImageSide)
    return Status::BadInput("omni calibration: image size " + std::to_string(size.width) + "x" + std::to_string(size.height) +
                            " is not usable");
  OmniCalibration out;
  std::vector<std::string> problems(views.size());
  std::vector<int> usable;
  for (size_t k = 0; k < views.size(); ++k) {
    const OmniView& v = views[k];
    if (v.board_points.size() != v.image_points.size())
      problems[k] = "board and image points differ in number";
    else if (v.image_points.size() < 6)
      problems[k] = "only " + std::to_string(v.image_points.size()) + " points (the linear step needs 6)";
    else
      usable.push_back(static_cast<int>(k));
  }
  if (usable.size() < 2)
    return Status::BadInput("omni calibration: " + std::to_string(usable.size()) +
                            " usable views; it needs at least 2 tilted views of the board");
  const Vec2 start = o.initial_center.x() >= 0 && o.initial_center.y() >= 0
                         ? o.initial_center
                         : Vec2((size.width - 1) / 2.0, (size.height - 1) / 2.0);
  if (job) job->BeginStage("omni calibration", o.center_iterations + 2, "linear steps");
  const int search_degree = o.degree > 0 ? o.degree : std::min(4, o.max_auto_degree);
  Linear lin;
  if (o.search_center) {
    FRINGE_RETURN_IF_ERROR(SearchCenter(views, usable, size, search_degree, o, start, &lin, job));
  } else {
    FRINGE_RETURN_IF_ERROR(LinearCalibrate(views, usable, size, start.x(), start.y(), search_degree, &lin));
  }
  const Vec2 centre(lin.camera.xc, lin.camera.yc);
  int degree = o.degree;
  if (degree == 0) {
    // Held-out choice: K folds of the views (at most 4), each degree trained on the others.
    const int V = static_cast<int>(usable.size());
    const int K = std::min(4, V);
    double best = INFINITY;
    std::vector<OmniDegreeScore> table;
    for (int N = 2; N <= o.max_auto_degree; ++N) {
      OmniDegreeScore row{N, 0, 0};
      Linear full;
      if (!LinearCalibrate(views, usable, size, centre.x(), centre.y(), N, &full).ok()) break;
      Refined rf;
      if (o.refine) Refine(views, full, o, false, &rf);
      else rf.camera = full.camera;
      double ss = 0;
      long cnt = 0;
      for (size_t k = 0; k < full.used.size(); ++k) {
        double r, m, s, e2;
        Errors(rf.camera, views[full.used[k]], o.refine ? rf.poses[k] : PackPose(full.poses[k]), &r, &m, &s, &e2);
        ss += e2;
        cnt += static_cast<long>(views[full.used[k]].board_points.size());
      }
      row.train_rms_px = std::sqrt(ss / std::max(1L, cnt));
      double hss = 0;
      long hcnt = 0;
      bool ok = V >= 3;
      for (int f = 0; f < K && ok; ++f) {
        std::vector<int> train, test;
        for (int i = 0; i < V; ++i) (i % K == f ? test : train).push_back(usable[i]);
        Linear L;
        if (train.size() < 2 || !LinearCalibrate(views, train, size, centre.x(), centre.y(), N, &L).ok()) {
          ok = false;
          break;
        }
        Refined tr;
        if (o.refine) Refine(views, L, o, false, &tr);
        else tr.camera = L.camera;
        for (int t : test) {
          std::array<double, 6> pose{};
          double r = 1e3, m, s, e2 = 1e6 * views[t].board_points.size();
          if (PoseWithIntrinsics(tr.camera, views[t], &pose)) Errors(tr.camera, views[t], pose, &r, &m, &s, &e2);
          hss += e2;
          hcnt += static_cast<long>(views[t].board_points.size());
        }
      }
      row.heldout_rms_px = ok ? std::sqrt(hss / std::max(1L, hcnt)) : 0;
      table.push_back(row);
      if (job && job->Cancelled()) return Status::Cancelled();
    }
    if (table.empty()) return Status::BadInput("omni calibration: no degree from 2 up gives a linear calibration");
    const bool heldout = table.front().heldout_rms_px > 0;
    for (const auto& r : table) best = std::min(best, heldout ? r.heldout_rms_px : r.train_rms_px);
    for (const auto& r : table)
      if ((heldout ? r.heldout_rms_px : r.train_rms_px) <= 1.02 * best) {
        degree = r.degree;
        break;
      }
    out.degrees = table;
  }
  if (degree != search_degree)
    FRINGE_RETURN_IF_ERROR(LinearCalibrate(views, usable, size, centre.x(), centre.y(), degree, &lin, &problems));
  else
    LinearCalibrate(views, usable, size, centre.x(), centre.y(), degree, &lin, &problems);
  out.linear_rms_px = lin.rms;
  if (job && !job->Step("refinement")) return Status::Cancelled();
  Refined rf;
  if (o.refine) {
    Refine(views, lin, o, true, &rf);
  } else {
    rf.camera = lin.camera;
    for (const auto& p : lin.poses) rf.poses.push_back(PackPose(p));
  }
  out.camera = rf.camera;
  out.std_dev = rf.std_dev;
  double ss = 0;
  long cnt = 0;
  out.views.resize(views.size());
  for (size_t k = 0; k < views.size(); ++k) {
    out.views[k].name = views[k].name;
    out.views[k].problem = problems[k];
  }
  for (size_t i = 0; i < lin.used.size(); ++i) {
    OmniViewResult& r = out.views[lin.used[i]];
    r.used = true;
    r.problem.clear();
    double e2;
    Errors(out.camera, views[lin.used[i]], rf.poses[i], &r.rms_px, &r.mean_px, &r.std_px, &e2, &r.residuals);
    r.camera_from_board = CameraFromBoard(rf.poses[i]);
    ss += e2;
    cnt += static_cast<long>(views[lin.used[i]].board_points.size());
  }
  out.rms_px = std::sqrt(ss / std::max(1L, cnt));
  if (out.degrees.empty()) out.degrees.push_back({degree, out.rms_px, 0});
  std::string bad;
  if (!out.camera.Check(&bad)) return Status::BadInput("omni calibration: the result is not a usable model (" + bad + ")");
  FRINGE_RETURN_IF_ERROR(out.camera.FitInverse(o.inverse_max_error_px));
  if (job) job->Step("done");
  return out;
}

base::StatusOr<OmniCalibration> CheckOmniModel(const TaylorOmniCamera& camera, const std::vector<OmniView>& views) {
  std::string bad;
  if (!camera.Check(&bad)) return Status::BadInput("omni model: " + bad);
  OmniCalibration out;
  out.camera = camera;
  double ss = 0;
  long cnt = 0;
  for (const OmniView& v : views) {
    OmniViewResult r;
    r.name = v.name;
    std::array<double, 6> pose;
    if (v.board_points.size() != v.image_points.size()) {
      r.problem = "board and image points differ in number";
    } else if (v.image_points.size() < 6) {
      r.problem = "fewer than 6 points";
    } else if (!PoseWithIntrinsics(camera, v, &pose)) {
      r.problem = "the model fits no pose to this view";
    } else {
      double e2;
      Errors(camera, v, pose, &r.rms_px, &r.mean_px, &r.std_px, &e2, &r.residuals);
      r.used = true;
      r.camera_from_board = CameraFromBoard(pose);
      ss += e2;
      cnt += static_cast<long>(v.board_points.size());
    }
    out.views.push_back(std::move(r));
  }
  if (cnt == 0) return Status::BadInput("omni model check: no view could be fitted");
  out.rms_px = out.linear_rms_px = std::sqrt(ss / cnt);
  return out;
}

}  // namespace fringe::calib
