#pragma once
// The "Camera" panel: which camera the studio uses and how it is set up.
//   - the list: the virtual scanner, the Aravis (GigE Vision / USB3 Vision) and V4L2 cameras
//     attached now (devices::ListAttachedDevices, as `fringe devices`), and "Capture folder…";
//     polled in the background, so cameras plugged in or out appear and disappear (hot-plug);
//   - camera settings: exposure, gain, pixel format, trigger, with the ranges and values read
//     back from the open camera and what it clamped or changed;
//   - synchronisation: the measured projector→camera latency (stored in the project).
// The panel only shows and asks: MainWindow opens devices, applies settings, measures.

#include <QWidget>

#include <atomic>
#include <optional>
#include <vector>

#include "core/devices/factory.h"
#include "core/devices/sync.h"

class QCheckBox;
class QComboBox;
class QDoubleSpinBox;
class QGroupBox;
class QLabel;
class QPushButton;
class QTimer;

namespace fringe::ui {

class Worker;

class CameraPanel : public QWidget {
  Q_OBJECT
 public:
  explicit CameraPanel(QWidget* parent = nullptr);
  ~CameraPanel() override;

  /// Polls the attached cameras every `interval_ms` (0 stops). The first listing reads formats.
  void startWatching(int interval_ms);
  /// Lists now (off the GUI thread; camerasChanged follows).
  void refresh();
  /// The real cameras of the last listing.
  const std::vector<devices::AttachedDevice>& cameras() const { return cameras_; }
  /// Marks the device in use: "virtual", "folder:DIR", "aravis:ID", "v4l2:/dev/videoN".
  void setCurrent(const QString& id);
  QString currentId() const;

  /// The open camera's controls (read back); `real` = false disables the settings (virtual, folder).
  void showControls(const devices::CameraControls& controls, bool real);
  /// What the user set in the settings box; with "whole refresh periods" on, the exposure is
  /// rounded up to whole periods of the projector screen's refresh rate (notes say so).
  devices::CameraSettings settings(std::vector<std::string>* notes = nullptr) const;
  /// The projector screen's refresh rate (0 unknown), for "whole refresh periods".
  void setRefreshHz(double hz);
  /// Notes of the last Apply (clamped values, values the driver changed), or an error.
  void showNotes(const QStringList& notes, bool error = false);
  void setLatency(const std::optional<devices::SyncOptions>& sync, const QString& where);
  void setMeasuring(bool on);

 signals:
  void cameraChosen(const QString& backend, const QString& source);  ///< "virtual" has no source
  void folderRequested();
  void applyRequested();  ///< MainWindow reads settings() and applies them
  void measureLatencyRequested();
  /// The listing changed: `added` and `removed` ids ("aravis:…", "v4l2:…").
  void camerasChanged(const QStringList& added, const QStringList& removed);

 private:
  void Rebuild();
  void OnListed(std::vector<devices::AttachedDevice> cameras);

  QComboBox* list_ = nullptr;
  QLabel* note_ = nullptr;
  QGroupBox* settings_box_ = nullptr;
  QDoubleSpinBox* exposure_ = nullptr;
  QDoubleSpinBox* gain_ = nullptr;
  QComboBox* format_ = nullptr;
  QComboBox* trigger_ = nullptr;
  QCheckBox* whole_periods_ = nullptr;
  double refresh_hz_ = 0;
  QPushButton* apply_ = nullptr;
  QLabel* notes_ = nullptr;
  QLabel* latency_ = nullptr;
  QPushButton* measure_ = nullptr;
  QTimer* poll_ = nullptr;

  std::vector<devices::AttachedDevice> cameras_;  ///< aravis and v4l2 only
  QString current_ = "virtual";
  QString folder_;
  devices::CameraControls controls_;
  bool listed_once_ = false;
  Worker* lister_ = nullptr;  ///< lists the attached cameras off the GUI thread
};

}  // namespace fringe::ui
