#include "ui/calibration/board_page.h"

#include <QComboBox>
#include <QDoubleSpinBox>
#include <QLocale>
#include <QFileDialog>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QLabel>
#include <QMessageBox>
#include <QPainter>
#include <QPdfWriter>
#include <QPushButton>
#include <QSpinBox>
#include <QVBoxLayout>

#include "ui/calibration/calibration_model.h"

namespace fringe::ui {

BoardPage::BoardPage(CalibrationModel* model, QWidget* parent) : QWizardPage(parent), model_(model) {
  setTitle("Board");
  setSubTitle("The calibration target. Print it at 100% scale and measure one square with a ruler; "
              "the virtual scanner uses the same board.");
  const calib::BoardSpec& b = model_->board();
  auto* form = new QFormLayout;
  type_ = new QComboBox;
  type_->addItems({"chessboard", "circles", "charuco"});
  type_->setToolTip("Chessboard: inner corners; circles: a symmetric circle grid; ChArUco: a chessboard with markers "
                    "(works when the board is partly out of view)");
  cols_ = new QSpinBox;
  cols_->setRange(2, 200);
  cols_->setValue(b.cols);
  rows_ = new QSpinBox;
  rows_->setRange(2, 200);
  rows_->setValue(b.rows);
  square_ = new QDoubleSpinBox;
  square_->setObjectName("squareMm");
  square_->setRange(1, 500);
  square_->setSuffix(" mm");
  square_->setValue(b.square_mm);
  marker_ = new QDoubleSpinBox;
  marker_->setObjectName("markerMm");
  marker_->setRange(0, 500);
  marker_->setSuffix(" mm");
  marker_->setValue(18);
  // A decimal point whatever the desktop's language: the board's sizes are written with one in its
  // spec, the CLI's --board and the files.
  // The board is remade when a size is entered, not at each key: a redraw between keys reformatted
  // the field ("32" -> "32.00 mm", the cursor past the unit) and dropped the decimals typed next.
  for (QDoubleSpinBox* mm : {square_, marker_}) {
    mm->setLocale(QLocale::c());
    mm->setKeyboardTracking(false);
  }
  form->addRow("Type", type_);
  form->addRow("Columns (inner corners / circles / squares)", cols_);
  form->addRow("Rows", rows_);
  form->addRow("Square size / spacing", square_);
  form->addRow("ChArUco marker size", marker_);
  message_ = new QLabel;
  message_->setWordWrap(true);
  preview_ = new QLabel;
  preview_->setMinimumSize(300, 200);
  preview_->setAlignment(Qt::AlignCenter);
  auto* save_svg = new QPushButton("Save printable SVG…");
  auto* save_pdf = new QPushButton("Save printable PDF…");
  auto* buttons = new QHBoxLayout;
  buttons->addWidget(save_svg);
  buttons->addWidget(save_pdf);
  buttons->addStretch(1);
  auto* layout = new QVBoxLayout(this);
  layout->addLayout(form);
  layout->addWidget(message_);
  layout->addWidget(preview_, 1);
  layout->addLayout(buttons);
  for (auto* w : {cols_, rows_}) connect(w, QOverload<int>::of(&QSpinBox::valueChanged), this, &BoardPage::Update);
  for (auto* w : {square_, marker_}) connect(w, QOverload<double>::of(&QDoubleSpinBox::valueChanged), this, &BoardPage::Update);
  connect(type_, QOverload<int>::of(&QComboBox::currentIndexChanged), this, &BoardPage::Update);
  connect(save_svg, &QPushButton::clicked, this, [this] {
    const QString path = QFileDialog::getSaveFileName(this, "Printable board", "board.svg", "SVG (*.svg)");
    if (path.isEmpty()) return;
    auto s = calib::WriteBoardSvg(model_->board(), model_->board().square_mm, path.toStdString());
    if (!s.ok()) QMessageBox::warning(this, "Board", QString::fromStdString(s.ToString()));
  });
  connect(save_pdf, &QPushButton::clicked, this, [this] {
    const QString path = QFileDialog::getSaveFileName(this, "Printable board", "board.pdf", "PDF (*.pdf)");
    if (!path.isEmpty()) SavePdf(path);
  });
  Update();
}

void BoardPage::Update() {
  QString spec = QString("%1:%2x%3:%4mm").arg(type_->currentText()).arg(cols_->value()).arg(rows_->value()).arg(square_->value());
  if (type_->currentText() == "charuco") spec += QString(":%1mm").arg(marker_->value());
  setSpec(spec);
}

bool BoardPage::setSpec(const QString& spec) {
  QString why;
  const bool ok = model_->setBoardSpec(spec, &why);
  if (ok != valid_) {
    valid_ = ok;
    emit completeChanged();
  }
  if (!ok) {
    message_->setText("<font color=#b00000>" + why.toHtmlEscaped() + "</font>");
    return false;
  }
  const calib::BoardSpec& b = model_->board();
  message_->setText("Board: <b>" + QString::fromStdString(b.ToString()) + "</b> — " + QString::number(b.PointCount()) +
                    " points, " + QString::number(b.SizeMm().x()) + " x " + QString::number(b.SizeMm().y()) + " mm");
  const cv::Mat img = calib::DrawBoard(b, 280.0 / std::max(b.SizeMm().x(), b.SizeMm().y()), b.square_mm);
  preview_->setPixmap(QPixmap::fromImage(
      QImage(img.data, img.cols, img.rows, static_cast<int>(img.step), QImage::Format_Grayscale8).copy()));
  return true;
}

void BoardPage::SavePdf(const QString& path) {
  // True scale: the page is the board plus its margin, in millimetres, drawn at 600 dpi.
  const calib::BoardSpec& b = model_->board();
  const Eigen::Vector2d size = b.SizeMm() + Eigen::Vector2d::Constant(2 * b.square_mm);
  QPdfWriter pdf(path);
  pdf.setResolution(600);
  pdf.setPageSize(QPageSize(QSizeF(size.x(), size.y()), QPageSize::Millimeter));
  pdf.setPageMargins(QMarginsF(0, 0, 0, 0));
  const cv::Mat img = calib::DrawBoard(b, 600 / 25.4, b.square_mm);
  QPainter p(&pdf);
  p.drawImage(QRectF(0, 0, img.cols, img.rows),
              QImage(img.data, img.cols, img.rows, static_cast<int>(img.step), QImage::Format_Grayscale8));
}

}  // namespace fringe::ui
