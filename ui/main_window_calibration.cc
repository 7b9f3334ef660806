// MainWindow: the calibrations scans use — a sensor calibration of any kind loaded or saved, the
// wizard's result, the gamma LUT and the colour calibration — and the status bar's text of them.
#include <QAction>
#include <QComboBox>
#include <QTimer>
#include <QFileInfo>
#include <QStandardPaths>
#include <QDateTime>

#include "core/base/logging.h"
#include "core/devices/sync.h"
#include "core/pipeline/calibrate.h"
#include "core/pipeline/colour_calibration.h"
#include "ui/calibration_wizard.h"
#include "ui/live_preview.h"
#include "ui/main_window.h"
#include "ui/scan_panel.h"

namespace fringe::ui {

namespace {
// A calibration file as the status bar shows it: the sensor, its path, "RMS 0.34 px, DATE". Any
// kind (an old file without sensor: as `kind` when given).
base::StatusOr<ActiveCalibration> ReadActiveCalibration(const QString& path,
                                                        std::optional<geometry::SensorKind> kind = std::nullopt) {
  auto sensor = kind ? geometry::ReadSensorCalibration(path.toStdString(), *kind)
                     : geometry::ReadSensorCalibration(path.toStdString());
  if (!sensor.ok()) return sensor.status();
  if (!pipeline::SensorScanFor(sensor->kind).ok())
    return base::Status::Unsupported(path.toStdString() + ": a " + sensor->Describe() + " does not scan fringes");
  const auto info = pipeline::ReadCalibrationInfo(path.toStdString());
  QString text = QString::fromStdString(info.date);
  if (info.rms_px >= 0) text = QString("RMS %1 px, %2").arg(info.rms_px, 0, 'f', 3).arg(text);
  return ActiveCalibration{*sensor, path, text};
}
}  // namespace

bool MainWindow::loadCalibration(const QString& path) {
  auto c = ReadActiveCalibration(path);
  if (!c.ok()) {
    ShowError("Load calibration", QString::fromStdString(c.status().ToString()));
    return false;
  }
  setActiveCalibration(c->sensor, c->label, c->info);
  return true;
}

bool MainWindow::saveCalibration(const QString& path) {
  std::optional<geometry::SensorCalibration> sensor;
  if (scan_panel_->stereo() && stereo_calibration_) sensor = stereo_calibration_->sensor;
  else if (scan_panel_->stereo() && device_stereo_) sensor = geometry::SensorCalibration::FromStereo(*device_stereo_);
  else if (calibration_) sensor = calibration_->sensor;
  else if (device_rig_) sensor = *device_rig_;
  if (!sensor) {
    ShowError("Save calibration", "There is no calibration to save: load one or run the calibration wizard.");
    return false;
  }
  const base::Status s = geometry::WriteSensorCalibration(path.toStdString(), *sensor);
  if (!s.ok()) ShowError("Save calibration", QString::fromStdString(s.ToString()));
  return s.ok();
}

void MainWindow::setActiveCalibration(const geometry::SensorCalibration& sensor, const QString& label,
                                      const QString& info) {
  if (sensor.kind == geometry::SensorKind::kCameraRig) {
    stereo_calibration_ = ActiveCalibration{sensor, label, info};
    FRINGE_LOG(kInfo) << "two-camera calibration for the following two-camera scans: " << label.toStdString();
  } else {
    calibration_ = ActiveCalibration{sensor, label, info};
    FRINGE_LOG(kInfo) << "calibration for the following scans: " << calibrationText().toStdString();
  }
  if (live_action_->isChecked()) RestartPreview();  // the preview decodes with it too
  UpdateStatus();
}

void MainWindow::clearActiveCalibration() {
  calibration_.reset();
  stereo_calibration_.reset();
  UpdateStatus();
}

bool MainWindow::loadStereoCalibration(const QString& path) {
  auto c = ReadActiveCalibration(path, geometry::SensorKind::kCameraRig);
  if (!c.ok()) {
    ShowError("Load two-camera calibration", QString::fromStdString(c.status().ToString()));
    return false;
  }
  setActiveCalibration(c->sensor, c->label, c->info);
  return true;
}

bool MainWindow::loadGammaLut(const QString& path) {
  if (path.isEmpty()) {
    gamma_lut_.clear();
    gamma_file_.clear();
  } else {
    auto lut = pipeline::ReadGammaLut(path.toStdString());
    if (!lut.ok()) {
      ShowError("Load gamma LUT", QString::fromStdString(lut.status().ToString()));
      return false;
    }
    gamma_lut_ = *lut;
    gamma_file_ = path;
    FRINGE_LOG(kInfo) << "gamma pre-compensation for the following scans: " << path.toStdString();
  }
  UpdateStatus();
  rebuild_timer_->start();  // the preview and the projected patterns follow
  return true;
}

bool MainWindow::loadColourCalibration(const QString& path) {
  if (path.isEmpty()) {
    colour_.reset();
    colour_file_.clear();
  } else {
    auto c = pipeline::ReadColourCalibration(path.toStdString());
    if (!c.ok()) {
      ShowError("Load colour calibration", QString::fromStdString(c.status().ToString()));
      return false;
    }
    colour_ = *c;
    colour_file_ = path;
    FRINGE_LOG(kInfo) << "colour compensation for the following scans: " << path.toStdString();
  }
  UpdateStatus();
  if (live_action_->isChecked()) RestartPreview();
  return true;
}

QString MainWindow::calibrationText() const {
  if (scan_panel_->stereo()) {
    if (stereo_calibration_)
      return "camera rig: " + stereo_calibration_->label +
             (stereo_calibration_->info.isEmpty() ? "" : " (" + stereo_calibration_->info + ")");
    if (device_stereo_) return "camera rig: " + device_stereo_source_;
    return "two cameras: none — load one (Calibrate > Load calibration…)";
  }
  QString extra;
  if (!gamma_file_.isEmpty()) extra += "; gamma LUT " + QFileInfo(gamma_file_).fileName();
  if (!colour_file_.isEmpty()) extra += "; colour " + QFileInfo(colour_file_).fileName();
  if (calibration_)
    return QString(calibration_->sensor.KindName()) + ": " + calibration_->label +
           (calibration_->info.isEmpty() ? "" : " (" + calibration_->info + ")") + extra;
  if (device_rig_) return "camera-projector: " + device_rig_source_ + extra;
  return "none — load one (Calibrate > Load calibration…)";
}

CalibrationWizard* MainWindow::openCalibrationWizard(bool rig) {
  auto* w = new CalibrationWizard(rig ? CalibrationWizard::Kind::kRig : CalibrationWizard::Kind::kCamera, this);
  w->setAttribute(Qt::WA_DeleteOnClose);
  if (device_ == "folder") w->useFolders({source_});
  if (realCamera()) {
    // The open camera (a rig: with the projector window, synced as scans are) is the wizard's
    // source; the studio's own live image stops so the two do not take turns with it, and
    // comes back when the wizard closes.
    const bool was_live = live_action_->isChecked();
    setLivePreview(false);
    preview_->stop();
    if (was_live) connect(w, &QObject::destroyed, this, [this] { if (realCamera()) setLivePreview(true); });
    if (rig && !patternsShown()) showProjectorOn(screen_combo_->currentIndex());
    DeviceOpener open = MakeOpener(false);
    const std::optional<devices::SyncOptions> sync = sync_;
    CalibrationModel::LiveDevice d;
    d.description = device_description_;
    d.keep_dir = QStandardPaths::writableLocation(QStandardPaths::AppLocalDataLocation) + "/calibration/" +
                 QDateTime::currentDateTime().toString("yyyyMMdd-hhmmss");
    d.open = [open, sync]() -> base::StatusOr<devices::DeviceSet> {
      auto set = open();
      if (set.ok() && sync && set->projector) set->projector = devices::MakeSyncedProjector(set->projector, *sync);
      return set;
    };
    w->offerDevice(std::move(d));
    w->useDevice();
    camera_wizards_.emplace_back(w);
  }
  // A rig result is offered for the following scans when the user presses Finish.
  connect(w, &QWizard::accepted, this, [this, w] {
    if (!w->rigResult() || !ask_use_calibration_()) return;
    const auto& r = *w->rigResult();
    setActiveCalibration(r.rig, "calibration wizard", QString("RMS %1 px").arg(r.stereo.rms_px, 0, 'f', 3));
  });
  w->show();
  return w;
}


}  // namespace fringe::ui
