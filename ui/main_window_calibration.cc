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

bool MainWindow::loadCalibration(const QString& path) {
  auto c = StudioSession::ReadCalibration(path);
  if (!c.ok()) {
    ShowError("Load calibration", QString::fromStdString(c.status().ToString()));
    return false;
  }
  setActiveCalibration(c->sensor, c->label, c->info);
  return true;
}

bool MainWindow::saveCalibration(const QString& path) {
  const std::optional<geometry::SensorCalibration> sensor = session_.CalibrationToSave(scan_panel_->stereo());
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
  session_.SetCalibration(ActiveCalibration{sensor, label, info});
  if (sensor.kind == geometry::SensorKind::kCameraRig)
    FRINGE_LOG(kInfo) << "two-camera calibration for the following two-camera scans: " << label.toStdString();
  else
    FRINGE_LOG(kInfo) << "calibration for the following scans: " << calibrationText().toStdString();
  if (live_action_->isChecked()) RestartPreview();  // the preview decodes with it too
  UpdateStatus();
}

void MainWindow::clearActiveCalibration() {
  session_.calibration.reset();
  session_.stereo_calibration.reset();
  UpdateStatus();
}

bool MainWindow::loadStereoCalibration(const QString& path) {
  auto c = StudioSession::ReadCalibration(path, geometry::SensorKind::kCameraRig);
  if (!c.ok()) {
    ShowError("Load two-camera calibration", QString::fromStdString(c.status().ToString()));
    return false;
  }
  setActiveCalibration(c->sensor, c->label, c->info);
  return true;
}

bool MainWindow::loadGammaLut(const QString& path) {
  if (const base::Status s = session_.LoadGammaLut(path); !s.ok()) {
    ShowError("Load gamma LUT", QString::fromStdString(s.ToString()));
    return false;
  }
  if (!path.isEmpty()) FRINGE_LOG(kInfo) << "gamma pre-compensation for the following scans: " << path.toStdString();
  UpdateStatus();
  rebuild_timer_->start();  // the preview and the projected patterns follow
  return true;
}

bool MainWindow::loadColourCalibration(const QString& path) {
  if (const base::Status s = session_.LoadColourCalibration(path); !s.ok()) {
    ShowError("Load colour calibration", QString::fromStdString(s.ToString()));
    return false;
  }
  if (!path.isEmpty()) FRINGE_LOG(kInfo) << "colour compensation for the following scans: " << path.toStdString();
  UpdateStatus();
  if (live_action_->isChecked()) RestartPreview();
  return true;
}

QString MainWindow::calibrationText() const { return session_.CalibrationText(scan_panel_->stereo()); }

CalibrationWizard* MainWindow::openCalibrationWizard(bool rig) {
  auto* w = new CalibrationWizard(rig ? CalibrationWizard::Kind::kRig : CalibrationWizard::Kind::kCamera, this);
  w->setAttribute(Qt::WA_DeleteOnClose);
  if (session_.device == "folder") w->useFolders({session_.source});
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
    const std::optional<devices::SyncOptions> sync = session_.sync;
    CalibrationModel::LiveDevice d;
    d.description = session_.description;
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
