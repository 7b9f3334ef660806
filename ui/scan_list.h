#pragma once
// The list of scans in the session: visibility checkbox, colour swatch, editable name;
// delete and recolour act on the selected entry.

#include <QColor>
#include <QListWidget>

#include <memory>

#include "core/pipeline/project.h"
#include "ui/scan_controller.h"

namespace fringe::ui {

struct ScanEntry {
  int view_id = -1;  ///< id in the 3D scene
  QString name;
  QColor color;
  bool visible = true;
  std::shared_ptr<const pipeline::ScanResult> result;
  /// Set when the scan is stored in a project folder (opened, or saved since): saving into that
  /// folder keeps its files, saving elsewhere copies them.
  QString stored_in;
  pipeline::ProjectScan stored;
  bool imported = false;  ///< a mesh/cloud file without captures (not part of projects)
};

/// A colour per scan from a colour-blind-safe palette.
QColor ScanColor(int index);

class ScanList;
/// The list with its Colour…, Rename…, Delete buttons under it.
QWidget* MakeScanListBox(ScanList* list, QWidget* dialog_parent);

class ScanList : public QListWidget {
  Q_OBJECT
 public:
  explicit ScanList(QWidget* parent = nullptr);
  int addEntry(ScanEntry entry);  ///< returns the row
  void removeRow(int row);
  void clearEntries();  ///< removes every entry (emits removed for each)
  void setColor(int row, const QColor& c);
  void rename(int row, const QString& name);
  ScanEntry& entry(int row) { return entries_[row]; }
  const ScanEntry& entry(int row) const { return entries_[row]; }
  int entryCount() const { return static_cast<int>(entries_.size()); }

 signals:
  void visibilityChanged(int row, bool visible);
  void colorChanged(int row, const QColor& c);
  void renamed(int row, const QString& name);
  void removed(int view_id);

 private:
  void Refresh(int row);
  std::vector<ScanEntry> entries_;
  bool updating_ = false;
};

}  // namespace fringe::ui
