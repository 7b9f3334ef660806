#pragma once
// The 3D tab: a toolbar (colour mode, representation, point size, lighting, axes, grid, pick mode,
// fit) over the VTK view, and a readout line (bounds, picked point, distance) that is elided to
// the space it has, so long texts never widen the window.

#include <QWidget>

class QComboBox;
class QLabel;
class QSettings;

namespace fringe::ui {

class VtkView;

class View3dPanel : public QWidget {
  Q_OBJECT
 public:
  explicit View3dPanel(QWidget* parent = nullptr);
  VtkView* view() const { return view_; }
  int colorMode() const;  ///< viz::ColorMode of the "Colour by" box
  /// Shows `mode` in the "Colour by" box without recolouring the scans (another panel coloured
  /// them so: the registration panel's views in their list colours or by residual).
  void showColorMode(int mode);
  QString readout() const { return readout_text_; }
  /// Shows the bounds of what is visible (call after scans are added, hidden or removed).
  void refreshReadout();
  /// Colour mode, representation, point size, lighting, axes and grid.
  void saveSettings(QSettings& s) const;
  void restoreSettings(const QSettings& s);

 signals:
  void colorModeChanged(int mode);

 protected:
  void resizeEvent(QResizeEvent* e) override;

 private:
  void SetReadout(const QString& text);

  VtkView* view_ = nullptr;
  QComboBox* color_ = nullptr;
  QLabel* readout_ = nullptr;
  QString readout_text_;
};

}  // namespace fringe::ui
