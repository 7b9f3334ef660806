#include "core/pipeline/calibration_views.h"

#include "core/calib/omni_detect.h"

#include <cmath>

#include <algorithm>
#include <opencv2/imgproc.hpp>

#include "core/devices/folder_camera.h"
#include "core/pipeline/maps_io.h"
#include "core/pipeline/scan.h"
#include "core/pipeline/virtual_calibration.h"

namespace fringe::pipeline {
namespace {

using base::Status;

std::string SizeText(const cv::Size& s) { return std::to_string(s.width) + "x" + std::to_string(s.height); }

cv::Mat Grey8(const cv::Mat& m) {
  cv::Mat g = m;
  if (g.channels() == 3) cv::cvtColor(g, g, cv::COLOR_BGR2GRAY);
  if (g.depth() == CV_16U) g.convertTo(g, CV_8U, 255.0 / 65535);
  return g.data == m.data ? g.clone() : g;
}

/// "a.png: no 9x6 chessboard found; b.png: …" for the skipped inputs.
std::string Skipped(const std::vector<ViewReport>& views) {
  std::string s;
  for (const auto& v : views) {
    if (v.used) continue;
    if (!s.empty()) s += "; ";
    s += v.source + ": " + v.problem;
  }
  return s;
}

}  // namespace

CalibrationViewSet::CalibrationViewSet(Kind kind, calib::BoardSpec board, RigSessionOptions options)
    : kind_(kind), board_(std::move(board)), options_(std::move(options)) {}

base::StatusOr<ViewReport> CalibrationViewSet::Keep(CalibrationView view, ViewReport report, const cv::Size& size) {
  if (image_size_.empty()) {
    image_size_ = size;
    first_ = report.source;
  }
  if (report.used) views_.push_back(std::move(view));
  reports_.push_back(report);
  return report;
}

base::StatusOr<ViewReport> CalibrationViewSet::AddImageFile(const std::string& path) {
  auto img = devices::ReadCapture(path);
  if (!img.ok()) return img.status();
  return AddImage(path, *img);
}

base::StatusOr<ViewReport> CalibrationViewSet::AddImage(const std::string& name, const cv::Mat& image) {
  if (kind_ != Kind::kCamera) return Status::InvalidArgument("a rig calibration takes capture folders, not images");
  if (!image_size_.empty() && image.size() != image_size_)
    return Status::BadInput(name + ": image is " + SizeText(image.size()) + " but " + first_ + " is " +
                            SizeText(image_size_) + " (all images must come from the same camera mode)");
  ViewReport r;
  r.source = name;
  CalibrationView v;
  v.name = name;
  std::string how;
  auto d = detector_ ? detector_(image, board_, options_.detection, &how) : calib::DetectBoard(image, board_, options_.detection);
  if (d.ok()) {
    r.used = true;
    r.corners = static_cast<int>(d->ids.size());
    if (!how.empty() && how != "direct") r.problem = v.note = "found in a " + how;
    v.camera = calib::ObservationsFromDetection(name, board_, *d);
    v.image = Grey8(image);
  } else {
    r.problem = d.status().message();
  }
  return Keep(std::move(v), r, image.size());
}

base::StatusOr<ViewReport> CalibrationViewSet::AddImageFileByOuterCorners(const std::string& path,
                                                                         const std::vector<Eigen::Vector2d>& clicks,
                                                                         const geometry::CameraModel* model) {
  if (kind_ != Kind::kCamera) return Status::InvalidArgument("a rig calibration takes capture folders, not images");
  auto image = devices::ReadCapture(path);
  if (!image.ok()) return image.status();
  if (!image_size_.empty() && image->size() != image_size_)
    return Status::BadInput(path + ": image is " + SizeText(image->size()) + " but " + first_ + " is " +
                            SizeText(image_size_) + " (all images must come from the same camera mode)");
  calib::OmniDetectionOptions o;
  o.detection = options_.detection;
  const geometry::PinholeModel plane(geometry::PinholeCamera::FromFov(image->cols, image->rows, 60));
  o.model = model ? model : polar_hints_ ? nullptr : &plane;
  auto d = calib::DetectBoardFromOuterCorners(*image, board_, clicks, o);
  if (!d.ok() && d.status().code() != base::StatusCode::kNoSignal) return d.status();
  reports_.erase(std::remove_if(reports_.begin(), reports_.end(),
                                [&](const ViewReport& r) { return r.source == path && !r.used; }),
                 reports_.end());
  ViewReport r;
  r.source = path;
  CalibrationView v;
  v.name = path;
  if (d.ok()) {
    r.used = true;
    r.corners = static_cast<int>(d->board.ids.size());
    r.problem = v.note = d->how;
    v.camera = calib::ObservationsFromDetection(path, board_, d->board);
    v.image = Grey8(*image);
  } else {
    r.problem = d.status().message();
  }
  return Keep(std::move(v), r, image->size());
}

base::StatusOr<ViewReport> CalibrationViewSet::AddCaptureFolder(const std::string& dir) {
  auto folder = devices::OpenCaptureFolder(dir);
  if (!folder.ok()) return folder.status();
  std::vector<cv::Mat> frames;
  FRINGE_RETURN_IF_ERROR(devices::LoadCaptures(*folder, &frames));
  return AddRigCapture(dir, frames, folder->sequence);
}

base::StatusOr<ViewReport> CalibrationViewSet::CaptureImage(devices::Camera& camera, const std::string& path) {
  if (kind_ != Kind::kCamera) return Status::InvalidArgument("a rig calibration captures fringes (CaptureRigView)");
  cv::Mat frame;
  FRINGE_RETURN_IF_ERROR(camera.Capture(&frame).WithContext("camera"));
  if (frame.empty()) return Status::IoError("camera: an empty frame");
  FRINGE_RETURN_IF_ERROR(WriteImageAtomically(path, frame));
  return AddImage(path, frame);
}

base::StatusOr<ViewReport> CalibrationViewSet::CaptureRigView(const devices::DeviceSet& dev, const std::string& dir,
                                                              base::JobContext* job) {
  if (kind_ != Kind::kRig) return Status::InvalidArgument("a camera calibration captures images (CaptureImage)");
  if (!dev.camera || !dev.projector) return Status::InvalidArgument("capture: no camera or projector");
  patterns::PatternSequence seq = CalibrationSequence(dev.projector->Width(), dev.projector->Height());
  if (job && !job->BeginStage("capture", seq.FrameCount(), "projecting the fringes")) return Status::Cancelled();
  std::vector<std::vector<cv::Mat>> frames;
  CaptureOptions capture;
  capture.keep_dir = dir;
  FRINGE_RETURN_IF_ERROR(CaptureSequence(dev, seq, capture, &frames, job));
  return AddRigCapture(dir, frames[0], seq);
}

base::StatusOr<ViewReport> CalibrationViewSet::AddRigCapture(const std::string& name, const std::vector<cv::Mat>& frames,
                                                             const patterns::PatternSequence& sequence) {
  if (kind_ != Kind::kRig) return Status::InvalidArgument("a camera calibration takes board images, not capture folders");
  if (frames.empty()) return Status::BadInput(name + ": no frames");
  const cv::Size proj(sequence.projector_width, sequence.projector_height);
  if (!image_size_.empty() && frames[0].size() != image_size_)
    return Status::BadInput(name + ": captures are " + SizeText(frames[0].size()) + " but " + first_ + "'s are " +
                            SizeText(image_size_));
  if (!projector_size_.empty() && proj != projector_size_ && !views_.empty())
    return Status::BadInput(name + "/sequence.json: projector " + SizeText(proj) + " but " + first_ + "'s is " +
                            SizeText(projector_size_));
  auto rv = ObserveRigView(name, frames, sequence, board_, options_);
  if (!rv.ok()) return rv.status();
  if (projector_size_.empty() || views_.empty()) projector_size_ = proj;
  CalibrationView v;
  v.name = name;
  v.camera = rv->camera;
  v.projector = rv->projector;
  v.note = rv->report.used ? rv->report.problem : "";
  if (rv->report.used) v.image = Grey8(rv->board_image);
  return Keep(std::move(v), rv->report, frames[0].size());
}

void CalibrationViewSet::Remove(int index) {
  if (index < 0 || index >= static_cast<int>(views_.size())) return;
  const std::string name = views_[index].name;
  views_.erase(views_.begin() + index);
  for (auto it = reports_.begin(); it != reports_.end(); ++it)
    if (it->used && it->source == name) {
      reports_.erase(it);
      break;
    }
  if (views_.empty() && reports_.empty()) Clear();
}

void CalibrationViewSet::Clear() {
  views_.clear();
  reports_.clear();
  image_size_ = {};
  projector_size_ = {};
  first_.clear();
}

int CalibrationViewSet::MinViews() const {
  const int n = kind_ == Kind::kRig ? std::max(options_.camera.min_views, options_.projector.min_views)
                                    : options_.camera.min_views;
  return std::max(1, n);
}

Status TooFewViews(const std::vector<ViewReport>& reports, int used, const calib::BoardSpec& board, int min_views) {
  if (used == 0 && !reports.empty())
    return Status::NoSignal("board " + board.ToString() + " found in none of the " + std::to_string(reports.size()) +
                            " inputs (" + Skipped(reports) + ")");
  const bool skipped = used < static_cast<int>(reports.size());
  return Status::BadInput("too few views: " + std::to_string(used) + " usable of " + std::to_string(reports.size()) +
                          ", at least " + std::to_string(min_views) + " needed" +
                          (skipped ? " (skipped: " + Skipped(reports) + ")" : ""));
}

Status CalibrationViewSet::CanSolve() const {
  const int used = static_cast<int>(views_.size());
  if (used >= MinViews()) return Status::Ok();
  return TooFewViews(reports_, used, board_, MinViews());
}

CoverageReport CalibrationViewSet::Coverage(int cols, int rows) const {
  CoverageReport c;
  c.cols = cols;
  c.rows = rows;
  c.width = image_size_.width;
  c.height = image_size_.height;
  c.counts.assign(static_cast<size_t>(cols) * rows, 0);
  if (image_size_.empty()) return c;
  for (const auto& v : views_)
    for (const auto& q : v.camera.image) {
      const int cx = std::clamp(static_cast<int>(cols * q.x() / c.width), 0, cols - 1);
      const int cy = std::clamp(static_cast<int>(rows * q.y() / c.height), 0, rows - 1);
      ++c.counts[static_cast<size_t>(cy) * cols + cx];
    }
  int covered = 0;
  const char* vertical[] = {"top", "middle", "bottom"};
  for (int y = 0; y < rows; ++y)
    for (int x = 0; x < cols; ++x) {
      if (c.counts[static_cast<size_t>(y) * cols + x] > 0) {
        ++covered;
        continue;
      }
      const std::string v = rows == 3 ? vertical[y] : "row " + std::to_string(y + 1);
      const std::string h = x == 0 ? "left" : x == cols - 1 ? "right" : cols == 3 ? "centre" : x < cols / 2 ? "centre-left" : "centre-right";
      c.empty.push_back(v + "-" + h);
    }
  c.covered_fraction = static_cast<double>(covered) / (cols * rows);
  auto at = [&](int x, int y) { return c.counts[static_cast<size_t>(y) * cols + x] > 0; };
  c.corners_covered = at(0, 0) && at(cols - 1, 0) && at(0, rows - 1) && at(cols - 1, rows - 1);
  return c;
}

std::vector<std::string> CalibrationViewSet::Hints() const {
  std::vector<std::string> missing;
  if (views_.empty()) return {"a first view: the board whole, tilted about 20–30°"};
  // Which board edge was turned towards the camera, from each view's perspective terms, scaled to
  // the board's half size (0.03: about 2° of tilt).
  bool left = false, right = false, up = false, down = false;
  const double scale = 0.5 * board_.SizeMm().maxCoeff();
  for (const auto& v : views_) {
    const auto p = calib::BoardPerspective(v.camera);
    if (!p) continue;
    right |= p->x() * scale > 0.03;
    left |= p->x() * scale < -0.03;
    down |= p->y() * scale > 0.03;
    up |= p->y() * scale < -0.03;
  }
  std::string edges;
  for (const auto& [seen, name] : {std::pair{left, "left"}, {right, "right"}, {up, "top"}, {down, "bottom"}})
    if (!seen) edges += std::string(edges.empty() ? "" : " / ") + name;
  if (!edges.empty() && !polar_hints_) missing.push_back("a view with the board's " + edges + " edge turned towards the camera");
  const CoverageReport c = polar_hints_ ? PolarCoverage() : Coverage();
  if (!c.empty.empty()) {
    std::string regions;
    for (const auto& e : c.empty) regions += std::string(regions.empty() ? "" : ", ") + e;
    if (polar_hints_)
      missing.push_back("board corners in the image circle's " + regions + (c.corners_covered ? "" : " (the outer ring matters most)"));
    else
      missing.push_back("board corners in the image's " + regions + (c.corners_covered ? "" : " (the image corners matter most)"));
  }
  const int short_by = MinViews() - static_cast<int>(views_.size());
  if (short_by > 0) missing.push_back("at least " + std::to_string(short_by) + " more view(s)");
  return missing;
}

std::string CalibrationViewSet::HintText() const {
  const auto h = Hints();
  if (h.empty()) return "Good coverage: every tilt direction and every part of the image, corners included, is seen.";
  std::string s = "Still missing: ";
  for (size_t i = 0; i < h.size(); ++i) s += (i ? "; " : "") + h[i];
  return s + ".";
}

base::StatusOr<calib::CameraCalibration> CalibrationViewSet::SolveCamera(base::JobContext* job) const {
  FRINGE_RETURN_IF_ERROR(CanSolve());
  std::vector<calib::ViewObservations> cam;
  for (const auto& v : views_) cam.push_back(v.camera);
  return calib::CalibrateCamera(cam, image_size_.width, image_size_.height, options_.camera, job);
}

CoverageReport CalibrationViewSet::PolarCoverage(int rings, int sectors) const {
  CoverageReport c;
  c.polar = true;
  c.rings = std::max(1, rings);
  c.sectors = std::max(1, sectors);
  c.cols = c.sectors;
  c.rows = c.rings;
  c.width = image_size_.width;
  c.height = image_size_.height;
  c.counts.assign(static_cast<size_t>(c.rings) * c.sectors, 0);
  if (image_size_.empty()) return c;
  cv::Point2d centre(0.5 * (c.width - 1), 0.5 * (c.height - 1));
  double radius = 0.5 * std::hypot(c.width, c.height);
  if (!views_.empty() && !views_.front().image.empty()) calib::FindImageCircle(views_.front().image, &centre, &radius);
  c.centre_x = centre.x, c.centre_y = centre.y, c.radius = radius;
  for (const auto& v : views_)
    for (const auto& q : v.camera.image) {
      const double dx = q.x() - centre.x, dy = q.y() - centre.y;
      const int ring = std::clamp(static_cast<int>(c.rings * std::hypot(dx, dy) / radius), 0, c.rings - 1);
      const double a = std::atan2(dy, dx) + M_PI;  // 0 at the left, growing clockwise on screen
      const int sector = std::clamp(static_cast<int>(c.sectors * a / (2 * M_PI)), 0, c.sectors - 1);
      ++c.counts[static_cast<size_t>(ring) * c.sectors + sector];
    }
  int covered = 0;
  static const char* kRing3[] = {"inner", "middle", "outer"};
  for (int r = 0; r < c.rings; ++r)
    for (int s = 0; s < c.sectors; ++s) {
      if (c.counts[static_cast<size_t>(r) * c.sectors + s] > 0) {
        ++covered;
        continue;
      }
      // The sector's direction from the centre, in image terms.
      const double a = (s + 0.5) * 2 * M_PI / c.sectors - M_PI;
      const double dx = std::cos(a), dy = std::sin(a);
      std::string dir = std::string(dy < -0.38 ? "top" : dy > 0.38 ? "bottom" : "") +
                        (std::abs(dy) > 0.38 && std::abs(dx) > 0.38 ? "-" : "") + (dx < -0.38 ? "left" : dx > 0.38 ? "right" : "");
      c.empty.push_back(std::string(c.rings == 3 ? kRing3[r] : ("ring " + std::to_string(r + 1)).c_str()) + " " + dir);
    }
  c.covered_fraction = static_cast<double>(covered) / c.counts.size();
  // The outer ring is where an omni model is least constrained (the image corners' role).
  c.corners_covered = true;
  for (int s = 0; s < c.sectors; ++s) c.corners_covered &= c.counts[static_cast<size_t>(c.rings - 1) * c.sectors + s] > 0;
  return c;
}

base::StatusOr<calib::OmniCalibration> CalibrationViewSet::SolveOmni(const calib::OmniCalibrationOptions& options,
                                                                     base::JobContext* job) const {
  if (kind_ != Kind::kCamera) return Status::InvalidArgument("the omni model is a camera's: a rig calibration cannot use it");
  if (views_.size() < 2) return TooFewViews(reports_, static_cast<int>(views_.size()), board_, 2);
  return calib::CalibrateOmni(OmniViews(), image_size_, options, job);
}

std::vector<calib::OmniView> CalibrationViewSet::OmniViews() const {
  std::vector<calib::OmniView> omni;
  for (const auto& v : views_) {
    calib::OmniView ov;
    ov.name = v.name;
    for (size_t j = 0; j < v.camera.object.size(); ++j) {
      ov.board_points.emplace_back(v.camera.object[j].x(), v.camera.object[j].y());
      ov.image_points.push_back(v.camera.image[j]);
    }
    omni.push_back(std::move(ov));
  }
  return omni;
}

base::StatusOr<calib::OmniCalibration> CalibrationViewSet::CheckOmni(const geometry::TaylorOmniCamera& camera) const {
  if (kind_ != Kind::kCamera) return Status::InvalidArgument("the omni model is a camera's: a rig cannot be checked with it");
  if (views_.empty()) return TooFewViews(reports_, 0, board_, 1);
  if (camera.width > 0 && camera.height > 0 && cv::Size(camera.width, camera.height) != image_size_)
    return Status::BadInput("the model is for " + SizeText(cv::Size(camera.width, camera.height)) + " images but " + first_ +
                            " is " + SizeText(image_size_));
  return calib::CheckOmniModel(camera, OmniViews());
}

std::function<base::StatusOr<calib::BoardDetection>(const cv::Mat&, const calib::BoardSpec&, const calib::DetectionOptions&,
                                                    std::string*)>
OmniBoardDetector() {
  return [](const cv::Mat& image, const calib::BoardSpec& board, const calib::DetectionOptions& detection,
            std::string* how) -> base::StatusOr<calib::BoardDetection> {
    calib::OmniDetectionOptions od;
    od.detection = detection;
    auto d = calib::DetectBoardOmni(image, board, od);
    if (!d.ok()) return d.status();
    if (how) *how = d->how;
    return d->board;
  };
}

base::StatusOr<RigSessionResult> CalibrationViewSet::SolveRig(base::JobContext* job) const {
  FRINGE_RETURN_IF_ERROR(CanSolve());
  if (projector_size_.empty()) return Status::InvalidArgument("rig calibration: the projector's resolution is unknown");
  std::vector<calib::ViewObservations> cam, proj;
  for (const auto& v : views_) {
    cam.push_back(v.camera);
    proj.push_back(v.projector);
  }
  auto out = pipeline::SolveRig(std::move(cam), std::move(proj), image_size_.width, image_size_.height, projector_size_.width,
                      projector_size_.height, options_, job);
  if (!out.ok()) return out.status();
  out->views = reports_;
  return out;
}

}  // namespace fringe::pipeline
