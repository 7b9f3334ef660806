#pragma once
// The "Options" panel: an editor for every option of the core's schema
// (pipeline::ScanOptionSchema(): decode, unwrapping, references, Gray code, triangulation, filter,
// mesh, two cameras, sync) that another panel does not already show, grouped as the schema groups
// them, each with the schema's label, range and help. It is generated from the schema, so an option
// added there appears here without a change to the studio.

#include <QWidget>
#include <map>
#include <string>
#include <vector>

#include "core/pipeline/options_schema.h"

class QSettings;

namespace fringe::ui {

class OptionsPanel : public QWidget {
  Q_OBJECT
 public:
  /// Editors for every schema option but those in `shown_elsewhere` (the scan panel's own fields).
  explicit OptionsPanel(const std::vector<std::string>& shown_elsewhere, QWidget* parent = nullptr);

  /// `base` with this panel's values set (its other options as they are in `base`).
  pipeline::ScanSettings settings(pipeline::ScanSettings base = {}) const;
  /// Shows these values (a reopened scan's options).
  void setSettings(const pipeline::ScanSettings& s);
  /// The schema names this panel edits, in the schema's order.
  std::vector<std::string> optionNames() const;
  /// The editor of `name` (its object name is the option's name), nullptr when not shown here.
  QWidget* editor(const std::string& name) const;
  void saveSettings(QSettings& s) const;
  void restoreSettings(const QSettings& s);

 signals:
  void changed();  ///< any option changed

 private:
  std::string Text(const pipeline::OptionSpec& o) const;
  void Show(const pipeline::OptionSpec& o, const std::string& text);

  std::vector<const pipeline::OptionSpec*> specs_;
  std::map<std::string, QWidget*> editors_;
  bool updating_ = false;
};

}  // namespace fringe::ui
