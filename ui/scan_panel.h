#pragma once
// The "Scan settings" panel: the pattern design (cue, steps, periods, directions), settle time,
// decoding thresholds and triangulation method. Its combo boxes come from the core tables
// (patterns::UnwrapCues, reconstruct::Methods); design() is what `fringe scan --pattern` takes,
// and the panel shows it as text.

#include <QWidget>

#include "core/patterns/design.h"
#include "core/pipeline/scan.h"

class QCheckBox;
class QComboBox;
class QDoubleSpinBox;
class QLabel;
class QLineEdit;
class QSettings;
class QSpinBox;

namespace fringe::ui {

class ScanPanel : public QWidget {
  Q_OBJECT
 public:
  explicit ScanPanel(QWidget* parent = nullptr);

  /// What the next scan projects: the user's design with what its method or two cameras need.
  patterns::PatternDesign design() const;
  /// The design as the user set the widgets (what is remembered between sessions).
  patterns::PatternDesign ownDesign() const;
  void setDesign(const patterns::PatternDesign& d);
  /// `base` (the Options panel's) with this panel's decode thresholds, search window and method.
  pipeline::ScanOptions scanOptions(pipeline::ScanOptions base = {}) const;
  /// The schema options this panel shows (the Options panel leaves them out).
  static std::vector<std::string> OwnedOptions();
  double settleMs() const;
  QString methodName() const;
  void setMethod(const QString& name);
  /// With a recording, the pattern comes from its sequence.json: the design widgets are disabled.
  void setFolderMode(bool folder);
  /// A virtual preset brings its own sequence (three frequencies, the visibility-modulated set…):
  /// the "Preset's own pattern" box can choose it instead of the design.
  void setOwnPatternAvailable(bool available);
  bool ownPattern() const;
  /// The device has two cameras: the "Two cameras" box can make scans match them by phase
  /// (pipeline::ScanOptions::stereo; the projector needs no calibration, both fringe directions).
  void setTwoCameras(bool available);
  bool stereo() const;
  /// The camera region searched for markers and reference lines (image pixels; empty = all),
  /// drawn over the γ map; part of scanOptions().
  void setSearchWindow(const QRect& window);
  QRect searchWindow() const { return search_window_; }
  void saveSettings(QSettings& s) const;
  void restoreSettings(const QSettings& s);

 signals:
  void changed();  ///< any setting that changes what a scan or the preview does

 private:
  void UpdateDesignText();

  QComboBox* cue_ = nullptr;
  QSpinBox* steps_ = nullptr;
  QSpinBox* periods_ = nullptr;
  QCheckBox* vertical_ = nullptr;
  QCheckBox* horizontal_ = nullptr;
  QLineEdit* design_text_ = nullptr;
  QDoubleSpinBox* settle_ = nullptr;
  QDoubleSpinBox* min_mod_ = nullptr;
  QDoubleSpinBox* min_gamma_ = nullptr;
  QDoubleSpinBox* max_residual_ = nullptr;
  QComboBox* method_ = nullptr;
  QCheckBox* own_pattern_ = nullptr;
  QCheckBox* stereo_ = nullptr;
  QLabel* window_label_ = nullptr;
  QRect search_window_;
  bool folder_ = false;
};

}  // namespace fringe::ui
