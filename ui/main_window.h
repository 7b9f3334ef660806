#pragma once
// The studio's main window. It wires widgets (CameraPanel, projector bar, ScanPanel, VirtualPanel,
// map tabs, View3dPanel, ScanList, log dock, status bar) to the core: scans go through
// pipeline::PrepareScan + RunPreparedScan (as `fringe scan`), projects through
// pipeline::SaveProject / LoadProject (as `fringe scan --project`), devices through
// devices::OpenDevices, latency through devices::MeasureLatency (as `fringe latency`). Long work
// runs on ScanController / Worker threads. Device handling is in main_window_devices.cc.
//
// A real camera (Aravis, V4L2) is opened once and shared, behind a mutex, by the live preview,
// scans and the settings panel; its projector is the projector window (MakeWindowProjector).

#include <QMainWindow>
#include <QMessageBox>
#include <QPointer>

#include <functional>
#include <memory>
#include <mutex>
#include <optional>

#include "core/devices/sync.h"
#include "core/pipeline/project.h"
#include "core/pipeline/scan.h"
#include "ui/live3d_runner.h"
#include "ui/live_preview.h"
#include "ui/scan_controller.h"
#include "ui/studio_session.h"

class QAction;
class QLabel;
class QPlainTextEdit;
class QProgressBar;
class QPushButton;
class QComboBox;
class QDockWidget;
class QTabWidget;
class QTimer;

namespace fringe::ui {

class CalibrationWizard;
class CameraPanel;
class Worker;
class MapView;
class ProjectorWindow;
class RegistrationPanel;
class ScanList;
class ScanPanel;
class OptionsPanel;
class View3dPanel;
class VirtualPanel;
class VtkView;

struct StudioOptions {
  QString device = "virtual";   ///< "virtual", "folder", "aravis", "v4l2"
  QString source = "plane500";  ///< preset or capture folder
  bool live = true;             ///< start the live preview at once
  bool use_settings = true;     ///< read/write QSettings (tests turn this off)
  bool device_from_settings = true;  ///< reopen the last device (false: `device`/`source` were asked for)
  bool show_result_in_3d = true;  ///< switch to the 3D view when a scan finishes
  int watch_cameras_ms = 3000;    ///< hot-plug polling of the camera list (0: list once)
  /// The virtual scanner's camera scaled to this size (0 × 0: the preset's; tests use 320 × 256
  /// where full size proves nothing, as `fringe scan --camera-size`).
  int virtual_camera_width = 0, virtual_camera_height = 0;
};

/// "scan" with the "OBJ (*.obj)" filter -> "scan.obj"; a name with an extension is kept.
QString WithFilterExtension(const QString& path, const QString& filter);

class MainWindow : public QMainWindow {
  Q_OBJECT
 public:
  explicit MainWindow(const StudioOptions& options, QWidget* parent = nullptr);
  ~MainWindow() override;

  // --- actions a user triggers (also used by tests) ---
  bool startScan();
  void cancelScan();
  void setLivePreview(bool on);
  /// Live 3D: the virtual scanner's scene (640×480) through the three-stage pipeline, the 3D view
  /// updated with every frame, fps and latency in the status bar. False with a message for a
  /// device it cannot run on (a real camera, a folder).
  bool setLive3d(bool on);
  /// Switches to the virtual scanner with a preset, a capture folder, or a real camera
  /// ("aravis" + id, "v4l2" + /dev/videoN; its projector is the projector window, shown at once).
  /// Shows a message and keeps the previous device on failure (a camera in use, gone).
  bool openDevice(const QString& device, const QString& source);
  /// Applies the camera settings to the open real camera; the panel shows what the camera
  /// clamped or changed. False with a message for a refused format/trigger or no real camera.
  bool applyCameraSettings(const devices::CameraSettings& settings, std::vector<std::string> notes = {});
  /// Applies what the Camera panel's settings say (its Apply button).
  bool applyCameraPanelSettings();
  /// Measures the projector→camera latency with a flashing pattern (the GUI stays live), uses it
  /// for the following scans and stores it in the open project. False with a message on failure.
  bool measureLatency();
  /// The latency and settle time scans wait (measured, or the project's).
  const std::optional<devices::SyncOptions>& sync() const { return session_.sync; }
  bool realCamera() const { return session_.RealCamera(); }
  const StudioSession& session() const { return session_; }
  /// The open real camera (null for the virtual scanner and folders).
  std::shared_ptr<devices::Camera> camera() const { return session_.camera; }
  /// `cloud`: the scan's points (every valid one) instead of its mesh.
  bool exportScan(int row, const QString& path, bool binary, bool colors, bool normals, bool cloud = false);
  /// Adds a PLY/OBJ mesh or cloud to the scan list (not saved with projects: it has no captures).
  bool importMesh(const QString& path);
  /// Saves every scan of the session (off the GUI thread; returns when done).
  bool saveProject(const QString& dir);
  /// Replaces the session by the project (asks about unsaved scans first).
  bool openProject(const QString& dir);
  /// Loads a rig calibration YAML for the following scans; false with a message when invalid.
  bool loadCalibration(const QString& path);
  bool saveCalibration(const QString& path);
  /// A camera-projector sensor serves one-camera scans, a camera rig two-camera scans.
  void setActiveCalibration(const geometry::SensorCalibration& sensor, const QString& label, const QString& info);
  void setActiveCalibration(const geometry::RigCalibration& rig, const QString& label, const QString& info) {
    setActiveCalibration(geometry::SensorCalibration::FromRig(rig), label, info);
  }
  /// Back to the device's own calibration (the virtual rig's, a folder's calibration.yaml).
  void clearActiveCalibration();
  const std::optional<ActiveCalibration>& activeCalibration() const { return session_.calibration; }
  /// Loads the two cameras' calibration (`fringe calibrate stereo`'s stereo.yaml) for two-camera
  /// scans; false with a message when invalid. Until one is loaded the device's own is used.
  bool loadStereoCalibration(const QString& path);
  /// The projector's gamma pre-compensation (fringe calibrate gamma's YAML) for the following
  /// scans, the preview and the projected patterns; an empty path clears it.
  bool loadGammaLut(const QString& path);
  /// The colour camera's crosstalk compensation (fringe calibrate colour's YAML) for the following
  /// decodes; an empty path clears it.
  bool loadColourCalibration(const QString& path);
  QString gammaLutFile() const { return session_.gamma_file; }
  QString colourCalibrationFile() const { return session_.colour_file; }
  const std::optional<ActiveCalibration>& activeStereoCalibration() const { return session_.stereo_calibration; }
  /// What scans are triangulated with: the rig calibration, or for two-camera scans the cameras'.
  QString calibrationText() const;
  void showProjectorOn(int screen_index);
  void hideProjector();
  bool patternsShown() const;

  // --- state (for the status bar and tests) ---
  ScanList* scanList() const { return scan_list_; }
  RegistrationPanel* registrationPanel() const { return registration_panel_; }
  VtkView* view3d() const;
  View3dPanel* view3dPanel() const { return view3d_panel_; }
  ScanPanel* scanPanel() const { return scan_panel_; }
  OptionsPanel* optionsPanel() const { return options_panel_; }
  CameraPanel* cameraPanel() const { return camera_panel_; }
  VirtualPanel* virtualPanel() const { return virtual_panel_; }
  QTabWidget* tabs() const { return tabs_; }
  MapView* mapView(const QString& name) const;
  ProjectorWindow* projectorWindow() const { return projector_; }
  LivePreview* livePreview() const { return preview_; }
  /// The preview frame the map tabs show now (nullptr before the first).
  std::shared_ptr<const PreviewFrame> shownPreview() const { return shown_preview_; }
  Live3dRunner* live3d() const { return live3d_; }
  /// The 3D view's id of the Live 3D cloud (−1 when none is shown).
  int live3dViewId() const { return live3d_view_id_; }
  ScanController* scanController() const { return controller_; }
  QString device() const { return session_.device; }
  QString source() const { return session_.source; }
  QString projectDir() const { return session_.project_dir; }
  /// The plan the next scan runs: `fringe scan` with the same plan scans the same way.
  pipeline::ScanPlan currentPlan() const;
  /// The options the next scan, the preview and Live 3D use: the Options panel's, with the scan
  /// panel's own fields.
  pipeline::ScanOptions currentOptions() const;
  /// What the panels say about the next scan (the session turns it into a plan and a sequence).
  ScanChoices currentChoices() const;
  /// The virtual panel's device options at the studio's virtual camera size.
  devices::DeviceOptions VirtualDeviceOptions() const;
  patterns::PatternSequence currentSequence() const;
  QString statusText() const;
  double previewFps() const;
  /// Opens the calibration wizard (non-modal): a camera, or camera + projector when `rig`.
  CalibrationWizard* openCalibrationWizard(bool rig);
  bool hasUnsavedChanges() const { return session_.unsaved; }
  QString lastError() const { return last_error_; }
  /// Replaces the "save changes?" question on close/open (tests answer it).
  void setUnsavedPrompt(std::function<QMessageBox::StandardButton()> ask) { ask_unsaved_ = std::move(ask); }
  /// Replaces the "use this calibration?" question when a rig wizard finishes.
  void setUseCalibrationPrompt(std::function<bool()> ask) { ask_use_calibration_ = std::move(ask); }

 signals:
  void scanAdded(int row);
  void scanEnded();  ///< finished, failed or cancelled
  void scanCancelled();

 protected:
  void closeEvent(QCloseEvent* e) override;

 private:
  void BuildUi();
  void BuildDocks();
  void BuildMenus();
  void RestartPreview();
  void OnPreviewFrame();
  void OnLive3dFrame();
  void OnScanFinished(std::shared_ptr<const ScanSnapshot> snap);
  void ShowScanMaps(int row);
  void ShowError(const QString& title, const QString& message);
  void UpdateStatus();
  void UpdateTitle();
  void MarkUnsaved(bool unsaved);
  void FlushLog();
  void AddRecentProject(const QString& dir);
  void RefreshRecentMenu();
  bool RunJobAndWait(std::function<base::Status(base::JobContext*)> work, base::Status* status);
  bool AskToSaveFirst();
  void SaveSettings() const;
  void RestoreSettings();
  DeviceOpener MakeOpener(bool loop_folder) const;
  // main_window_devices.cc
  QDockWidget* BuildCameraDock();
  bool OpenRealCamera(const QString& device, const QString& source);
  void OnCamerasChanged(const QStringList& added, const QStringList& removed);
  QSize ProjectorSize() const;  ///< the calibration's projector, else the projector screen's size
  std::shared_ptr<devices::Projector> MakeWindowProjectorForScan() const;

  StudioOptions options_;
  /// The session: device, calibrations, sync, project (the model the widgets are wired to).
  StudioSession session_;
  /// Calibration wizards capturing from session_.camera: they let go of it when the studio switches.
  std::vector<QPointer<CalibrationWizard>> camera_wizards_;
  void WithdrawCameraFromWizards(const QString& next);

  // widgets
  CameraPanel* camera_panel_ = nullptr;
  QComboBox* screen_combo_ = nullptr;
  QPushButton* show_patterns_ = nullptr;
  QAction* live_action_ = nullptr;
  QAction* live3d_action_ = nullptr;
  QAction* scan_action_ = nullptr;
  QAction* cancel_action_ = nullptr;
  ScanPanel* scan_panel_ = nullptr;
  OptionsPanel* options_panel_ = nullptr;  ///< every schema option the scan panel does not show
  VirtualPanel* virtual_panel_ = nullptr;
  QWidget* virtual_dock_ = nullptr;
  QTabWidget* tabs_ = nullptr;
  std::vector<std::pair<QString, MapView*>> maps_;
  View3dPanel* view3d_panel_ = nullptr;
  ScanList* scan_list_ = nullptr;
  RegistrationPanel* registration_panel_ = nullptr;
  QPlainTextEdit* log_ = nullptr;
  QLabel* device_label_ = nullptr;
  QLabel* calib_label_ = nullptr;
  QLabel* fps_label_ = nullptr;
  QLabel* scan_label_ = nullptr;
  QProgressBar* progress_ = nullptr;
  QMenu* recent_menu_ = nullptr;
  QAction* export_colors_ = nullptr;
  QAction* export_normals_ = nullptr;
  ProjectorWindow* projector_ = nullptr;
  QTimer* rebuild_timer_ = nullptr;
  QTimer* log_timer_ = nullptr;

  LivePreview* preview_ = nullptr;
  Live3dRunner* live3d_ = nullptr;
  int live3d_view_id_ = -1;
  ScanController* controller_ = nullptr;
  Worker* jobs_ = nullptr;
  std::shared_ptr<const PreviewFrame> shown_preview_;
  bool closing_ = false;
  QString last_error_;
  std::function<QMessageBox::StandardButton()> ask_unsaved_;
  std::function<bool()> ask_use_calibration_;
  std::mutex log_mutex_;
  QStringList log_queue_;
};

}  // namespace fringe::ui
