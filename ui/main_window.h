#pragma once
// The studio's main window: device bar, scan settings, virtual scanner controls, map tabs with
// live preview, the 3D view, the scan list, export, projects, log dock and status bar.

#include <QMainWindow>
#include <QMessageBox>

#include <functional>
#include <memory>
#include <mutex>

#include "core/sim/presets.h"
#include "ui/live_preview.h"
#include "ui/scan_controller.h"

class QAction;
class QCheckBox;
class QComboBox;
class QDoubleSpinBox;
class QLabel;
class QPlainTextEdit;
class QProgressBar;
class QPushButton;
class QSpinBox;
class QTabWidget;
class QTimer;

namespace fringe::ui {

class CalibrationWizard;

class MapView;
class ProjectorWindow;
class ScanList;
class VtkView;

struct StudioOptions {
  QString device = "virtual";   ///< "virtual" or "folder"
  QString source = "plane500";  ///< preset or capture folder
  bool live = true;             ///< start the live preview at once
  bool use_settings = true;     ///< read/write QSettings (tests turn this off)
  bool show_result_in_3d = true;  ///< switch to the 3D view when a scan finishes
};

class MainWindow : public QMainWindow {
  Q_OBJECT
 public:
  explicit MainWindow(const StudioOptions& options, QWidget* parent = nullptr);
  ~MainWindow() override;

  // --- actions a user triggers (also used by tests) ---
  bool startScan();
  void cancelScan();
  void setLivePreview(bool on);
  /// Switches to the virtual scanner with a preset, or to a capture folder. Shows a message and
  /// keeps the previous device on failure.
  bool openDevice(const QString& device, const QString& source);
  bool exportScan(int row, const QString& path, bool binary, bool colors, bool normals);
  bool saveProject(const QString& dir);
  bool openProject(const QString& dir);
  void showProjectorOn(int screen_index);

  // --- state (for the status bar and tests) ---
  ScanList* scanList() const { return scan_list_; }
  VtkView* view3d() const { return view3d_; }
  QTabWidget* tabs() const { return tabs_; }
  MapView* mapView(const QString& name) const;
  ProjectorWindow* projectorWindow() const { return projector_; }
  LivePreview* livePreview() const { return preview_; }
  ScanController* scanController() const { return controller_; }
  const sim::Scenario& scenario() const { return scenario_; }
  patterns::PatternSequence currentSequence() const;
  QString statusText() const;
  double previewFps() const;
  /// Opens the calibration wizard (non-modal): a camera, or camera + projector when `rig`.
  CalibrationWizard* openCalibrationWizard(bool rig);
  bool hasUnsavedChanges() const { return unsaved_; }
  QString lastError() const { return last_error_; }
  /// Replaces the "save changes?" question on close (tests answer it).
  void setUnsavedPrompt(std::function<QMessageBox::StandardButton()> ask) { ask_unsaved_ = std::move(ask); }

 signals:
  void scanAdded(int row);
  void scanEnded();  ///< finished, failed or cancelled

 protected:
  void closeEvent(QCloseEvent* e) override;

 private:
  void BuildUi();
  void BuildMenus();
  QWidget* BuildScanPanel();
  QWidget* BuildVirtualPanel();
  QWidget* Build3dTab();
  void RebuildScenario();
  void RestartPreview();
  void OnPreviewFrame();
  void OnScanFinished(std::shared_ptr<const ScanSnapshot> snap);
  void ShowError(const QString& title, const QString& message);
  void UpdateStatus();
  void FlushLog();
  void AddRecentProject(const QString& dir);
  void RefreshRecentMenu();
  /// A function that opens the current device on a worker thread, from copies of the settings.
  ui::DeviceOpener MakeOpener(int supersampling, bool loop_folder) const;
  pipeline::ScanOptions CurrentScanOptions() const;

  StudioOptions options_;
  sim::Scenario base_scenario_;  ///< the preset as loaded
  sim::Scenario scenario_;       ///< with the user's scene/pose/noise changes
  std::shared_ptr<const sim::VirtualRig> preview_rig_;
  QString folder_;               ///< capture folder when device == folder
  geometry::RigCalibration folder_rig_;
  patterns::PatternSequence folder_sequence_;

  // widgets
  QComboBox* device_combo_ = nullptr;
  QComboBox* screen_combo_ = nullptr;
  QAction* live_action_ = nullptr;
  QAction* scan_action_ = nullptr;
  QAction* cancel_action_ = nullptr;
  QComboBox* method_combo_ = nullptr;
  QSpinBox* steps_spin_ = nullptr;
  QSpinBox* periods_spin_ = nullptr;
  QCheckBox* both_dirs_check_ = nullptr;
  QDoubleSpinBox* settle_spin_ = nullptr;
  QDoubleSpinBox* min_mod_spin_ = nullptr;
  QDoubleSpinBox* min_gamma_spin_ = nullptr;
  QComboBox* recon_combo_ = nullptr;
  QComboBox* scene_combo_ = nullptr;
  QDoubleSpinBox* distance_spin_ = nullptr;
  QDoubleSpinBox* yaw_spin_ = nullptr;
  QDoubleSpinBox* pitch_spin_ = nullptr;
  QDoubleSpinBox* noise_spin_ = nullptr;
  QDoubleSpinBox* gamma_spin_ = nullptr;
  QDoubleSpinBox* ambient_spin_ = nullptr;
  QTabWidget* tabs_ = nullptr;
  std::vector<std::pair<QString, MapView*>> maps_;
  VtkView* view3d_ = nullptr;
  QComboBox* color_combo_ = nullptr;
  QLabel* readout_ = nullptr;
  ScanList* scan_list_ = nullptr;
  QPlainTextEdit* log_ = nullptr;
  QLabel* device_label_ = nullptr;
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
  ScanController* controller_ = nullptr;
  std::shared_ptr<const PreviewFrame> shown_preview_;
  bool unsaved_ = false;
  bool closing_ = false;
  int scan_counter_ = 0;
  QString last_error_;
  std::function<QMessageBox::StandardButton()> ask_unsaved_;
  std::mutex log_mutex_;
  QStringList log_queue_;
};

}  // namespace fringe::ui
