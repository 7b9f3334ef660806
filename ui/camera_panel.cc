#include "ui/camera_panel.h"

#include "ui/worker.h"

#include <QCheckBox>
#include <QComboBox>
#include <QCoreApplication>
#include <QDoubleSpinBox>
#include <QFileInfo>
#include <QFormLayout>
#include <QGroupBox>
#include <QLabel>
#include <QMetaObject>
#include <QPointer>
#include <QPushButton>
#include <QTimer>
#include <QVBoxLayout>

#include <set>

namespace fringe::ui {

namespace {

const char* kFolderItem = "folder";

QString Join(const std::vector<std::string>& v) {
  QStringList l;
  for (const auto& s : v) l << QString::fromStdString(s);
  return l.join(", ");
}

}  // namespace

CameraPanel::CameraPanel(QWidget* parent) : QWidget(parent) {
  auto* v = new QVBoxLayout(this);
  list_ = new QComboBox;
  list_->setObjectName("cameraList");
  list_->setToolTip("The camera: the virtual scanner, a GenICam (Aravis) or V4L2 camera attached now, or a folder "
                    "of captured frames to replay. Cameras plugged in or out appear here within seconds.");
  v->addWidget(list_);
  note_ = new QLabel;
  note_->setObjectName("cameraNote");
  note_->setWordWrap(true);
  v->addWidget(note_);

  settings_box_ = new QGroupBox("Camera settings");
  settings_box_->setObjectName("cameraSettings");
  auto* f = new QFormLayout(settings_box_);
  exposure_ = new QDoubleSpinBox;
  exposure_->setObjectName("exposure");
  exposure_->setDecimals(0);
  exposure_->setRange(0, 1e9);
  exposure_->setSuffix(" µs");
  exposure_->setToolTip("Exposure time; a value outside the camera's range is clamped (and said so). Use whole "
                        "refresh periods of the projector (16 667 µs at 60 Hz).");
  f->addRow("Exposure", exposure_);
  gain_ = new QDoubleSpinBox;
  gain_->setObjectName("gain");
  gain_->setRange(-1000, 1000);
  gain_->setToolTip("Analogue gain (the camera's own unit, usually dB)");
  f->addRow("Gain", gain_);
  format_ = new QComboBox;
  format_->setObjectName("pixelFormat");
  format_->setToolTip("Pixel format: Mono16/Mono12 keep the sensor's bit depth; MJPG is compressed (lossy)");
  f->addRow("Pixel format", format_);
  trigger_ = new QComboBox;
  trigger_->setObjectName("trigger");
  trigger_->setToolTip("free: the newest frame of a free-running camera; software: one frame per pattern; a line: "
                       "the projector triggers the camera");
  f->addRow("Trigger", trigger_);
  whole_periods_ = new QCheckBox("Whole projector refresh periods");
  whole_periods_->setObjectName("wholePeriods");
  whole_periods_->setChecked(true);
  whole_periods_->setToolTip("Rounds the exposure up to whole refresh periods of the projector screen: a part of a "
                             "period sees a varying share of a DLP's bit planes or an LCD's update");
  f->addRow(whole_periods_);
  apply_ = new QPushButton("Apply");
  apply_->setObjectName("applyCameraSettings");
  f->addRow(apply_);
  notes_ = new QLabel;
  notes_->setObjectName("settingsNotes");
  notes_->setWordWrap(true);
  f->addRow(notes_);
  v->addWidget(settings_box_);

  auto* sync = new QGroupBox("Synchronisation");
  auto* s = new QVBoxLayout(sync);
  latency_ = new QLabel("latency not measured");
  latency_->setObjectName("latency");
  latency_->setWordWrap(true);
  s->addWidget(latency_);
  measure_ = new QPushButton("Measure latency");
  measure_->setObjectName("measureLatency");
  measure_->setToolTip("Flashes black and white on the projector and finds how long the camera takes to see a new "
                       "pattern; scans then wait that long after each pattern. Stored in the project.");
  s->addWidget(measure_);
  v->addWidget(sync);
  v->addStretch(1);

  connect(list_, QOverload<int>::of(&QComboBox::activated), this, [this](int i) {
    const QString id = list_->itemData(i).toString();
    if (id == kFolderItem) {
      emit folderRequested();
      return;
    }
    const int colon = id.indexOf(':');
    emit cameraChosen(colon < 0 ? id : id.left(colon), colon < 0 ? QString() : id.mid(colon + 1));
  });
  connect(apply_, &QPushButton::clicked, this, &CameraPanel::applyRequested);
  connect(measure_, &QPushButton::clicked, this, &CameraPanel::measureLatencyRequested);
  poll_ = new QTimer(this);
  lister_ = new Worker(this);
  connect(poll_, &QTimer::timeout, this, &CameraPanel::refresh);
  showControls({}, false);
  Rebuild();
}

CameraPanel::~CameraPanel() {
  lister_->join();
}

void CameraPanel::startWatching(int interval_ms) {
  if (interval_ms <= 0) {
    poll_->stop();
    return;
  }
  poll_->start(interval_ms);
  refresh();
}

void CameraPanel::refresh() {
  if (lister_->busy()) return;  // one listing at a time
  const bool probe = !listed_once_;
  auto listed = std::make_shared<std::vector<devices::AttachedDevice>>();
  lister_->start(
      [listed, probe](base::JobContext*) {
        devices::ListOptions o;
        o.probe_cameras = probe;  // polling never opens a camera (ours may be streaming)
        for (auto& d : devices::ListAttachedDevices(o))
          if (d.kind == "aravis" || d.kind == "v4l2") listed->push_back(std::move(d));
        return base::Status::Ok();
      },
      [this, listed](const base::Status&) { OnListed(std::move(*listed)); });
}

void CameraPanel::OnListed(std::vector<devices::AttachedDevice> cameras) {
  std::set<std::string> before, after;
  for (const auto& c : cameras_) before.insert(c.id);
  for (const auto& c : cameras) after.insert(c.id);
  QStringList added, removed;
  for (const auto& id : after)
    if (!before.count(id)) added << QString::fromStdString(id);
  for (const auto& id : before)
    if (!after.count(id)) removed << QString::fromStdString(id);
  // A polled entry (no formats read) keeps what the first listing read about the same camera.
  for (auto& c : cameras) {
    for (const auto& old : cameras_)
      if (old.id == c.id && c.formats.empty()) {
        c.formats = old.formats;
        c.width = old.width;
        c.height = old.height;
      }
  }
  cameras_ = std::move(cameras);
  listed_once_ = true;
  if (!added.isEmpty() || !removed.isEmpty()) {
    Rebuild();
    emit camerasChanged(added, removed);
  }
}

void CameraPanel::Rebuild() {
  const QSignalBlocker block(list_);
  list_->clear();
  list_->addItem("Virtual scanner", "virtual");
  list_->setItemData(0, "The simulated camera and projector (scene in the Virtual scanner panel)", Qt::ToolTipRole);
  bool current_listed = current_ == "virtual" || current_.startsWith("folder:");
  for (const auto& c : cameras_) {
    const QString id = QString::fromStdString(c.id);
    QString label = QString::fromStdString(c.name);
    if (c.width > 0) label += QString("  %1x%2").arg(c.width).arg(c.height);
    list_->addItem(label, id);
    QString tip = id;
    if (!c.formats.empty()) tip += "\nformats: " + Join(c.formats);
    if (!c.note.empty()) tip += "\n" + QString::fromStdString(c.note);
    list_->setItemData(list_->count() - 1, tip, Qt::ToolTipRole);
    current_listed |= id == current_;
  }
  if (!current_listed) {
    // The camera in use is gone (unplugged): it stays shown, marked, until another is chosen.
    list_->addItem(current_ + " (disconnected)", current_);
  }
  if (current_.startsWith("folder:")) {
    list_->addItem("Folder: " + QFileInfo(current_.mid(7)).fileName(), current_);
  }
  list_->addItem("Capture folder…", kFolderItem);
  list_->setCurrentIndex(std::max(0, list_->findData(current_)));
  // What the list knows about the current camera.
  QString note;
  for (const auto& c : cameras_)
    if (QString::fromStdString(c.id) == current_) {
      if (!c.formats.empty()) note = "formats: " + Join(c.formats);
      if (!c.note.empty()) note += (note.isEmpty() ? "" : "\n") + QString::fromStdString(c.note);
    }
  if (!current_listed) note = "disconnected: choose another camera, or plug it in again";
  note_->setText(note);
  note_->setVisible(!note.isEmpty());
}

void CameraPanel::setCurrent(const QString& id) {
  current_ = id;
  Rebuild();
}

QString CameraPanel::currentId() const { return current_; }

void CameraPanel::showControls(const devices::CameraControls& c, bool real) {
  controls_ = c;
  settings_box_->setEnabled(real);
  settings_box_->setToolTip(real ? QString() : "The virtual scanner and recordings have no camera settings");
  exposure_->setEnabled(c.exposure_available);
  if (c.exposure_available) {
    // The spin box allows any value: out-of-range ones are clamped by the camera, and reported.
    exposure_->setValue(c.exposure_us);
    exposure_->setToolTip(QString("Exposure time, %1 to %2 µs on this camera; a value outside is clamped (and said "
                                  "so). Use whole refresh periods of the projector (16 667 µs at 60 Hz).")
                              .arg(c.exposure_min_us)
                              .arg(c.exposure_max_us));
  }
  gain_->setEnabled(c.gain_available);
  if (c.gain_available) {
    gain_->setValue(c.gain);
    gain_->setToolTip(QString("Gain, %1 to %2 on this camera").arg(c.gain_min).arg(c.gain_max));
  }
  format_->clear();
  for (const auto& p : c.pixel_formats) format_->addItem(QString::fromStdString(p));
  format_->setCurrentText(QString::fromStdString(c.pixel_format));
  format_->setEnabled(!c.pixel_formats.empty());
  trigger_->clear();
  for (const auto& t : c.triggers) trigger_->addItem(QString::fromStdString(t));
  trigger_->setCurrentText(QString::fromStdString(c.trigger));
  trigger_->setEnabled(!c.triggers.empty());
  apply_->setEnabled(real);
  whole_periods_->setEnabled(real && refresh_hz_ > 0);
}

void CameraPanel::setRefreshHz(double hz) {
  refresh_hz_ = hz;
  whole_periods_->setText(hz > 0 ? QString("Whole refresh periods (%1 Hz projector)").arg(hz, 0, 'f', 1)
                                 : "Whole projector refresh periods (rate unknown)");
  whole_periods_->setEnabled(hz > 0);
}

devices::CameraSettings CameraPanel::settings(std::vector<std::string>* notes) const {
  devices::CameraSettings s;
  if (exposure_->isEnabled() && exposure_->value() != controls_.exposure_us) s.exposure_us = exposure_->value();
  if (whole_periods_->isEnabled() && whole_periods_->isChecked()) devices::RoundExposureToRefresh(refresh_hz_, &s, notes);
  if (gain_->isEnabled() && gain_->value() != controls_.gain) s.gain = gain_->value();
  if (format_->isEnabled() && format_->currentText().toStdString() != controls_.pixel_format)
    s.pixel_format = format_->currentText().toStdString();
  if (trigger_->isEnabled() && trigger_->currentText().toStdString() != controls_.trigger)
    s.trigger = trigger_->currentText().toStdString();
  return s;
}

void CameraPanel::showNotes(const QStringList& notes, bool error) {
  notes_->setText(notes.join("\n"));
  notes_->setStyleSheet(error ? "color: #b00020" : "");
}

void CameraPanel::setLatency(const std::optional<devices::SyncOptions>& sync, const QString& where) {
  if (!sync) {
    latency_->setText("latency not measured (scans wait only the settle time)");
    return;
  }
  latency_->setText(QString("latency %1 ms, settle %2 ms%3")
                        .arg(sync->latency_ms, 0, 'f', 1)
                        .arg(sync->settle_ms, 0, 'f', 1)
                        .arg(where.isEmpty() ? QString() : " — " + where));
}

void CameraPanel::setMeasuring(bool on) {
  measure_->setEnabled(!on);
  measure_->setText(on ? "Measuring…" : "Measure latency");
}

}  // namespace fringe::ui
