#pragma once
// The registration panel: pick scans of the session, register them (core/registration: by
// projector coordinate, features + ICP, or ICP), see each view in its own colour or by its residual
// per point in the 3D view, accept or undo the poses, export the merged model. The work runs on a
// Worker thread; the panel only shows results.

#include <QWidget>

#include <functional>
#include <memory>
#include <vector>

#include "core/registration/registration.h"

class QCheckBox;
class QComboBox;
class QLabel;
class QListWidget;
class QPushButton;
class QTableWidget;

namespace fringe::viz {
class SceneView;
}

namespace fringe::ui {

class Worker;
class ScanList;

class RegistrationPanel : public QWidget {
  Q_OBJECT
 public:
  /// `scene` returns the 3D view's scene; `repaint` redraws the view after a change.
  RegistrationPanel(ScanList* scans, std::function<viz::SceneView&()> scene, std::function<void()> repaint,
                    QWidget* parent = nullptr);
  ~RegistrationPanel() override;

  /// Refills the scan choice from the session (all ticked).
  void refreshScans();
  /// Registers the ticked scans with the chosen method; false when fewer than two are ticked or a
  /// job runs. `registered` is emitted when it is done.
  bool registerScans();
  /// Keeps the shown poses (the views stay where they are).
  void accept();
  /// Puts every view back in its own camera frame.
  void undo();
  /// Writes the merged model of the registered views (PLY/OBJ); errors go to `error`.
  bool exportMerged(const QString& path);

  const registration::RegistrationResult* result() const { return result_.get(); }
  bool showingResiduals() const;
  QTableWidget* table() const { return table_; }
  QComboBox* methodBox() const { return method_; }
  QListWidget* scanChoice() const { return choice_; }

 signals:
  void registered(bool ok);
  /// The views are shown in `mode` (viz::ColorMode: solid list colours, or quality = residual).
  void viewsColoured(int mode);
  void error(const QString& title, const QString& message);

 private:
  void ShowViews();
  void RestoreViews();
  ScanList* scans_;
  std::function<viz::SceneView&()> scene_;
  std::function<void()> repaint_;
  QListWidget* choice_;
  QComboBox* method_;
  QCheckBox* global_;
  QCheckBox* residuals_;
  QPushButton* register_button_;
  QPushButton* accept_button_;
  QPushButton* undo_button_;
  QPushButton* export_button_;
  QTableWidget* table_;
  QLabel* summary_;
  Worker* runner_;
  // The last registration: the scans' rows in the session list, their clouds, poses, residuals.
  std::vector<int> rows_;
  std::vector<registration::ScanView> views_;
  std::unique_ptr<registration::RegistrationResult> result_;
  std::vector<std::vector<float>> residual_;
  bool shown_ = false;  ///< the 3D view shows the registered views (not the originals)
};

}  // namespace fringe::ui
