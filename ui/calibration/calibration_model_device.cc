// CalibrationModel's live camera source (a LiveDevice the studio offers): opening it, the live
// image while the Views page shows, and captures kept as files (calibration_model.h).
#include "ui/calibration/calibration_model.h"

#include <QDir>
#include <QFileInfo>
#include <QTimer>

#include <opencv2/imgproc.hpp>

#include "ui/worker.h"

namespace fringe::ui {

void CalibrationModel::offerDevice(LiveDevice device) {
  offered_ = std::move(device);
  device_.reset();
  device_problem_.clear();
}

void CalibrationModel::useDevice() {
  ResetSource();
  virtual_source_ = false;
  device_source_ = true;
  folders_.clear();
  device_problem_.clear();
  if (!offered_) {
    device_problem_ = "No camera is open in the studio: choose one in its Camera box first.";
  } else if (!device_) {
    auto opened = offered_->open ? offered_->open() : base::StatusOr<devices::DeviceSet>(base::Status::IoError("not open"));
    if (!opened.ok()) device_problem_ = offered_->description + ": " + QString::fromStdString(opened.status().message());
    else if (!opened->camera) device_problem_ = offered_->description + ": no camera";
    else if (kind_ == Kind::kRig && !opened->projector) device_problem_ = offered_->description + ": no projector";
    else device_ = std::make_shared<devices::DeviceSet>(*std::move(opened));
  }
  emit viewsChanged();
}

void CalibrationModel::withdrawDevice(const QString& why) {
  if (!offered_ && !device_) return;
  live_ = false;
  if (device_) {
    // Let go of the camera now, so that the studio can open it again: a Show waiting for the
    // projector window (which this GUI thread presents) returns, a capture stops at its next
    // frame, and the workers that hold the devices end.
    if (device_->projector) device_->projector->Interrupt();
    preview_jobs_->cancel();
    preview_jobs_->join();
    if (capturing_) {
      jobs_->cancel();
      jobs_->join();
    }
  }
  offered_.reset();
  device_.reset();
  capture_requested_ = false;
  if (device_source_) {
    device_problem_ = why;
    emit status("<font color=#b00000>" + why.toHtmlEscaped() + "</font>");
  }
  emit viewsChanged();
}

void CalibrationModel::setKeepDir(const QString& dir) {
  if (offered_) offered_->keep_dir = dir;
}

void CalibrationModel::setLive(bool on) {
  live_ = on && device_source_;
  if (live_) refreshPreview();
}

void CalibrationModel::RefreshDevicePreview() {
  if (!device_ || preview_pending_ || busy()) return;
  preview_pending_ = true;
  auto dev = device_;
  const bool show_white = kind_ == Kind::kRig && !white_shown_;
  const calib::BoardSpec board = views_.board();
  // The quick search keeps the live image live (~4 ms with a board in a 1280x1024 frame, ~0.2 s
  // without, against ~0.8 and ~2 s: bench BM_DetectBoard); a capture searches fully, with the
  // lens's finder (for the omni lens also in rectified views).
  calib::DetectionOptions detection = views_.options().detection;
  detection.quick = true;
  const bool omni = lens_ == Lens::kOmni;
  struct Out {
    cv::Mat image;
    std::vector<Eigen::Vector2d> corners;
    QString error;
  };
  auto out = std::make_shared<Out>();
  const bool started = preview_jobs_->start(
      [dev, show_white, board, detection, omni, out](base::JobContext*) -> base::Status {
        if (show_white) {
          // The board under the projector's white light, as the fringes will light it.
          patterns::PatternSequence white;
          white.projector_width = dev->projector->Width();
          white.projector_height = dev->projector->Height();
          white.groups.resize(1);
          white.groups[0].type = patterns::GroupType::kWhite;
          FRINGE_RETURN_IF_ERROR(dev->projector->Show(white, 0).WithContext("projector"));
        }
        cv::Mat frame;
        FRINGE_RETURN_IF_ERROR(dev->camera->Capture(&frame).WithContext("camera"));
        if (frame.empty()) return base::Status::IoError("camera: an empty frame");
        auto d = calib::DetectBoard(frame, board, detection);
        if (d.ok()) out->corners = d->image_points;
        else out->error = QString::fromStdString(d.status().message()) + (omni ? "; Capture also searches rectified views" : "");
        if (frame.channels() == 3) cv::cvtColor(frame, frame, cv::COLOR_BGR2GRAY);
        out->image = frame;
        return base::Status::Ok();
      },
      [this, out, show_white](const base::Status& s) {
        preview_pending_ = false;
        if (!device_source_) return;
        if (s.ok() && show_white) white_shown_ = true;
        if (s.ok()) preview_image_ = out->image;
        preview_corners_ = out->corners;
        preview_found_ = !out->corners.empty();
        preview_caption_ = !s.ok() ? QString::fromStdString(s.message())
                           : preview_found_ ? QString("live: board found: %1 points").arg(preview_corners_.size())
                                            : "live: board not found: " + out->error;
        emit previewUpdated();
        if (capture_requested_) {
          capture_requested_ = false;
          CaptureFromDevice();
          if (busy()) return;  // the capture's end refreshes the preview
        }
        // A camera that failed is tried again, more slowly (a frame that timed out, a cable).
        if (live_) QTimer::singleShot(s.ok() ? live_interval_ms : 1000, this, [this] {
          if (live_) refreshPreview();
        });
      });
  if (!started) preview_pending_ = false;
}

QString CalibrationModel::NextKeepPath() const {
  const QString suffix = kind_ == Kind::kCamera ? ".png" : "";
  for (int n = 1;; ++n) {
    const QString path = QDir(keepDir()).filePath(QString("view_%1%2").arg(n, 2, 10, QChar('0')).arg(suffix));
    if (!QFileInfo::exists(path)) return path;
  }
}

void CalibrationModel::CaptureFromDevice() {
  if (!device_ || busy()) return;
  if (preview_pending_) {
    capture_requested_ = true;  // the camera (and a rig's projector) is the preview's until it ends
    return;
  }
  if (!QDir().mkpath(keepDir())) {
    Fail(keepDir() + ": cannot create the folder for the captured views");
    return;
  }
  auto set = std::make_shared<pipeline::CalibrationViewSet>(views_);
  auto dev = device_;
  auto report = std::make_shared<pipeline::ViewReport>();
  const QString path = NextKeepPath();
  emit status(kind_ == Kind::kCamera ? "capturing…" : "capturing: projecting the fringes…");
  capturing_ = true;
  jobs_->start(
      [set, dev, path, report](base::JobContext* job) -> base::Status {
        auto r = set->kind() == Kind::kCamera ? set->CaptureImage(*dev->camera, path.toStdString())
                                              : set->CaptureRigView(*dev, path.toStdString(), job);
        if (!r.ok()) return r.status();
        *report = *r;
        return base::Status::Ok();
      },
      [this, set, report, path](const base::Status& s) {
        capturing_ = false;
        white_shown_ = false;  // a rig capture leaves its last fringe on show
        if (!s.ok()) {
          last_error_ = s.code() == base::StatusCode::kCancelled ? "capture cancelled"
                                                                 : "not captured: " + QString::fromStdString(s.message());
          emit status("<font color=#b00000>" + last_error_.toHtmlEscaped() + "</font>");
          emit viewsChanged();
        } else {
          ViewsReplaced(*set, {});
          if (!report->used) {
            last_error_ = QFileInfo(path).fileName() + ": " + QString::fromStdString(report->problem);
            emit status("<font color=#b00000>" + last_error_.toHtmlEscaped() + "</font> — kept in " +
                        keepDir().toHtmlEscaped() + (kind_ == Kind::kCamera ? ": fix it by hand, or " : ": ") +
                        "move the board and capture again");
          }
        }
        if (live_) refreshPreview();
      });
}

}  // namespace fringe::ui
