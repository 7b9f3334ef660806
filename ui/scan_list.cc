#include "ui/scan_list.h"

#include <QPainter>
#include <QPixmap>

namespace fringe::ui {

ScanList::ScanList(QWidget* parent) : QListWidget(parent) {
  setEditTriggers(QAbstractItemView::DoubleClicked | QAbstractItemView::EditKeyPressed);
  connect(this, &QListWidget::itemChanged, this, [this](QListWidgetItem* item) {
    if (updating_) return;
    const int r = row(item);
    if (r < 0 || r >= entryCount()) return;
    ScanEntry& e = entries_[r];
    const bool visible = item->checkState() == Qt::Checked;
    if (visible != e.visible) {
      e.visible = visible;
      emit visibilityChanged(r, visible);
    }
    if (item->text() != e.name && !item->text().trimmed().isEmpty()) {
      e.name = item->text().trimmed();
      emit renamed(r, e.name);
    }
  });
}

int ScanList::addEntry(ScanEntry e) {
  entries_.push_back(std::move(e));
  updating_ = true;
  auto* item = new QListWidgetItem(this);
  item->setFlags(item->flags() | Qt::ItemIsUserCheckable | Qt::ItemIsEditable);
  updating_ = false;
  const int r = entryCount() - 1;
  Refresh(r);
  setCurrentRow(r);
  return r;
}

void ScanList::Refresh(int r) {
  updating_ = true;
  const ScanEntry& e = entries_[r];
  QListWidgetItem* it = item(r);
  it->setText(e.name);
  it->setCheckState(e.visible ? Qt::Checked : Qt::Unchecked);
  QPixmap swatch(14, 14);
  swatch.fill(e.color);
  it->setIcon(QIcon(swatch));
  it->setToolTip(QString("%1 points, %2 faces")
                     .arg(e.result ? static_cast<qulonglong>(e.result->points) : 0)
                     .arg(e.result ? static_cast<qulonglong>(e.result->mesh.faces.size()) : 0));
  updating_ = false;
}

void ScanList::removeRow(int r) {
  if (r < 0 || r >= entryCount()) return;
  const int id = entries_[r].view_id;
  entries_.erase(entries_.begin() + r);
  delete takeItem(r);
  emit removed(id);
}

void ScanList::setColor(int r, const QColor& c) {
  if (r < 0 || r >= entryCount()) return;
  entries_[r].color = c;
  Refresh(r);
  emit colorChanged(r, c);
}

void ScanList::rename(int r, const QString& name) {
  if (r < 0 || r >= entryCount() || name.trimmed().isEmpty()) return;
  entries_[r].name = name.trimmed();
  Refresh(r);
  emit renamed(r, entries_[r].name);
}

}  // namespace fringe::ui
