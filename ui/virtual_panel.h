#pragma once
// The "Virtual scanner" panel: the scene preset and what a user changes about it (object pose,
// camera noise, projector gamma, ambient light), as devices::DeviceOptions.

#include <QWidget>

#include "core/devices/factory.h"

class QComboBox;
class QDoubleSpinBox;
class QSettings;

namespace fringe::ui {

class VirtualPanel : public QWidget {
  Q_OBJECT
 public:
  explicit VirtualPanel(QWidget* parent = nullptr);
  QString scene() const;
  /// Selects a preset without emitting sceneChosen (false if the panel does not list it).
  bool setScene(const QString& preset);
  /// The virtual device's options: the scene preset with the panel's changes.
  devices::DeviceOptions deviceOptions() const;
  void saveSettings(QSettings& s) const;
  void restoreSettings(const QSettings& s);

 signals:
  void sceneChosen(const QString& preset);  ///< the user picked another scene
  void changed();                           ///< pose, noise, gamma or ambient changed

 private:
  QComboBox* scene_ = nullptr;
  QDoubleSpinBox* offset_ = nullptr;
  QDoubleSpinBox* yaw_ = nullptr;
  QDoubleSpinBox* pitch_ = nullptr;
  QDoubleSpinBox* noise_ = nullptr;
  QDoubleSpinBox* gamma_ = nullptr;
  QDoubleSpinBox* ambient_ = nullptr;
};

}  // namespace fringe::ui
