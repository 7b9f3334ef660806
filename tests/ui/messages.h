#pragma once
// Shared by the studio's GUI tests: the error dialogs a user would read and close.
#include <QMessageBox>
#include <QStringList>
#include <QWidget>

namespace fringe::test {

/// Closes the message boxes open on `w` (the studio's errors are window-modal, non-blocking)
/// and returns their texts.
inline QStringList TakeMessages(QWidget* w) {
  QStringList texts;
  for (auto* box : w->findChildren<QMessageBox*>()) {
    texts << box->text();
    box->close();
  }
  return texts;
}

}  // namespace fringe::test
