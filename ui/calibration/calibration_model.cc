#include "ui/calibration/calibration_model.h"

#include <QFileInfo>

#include "core/sim/renderer.h"
#include "ui/worker.h"

namespace fringe::ui {

namespace {


// The virtual rig with the board at `pose`: what the live preview and a capture both render.
// The omni lens sees it through the virtual fisheye, in room light (the projector lights a small
// part of a fisheye's view).
base::StatusOr<std::unique_ptr<sim::VirtualRig>> BoardRig(const calib::BoardSpec& board, const CalibrationModel::Pose& pose,
                                                          const geometry::RigCalibration& rig, const sim::RenderOptions& ro,
                                                          bool fisheye) {
  auto scene = pipeline::BoardScene(board, CalibrationModel::BoardFromPose(board, pose), board.square_mm);
  if (!scene.ok()) return scene.status();
  if (fisheye) {
    auto lens = std::make_shared<geometry::EquidistantFisheye>(pipeline::VirtualFisheye());
    geometry::RigCalibration with_lens = rig;  // its projector; the camera is the lens (only its size is the rig's)
    with_lens.camera = geometry::PinholeCamera::FromFov(lens->width, lens->height, 90);
    return std::make_unique<sim::VirtualRig>(with_lens, *scene, pipeline::RoomLight(ro), lens);
  }
  return std::make_unique<sim::VirtualRig>(rig, *scene, ro);
}

}  // namespace

geometry::Rigid3 CalibrationModel::BoardFromPose(const calib::BoardSpec& board, const Pose& p) {
  const double d2r = M_PI / 180;
  const Eigen::Matrix3d r = (Eigen::AngleAxisd(p[5] * d2r, Eigen::Vector3d::UnitZ()) *
                             Eigen::AngleAxisd(p[3] * d2r, Eigen::Vector3d::UnitY()) *
                             Eigen::AngleAxisd(p[4] * d2r, Eigen::Vector3d::UnitX()))
                                .toRotationMatrix();
  const Eigen::Vector3d centre((board.cols - 1) * 0.5 * board.square_mm, (board.rows - 1) * 0.5 * board.square_mm, 0);
  return geometry::Rigid3(r, Eigen::Vector3d(p[0], p[1], p[2]) - r * centre);
}

CalibrationModel::CalibrationModel(Kind kind, QObject* parent)
    : QObject(parent),
      kind_(kind),
      views_(kind, *calib::BoardSpec::Parse("chessboard:9x6:25mm")),
      virtual_rig_(pipeline::DistortedStandardRig()) {
  jobs_ = new Worker(this);
  preview_jobs_ = new Worker(this);
  connect(jobs_, &Worker::progress, this, &CalibrationModel::progress);
  connect(jobs_, &Worker::busyChanged, this, &CalibrationModel::busyChanged);
  views_.mutable_options().camera.model = calib::DistortionModel::kK1K2;
  views_.mutable_options().projector.model = calib::DistortionModel::kK1K2;
}

CalibrationModel::~CalibrationModel() {
  jobs_->cancel();
  preview_jobs_->cancel();
}

bool CalibrationModel::busy() const { return jobs_->busy(); }

bool CalibrationModel::setBoardSpec(const QString& spec, QString* message) {
  auto b = calib::BoardSpec::Parse(spec.toStdString());
  if (!b.ok()) {
    if (message) *message = QString::fromStdString(b.status().message());
    return false;
  }
  if (b->ToString() != views_.board().ToString() || viewCount() == 0) {
    views_ = pipeline::CalibrationViewSet(kind_, *b, views_.options());
    ApplyLens(&views_);
    refused_.clear();
    camera_result_.reset();
    rig_result_.reset();
    omni_result_.reset();
    emit viewsChanged();
  }
  return true;
}

void CalibrationModel::ResetSource() {
  views_.Clear();
  refused_.clear();
  camera_result_.reset();
  rig_result_.reset();
  omni_result_.reset();
  live_ = false;
  capture_requested_ = false;
  // A stale preview of another source must not be shown as "found".
  preview_found_ = false;
  preview_image_ = cv::Mat();
  preview_corners_.clear();
  preview_caption_.clear();
}

void CalibrationModel::useVirtualScanner() {
  ResetSource();
  virtual_source_ = true;
  device_source_ = false;
  folders_.clear();
  emit viewsChanged();
}

void CalibrationModel::useFolders(const QStringList& paths) {
  ResetSource();
  virtual_source_ = false;
  device_source_ = false;
  folders_ = paths;
  emit viewsChanged();
}

QString CalibrationModel::sourceProblem() const {
  if (virtual_source_) return {};
  if (device_source_) {
    if (!device_problem_.isEmpty()) return device_problem_;
    if (keepDir().isEmpty()) return "Choose a folder for the captured views.";
    return {};
  }
  if (folders_.isEmpty())
    return kind_ == Kind::kCamera ? "Choose board images (Browse…), or the virtual scanner."
                                  : "Choose capture folders (Browse…), or the virtual scanner.";
  for (const QString& p : folders_)
    if (!QFileInfo::exists(p)) return p + ": does not exist";
  return {};
}

void CalibrationModel::setVirtualPose(const Pose& pose) {
  pose_ = pose;
  refreshPreview();
}

void CalibrationModel::refreshPreview() {
  if (device_source_) return RefreshDevicePreview();
  if (!virtual_source_ || preview_pending_) return;  // a running one picks up the newest pose when it ends
  preview_pending_ = true;
  const calib::BoardSpec board = views_.board();
  const Pose requested = pose_;
  const geometry::RigCalibration rig = virtual_rig_;
  const calib::DetectionOptions detection = views_.options().detection;
  const bool fisheye = lens_ == Lens::kOmni;
  struct Out {
    cv::Mat image;
    std::vector<Eigen::Vector2d> corners;
    QString error;
  };
  auto out = std::make_shared<Out>();
  preview_jobs_->start(
      [board, requested, rig, detection, fisheye, out](base::JobContext*) {
        sim::RenderOptions ro;
        ro.supersampling = 1;  // live: one sample per pixel
        auto vr = BoardRig(board, requested, rig, ro, fisheye);
        if (!vr.ok()) return vr.status();
        out->image = (*vr)->RenderUniform(1.0, 0);
        auto d = calib::DetectBoard(out->image, board, detection);
        if (d.ok()) out->corners = d->image_points;
        else out->error = QString::fromStdString(d.status().message());
        return base::Status::Ok();
      },
      [this, out, requested](const base::Status& s) {
        preview_pending_ = false;
        if (!virtual_source_) return;
        preview_image_ = out->image;
        preview_corners_ = out->corners;
        preview_found_ = !out->corners.empty();
        preview_caption_ = !s.ok() ? "board not placed: " + QString::fromStdString(s.message())
                           : preview_found_ ? QString("board found: %1 points").arg(preview_corners_.size())
                                            : "board not found: " + out->error;
        emit previewUpdated();
        if (requested != pose_) refreshPreview();  // the pose moved meanwhile
      });
}

void CalibrationModel::captureView() {
  if (device_source_) return CaptureFromDevice();
  if (!virtual_source_ || busy()) return;
  auto set = std::make_shared<pipeline::CalibrationViewSet>(views_);
  const Pose pose = pose_;
  const geometry::RigCalibration rig = virtual_rig_;
  const int number = ++capture_counter_;
  const bool fisheye = lens_ == Lens::kOmni;
  auto seen = std::make_shared<cv::Mat>();
  emit status("capturing…");
  jobs_->start(
      [set, pose, rig, number, fisheye, seen](base::JobContext* job) -> base::Status {
        sim::RenderOptions ro;
        ro.seed = 1000 + number;
        auto made = BoardRig(set->board(), pose, rig, ro, fisheye);
        if (!made.ok()) return made.status();
        const sim::VirtualRig& vr = **made;
        const std::string name = "virtual view " + std::to_string(number);
        base::StatusOr<pipeline::ViewReport> r = base::Status::Ok();
        if (set->kind() == Kind::kCamera) {
          *seen = vr.RenderUniform(1.0, 0);
          r = set->AddImage(name, *seen);
        } else {
          const auto seq = pipeline::CalibrationSequence(rig.projector.width, rig.projector.height);
          job->BeginStage("capture", seq.FrameCount(), "projecting the fringes");
          std::vector<cv::Mat> frames;
          for (int i = 0; i < seq.FrameCount(); ++i) {
            frames.push_back(vr.RenderFrame(seq, i));
            if (!job->Step()) return base::Status::Cancelled();
          }
          *seen = frames.front();
          r = set->AddRigCapture(name, frames, seq);
        }
        if (!r.ok()) return r.status();
        if (!r->used) return base::Status::NoSignal(r->problem);
        return base::Status::Ok();
      },
      [this, set, seen](const base::Status& s) {
        if (!s.ok()) {
          last_error_ = "not captured: " + QString::fromStdString(s.message());
          preview_image_ = *seen;  // what the camera saw
          preview_caption_ = last_error_;
          emit status("<font color=#b00000>" + last_error_.toHtmlEscaped() + "</font>");
          emit previewUpdated();
          emit viewsChanged();
          return;
        }
        ViewsReplaced(*set, {});
      });
}

void CalibrationModel::loadFolders() {
  if (virtual_source_ || device_source_ || busy()) return;
  auto set = std::make_shared<pipeline::CalibrationViewSet>(kind_, views_.board(), views_.options());
  ApplyLens(set.get());
  auto error = std::make_shared<QString>();
  const QStringList paths = folders_;
  emit status("loading and detecting…");
  jobs_->start(
      [set, paths, error](base::JobContext* job) -> base::Status {
        job->BeginStage("load", paths.size(), "finding the board");
        for (const QString& path : paths) {
          const std::string p = path.toStdString();
          auto r = set->kind() == Kind::kCamera ? set->AddImageFile(p) : set->AddCaptureFolder(p);
          if (!r.ok()) {
            // Refused as `fringe calibrate` refuses it; what was loaded before stays.
            *error = QString::fromStdString(r.status().message());
            break;
          }
          if (!job->Step(p)) return base::Status::Cancelled();
        }
        return base::Status::Ok();
      },
      [this, set, error](const base::Status& s) {
        if (s.code() == base::StatusCode::kCancelled) {
          emit status("loading cancelled");
          emit viewsChanged();
          return;
        }
        ViewsReplaced(*set, *error);
      });
}

void CalibrationModel::ViewsReplaced(pipeline::CalibrationViewSet set, const QString& error) {
  views_ = std::move(set);
  refused_.clear();
  if (!error.isEmpty()) refused_ << error;
  camera_result_.reset();
  rig_result_.reset();
  omni_result_.reset();
  saved_ = false;
  QString s = QString("%1 view(s)").arg(viewCount());
  const QStringList sk = skipped();
  if (!sk.isEmpty()) s += "; skipped: <font color=#b00000>" + sk.join("; ").toHtmlEscaped() + "</font>";
  emit status(s);
  emit viewsChanged();
}

QStringList CalibrationModel::skipped() const {
  QStringList out;
  for (const auto& r : views_.reports())
    if (!r.used) out << QString::fromStdString(r.source + ": " + r.problem);
  for (const QString& e : refused_) out << "refused: " + e;
  return out;
}

void CalibrationModel::removeView(int i) {
  if (busy() || i < 0 || i >= viewCount()) return;
  views_.Remove(i);
  camera_result_.reset();
  rig_result_.reset();
  omni_result_.reset();
  emit viewsChanged();
}

QStringList CalibrationModel::skippedImages() const {
  QStringList out;
  if (kind_ != Kind::kCamera || virtual_source_) return out;
  for (const auto& r : views_.reports())
    if (!r.used) out << QString::fromStdString(r.source);
  return out;
}

void CalibrationModel::fixByOuterCorners(const QString& path, const std::vector<Eigen::Vector2d>& clicks) {
  if (busy()) return;
  auto set = std::make_shared<pipeline::CalibrationViewSet>(views_);
  auto report = std::make_shared<pipeline::ViewReport>();
  std::shared_ptr<const geometry::TaylorOmniCamera> model;
  if (omni_result_) model = std::make_shared<geometry::TaylorOmniCamera>(omni_result_->camera);
  emit status("finding the board from the clicked corners…");
  jobs_->start(
      [set, report, model, path, clicks](base::JobContext*) -> base::Status {
        auto r = set->AddImageFileByOuterCorners(path.toStdString(), clicks, model.get());
        if (!r.ok()) return r.status();
        *report = *r;
        return base::Status::Ok();
      },
      [this, set, report](const base::Status& s) {
        if (!s.ok() || !report->used) {
          // Nothing changes: the image stays skipped (a refused input is refused as the CLI would).
          last_error_ = "not fixed: " + QString::fromStdString(s.ok() ? report->problem : s.message());
          emit status("<font color=#b00000>" + last_error_.toHtmlEscaped() + "</font>");
          emit viewsChanged();
          return;
        }
        ViewsReplaced(*set, {});
      });
}

void CalibrationModel::setModels(calib::DistortionModel camera, bool camera_fix_aspect, bool camera_fix_pp,
                                 calib::DistortionModel projector, bool projector_fix_aspect, bool projector_fix_pp) {
  auto& o = views_.mutable_options();
  o.camera.model = camera;
  o.camera.fix_aspect_ratio = camera_fix_aspect;
  o.camera.fix_principal_point = camera_fix_pp;
  o.projector.model = projector;
  o.projector.fix_aspect_ratio = projector_fix_aspect;
  o.projector.fix_principal_point = projector_fix_pp;
}

void CalibrationModel::setLens(Lens lens) {
  if (kind_ != Kind::kCamera || lens == lens_) return;
  lens_ = lens;
  ApplyLens(&views_);
  camera_result_.reset();
  omni_result_.reset();
  if (virtual_source_) {
    // Another virtual camera: its views so far were another lens's images.
    views_.Clear();
    pose_ = DefaultPose(lens_);
    refreshPreview();
  }
  emit viewsChanged();
}

CalibrationModel::Pose CalibrationModel::DefaultPose(Lens lens) {
  // The fisheye's board nearer and off the axis (its pixels per degree are few).
  return lens == Lens::kOmni ? Pose{150, -60, 280, 25, -15, 5} : Pose{-40, 0, 700, 15, -10, 5};
}

void CalibrationModel::ApplyLens(pipeline::CalibrationViewSet* set) const {
  const bool omni = lens_ == Lens::kOmni;
  set->SetDetector(omni ? pipeline::OmniBoardDetector() : pipeline::CalibrationViewSet::Detector());
  set->SetPolarHints(omni);
}

void CalibrationModel::setOmniDegree(int degree) {
  if (degree == 0 || (degree >= 2 && degree <= 12)) omni_degree_ = degree;
}

void CalibrationModel::Fail(const QString& message) {
  last_error_ = message;
  emit status("<font color=#b00000>" + message.toHtmlEscaped() + "</font>");
  emit failed(message);
}

void CalibrationModel::solve() {
  if (busy()) return;
  if (const base::Status can = views_.CanSolve(); !can.ok()) return Fail(QString::fromStdString(can.message()));
  camera_result_.reset();
  rig_result_.reset();
  omni_result_.reset();
  auto set = std::make_shared<const pipeline::CalibrationViewSet>(views_);
  if (lens_ == Lens::kOmni && kind_ == Kind::kCamera) {
    auto omni = std::make_shared<std::optional<calib::OmniCalibration>>();
    calib::OmniCalibrationOptions o;
    o.degree = omni_degree_;
    emit status("solving (omni)…");
    jobs_->start(
        [set, omni, o](base::JobContext* job) -> base::Status {
          auto r = set->SolveOmni(o, job);
          if (!r.ok()) return r.status();
          *omni = *r;
          return base::Status::Ok();
        },
        [this, omni](const base::Status& s) {
          if (!s.ok()) return Fail(s.code() == base::StatusCode::kCancelled ? "solve cancelled" : QString::fromStdString(s.ToString()));
          omni_result_ = *omni;
          emit status(QString::fromStdString(pipeline::BriefReport(*omni_result_)));
          emit solved();
        });
    return;
  }
  auto cam = std::make_shared<std::optional<calib::CameraCalibration>>();
  auto rig = std::make_shared<std::optional<pipeline::RigSessionResult>>();
  emit status("solving…");
  jobs_->start(
      [set, cam, rig](base::JobContext* job) -> base::Status {
        if (set->kind() == Kind::kCamera) {
          auto r = set->SolveCamera(job);
          if (!r.ok()) return r.status();
          *cam = *r;
        } else {
          auto r = set->SolveRig(job);
          if (!r.ok()) return r.status();
          *rig = *r;
        }
        return base::Status::Ok();
      },
      [this, cam, rig](const base::Status& s) {
        if (!s.ok()) return Fail(s.code() == base::StatusCode::kCancelled ? "solve cancelled" : QString::fromStdString(s.ToString()));
        camera_result_ = *cam;
        rig_result_ = *rig;
        emit status(QString::fromStdString(camera_result_ ? pipeline::BriefReport(*camera_result_) : pipeline::BriefReport(*rig_result_)));
        emit solved();
      });
}

void CalibrationModel::cancel() { jobs_->cancel(); }

QString CalibrationModel::summaryText() const {
  auto truth = [](const char* who, const geometry::PinholeCamera& k) {
    return QString("  virtual scanner's exact %1: fx %2 fy %3 cx %4 cy %5 k1 %6 k2 %7\n")
        .arg(who).arg(k.fx).arg(k.fy).arg(k.cx).arg(k.cy).arg(k.distortion[0]).arg(k.distortion[1]);
  };
  if (omni_result_) {
    QString s = QString::fromStdString(pipeline::FullReport(*omni_result_));
    if (virtual_source_) {
      // The virtual lens is known exactly: how the result's rays agree with it where boards were.
      std::vector<Eigen::Vector2d> corners;
      for (const auto& v : views_.views()) corners.insert(corners.end(), v.camera.image.begin(), v.camera.image.end());
      s += "\n" + QString::fromStdString(pipeline::TruthReport(*omni_result_, pipeline::VirtualFisheye(), corners));
    }
    return s;
  }
  if (camera_result_) {
    QString s = QString::fromStdString(pipeline::FullReport(*camera_result_));
    if (virtual_source_) s += "\n" + truth("camera", virtual_rig_.camera);
    return s;
  }
  if (rig_result_) {
    QString s = QString::fromStdString(pipeline::FullReport(*rig_result_));
    if (virtual_source_) {
      const auto& vt = virtual_rig_.projector_from_camera.translation;
      s += "\n" + truth("camera", virtual_rig_.camera) + truth("projector", virtual_rig_.projector) +
           QString("  virtual scanner's exact translation (%1, %2, %3) mm\n").arg(vt.x()).arg(vt.y()).arg(vt.z());
    }
    return s;
  }
  return "Not solved yet: go back and press Solve.";
}

bool CalibrationModel::saveTo(const QString& path) {
  base::Status s = base::Status::InvalidArgument("nothing to save: solve first");
  if (omni_result_) s = pipeline::WriteOmniCalibrationReport(path.toStdString(), *omni_result_, board());
  else if (camera_result_) s = pipeline::WriteCameraCalibrationReport(path.toStdString(), *camera_result_, board());
  else if (rig_result_) s = pipeline::WriteRigCalibrationReport(path.toStdString(), *rig_result_, board());
  if (!s.ok()) {
    last_error_ = QString::fromStdString(s.ToString());
    return false;
  }
  saved_ = true;
  return true;
}

bool CalibrationModel::previewBusy() const { return preview_jobs_->busy(); }

void CalibrationModel::setVirtualCameraSize(int width, int height) {
  if (width >= 16 && height >= 16) virtual_rig_.camera = virtual_rig_.camera.ScaledTo(width, height);
}

}  // namespace fringe::ui
