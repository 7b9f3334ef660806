#include "ui/registration_panel.h"

#include <QEventLoop>
#include <QCheckBox>
#include <QComboBox>
#include <QFileDialog>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QLabel>
#include <QListWidget>
#include <QPushButton>
#include <QTableWidget>
#include <QVBoxLayout>

#include <cmath>

#include "core/mesh/mesh_io.h"
#include "ui/worker.h"
#include "ui/scan_list.h"
#include "ui/viz/scene_view.h"

namespace fringe::ui {
namespace {

geometry::PointCloud CloudOf(const ScanEntry& e) {
  if (!e.result) return {};
  return e.result->cloud.size() > 0 ? e.result->cloud.Compacted() : e.result->mesh.vertices.Compacted();
}

}  // namespace

RegistrationPanel::RegistrationPanel(ScanList* scans, std::function<viz::SceneView&()> scene, std::function<void()> repaint,
                                     QWidget* parent)
    : QWidget(parent), scans_(scans), scene_(std::move(scene)), repaint_(std::move(repaint)) {
  setObjectName("registration");
  runner_ = new Worker(this);
  auto* layout = new QVBoxLayout(this);
  choice_ = new QListWidget;
  choice_->setObjectName("registrationScans");
  choice_->setToolTip("The scans to register; the first ticked one's frame is the world");
  choice_->setMaximumHeight(110);
  layout->addWidget(new QLabel("Scans (the first is the world frame):"));
  layout->addWidget(choice_);
  auto* form = new QFormLayout;
  method_ = new QComboBox;
  method_->setObjectName("registrationMethod");
  method_->addItem("Phase: projector fixed to the object", "phase");
  method_->addItem("Features (FPFH + RANSAC), then ICP", "features");
  method_->addItem("ICP: scans roughly aligned", "icp");
  method_->setToolTip("Phase pairs the points lit by the same projector pixel (scans with fringes in both directions); "
                      "features work on any scans");
  form->addRow("Method:", method_);
  global_ = new QCheckBox("Global alignment of all views");
  global_->setChecked(true);
  form->addRow(global_);
  residuals_ = new QCheckBox("Colour by residual (mm)");
  residuals_->setObjectName("registrationResiduals");
  residuals_->setToolTip("Each point's distance to the nearest point of the other views; otherwise each view in its colour");
  form->addRow(residuals_);
  layout->addLayout(form);
  auto* buttons = new QHBoxLayout;
  register_button_ = new QPushButton("Register");
  register_button_->setObjectName("registerButton");
  accept_button_ = new QPushButton("Accept");
  undo_button_ = new QPushButton("Undo");
  export_button_ = new QPushButton("Export merged…");
  for (auto* b : {register_button_, accept_button_, undo_button_, export_button_}) buttons->addWidget(b);
  layout->addLayout(buttons);
  table_ = new QTableWidget(0, 5);
  table_->setObjectName("registrationTable");
  table_->setHorizontalHeaderLabels({"View", "Rotation (°)", "Translation (mm)", "RMS (mm)", "Overlap"});
  table_->horizontalHeader()->setSectionResizeMode(QHeaderView::ResizeToContents);
  table_->verticalHeader()->hide();
  table_->setEditTriggers(QAbstractItemView::NoEditTriggers);
  layout->addWidget(table_, 1);
  summary_ = new QLabel;
  summary_->setWordWrap(true);
  layout->addWidget(summary_);
  accept_button_->setEnabled(false);
  undo_button_->setEnabled(false);
  export_button_->setEnabled(false);

  connect(register_button_, &QPushButton::clicked, this, [this] { registerScans(); });
  connect(accept_button_, &QPushButton::clicked, this, [this] { accept(); });
  connect(undo_button_, &QPushButton::clicked, this, [this] { undo(); });
  connect(export_button_, &QPushButton::clicked, this, [this] {
    const QString path = QFileDialog::getSaveFileName(this, "Export merged model", "merged.ply", "Meshes (*.ply *.obj)");
    if (!path.isEmpty()) exportMerged(path);
  });
  connect(residuals_, &QCheckBox::toggled, this, [this] {
    if (shown_) ShowViews();
  });
  connect(scans_->model(), &QAbstractItemModel::rowsInserted, this, [this] { refreshScans(); });
  connect(scans_->model(), &QAbstractItemModel::rowsRemoved, this, [this] {
    // The rows of the last registration no longer name the same scans.
    if (shown_) RestoreViews();
    result_.reset();
    refreshScans();
  });
  refreshScans();
}

RegistrationPanel::~RegistrationPanel() { runner_->join(); }

bool RegistrationPanel::showingResiduals() const { return residuals_->isChecked(); }

void RegistrationPanel::refreshScans() {
  choice_->clear();
  for (int r = 0; r < scans_->entryCount(); ++r) {
    auto* item = new QListWidgetItem(scans_->entry(r).name, choice_);
    item->setFlags(item->flags() | Qt::ItemIsUserCheckable);
    item->setCheckState(Qt::Checked);
    item->setData(Qt::UserRole, r);
  }
  register_button_->setEnabled(scans_->entryCount() >= 2);
}

bool RegistrationPanel::registerScans() {
  if (runner_->busy()) return false;
  if (shown_) RestoreViews();
  std::vector<int> rows;
  for (int i = 0; i < choice_->count(); ++i)
    if (choice_->item(i)->checkState() == Qt::Checked) rows.push_back(choice_->item(i)->data(Qt::UserRole).toInt());
  if (rows.size() < 2) {
    emit error("Registration", "Tick at least two scans to register.");
    return false;
  }
  auto views = std::make_shared<std::vector<registration::ScanView>>();
  for (int r : rows) views->push_back({scans_->entry(r).name.toStdString(), CloudOf(scans_->entry(r))});
  registration::RegistrationOptions opt;
  opt.method = *registration::ParseMethod(method_->currentData().toString().toStdString());
  opt.global = global_->isChecked();
  auto out = std::make_shared<registration::RegistrationResult>();
  auto residual = std::make_shared<std::vector<std::vector<float>>>();
  register_button_->setEnabled(false);
  summary_->setText("Registering…");
  const bool started = runner_->start(
      [views, opt, out, residual](base::JobContext* job) -> base::Status {
        auto r = registration::RegisterViews(*views, opt, job);
        if (!r.ok()) return r.status();
        *out = std::move(r).value();
        *residual = registration::PointResiduals(*views, out->views);
        return base::Status::Ok();
      },
      [this, rows, views, out, residual](const base::Status& s) {
        register_button_->setEnabled(true);
        if (!s.ok()) {
          summary_->setText("Registration failed.");
          if (s.code() != base::StatusCode::kCancelled) emit error("Registration failed", QString::fromStdString(s.ToString()));
          emit registered(false);
          return;
        }
        rows_ = rows;
        views_ = std::move(*views);
        result_ = std::make_unique<registration::RegistrationResult>(std::move(*out));
        residual_ = std::move(*residual);
        table_->setRowCount(static_cast<int>(result_->views.size()));
        int ok_views = 0;
        for (size_t i = 0; i < result_->views.size(); ++i) {
          const auto& v = result_->views[i];
          ok_views += v.registered;
          const geometry::Rigid3& t = v.world_from_view;
          auto set = [&](int c, const QString& text) { table_->setItem(static_cast<int>(i), c, new QTableWidgetItem(text)); };
          set(0, QString::fromStdString(v.name));
          if (!v.registered) {
            set(1, "unregistered");
            set(2, QString::fromStdString(v.reason));
            set(3, "");
            set(4, QString::number(100 * v.overlap, 'f', 0) + " %");
            continue;
          }
          set(1, QString::number(registration::RotationAngleDeg(t.rotation), 'f', 3));
          set(2, QString("%1, %2, %3").arg(t.translation.x(), 0, 'f', 2).arg(t.translation.y(), 0, 'f', 2).arg(t.translation.z(), 0, 'f', 2));
          set(3, QString::number(v.rms_mm, 'f', 4));
          set(4, QString::number(100 * v.overlap, 'f', 0) + " %");
        }
        summary_->setText(QString("%1 of %2 views registered (%3, %4 view pairs, %5 s). Accept keeps the poses, Undo "
                                  "puts the views back.")
                              .arg(ok_views)
                              .arg(result_->views.size())
                              .arg(registration::MethodName(
                                  *registration::ParseMethod(method_->currentData().toString().toStdString())))
                              .arg(result_->edges.size())
                              .arg(result_->seconds, 0, 'f', 1));
        ShowViews();
        accept_button_->setEnabled(true);
        undo_button_->setEnabled(true);
        export_button_->setEnabled(ok_views >= 2);
        emit registered(ok_views >= 2);
      });
  if (!started) register_button_->setEnabled(true);
  return started;
}

void RegistrationPanel::ShowViews() {
  if (!result_) return;
  viz::SceneView& scene = scene_();
  for (size_t i = 0; i < rows_.size() && i < result_->views.size(); ++i) {
    ScanEntry& e = scans_->entry(rows_[i]);
    const auto& pose = result_->views[i];
    if (!pose.registered) continue;
    geometry::TriangleMesh m;
    m.vertices = views_[i].cloud;
    const Eigen::Matrix3f r = pose.world_from_view.rotation.cast<float>();
    const Eigen::Vector3f t = pose.world_from_view.translation.cast<float>();
    for (auto& p : m.vertices.points) p = r * p + t;
    for (auto& n : m.vertices.normals) n = r * n;
    // The residual as the quality the quality colour mode shows (0 mm … 1 mm full scale).
    m.vertices.quality.resize(m.vertices.points.size());
    for (size_t k = 0; k < m.vertices.points.size(); ++k) {
      const float d = k < residual_[i].size() ? residual_[i][k] : NAN;
      m.vertices.quality[k] = std::isfinite(d) ? std::min(1.0f, d) : 1.0f;
    }
    scene.RemoveScan(e.view_id);
    e.view_id = scene.AddScan(m);
    if (residuals_->isChecked()) {
      scene.SetColorMode(e.view_id, viz::ColorMode::kQuality);
    } else {
      scene.SetSolidColor(e.view_id, {static_cast<unsigned char>(e.color.red()), static_cast<unsigned char>(e.color.green()),
                                      static_cast<unsigned char>(e.color.blue())});
      scene.SetColorMode(e.view_id, viz::ColorMode::kSolid);
    }
    scene.SetVisible(e.view_id, e.visible);
  }
  shown_ = true;
  scene.ResetCamera();
  repaint_();
  emit viewsColoured(static_cast<int>(residuals_->isChecked() ? viz::ColorMode::kQuality : viz::ColorMode::kSolid));
}

void RegistrationPanel::RestoreViews() {
  viz::SceneView& scene = scene_();
  for (int row : rows_) {
    if (row >= scans_->entryCount()) continue;
    ScanEntry& e = scans_->entry(row);
    if (!e.result) continue;
    scene.RemoveScan(e.view_id);
    e.view_id = scene.AddScan(e.result->mesh.faces.empty() ? geometry::TriangleMesh{e.result->cloud, {}, {}} : e.result->mesh);
    scene.SetVisible(e.view_id, e.visible);
  }
  shown_ = false;
  scene.ResetCamera();
  repaint_();
}

void RegistrationPanel::accept() {
  if (!result_) return;
  if (!shown_) ShowViews();
  accept_button_->setEnabled(false);
  summary_->setText(summary_->text().section(". Accept", 0, 0) + ". Accepted: the views stay in the first scan's frame.");
}

void RegistrationPanel::undo() {
  if (shown_) RestoreViews();
  accept_button_->setEnabled(result_ != nullptr);
}

bool RegistrationPanel::exportMerged(const QString& path) {
  if (!result_) {
    emit error("Export merged model", "Register the scans first.");
    return false;
  }
  if (runner_->busy()) return false;
  // Merged and written on the panel's job thread (progress and cancel as registration's); the
  // GUI thread waits in its own event loop, so the window stays live.
  auto merged = std::make_shared<registration::MergeResult>();
  const std::string p = path.toStdString();
  const auto* views = &views_;
  const auto* poses = &result_->views;
  base::Status s;
  QEventLoop loop;
  bool finished = false;
  summary_->setText("Merging…");
  const bool started = runner_->start(
      [views, poses, merged, p](base::JobContext* job) -> base::Status {
        job->BeginStage("merge", 2, "merging the views");
        auto m = registration::MergeViews(*views, *poses);
        if (!m.ok()) return m.status();
        *merged = std::move(m).value();
        if (!job->Step("merged")) return base::Status::Cancelled();
        FRINGE_RETURN_IF_ERROR(mesh::WritePointCloud(p, merged->points));
        return job->Step("written") ? base::Status::Ok() : base::Status::Cancelled();
      },
      [&](const base::Status& st) {
        s = st;
        finished = true;
        loop.quit();
      });
  if (!started) return false;
  if (!finished) loop.exec();
  if (!s.ok()) {
    summary_->setText("Merging failed.");
    emit error("Export merged model", QString::fromStdString(s.ToString()));
    return false;
  }
  summary_->setText(QString("Merged %1 points of %2 (voxel %3 mm) into %4")
                        .arg(merged->points.size())
                        .arg(merged->input_points)
                        .arg(merged->voxel_mm, 0, 'f', 3)
                        .arg(path));
  return true;
}

}  // namespace fringe::ui
