#include "ui/calibration/source_page.h"

#include <QComboBox>
#include <QDir>
#include <QFileDialog>
#include <QFileInfo>
#include <QHBoxLayout>
#include <QLabel>
#include <QLineEdit>
#include <QPushButton>
#include <QRadioButton>
#include <QVBoxLayout>

#include "ui/calibration/calibration_model.h"

namespace fringe::ui {

SourcePage::SourcePage(CalibrationModel* model, QWidget* parent) : QWizardPage(parent), model_(model) {
  const bool camera = model_->kind() == CalibrationModel::Kind::kCamera;
  setTitle("Source");
  setSubTitle(camera ? "Where the board views come from: the studio's camera, the virtual scanner, or board images you "
                       "captured."
                     : "Where the board poses come from: the studio's camera and projector, the virtual scanner, or "
                       "capture folders — one per pose, each with a sequence.json and fringes in both directions.");
  virtual_ = new QRadioButton("Virtual scanner: a board you move in front of the simulated rig");
  folder_ = new QRadioButton(camera ? "Board images (select files or a folder)" : "Capture folders (one board pose each)");
  device_ = new QRadioButton;
  device_->setObjectName("deviceSource");
  virtual_->setChecked(true);
  keep_ = new QLineEdit;
  keep_->setObjectName("keepDir");
  keep_->setToolTip(camera ? "Each captured view is written here (view_01.png, …) and can be loaded again as board images"
                           : "Each captured pose is written here as a capture folder (view_01/, …) and can be loaded again");
  auto* keep_browse = new QPushButton("Browse…");
  keep_row_ = new QWidget;
  auto* keep_layout = new QHBoxLayout(keep_row_);
  keep_layout->setContentsMargins(0, 0, 0, 0);
  keep_layout->addWidget(new QLabel("Captured views are kept in"));
  keep_layout->addWidget(keep_, 1);
  keep_layout->addWidget(keep_browse);
  paths_ = new QLineEdit;
  paths_->setPlaceholderText(camera ? "images, separated by ';'" : "folders, separated by ';'");
  message_ = new QLabel;
  message_->setWordWrap(true);
  auto* browse = new QPushButton("Browse…");
  auto* row = new QHBoxLayout;
  row->addWidget(paths_, 1);
  row->addWidget(browse);
  lens_ = new QComboBox;
  lens_->setObjectName("lens");
  lens_->addItem("Pinhole lens (OpenCV distortion)");
  lens_->addItem("Omnidirectional or fisheye (Taylor model, OCamCalib's)");
  lens_->setToolTip("Mirror (catadioptric) cameras and fisheye lenses beyond ~150°: Scaramuzza's Taylor model; "
                    "boards bent by the lens are also searched in rectified views");
  auto* lens_row = new QHBoxLayout;
  lens_row->addWidget(new QLabel("Lens"));
  lens_row->addWidget(lens_, 1);
  auto* layout = new QVBoxLayout(this);
  if (camera) layout->addLayout(lens_row);
  lens_->setVisible(camera);
  layout->addWidget(device_);
  layout->addWidget(keep_row_);
  layout->addWidget(virtual_);
  layout->addWidget(folder_);
  layout->addLayout(row);
  layout->addWidget(message_);
  layout->addStretch(1);
  connect(lens_, qOverload<int>(&QComboBox::currentIndexChanged), this, [this](int i) {
    model_->setLens(i == 1 ? CalibrationModel::Lens::kOmni : CalibrationModel::Lens::kPinhole);
  });
  connect(virtual_, &QRadioButton::toggled, this, [this](bool on) {
    if (on && !model_->virtualSource()) model_->useVirtualScanner();
    syncFromModel();
  });
  connect(folder_, &QRadioButton::toggled, this, [this](bool on) {
    if (on) ApplyFolderText();
    syncFromModel();
  });
  connect(device_, &QRadioButton::toggled, this, [this](bool on) {
    if (on && !model_->deviceSource()) model_->useDevice();
    syncFromModel();
  });
  connect(keep_, &QLineEdit::editingFinished, this, [this] {
    model_->setKeepDir(keep_->text().trimmed());
    syncFromModel();
  });
  connect(keep_browse, &QPushButton::clicked, this, [this] {
    const QString dir = QFileDialog::getExistingDirectory(this, "Folder for the captured views", model_->keepDir());
    if (dir.isEmpty()) return;
    model_->setKeepDir(dir);
    syncFromModel();
  });
  connect(browse, &QPushButton::clicked, this, [this, camera] {
    QStringList paths;
    if (camera) {
      paths = QFileDialog::getOpenFileNames(this, "Board images", {}, "Images (*.png *.tif *.tiff *.jpg *.bmp)");
    } else {
      const QString dir = QFileDialog::getExistingDirectory(this, "Folder holding one capture folder per pose");
      if (!dir.isEmpty()) {
        for (const auto& e : QDir(dir).entryInfoList(QDir::Dirs | QDir::NoDotAndDotDot, QDir::Name))
          if (QFileInfo::exists(e.filePath() + "/sequence.json")) paths << e.filePath();
        if (paths.isEmpty() && QFileInfo::exists(dir + "/sequence.json")) paths << dir;
        if (paths.isEmpty()) message_->setText("<font color=#b00000>" + dir.toHtmlEscaped() + ": no capture folder (with a sequence.json) in it</font>");
      }
    }
    if (!paths.isEmpty()) model_->useFolders(paths);
    syncFromModel();
  });
  connect(paths_, &QLineEdit::editingFinished, this, [this] {
    if (folder_->isChecked()) ApplyFolderText();
    syncFromModel();
  });
  syncFromModel();
}

void SourcePage::ApplyFolderText() {
  const QStringList paths = paths_->text().split(';', Qt::SkipEmptyParts);
  if (paths != model_->folders() || model_->virtualSource() || model_->deviceSource()) model_->useFolders(paths);
}

void SourcePage::syncFromModel() {
  const bool files = !model_->virtualSource() && !model_->deviceSource();
  {
    const QSignalBlocker b1(virtual_), b2(folder_), b3(lens_), b4(device_);
    (model_->virtualSource() ? virtual_ : model_->deviceSource() ? device_ : folder_)->setChecked(true);
    lens_->setCurrentIndex(model_->lens() == CalibrationModel::Lens::kOmni ? 1 : 0);
  }
  const bool camera = model_->kind() == CalibrationModel::Kind::kCamera;
  device_->setText(camera ? "Camera: " + model_->deviceDescription() + " — capture board views live"
                          : "Camera + projector: " + model_->deviceDescription() +
                                " with the projector window — capture board poses under the fringes");
  device_->setVisible(model_->deviceOffered());
  keep_row_->setVisible(model_->deviceSource());
  if (keep_->text() != model_->keepDir()) keep_->setText(model_->keepDir());
  if (files) paths_->setText(model_->folders().join(';'));
  paths_->setEnabled(files);
  const QString problem = model_->sourceProblem();
  message_->setText(problem.isEmpty() ? QString() : "<font color=#b00000>" + problem.toHtmlEscaped() + "</font>");
  emit completeChanged();
}

bool SourcePage::isComplete() const { return model_->sourceProblem().isEmpty(); }

}  // namespace fringe::ui
