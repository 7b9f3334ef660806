#include "ui/calibration_wizard.h"

#include <QCheckBox>
#include <QComboBox>
#include <QDir>
#include <QDoubleSpinBox>
#include <QFileDialog>
#include <QFileInfo>
#include <QFormLayout>
#include <QFutureWatcher>
#include <QGroupBox>
#include <QHBoxLayout>
#include <QLabel>
#include <QLineEdit>
#include <QListWidget>
#include <QMessageBox>
#include <QMouseEvent>
#include <QPainter>
#include <QPdfWriter>
#include <QProgressBar>
#include <QPushButton>
#include <QRadioButton>
#include <QSpinBox>
#include <QTextEdit>
#include <QTimer>
#include <QVBoxLayout>
#include <QtConcurrent/QtConcurrent>
#include <cmath>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "core/devices/folder_camera.h"
#include "core/sim/renderer.h"

namespace fringe::ui {

// --- small display widgets ----------------------------------------------------------------------

/// A grey image scaled to fit, with points (detected corners, green) and optional vectors (residuals,
/// red, drawn `vector_scale` times longer).
class ImageOverlayView : public QWidget {
 public:
  explicit ImageOverlayView(QWidget* parent = nullptr) : QWidget(parent) { setMinimumSize(320, 256); }
  void set(const cv::Mat& grey, std::vector<Eigen::Vector2d> points, std::vector<Eigen::Vector2d> vectors = {},
           double vector_scale = 1, QString caption = {}) {
    cv::Mat g8 = grey;
    if (!g8.empty() && g8.depth() != CV_8U) g8.convertTo(g8, CV_8U, 255.0 / 65535);
    image_ = g8.empty() ? QImage() : QImage(g8.data, g8.cols, g8.rows, static_cast<int>(g8.step), QImage::Format_Grayscale8).copy();
    points_ = std::move(points);
    vectors_ = std::move(vectors);
    scale_ = vector_scale;
    caption_ = std::move(caption);
    update();
  }

 protected:
  void paintEvent(QPaintEvent*) override {
    QPainter p(this);
    p.fillRect(rect(), QColor(40, 40, 40));
    if (image_.isNull()) {
      p.setPen(Qt::white);
      p.drawText(rect(), Qt::AlignCenter, caption_.isEmpty() ? "no image yet" : caption_);
      return;
    }
    const QSize s = image_.size().scaled(size(), Qt::KeepAspectRatio);
    const QRect r((width() - s.width()) / 2, (height() - s.height()) / 2, s.width(), s.height());
    p.drawImage(r, image_);
    const double k = static_cast<double>(r.width()) / image_.width();
    auto at = [&](const Eigen::Vector2d& q) { return QPointF(r.left() + (q.x() + 0.5) * k, r.top() + (q.y() + 0.5) * k); };
    p.setRenderHint(QPainter::Antialiasing);
    p.setPen(QPen(QColor(0, 230, 0), 1.5));
    for (const auto& q : points_) p.drawEllipse(at(q), 3, 3);
    p.setPen(QPen(QColor(255, 60, 60), 1.5));
    for (size_t i = 0; i < vectors_.size() && i < points_.size(); ++i)
      p.drawLine(at(points_[i]), at(points_[i] + scale_ * vectors_[i]));
    if (!caption_.isEmpty()) {
      p.setPen(Qt::white);
      p.drawText(r.adjusted(6, 4, -6, -4), Qt::AlignLeft | Qt::AlignTop, caption_);
    }
  }

 private:
  QImage image_;
  std::vector<Eigen::Vector2d> points_, vectors_;
  double scale_ = 1;
  QString caption_;
};

/// Where corners have been seen: the image frame split in 3 x 3 cells shaded by count, every corner
/// as a dot.
class CoverageView : public QWidget {
 public:
  explicit CoverageView(QWidget* parent = nullptr) : QWidget(parent) { setMinimumSize(200, 160); }
  void set(int width, int height, std::vector<Eigen::Vector2d> corners) {
    w_ = width;
    h_ = height;
    corners_ = std::move(corners);
    update();
  }
  /// Corners per cell (row-major 3 x 3).
  std::array<int, 9> Cells() const {
    std::array<int, 9> c{};
    if (w_ <= 0) return c;
    for (const auto& q : corners_) {
      const int cx = std::clamp(static_cast<int>(3 * q.x() / w_), 0, 2), cy = std::clamp(static_cast<int>(3 * q.y() / h_), 0, 2);
      ++c[cy * 3 + cx];
    }
    return c;
  }

 protected:
  void paintEvent(QPaintEvent*) override {
    QPainter p(this);
    p.fillRect(rect(), palette().window());
    if (w_ <= 0) return;
    const QSize s = QSize(w_, h_).scaled(size() - QSize(4, 4), Qt::KeepAspectRatio);
    const QRect r(2, 2, s.width(), s.height());
    const auto cells = Cells();
    for (int i = 0; i < 9; ++i) {
      const QRect c(r.left() + (i % 3) * r.width() / 3, r.top() + (i / 3) * r.height() / 3, r.width() / 3, r.height() / 3);
      const int shade = std::min(255, 40 * cells[i] / 10);
      p.fillRect(c, QColor(255 - shade / 2, 255, 255 - shade / 2));
    }
    p.setPen(QColor(0, 90, 200));
    const double k = static_cast<double>(r.width()) / w_;
    for (const auto& q : corners_) p.drawPoint(QPointF(r.left() + q.x() * k, r.top() + q.y() * k));
    p.setPen(Qt::black);
    p.drawRect(r.adjusted(0, 0, -1, -1));
  }

 private:
  int w_ = 0, h_ = 0;
  std::vector<Eigen::Vector2d> corners_;
};

/// Per-view RMS as bars (camera; projector beside it for a rig), the overall RMS as a line; a click
/// selects a view.
class ErrorBarChart : public QWidget {
 public:
  explicit ErrorBarChart(std::function<void(int)> on_select, QWidget* parent = nullptr)
      : QWidget(parent), on_select_(std::move(on_select)) {
    setMinimumHeight(150);
  }
  void set(std::vector<double> a, std::vector<double> b, double overall) {
    a_ = std::move(a);
    b_ = std::move(b);
    overall_ = overall;
    update();
  }
  void setSelected(int i) {
    selected_ = i;
    update();
  }

 protected:
  void paintEvent(QPaintEvent*) override {
    QPainter p(this);
    p.fillRect(rect(), Qt::white);
    const QRect plot = rect().adjusted(48, 10, -10, -22);
    p.setPen(Qt::black);
    p.drawRect(plot);
    if (a_.empty()) {
      p.drawText(plot, Qt::AlignCenter, "solve to see the error of each view");
      return;
    }
    double top = overall_;
    for (double v : a_) top = std::max(top, v);
    for (double v : b_) top = std::max(top, v);
    top *= 1.15;
    const int n = static_cast<int>(a_.size());
    const double slot = static_cast<double>(plot.width()) / n;
    for (int i = 0; i < n; ++i) {
      auto bar = [&](double v, double x0, double w, QColor c) {
        const int h = static_cast<int>(plot.height() * v / top);
        p.fillRect(QRectF(plot.left() + x0, plot.bottom() - h, w, h), c);
      };
      const QColor ca = i == selected_ ? QColor(230, 120, 0) : QColor(60, 120, 200);
      if (b_.empty()) {
        bar(a_[i], i * slot + 0.15 * slot, 0.7 * slot, ca);
      } else {
        bar(a_[i], i * slot + 0.1 * slot, 0.4 * slot, ca);
        bar(b_[i], i * slot + 0.5 * slot, 0.4 * slot, i == selected_ ? QColor(230, 170, 60) : QColor(120, 180, 90));
      }
      p.setPen(Qt::black);
      p.drawText(QRectF(plot.left() + i * slot, plot.bottom() + 2, slot, 18), Qt::AlignCenter, QString::number(i + 1));
    }
    const int y = plot.bottom() - static_cast<int>(plot.height() * overall_ / top);
    p.setPen(QPen(Qt::red, 1, Qt::DashLine));
    p.drawLine(plot.left(), y, plot.right(), y);
    p.setPen(Qt::black);
    p.drawText(QRect(0, plot.top() - 6, 46, 14), Qt::AlignRight, QString::number(top, 'f', 2));
    p.drawText(QRect(0, plot.bottom() - 8, 46, 14), Qt::AlignRight, "0 px");
    p.drawText(QRect(0, y - 7, 46, 14), Qt::AlignRight, QString::number(overall_, 'f', 3));
  }
  void mousePressEvent(QMouseEvent* e) override {
    const QRect plot = rect().adjusted(48, 10, -10, -22);
    if (a_.empty() || !plot.contains(e->pos())) return;
    const int i = static_cast<int>((e->pos().x() - plot.left()) * a_.size() / plot.width());
    if (on_select_) on_select_(i);
  }

 private:
  std::vector<double> a_, b_;
  double overall_ = 0;
  int selected_ = -1;
  std::function<void(int)> on_select_;
};

// --- the wizard ---------------------------------------------------------------------------------

namespace {

QString Pm(double v, double s, int digits) {
  return QString("%1 ± %2").arg(v, 0, 'f', digits).arg(s, 0, 'f', digits);
}

cv::Mat ToGrey8(const cv::Mat& m) {
  cv::Mat g = m;
  if (g.channels() == 3) cv::cvtColor(g, g, cv::COLOR_BGR2GRAY);
  if (g.depth() == CV_16U) g.convertTo(g, CV_8U, 255.0 / 65535);
  return g;
}

}  // namespace

CalibrationWizard::CalibrationWizard(Kind kind, QWidget* parent)
    : QWizard(parent), kind_(kind), virtual_rig_(pipeline::DistortedStandardRig()) {
  board_ = *calib::BoardSpec::Parse("chessboard:9x6:25mm");
  cancel_ = std::make_shared<std::atomic<bool>>(false);
  setWindowTitle(kind == Kind::kCamera ? "Calibrate a camera" : "Calibrate camera + projector");
  setWizardStyle(QWizard::ClassicStyle);
  setOption(QWizard::NoBackButtonOnStartPage);
  setPage(kBoardPage, BuildBoardPage());
  setPage(kSourcePage, BuildSourcePage());
  setPage(kViewsPage, BuildViewsPage());
  setPage(kSolvePage, BuildSolvePage());
  setPage(kSummaryPage, BuildSummaryPage());
  resize(1100, 760);
  connect(this, &QWizard::currentIdChanged, this, [this](int id) {
    if (id == kViewsPage) {
      const bool v = virtual_source_;
      pose_box_->setVisible(v);
      capture_button_->setVisible(v);
      load_button_->setVisible(!v);
      if (v) refreshPreview();
      else if (views_.empty()) loadFolders();
    }
    if (id == kSummaryPage) summary_->setPlainText(summaryText());
  });
}

CalibrationWizard::~CalibrationWizard() {
  *cancel_ = true;
  QThreadPool::globalInstance()->waitForDone();
}

void CalibrationWizard::RunAsync(std::function<void()> work, std::function<void()> done) {
  auto* watcher = new QFutureWatcher<void>(this);
  connect(watcher, &QFutureWatcher<void>::finished, this, [watcher, done] {
    done();
    watcher->deleteLater();
  });
  watcher->setFuture(QtConcurrent::run(std::move(work)));
}

// --- page 1: board ----------------------------------------------------------------------------

QWizardPage* CalibrationWizard::BuildBoardPage() {
  auto* page = new QWizardPage;
  page->setTitle("Board");
  page->setSubTitle("The calibration target. Print it at 100% scale and measure one square with a ruler; "
                    "the virtual scanner uses the same board.");
  auto* form = new QFormLayout;
  board_type_ = new QComboBox;
  board_type_->addItems({"chessboard", "circles", "charuco"});
  board_cols_ = new QSpinBox;
  board_cols_->setRange(2, 200);
  board_cols_->setValue(board_.cols);
  board_rows_ = new QSpinBox;
  board_rows_->setRange(2, 200);
  board_rows_->setValue(board_.rows);
  board_square_ = new QDoubleSpinBox;
  board_square_->setRange(1, 500);
  board_square_->setSuffix(" mm");
  board_square_->setValue(board_.square_mm);
  board_marker_ = new QDoubleSpinBox;
  board_marker_->setRange(0, 500);
  board_marker_->setSuffix(" mm");
  board_marker_->setValue(18);
  form->addRow("Type", board_type_);
  form->addRow("Columns (inner corners / circles / squares)", board_cols_);
  form->addRow("Rows", board_rows_);
  form->addRow("Square size / spacing", board_square_);
  form->addRow("ChArUco marker size", board_marker_);
  board_message_ = new QLabel;
  board_message_->setWordWrap(true);
  board_preview_ = new QLabel;
  board_preview_->setMinimumSize(360, 260);
  board_preview_->setAlignment(Qt::AlignCenter);
  auto* save_svg = new QPushButton("Save printable SVG…");
  auto* save_pdf = new QPushButton("Save printable PDF…");
  auto* buttons = new QHBoxLayout;
  buttons->addWidget(save_svg);
  buttons->addWidget(save_pdf);
  buttons->addStretch(1);
  auto* layout = new QVBoxLayout(page);
  layout->addLayout(form);
  layout->addWidget(board_message_);
  layout->addWidget(board_preview_, 1);
  layout->addLayout(buttons);
  auto update_board = [this] {
    QString spec = QString("%1:%2x%3:%4mm")
                       .arg(board_type_->currentText())
                       .arg(board_cols_->value())
                       .arg(board_rows_->value())
                       .arg(board_square_->value());
    if (board_type_->currentText() == "charuco") spec += QString(":%1mm").arg(board_marker_->value());
    setBoardSpec(spec);
  };
  for (auto* w : {board_cols_, board_rows_}) connect(w, QOverload<int>::of(&QSpinBox::valueChanged), this, update_board);
  for (auto* w : {board_square_, board_marker_})
    connect(w, QOverload<double>::of(&QDoubleSpinBox::valueChanged), this, update_board);
  connect(board_type_, QOverload<int>::of(&QComboBox::currentIndexChanged), this, update_board);
  connect(save_svg, &QPushButton::clicked, this, [this] {
    const QString path = QFileDialog::getSaveFileName(this, "Printable board", "board.svg", "SVG (*.svg)");
    if (path.isEmpty()) return;
    auto s = calib::WriteBoardSvg(board_, board_.square_mm, path.toStdString());
    if (!s.ok()) QMessageBox::warning(this, "Board", QString::fromStdString(s.ToString()));
  });
  connect(save_pdf, &QPushButton::clicked, this, [this] {
    const QString path = QFileDialog::getSaveFileName(this, "Printable board", "board.pdf", "PDF (*.pdf)");
    if (path.isEmpty()) return;
    // True scale: the page is the board plus its margin, in millimetres, drawn at 600 dpi.
    const Eigen::Vector2d size = board_.SizeMm() + Eigen::Vector2d::Constant(2 * board_.square_mm);
    QPdfWriter pdf(path);
    pdf.setResolution(600);
    pdf.setPageSize(QPageSize(QSizeF(size.x(), size.y()), QPageSize::Millimeter));
    pdf.setPageMargins(QMarginsF(0, 0, 0, 0));
    const double px_per_mm = 600 / 25.4;
    const cv::Mat img = calib::DrawBoard(board_, px_per_mm, board_.square_mm);
    QPainter p(&pdf);
    p.drawImage(QRectF(0, 0, img.cols, img.rows),
                QImage(img.data, img.cols, img.rows, static_cast<int>(img.step), QImage::Format_Grayscale8));
  });
  update_board();
  return page;
}

bool CalibrationWizard::setBoardSpec(const QString& spec) {
  auto b = calib::BoardSpec::Parse(spec.toStdString());
  if (!b.ok()) {
    board_message_->setText("<font color=#b00000>" + QString::fromStdString(b.status().message()) + "</font>");
    return false;
  }
  board_ = *b;
  board_message_->setText("Board: <b>" + QString::fromStdString(board_.ToString()) + "</b> — " +
                          QString::number(board_.PointCount()) + " points, " +
                          QString::number(board_.SizeMm().x()) + " x " + QString::number(board_.SizeMm().y()) + " mm");
  const cv::Mat img = calib::DrawBoard(board_, 300.0 / std::max(board_.SizeMm().x(), board_.SizeMm().y()), board_.square_mm);
  board_preview_->setPixmap(QPixmap::fromImage(
      QImage(img.data, img.cols, img.rows, static_cast<int>(img.step), QImage::Format_Grayscale8).copy()));
  views_.clear();
  UpdateViewList();
  return true;
}

// --- page 2: source ---------------------------------------------------------------------------

QWizardPage* CalibrationWizard::BuildSourcePage() {
  auto* page = new QWizardPage;
  page->setTitle("Source");
  page->setSubTitle(kind_ == Kind::kCamera
                        ? "Where the board views come from: the virtual scanner, or board images you captured."
                        : "Where the board poses come from: the virtual scanner, or capture folders — one per pose, "
                          "each with a sequence.json and fringes in both directions.");
  source_virtual_ = new QRadioButton("Virtual scanner: a board you move in front of the simulated rig");
  source_folder_ = new QRadioButton(kind_ == Kind::kCamera ? "Board images (select files or a folder)"
                                                            : "Capture folders (one board pose each)");
  source_virtual_->setChecked(true);
  folder_edit_ = new QLineEdit;
  folder_edit_->setPlaceholderText(kind_ == Kind::kCamera ? "images, separated by ';'" : "folders, separated by ';'");
  auto* browse = new QPushButton("Browse…");
  auto* row = new QHBoxLayout;
  row->addWidget(folder_edit_, 1);
  row->addWidget(browse);
  auto* layout = new QVBoxLayout(page);
  layout->addWidget(source_virtual_);
  layout->addWidget(source_folder_);
  layout->addLayout(row);
  layout->addStretch(1);
  connect(source_virtual_, &QRadioButton::toggled, this, [this](bool on) {
    if (on) useVirtualScanner();
  });
  connect(browse, &QPushButton::clicked, this, [this] {
    QStringList paths;
    if (kind_ == Kind::kCamera) {
      paths = QFileDialog::getOpenFileNames(this, "Board images", {}, "Images (*.png *.tif *.tiff *.jpg *.bmp)");
    } else {
      const QString dir = QFileDialog::getExistingDirectory(this, "Folder holding one capture folder per pose");
      if (!dir.isEmpty()) {
        for (const auto& e : QDir(dir).entryInfoList(QDir::Dirs | QDir::NoDotAndDotDot, QDir::Name))
          if (QFileInfo::exists(e.filePath() + "/sequence.json")) paths << e.filePath();
        if (paths.isEmpty() && QFileInfo::exists(dir + "/sequence.json")) paths << dir;
      }
    }
    if (!paths.isEmpty()) useFolders(paths);
  });
  connect(folder_edit_, &QLineEdit::editingFinished, this, [this] {
    if (!folder_edit_->text().isEmpty()) useFolders(folder_edit_->text().split(';', Qt::SkipEmptyParts));
  });
  return page;
}

void CalibrationWizard::useVirtualScanner() {
  virtual_source_ = true;
  if (source_virtual_ && !source_virtual_->isChecked()) source_virtual_->setChecked(true);
  views_.clear();
  skipped_.clear();
  UpdateViewList();
}

void CalibrationWizard::useFolders(const QStringList& paths) {
  virtual_source_ = false;
  folder_paths_ = paths;
  if (source_folder_ && !source_folder_->isChecked()) source_folder_->setChecked(true);
  if (folder_edit_) folder_edit_->setText(paths.join(';'));
  views_.clear();
  skipped_.clear();
  UpdateViewList();
}

// --- page 3: views ----------------------------------------------------------------------------

QWizardPage* CalibrationWizard::BuildViewsPage() {
  auto* page = new QWizardPage;
  page->setTitle("Views");
  page->setSubTitle("Show the board in many poses: tilted 20–45° in every direction, near every image corner, "
                    "filling the view. Green dots: the board as detected.");
  live_view_ = new ImageOverlayView;
  coverage_ = new CoverageView;
  hint_label_ = new QLabel;
  hint_label_->setWordWrap(true);
  view_list_ = new QListWidget;
  views_status_ = new QLabel;
  views_status_->setWordWrap(true);
  pose_box_ = new QGroupBox("Virtual board pose");
  auto* pose_form = new QFormLayout(pose_box_);
  const char* names[6] = {"x (mm)", "y (mm)", "distance (mm)", "yaw (°)", "pitch (°)", "roll (°)"};
  const double lo[6] = {-300, -300, 250, -60, -60, -180}, hi[6] = {300, 300, 1500, 60, 60, 180};
  for (int i = 0; i < 6; ++i) {
    pose_spins_[i] = new QDoubleSpinBox;
    pose_spins_[i]->setRange(lo[i], hi[i]);
    pose_spins_[i]->setValue(pose_[i]);
    pose_spins_[i]->setSingleStep(i < 3 ? 10 : 5);
    pose_form->addRow(names[i], pose_spins_[i]);
    connect(pose_spins_[i], QOverload<double>::of(&QDoubleSpinBox::valueChanged), this, [this, i](double v) {
      pose_[i] = v;
      refreshPreview();
    });
  }
  capture_button_ = new QPushButton("Capture view");
  capture_button_->setShortcut(QKeySequence(Qt::Key_Space));
  load_button_ = new QPushButton("Reload");
  auto* remove = new QPushButton("Remove view");
  connect(capture_button_, &QPushButton::clicked, this, &CalibrationWizard::captureView);
  connect(load_button_, &QPushButton::clicked, this, &CalibrationWizard::loadFolders);
  connect(remove, &QPushButton::clicked, this, [this] {
    if (view_list_->currentRow() >= 0) removeView(view_list_->currentRow());
  });
  auto* side = new QVBoxLayout;
  side->addWidget(pose_box_);
  side->addWidget(capture_button_);
  side->addWidget(load_button_);
  side->addWidget(new QLabel("Coverage of the image"));
  side->addWidget(coverage_);
  side->addWidget(hint_label_);
  side->addWidget(view_list_, 1);
  side->addWidget(remove);
  auto* main = new QHBoxLayout;
  main->addWidget(live_view_, 3);
  main->addLayout(side, 1);
  auto* layout = new QVBoxLayout(page);
  layout->addLayout(main, 1);
  layout->addWidget(views_status_);
  connect(view_list_, &QListWidget::currentRowChanged, this, [this](int row) {
    if (row < 0 || row >= viewCount()) return;
    const View& v = views_[row];
    live_view_->set(v.image, v.camera.image, {}, 1, v.name);
  });
  return page;
}

geometry::Rigid3 CalibrationWizard::VirtualPose() const {
  const double d2r = M_PI / 180;
  const Eigen::Matrix3d r = (Eigen::AngleAxisd(pose_[5] * d2r, Eigen::Vector3d::UnitZ()) *
                             Eigen::AngleAxisd(pose_[3] * d2r, Eigen::Vector3d::UnitY()) *
                             Eigen::AngleAxisd(pose_[4] * d2r, Eigen::Vector3d::UnitX()))
                                .toRotationMatrix();
  const Eigen::Vector3d centre((board_.cols - 1) * 0.5 * board_.square_mm, (board_.rows - 1) * 0.5 * board_.square_mm, 0);
  return geometry::Rigid3(r, Eigen::Vector3d(pose_[0], pose_[1], pose_[2]) - r * centre);
}

void CalibrationWizard::setVirtualPose(double x, double y, double distance, double yaw, double pitch, double roll) {
  const double v[6] = {x, y, distance, yaw, pitch, roll};
  for (int i = 0; i < 6; ++i) {
    pose_[i] = v[i];
    const QSignalBlocker block(pose_spins_[i]);
    pose_spins_[i]->setValue(v[i]);
  }
  refreshPreview();
}

void CalibrationWizard::refreshPreview() {
  if (!virtual_source_) return;
  if (preview_pending_) return;  // the running one picks up the newest pose when it ends
  preview_pending_ = true;
  const calib::BoardSpec board = board_;
  const geometry::Rigid3 pose = VirtualPose();
  const geometry::RigCalibration rig = virtual_rig_;
  const double requested[6] = {pose_[0], pose_[1], pose_[2], pose_[3], pose_[4], pose_[5]};
  auto result = std::make_shared<std::pair<cv::Mat, std::vector<Eigen::Vector2d>>>();
  auto error = std::make_shared<QString>();
  RunAsync(
      [board, pose, rig, result, error] {
        auto scene = pipeline::BoardScene(board, pose, board.square_mm);
        if (!scene.ok()) {
          *error = QString::fromStdString(scene.status().message());
          return;
        }
        sim::RenderOptions ro;
        ro.supersampling = 1;
        sim::VirtualRig vr(rig, *scene, ro);
        result->first = vr.RenderUniform(1.0, 0);
        auto d = calib::DetectBoard(result->first, board);
        if (d.ok()) result->second = d->image_points;
        else *error = QString::fromStdString(d.status().message());
      },
      [this, result, error, requested] {
        preview_pending_ = false;
        preview_image_ = result->first;
        preview_corners_ = result->second;
        preview_found_ = !result->second.empty();
        live_view_->set(preview_image_, preview_corners_, {}, 1,
                        preview_found_ ? QString("board found: %1 points").arg(preview_corners_.size())
                                       : "board not found: " + *error);
        emit previewUpdated();
        for (int i = 0; i < 6; ++i)
          if (requested[i] != pose_[i]) {
            refreshPreview();  // the pose moved meanwhile
            break;
          }
      });
}

void CalibrationWizard::captureView() {
  if (!virtual_source_ || busy_) return;
  busy_ = true;
  capture_button_->setEnabled(false);
  views_status_->setText("capturing…");
  const calib::BoardSpec board = board_;
  const geometry::Rigid3 pose = VirtualPose();
  const geometry::RigCalibration rig = virtual_rig_;
  const bool fringes = kind_ == Kind::kRig;
  const int number = ++capture_counter_;
  auto view = std::make_shared<View>();
  auto error = std::make_shared<QString>();
  RunAsync(
      [board, pose, rig, fringes, number, view, error] {
        auto scene = pipeline::BoardScene(board, pose, board.square_mm);
        if (!scene.ok()) {
          *error = QString::fromStdString(scene.status().message());
          return;
        }
        sim::RenderOptions ro;
        ro.seed = 1000 + number;
        sim::VirtualRig vr(rig, *scene, ro);
        view->name = QString("virtual view %1").arg(number);
        if (!fringes) {
          view->image = vr.RenderUniform(1.0, 0);
          auto d = calib::DetectBoard(view->image, board);
          if (!d.ok()) {
            *error = QString::fromStdString(d.status().message());
            return;
          }
          view->camera = calib::ObservationsFromDetection(view->name.toStdString(), board, *d);
          return;
        }
        const auto seq = pipeline::CalibrationSequence(rig.projector.width, rig.projector.height);
        std::vector<cv::Mat> frames;
        for (int i = 0; i < seq.FrameCount(); ++i) frames.push_back(vr.RenderFrame(seq, i));
        auto rv = pipeline::ObserveRigView(view->name.toStdString(), frames, seq, board, {});
        if (!rv.ok()) {
          *error = QString::fromStdString(rv.status().message());
          return;
        }
        if (!rv->report.used) {
          *error = QString::fromStdString(rv->report.problem);
          return;
        }
        view->image = ToGrey8(rv->board_image);
        view->camera = rv->camera;
        view->projector = rv->projector;
        view->note = QString::fromStdString(rv->report.problem);
      },
      [this, view, error] {
        busy_ = false;
        capture_button_->setEnabled(true);
        if (!error->isEmpty()) {
          last_error_ = "not captured: " + *error;
          views_status_->setText("<font color=#b00000>" + last_error_ + "</font>");
          if (!view->image.empty()) live_view_->set(view->image, {}, {}, 1, last_error_);  // what the camera saw
          emit viewsChanged();
          return;
        }
        views_.push_back(*view);
        UpdateViewList();
        emit viewsChanged();
      });
}

void CalibrationWizard::loadFolders() {
  if (virtual_source_ || busy_) return;
  busy_ = true;
  views_status_->setText("loading and detecting…");
  const calib::BoardSpec board = board_;
  const QStringList paths = folder_paths_;
  const Kind kind = kind_;
  auto cancel = cancel_;
  auto loaded = std::make_shared<std::vector<View>>();
  auto skipped = std::make_shared<QStringList>();
  auto error = std::make_shared<QString>();
  RunAsync(
      [board, paths, kind, cancel, loaded, skipped, error] {
        cv::Size size;
        for (const QString& path : paths) {
          if (*cancel) return;
          const std::string p = path.toStdString();
          View v;
          v.name = path;
          if (kind == Kind::kCamera) {
            auto img = devices::ReadCapture(p);
            if (!img.ok()) {
              *skipped << QString::fromStdString(img.status().message());
              continue;
            }
            if (!size.empty() && img->size() != size) {
              *skipped << path + QString(": image is %1x%2, the others %3x%4").arg(img->cols).arg(img->rows).arg(size.width).arg(size.height);
              continue;
            }
            size = img->size();
            auto d = calib::DetectBoard(*img, board);
            if (!d.ok()) {
              *skipped << path + ": " + QString::fromStdString(d.status().message());
              continue;
            }
            v.image = ToGrey8(*img);
            v.camera = calib::ObservationsFromDetection(p, board, *d);
          } else {
            auto folder = devices::OpenCaptureFolder(p);
            std::vector<cv::Mat> frames;
            base::Status s = folder.ok() ? devices::LoadCaptures(*folder, &frames) : folder.status();
            if (!s.ok()) {
              *skipped << QString::fromStdString(s.message());
              continue;
            }
            auto rv = pipeline::ObserveRigView(p, frames, folder->sequence, board, {});
            if (!rv.ok()) {
              *skipped << QString::fromStdString(rv.status().message());
              continue;
            }
            if (!rv->report.used) {
              *skipped << path + ": " + QString::fromStdString(rv->report.problem);
              continue;
            }
            v.image = ToGrey8(rv->board_image);
            v.camera = rv->camera;
            v.projector = rv->projector;
            v.note = QString::fromStdString(rv->report.problem);
            v.projector_size = cv::Size(folder->sequence.projector_width, folder->sequence.projector_height);
          }
          loaded->push_back(std::move(v));
        }
      },
      [this, loaded, skipped] {
        busy_ = false;
        views_ = *loaded;
        skipped_ = *skipped;
        UpdateViewList();
        if (!views_.empty()) view_list_->setCurrentRow(0);
        emit viewsChanged();
      });
}

void CalibrationWizard::removeView(int i) {
  if (i < 0 || i >= viewCount()) return;
  views_.erase(views_.begin() + i);
  UpdateViewList();
  emit viewsChanged();
}

QString CalibrationWizard::hintText() const {
  if (views_.empty()) return "Capture a first view: the board whole, tilted about 20–30°.";
  QStringList missing;
  // Tilt directions from each view's homography: the perspective terms' signs say which board
  // edge is nearer the camera.
  bool left = false, right = false, up = false, down = false;
  for (const auto& v : views_) {
    std::vector<cv::Point2f> o, im;
    for (size_t i = 0; i < v.camera.object.size(); ++i) {
      o.emplace_back(static_cast<float>(v.camera.object[i].x()), static_cast<float>(v.camera.object[i].y()));
      im.emplace_back(static_cast<float>(v.camera.image[i].x()), static_cast<float>(v.camera.image[i].y()));
    }
    if (o.size() < 4) continue;
    const cv::Mat hm = cv::findHomography(o, im);
    if (hm.empty()) continue;
    const double h31 = hm.at<double>(2, 0) / hm.at<double>(2, 2), h32 = hm.at<double>(2, 1) / hm.at<double>(2, 2);
    const double scale = 0.5 * board_.SizeMm().maxCoeff();
    if (h31 * scale > 0.03) right = true;
    if (h31 * scale < -0.03) left = true;
    if (h32 * scale > 0.03) down = true;
    if (h32 * scale < -0.03) up = true;
  }
  QStringList edges;
  if (!left) edges << "left";
  if (!right) edges << "right";
  if (!up) edges << "top";
  if (!down) edges << "bottom";
  if (!edges.isEmpty()) missing << "a view with the board's " + edges.join(" / ") + " edge turned towards the camera";
  const auto cells = coverage_->Cells();  // UpdateViewList keeps the map current
  const char* names[9] = {"top-left", "top", "top-right", "left", "centre", "right", "bottom-left", "bottom", "bottom-right"};
  QStringList empty;
  for (int i = 0; i < 9; ++i)
    if (cells[i] == 0) empty << names[i];
  if (!empty.isEmpty()) missing << "put corners into the image's " + empty.join(", ");
  if (views_.size() < 3) missing << QString("at least %1 more view(s) needed").arg(3 - views_.size());
  return missing.isEmpty() ? "Good coverage: every tilt direction and image region is seen." : "Still missing: " + missing.join("; ") + ".";
}

void CalibrationWizard::UpdateViewList() {
  if (!view_list_) return;
  view_list_->clear();
  for (const auto& v : views_) {
    QString text = QString("%1 — %2 corners").arg(QFileInfo(v.name).fileName().isEmpty() ? v.name : QFileInfo(v.name).fileName()).arg(v.camera.image.size());
    if (kind_ == Kind::kRig) text += QString(", %1 in the projector").arg(v.projector.image.size());
    if (!v.note.isEmpty()) text += " (" + v.note + ")";
    view_list_->addItem(text);
  }
  std::vector<Eigen::Vector2d> corners;
  int w = 0, h = 0;
  for (const auto& v : views_) {
    corners.insert(corners.end(), v.camera.image.begin(), v.camera.image.end());
    w = std::max(w, v.image.cols);
    h = std::max(h, v.image.rows);
  }
  coverage_->set(w, h, corners);
  hint_label_->setText(hintText());
  QString status = QString("%1 view(s)").arg(views_.size());
  if (!skipped_.isEmpty()) status += "; skipped: <font color=#b00000>" + skipped_.join("; ").toHtmlEscaped() + "</font>";
  views_status_->setText(status);
  camera_result_.reset();
  rig_result_.reset();
}

// --- page 4: solve ----------------------------------------------------------------------------

QWizardPage* CalibrationWizard::BuildSolvePage() {
  auto* page = new QWizardPage;
  page->setTitle("Solve");
  page->setSubTitle("Bundle adjustment over every view. Bars: each view's RMS reprojection error (click one to see "
                    "its residual vectors, drawn 50x longer); drop views that stand out and solve again.");
  camera_model_ = new QComboBox;
  projector_model_ = new QComboBox;
  for (auto* c : {camera_model_, projector_model_}) c->addItems({"none", "k1", "k1k2", "k1k2p1p2", "full"});
  camera_model_->setCurrentText("k1k2");
  projector_model_->setCurrentText("k1k2");
  camera_fix_aspect_ = new QCheckBox("fixed aspect");
  camera_fix_pp_ = new QCheckBox("fixed principal point");
  projector_fix_aspect_ = new QCheckBox("fixed aspect");
  projector_fix_pp_ = new QCheckBox("fixed principal point");
  solve_button_ = new QPushButton("Solve");
  cancel_button_ = new QPushButton("Cancel");
  cancel_button_->setEnabled(false);
  drop_button_ = new QPushButton("Drop selected view and re-solve");
  progress_ = new QProgressBar;
  progress_->setRange(0, 100);
  chart_ = new ErrorBarChart([this](int i) {
    chart_->setSelected(i);
    view_list_->setCurrentRow(i);
    ShowSelectedResiduals();
  });
  residual_view_ = new ImageOverlayView;
  solve_status_ = new QLabel;
  solve_status_->setWordWrap(true);
  auto* row = new QHBoxLayout;
  row->addWidget(new QLabel("Camera model"));
  row->addWidget(camera_model_);
  row->addWidget(camera_fix_aspect_);
  row->addWidget(camera_fix_pp_);
  if (kind_ == Kind::kRig) {
    row->addWidget(new QLabel("Projector model"));
    row->addWidget(projector_model_);
    row->addWidget(projector_fix_aspect_);
    row->addWidget(projector_fix_pp_);
  } else {
    for (QWidget* w : std::initializer_list<QWidget*>{projector_model_, projector_fix_aspect_, projector_fix_pp_}) w->hide();
  }
  row->addWidget(solve_button_);
  row->addWidget(cancel_button_);
  row->addWidget(drop_button_);
  row->addWidget(progress_, 1);
  auto* layout = new QVBoxLayout(page);
  layout->addLayout(row);
  layout->addWidget(solve_status_);
  auto* split = new QHBoxLayout;
  split->addWidget(chart_, 1);
  split->addWidget(residual_view_, 1);
  layout->addLayout(split, 1);
  connect(solve_button_, &QPushButton::clicked, this, &CalibrationWizard::solve);
  connect(cancel_button_, &QPushButton::clicked, this, &CalibrationWizard::cancelSolve);
  connect(drop_button_, &QPushButton::clicked, this, [this] {
    const int i = view_list_->currentRow();
    if (i < 0) return;
    removeView(i);
    solve();
  });
  return page;
}

void CalibrationWizard::solve() {
  if (busy_) return;
  if (views_.size() < 3) {
    last_error_ = QString("too few views: %1, at least 3 needed").arg(views_.size());
    solve_status_->setText("<font color=#b00000>" + last_error_ + "</font>");
    emit failed(last_error_);
    return;
  }
  std::vector<calib::ViewObservations> cam, proj;
  for (const auto& v : views_) {
    cam.push_back(v.camera);
    proj.push_back(v.projector);
  }
  const int cw = views_.front().image.cols, ch = views_.front().image.rows;
  int pw = virtual_rig_.projector.width, ph = virtual_rig_.projector.height;
  if (!virtual_source_ && kind_ == Kind::kRig) {
    pw = views_.front().projector_size.width;
    ph = views_.front().projector_size.height;
    for (const auto& v : views_)
      if (v.projector_size != views_.front().projector_size) {
        last_error_ = v.name + ": another projector resolution than " + views_.front().name;
        solve_status_->setText("<font color=#b00000>" + last_error_.toHtmlEscaped() + "</font>");
        emit failed(last_error_);
        return;
      }
  }
  busy_ = true;
  *cancel_ = false;
  solve_button_->setEnabled(false);
  cancel_button_->setEnabled(true);
  progress_->setValue(0);
  solve_status_->setText("solving…");
  pipeline::RigSessionOptions o;
  calib::ParseDistortionModel(camera_model_->currentText().toStdString(), &o.camera.model);
  calib::ParseDistortionModel(projector_model_->currentText().toStdString(), &o.projector.model);
  o.camera.fix_aspect_ratio = camera_fix_aspect_->isChecked();
  o.camera.fix_principal_point = camera_fix_pp_->isChecked();
  o.projector.fix_aspect_ratio = projector_fix_aspect_->isChecked();
  o.projector.fix_principal_point = projector_fix_pp_->isChecked();
  const Kind kind = kind_;
  auto cancel = cancel_;
  auto cam_out = std::make_shared<std::optional<calib::CameraCalibration>>();
  auto rig_out = std::make_shared<std::optional<pipeline::RigSessionResult>>();
  auto error = std::make_shared<QString>();
  auto fraction = std::make_shared<std::atomic<int>>(0);
  auto* poll = new QTimer(this);
  connect(poll, &QTimer::timeout, this, [this, fraction] { progress_->setValue(*fraction); });
  poll->start(100);
  RunAsync(
      [=] {
        base::JobContext job([cancel, fraction](const base::Progress& p) {
          *fraction = static_cast<int>(100 * p.fraction);
          return !*cancel;
        });
        if (kind == Kind::kCamera) {
          auto r = calib::CalibrateCamera(cam, cw, ch, o.camera, &job);
          if (r.ok()) *cam_out = *r;
          else *error = QString::fromStdString(r.status().ToString());
        } else {
          auto r = pipeline::SolveRig(cam, proj, cw, ch, pw, ph, o, &job);
          if (r.ok()) *rig_out = *r;
          else *error = QString::fromStdString(r.status().ToString());
        }
      },
      [this, cam_out, rig_out, error, poll] {
        poll->deleteLater();
        busy_ = false;
        solve_button_->setEnabled(true);
        cancel_button_->setEnabled(false);
        progress_->setValue(100);
        if (!error->isEmpty()) {
          last_error_ = *error;
          solve_status_->setText("<font color=#b00000>" + last_error_.toHtmlEscaped() + "</font>");
          emit failed(last_error_);
          return;
        }
        camera_result_ = *cam_out;
        rig_result_ = *rig_out;
        UpdateSolveDisplay();
        emit solved();
      });
}

void CalibrationWizard::cancelSolve() { *cancel_ = true; }

void CalibrationWizard::setModels(calib::DistortionModel camera, bool camera_fix_aspect, bool camera_fix_pp,
                                  calib::DistortionModel projector, bool projector_fix_aspect, bool projector_fix_pp) {
  camera_model_->setCurrentText(calib::DistortionModelName(camera));
  projector_model_->setCurrentText(calib::DistortionModelName(projector));
  camera_fix_aspect_->setChecked(camera_fix_aspect);
  camera_fix_pp_->setChecked(camera_fix_pp);
  projector_fix_aspect_->setChecked(projector_fix_aspect);
  projector_fix_pp_->setChecked(projector_fix_pp);
}

void CalibrationWizard::UpdateSolveDisplay() {
  if (camera_result_) {
    chart_->set(camera_result_->view_rms_px, {}, camera_result_->rms_px);
    solve_status_->setText(QString("RMS %1 px over %2 points in %3 views")
                               .arg(camera_result_->rms_px, 0, 'f', 4)
                               .arg(camera_result_->observations)
                               .arg(camera_result_->view_rms_px.size()));
  } else if (rig_result_) {
    chart_->set(rig_result_->camera.view_rms_px, rig_result_->projector.view_rms_px, rig_result_->stereo.rms_px);
    solve_status_->setText(QString("camera RMS %1 px, projector RMS %2 px, stereo RMS %3 px (blue: camera, green: "
                                   "projector, dashed: stereo)")
                               .arg(rig_result_->camera.rms_px, 0, 'f', 4)
                               .arg(rig_result_->projector.rms_px, 0, 'f', 4)
                               .arg(rig_result_->stereo.rms_px, 0, 'f', 4));
  }
  chart_->setSelected(0);
  view_list_->setCurrentRow(0);
  ShowSelectedResiduals();
}

void CalibrationWizard::ShowSelectedResiduals() {
  const int i = view_list_->currentRow();
  const calib::CameraCalibration* c = camera_result_ ? &*camera_result_ : rig_result_ ? &rig_result_->camera : nullptr;
  if (!c || i < 0 || i >= viewCount() || i >= static_cast<int>(c->residuals.size())) return;
  residual_view_->set(views_[i].image, views_[i].camera.image, c->residuals[i], 50,
                      QString("view %1: RMS %2 px (residuals x50)").arg(i + 1).arg(c->view_rms_px[i], 0, 'f', 3));
}

// --- page 5: summary --------------------------------------------------------------------------

QWizardPage* CalibrationWizard::BuildSummaryPage() {
  auto* page = new QWizardPage;
  page->setTitle("Summary");
  page->setSubTitle("The parameters with their standard deviations. Save writes OpenCV YAML that the studio and "
                    "`fringe` read.");
  summary_ = new QTextEdit;
  summary_->setReadOnly(true);
  summary_->setFontFamily("monospace");
  auto* save = new QPushButton("Save…");
  auto* layout = new QVBoxLayout(page);
  layout->addWidget(summary_, 1);
  layout->addWidget(save, 0, Qt::AlignRight);
  connect(save, &QPushButton::clicked, this, [this] {
    const QString path = QFileDialog::getSaveFileName(this, "Save calibration",
                                                      kind_ == Kind::kCamera ? "camera.yaml" : "calibration.yaml",
                                                      "OpenCV YAML (*.yaml *.yml)");
    if (path.isEmpty()) return;
    if (!saveTo(path)) QMessageBox::warning(this, "Save calibration", lastError());
  });
  return page;
}

QString CalibrationWizard::summaryText() const {
  auto device = [](const char* who, const calib::CameraCalibration& c) {
    const auto& k = c.camera;
    QString s = QString("%1 (%2x%3, model %4): RMS %5 px\n").arg(who).arg(k.width).arg(k.height)
                    .arg(calib::DistortionModelName(c.model)).arg(c.rms_px, 0, 'f', 4);
    s += QString("  fx %1   fy %2\n  cx %3   cy %4\n")
             .arg(Pm(k.fx, c.std.fx, 2), Pm(k.fy, c.std.fy, 2), Pm(k.cx, c.std.cx, 2), Pm(k.cy, c.std.cy, 2));
    const char* names[] = {"k1", "k2", "p1", "p2", "k3"};
    const auto free = calib::FreeDistortion(c.model);
    for (int i = 0; i < 5; ++i)
      if (free[i]) s += QString("  %1 %2\n").arg(names[i]).arg(Pm(k.distortion[i], c.std.distortion[i], 5));
    return s;
  };
  auto truth = [this](const char* who, const geometry::PinholeCamera& k) {
    return QString("  virtual scanner's exact %1: fx %2 fy %3 cx %4 cy %5 k1 %6 k2 %7\n")
        .arg(who).arg(k.fx).arg(k.fy).arg(k.cx).arg(k.cy).arg(k.distortion[0]).arg(k.distortion[1]);
  };
  if (camera_result_) {
    QString s = device("camera", *camera_result_);
    if (virtual_source_) s += "\n" + truth("camera", virtual_rig_.camera);
    return s;
  }
  if (rig_result_) {
    QString s = device("camera", rig_result_->camera) + "\n" + device("projector", rig_result_->projector);
    const auto& t = rig_result_->rig.projector_from_camera.translation;
    const auto& ts = rig_result_->stereo.translation_std;
    s += QString("\nprojector_from_camera: stereo RMS %1 px\n  translation (%2, %3, %4) mm\n")
             .arg(rig_result_->stereo.rms_px, 0, 'f', 4)
             .arg(Pm(t.x(), ts.x(), 2), Pm(t.y(), ts.y(), 2), Pm(t.z(), ts.z(), 2));
    if (virtual_source_) {
      const auto& vt = virtual_rig_.projector_from_camera.translation;
      s += "\n" + truth("camera", virtual_rig_.camera) + truth("projector", virtual_rig_.projector) +
           QString("  virtual scanner's exact translation (%1, %2, %3) mm\n").arg(vt.x()).arg(vt.y()).arg(vt.z());
    }
    return s;
  }
  return "Not solved yet: go back and press Solve.";
}

bool CalibrationWizard::saveTo(const QString& path) {
  base::Status s = base::Status::InvalidArgument("nothing to save: solve first");
  if (camera_result_) s = pipeline::WriteCameraCalibrationReport(path.toStdString(), *camera_result_, board_);
  else if (rig_result_) s = pipeline::WriteRigCalibrationReport(path.toStdString(), *rig_result_, board_);
  if (!s.ok()) {
    last_error_ = QString::fromStdString(s.ToString());
    return false;
  }
  return true;
}

}  // namespace fringe::ui
