#include "core/geometry/omni_sfm.h"

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <cmath>
#include <map>
#include <sstream>

#include "core/base/atomic_file.h"
#include "core/base/numbers.h"

namespace fringe::geometry {
using base::Status;

bool TwoViewOptions::Check(std::string* why) const {
  if (!(max_epipolar_deg >= 0 && max_epipolar_deg <= 45)) {
    if (why) *why = "max_epipolar_deg: must be in [0, 45]";
    return false;
  }
  return true;
}

namespace {

Eigen::Matrix3d Skew(const Eigen::Vector3d& t) {
  Eigen::Matrix3d S;
  S << 0, -t.z(), t.y(), t.z(), 0, -t.x(), -t.y(), t.x(), 0;
  return S;
}

// The normalisation of one view's rays (Hartley's, on the sphere): a turn taking their mean to
// z, then, when every ray is within 80° of it, the plane z = 1 scaled to a mean distance √2 from
// the axis. Returns H with p' ∝ H p; the identity for rays spread wider.
Eigen::Matrix3d Normaliser(const std::vector<Eigen::Vector3d>& r, const std::vector<bool>& use) {
  Eigen::Vector3d m = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < r.size(); ++i)
    if (use[i]) m += r[i];
  if (!(m.norm() > 1e-9)) return Eigen::Matrix3d::Identity();
  m.normalize();
  const Eigen::Matrix3d Q = Eigen::Quaterniond::FromTwoVectors(m, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  double spread = 0;
  int n = 0;
  for (size_t i = 0; i < r.size(); ++i) {
    if (!use[i]) continue;
    const Eigen::Vector3d q = Q * r[i];
    if (q.z() < std::cos(80 * M_PI / 180)) return Eigen::Matrix3d::Identity();
    spread += std::hypot(q.x() / q.z(), q.y() / q.z());
    ++n;
  }
  const double s = spread > 0 ? std::sqrt(2.0) * n / spread : 1.0;
  return Eigen::Vector3d(s, s, 1).asDiagonal() * Q;
}

// The eight-point estimate over the used matches (normalised), projected to an essential matrix.
bool EightPoint(const std::vector<Eigen::Vector3d>& a, const std::vector<Eigen::Vector3d>& b, const std::vector<bool>& use,
                Eigen::Matrix3d* E) {
  int n = 0;
  for (bool u : use) n += u;
  if (n < 8) return false;
  const Eigen::Matrix3d Ha = Normaliser(a, use), Hb = Normaliser(b, use);
  Eigen::MatrixXd A(n, 9);
  int r = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    if (!use[i]) continue;
    const Eigen::Vector3d pa = Ha * a[i], pb = Hb * b[i];
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k) A(r, 3 * j + k) = pb(j) * pa(k);
    ++r;
  }
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(A, Eigen::ComputeFullV);
  const Eigen::VectorXd sv = svd.singularValues();
  // E fixed: one clear null direction (the 8th singular value well above the 9th).
  if (sv.size() < 9 || !(sv(7) > 1e-9 * sv(0))) return false;
  const Eigen::VectorXd e = svd.matrixV().col(8);
  Eigen::Matrix3d Fn;
  Fn << e(0), e(1), e(2), e(3), e(4), e(5), e(6), e(7), e(8);
  const Eigen::Matrix3d F = Hb.transpose() * Fn * Ha;  // back to the rays' own frames
  Eigen::JacobiSVD<Eigen::Matrix3d> s3(F, Eigen::ComputeFullU | Eigen::ComputeFullV);
  *E = s3.matrixU() * Eigen::Vector3d(1, 1, 0).asDiagonal() * s3.matrixV().transpose();
  return true;
}

// Depths along the two rays of the points nearest each other: λ1 a (first frame) and
// λ2 b (second frame), with x2 = R x1 + t.
bool Depths(const Eigen::Matrix3d& R, const Eigen::Vector3d& t, const Eigen::Vector3d& a, const Eigen::Vector3d& b, double* l1,
            double* l2) {
  // In the second frame: λ1 (R a) + t ≈ λ2 b.
  const Eigen::Vector3d d1 = R * a, d2 = b;
  const double aa = d1.dot(d1), bb = d2.dot(d2), ab = d1.dot(d2);
  const double den = aa * bb - ab * ab;
  if (!(den > 1e-14 * aa * bb)) return false;
  const double ta = d1.dot(t), tb = d2.dot(t);
  // minimise |λ1 d1 + t − λ2 d2|²
  *l1 = (ab * tb - bb * ta) / den;
  *l2 = (aa * tb - ab * ta) / den;
  return true;
}

double EpipolarAngleDeg(const Eigen::Matrix3d& E, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const Eigen::Vector3d n2 = E * a, n1 = E.transpose() * b;
  auto ang = [](const Eigen::Vector3d& n, const Eigen::Vector3d& p) {
    const double nn = n.norm() * p.norm();
    return nn > 0 ? std::asin(std::min(1.0, std::abs(n.dot(p)) / nn)) * 180 / M_PI : 90.0;
  };
  return std::max(ang(n2, b), ang(n1, a));
}

// Levenberg–Marquardt on (R, t), |t| = 1: each inlier's two residuals are the sines of the
// angles between a ray and the other ray's epipolar plane.
void RefinePose(const std::vector<Eigen::Vector3d>& a, const std::vector<Eigen::Vector3d>& b, const std::vector<bool>& use,
                Eigen::Matrix3d* R, Eigen::Vector3d* t) {
  auto residuals = [&](const Eigen::Matrix3d& Rm, const Eigen::Vector3d& tv, Eigen::VectorXd* r) {
    const Eigen::Matrix3d E = Skew(tv) * Rm;
    std::vector<double> out;
    for (size_t i = 0; i < a.size(); ++i) {
      if (!use[i]) continue;
      const Eigen::Vector3d n2 = E * a[i], n1 = E.transpose() * b[i];
      out.push_back(n2.norm() > 0 ? b[i].dot(n2) / n2.norm() : 0);
      out.push_back(n1.norm() > 0 ? a[i].dot(n1) / n1.norm() : 0);
    }
    *r = Eigen::Map<Eigen::VectorXd>(out.data(), static_cast<int>(out.size()));
  };
  auto apply = [&](const Eigen::Matrix<double, 5, 1>& d, const Eigen::Matrix3d& Rm, const Eigen::Vector3d& tv,
                   Eigen::Matrix3d* Ro, Eigen::Vector3d* to) {
    const Eigen::Vector3d w = d.head<3>();
    *Ro = (w.norm() > 0 ? Eigen::AngleAxisd(w.norm(), w.normalized()).toRotationMatrix() : Eigen::Matrix3d::Identity()) * Rm;
    Eigen::Vector3d b1 = tv.unitOrthogonal(), b2 = tv.cross(b1);
    *to = (tv + d(3) * b1 + d(4) * b2).normalized();
  };
  double lambda = 1e-3;
  Eigen::VectorXd r0;
  residuals(*R, *t, &r0);
  double cost = r0.squaredNorm();
  for (int it = 0; it < 50; ++it) {
    Eigen::MatrixXd J(r0.size(), 5);
    for (int k = 0; k < 5; ++k) {
      Eigen::Matrix<double, 5, 1> d = Eigen::Matrix<double, 5, 1>::Zero();
      d(k) = 1e-7;
      Eigen::Matrix3d Rk;
      Eigen::Vector3d tk;
      apply(d, *R, *t, &Rk, &tk);
      Eigen::VectorXd rk;
      residuals(Rk, tk, &rk);
      J.col(k) = (rk - r0) / 1e-7;
    }
    const Eigen::Matrix<double, 5, 5> JtJ = J.transpose() * J;
    const Eigen::Matrix<double, 5, 1> g = J.transpose() * r0;
    bool improved = false;
    for (int tries = 0; tries < 10 && !improved; ++tries) {
      Eigen::Matrix<double, 5, 5> A = JtJ;
      A.diagonal() *= 1 + lambda;
      const Eigen::Matrix<double, 5, 1> d = -A.ldlt().solve(g);
      Eigen::Matrix3d Rn;
      Eigen::Vector3d tn;
      apply(d, *R, *t, &Rn, &tn);
      Eigen::VectorXd rn;
      residuals(Rn, tn, &rn);
      if (rn.squaredNorm() < cost) {
        improved = true;
        const double gain = cost - rn.squaredNorm();
        *R = Rn, *t = tn, r0 = rn, cost = rn.squaredNorm();
        lambda = std::max(1e-9, lambda / 3);
        if (gain < 1e-14 * std::max(1e-30, cost)) return;
      } else {
        lambda *= 10;
      }
    }
    if (!improved) return;
  }
}

}  // namespace

base::StatusOr<TwoViewResult> RelativePoseFromRays(const std::vector<Eigen::Vector3d>& rays1,
                                                   const std::vector<Eigen::Vector3d>& rays2, const TwoViewOptions& o) {
  std::string why;
  if (!o.Check(&why)) return Status::InvalidArgument("two-view: " + why);
  if (rays1.size() != rays2.size())
    return Status::BadInput("two-view: " + std::to_string(rays1.size()) + " rays in the first image but " +
                            std::to_string(rays2.size()) + " in the second");
  const size_t n = rays1.size();
  if (n < 8) return Status::BadInput("two-view: " + std::to_string(n) + " matches; the eight-point algorithm needs 8");
  std::vector<Eigen::Vector3d> a(n), b(n);
  for (size_t i = 0; i < n; ++i) {
    if (!(rays1[i].norm() > 0) || !(rays2[i].norm() > 0) || !rays1[i].allFinite() || !rays2[i].allFinite())
      return Status::BadInput("two-view: match " + std::to_string(i) + " has no ray (a pixel outside the model?)");
    a[i] = rays1[i].normalized();
    b[i] = rays2[i].normalized();
  }
  TwoViewResult out;
  std::vector<bool> use(n, true);
  Eigen::Matrix3d E;
  if (!EightPoint(a, b, use, &E))
    return Status::BadInput("two-view: the matches do not fix the essential matrix (too few, or all on one plane "
                            "through both centres)");
  if (o.max_epipolar_deg > 0) {
    int kept = 0;
    for (size_t i = 0; i < n; ++i) kept += use[i] = EpipolarAngleDeg(E, a[i], b[i]) <= o.max_epipolar_deg;
    if (kept >= 8 && kept < static_cast<int>(n)) {
      Eigen::Matrix3d E2;
      if (EightPoint(a, b, use, &E2)) E = E2;
    } else if (kept < 8) {
      use.assign(n, true);
    }
  }
  // The four (R, t) of E = [t]× R; the one with positive depths along both rays.
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(E, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d U = svd.matrixU(), V = svd.matrixV();
  if (U.determinant() < 0) U = -U;
  if (V.determinant() < 0) V = -V;
  Eigen::Matrix3d W;
  W << 0, -1, 0, 1, 0, 0, 0, 0, 1;
  const Eigen::Matrix3d Rs[2] = {U * W * V.transpose(), U * W.transpose() * V.transpose()};
  const Eigen::Vector3d u3 = U.col(2);
  int best = -1, best_count = -1;
  Eigen::Matrix3d bestR;
  Eigen::Vector3d bestt;
  for (const Eigen::Matrix3d& R : Rs)
    for (double s : {1.0, -1.0}) {
      const Eigen::Vector3d t = s * u3;
      int front = 0;
      for (size_t i = 0; i < n; ++i) {
        double l1, l2;
        if (use[i] && Depths(R, t, a[i], b[i], &l1, &l2) && l1 > 0 && l2 > 0) ++front;
      }
      if (front > best_count) best_count = front, bestR = R, bestt = t, best = 1;
    }
  int used = 0;
  for (bool u : use) used += u;
  if (best < 0 || best_count < 0.5 * used)
    return Status::NoSignal("two-view: no relative pose puts most matched points in front of both cameras (" +
                            std::to_string(best_count) + " of " + std::to_string(used) + ")");
  // Refined on the angles, then the inliers again with the refined pose.
  RefinePose(a, b, use, &bestR, &bestt);
  if (o.max_epipolar_deg > 0) {
    const Eigen::Matrix3d Er = Skew(bestt) * bestR;
    std::vector<bool> again(n);
    int kept = 0;
    for (size_t i = 0; i < n; ++i) kept += again[i] = EpipolarAngleDeg(Er, a[i], b[i]) <= o.max_epipolar_deg;
    if (kept >= 8) {
      use = again;
      RefinePose(a, b, use, &bestR, &bestt);
    }
  }
  out.second_from_first = Rigid3(bestR, bestt);
  out.essential = Skew(bestt) * bestR;
  out.points.assign(n, Eigen::Vector3d::Constant(NAN));
  out.inlier.assign(n, false);
  double ss = 0;
  for (size_t i = 0; i < n; ++i) {
    double l1, l2;
    if (!use[i] || !Depths(bestR, bestt, a[i], b[i], &l1, &l2) || !(l1 > 0 && l2 > 0)) continue;
    const Eigen::Vector3d p1 = l1 * a[i], p2 = bestR.transpose() * (l2 * b[i] - bestt);
    out.points[i] = 0.5 * (p1 + p2);
    out.inlier[i] = true;
    ++out.inliers;
    const double e = EpipolarAngleDeg(out.essential, a[i], b[i]);
    ss += e * e;
  }
  out.epipolar_rms_deg = out.inliers ? std::sqrt(ss / out.inliers) : 0;
  return out;
}

Status ScaleTwoView(int i, int j, double length, TwoViewResult* r) {
  const int n = static_cast<int>(r->points.size());
  if (i < 0 || j < 0 || i >= n || j >= n || i == j)
    return Status::InvalidArgument("two-view scale: points " + std::to_string(i) + " and " + std::to_string(j) +
                                   " are not two of the " + std::to_string(n) + " matches");
  if (!(length > 0) || !std::isfinite(length)) return Status::InvalidArgument("two-view scale: the length must be > 0");
  if (!r->inlier[i] || !r->inlier[j])
    return Status::BadInput("two-view scale: point " + std::to_string(r->inlier[i] ? j : i) + " was not triangulated");
  const double d = (r->points[i] - r->points[j]).norm();
  if (!(d > 0)) return Status::BadInput("two-view scale: the two points coincide");
  const double s = length / d;
  for (auto& p : r->points) p *= s;
  r->second_from_first.translation *= s;
  r->scale *= s;
  return Status::Ok();
}

std::vector<PlaneGroupFit> FitPlaneGroups(const std::vector<Eigen::Vector3d>& points, const std::vector<std::string>& labels) {
  std::map<std::string, std::vector<Eigen::Vector3d>> groups;
  for (size_t i = 0; i < points.size() && i < labels.size(); ++i)
    if (!labels[i].empty() && points[i].allFinite()) groups[labels[i]].push_back(points[i]);
  std::vector<PlaneGroupFit> out;
  for (const auto& [label, pts] : groups) {
    if (pts.size() < 3) continue;
    PlaneGroupFit f;
    f.label = label;
    f.points = static_cast<int>(pts.size());
    if (FitPlane(pts, &f.plane, &f.rms)) out.push_back(f);
  }
  return out;
}

double PlaneAngleDeg(const Plane& a, const Plane& b) {
  const double c = std::min(1.0, std::abs(a.normal.normalized().dot(b.normal.normalized())));
  return std::acos(c) * 180 / M_PI;
}

base::StatusOr<ImageMatches> ReadMatchFile(const std::string& path) {
  auto text = base::ReadTextFile(path, 64u << 20);
  if (!text.ok()) return text.status();
  ImageMatches m;
  std::istringstream in(*text);
  std::string line;
  int no = 0;
  while (std::getline(in, line)) {
    ++no;
    for (char& ch : line)
      if (ch == ',' || ch == '\t' || ch == '\r') ch = ' ';
    const size_t first = line.find_first_not_of(' ');
    if (first == std::string::npos || line[first] == '#') continue;
    std::istringstream ls(line);
    double v[4];
    for (double& x : v) {
      std::string tok;
      if (!(ls >> tok) || !base::ParseDouble(tok, &x) || !std::isfinite(x))
        return base::Status::BadInput(path + ":" + std::to_string(no) + ": expected 'x1 y1 x2 y2 [label]'");
    }
    std::string label;
    ls >> label;
    m.first.emplace_back(v[0], v[1]);
    m.second.emplace_back(v[2], v[3]);
    m.labels.push_back(label);
    if (m.first.size() > 1000000) return base::Status::BadInput(path + ": more than 1 000 000 matches");
  }
  if (m.first.empty()) return base::Status::BadInput(path + ": no matches");
  return m;
}

base::StatusOr<TwoViewSession> RunTwoViewSession(const CameraModel& first, const CameraModel& second,
                                                 const ImageMatches& matches, const TwoViewOptions& options,
                                                 const std::optional<KnownLength>& known) {
  const size_t n = matches.first.size();
  if (matches.second.size() != n)
    return base::Status::BadInput("matches: " + std::to_string(n) + " points in the first image, " +
                                  std::to_string(matches.second.size()) + " in the second");
  std::vector<Eigen::Vector3d> r1(n), r2(n);
  for (size_t i = 0; i < n; ++i)
    if (!first.PixelToRay(matches.first[i], &r1[i]) || !second.PixelToRay(matches.second[i], &r2[i]))
      return base::Status::BadInput("match " + std::to_string(i) + " lies outside the camera model");
  auto views = RelativePoseFromRays(r1, r2, options);
  if (!views.ok()) return views.status();
  TwoViewSession session;
  session.views = std::move(*views);
  if (known) {
    FRINGE_RETURN_IF_ERROR(ScaleTwoView(known->i, known->j, known->length_mm, &session.views));
    session.metric = true;
  }
  std::vector<std::string> labels = matches.labels;
  labels.resize(n);
  session.planes = FitPlaneGroups(session.views.points, labels);
  return session;
}

}  // namespace fringe::geometry
