#include "ui/scan_list.h"

#include <QColorDialog>
#include <QHBoxLayout>
#include <QInputDialog>
#include <QPushButton>
#include <QVBoxLayout>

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

void ScanList::clearEntries() {
  while (entryCount() > 0) removeRow(entryCount() - 1);
}

QColor ScanColor(int i) {
  static const QColor palette[] = {QColor(230, 159, 0), QColor(86, 180, 233), QColor(0, 158, 115),
                                   QColor(240, 228, 66), QColor(0, 114, 178), QColor(213, 94, 0),
                                   QColor(204, 121, 167)};
  return palette[i % 7];
}

QWidget* MakeScanListBox(ScanList* list, QWidget* dialog_parent) {
  auto* box = new QWidget;
  auto* layout = new QVBoxLayout(box);
  layout->addWidget(list);
  auto* buttons = new QHBoxLayout;
  auto* color_btn = new QPushButton("Colour…");
  auto* rename_btn = new QPushButton("Rename…");
  auto* delete_btn = new QPushButton("Delete");
  buttons->addWidget(color_btn);
  buttons->addWidget(rename_btn);
  buttons->addWidget(delete_btn);
  layout->addLayout(buttons);
  QObject::connect(color_btn, &QPushButton::clicked, list, [list, dialog_parent] {
    const int r = list->currentRow();
    if (r < 0) return;
    const QColor c = QColorDialog::getColor(list->entry(r).color, dialog_parent, "Scan colour");
    if (c.isValid()) list->setColor(r, c);
  });
  QObject::connect(rename_btn, &QPushButton::clicked, list, [list, dialog_parent] {
    const int r = list->currentRow();
    if (r < 0) return;
    bool ok = false;
    const QString n = QInputDialog::getText(dialog_parent, "Rename scan", "Name:", QLineEdit::Normal,
                                            list->entry(r).name, &ok);
    if (ok) list->rename(r, n);
  });
  QObject::connect(delete_btn, &QPushButton::clicked, list, [list] { list->removeRow(list->currentRow()); });
  return box;
}

}  // namespace fringe::ui
