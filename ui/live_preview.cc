#include "ui/live_preview.h"

#include <QMetaObject>
#include <algorithm>
#include <chrono>
#include <deque>
#include <limits>

namespace fringe::ui {

LivePreview::LivePreview(QObject* parent) : QObject(parent) {}

LivePreview::~LivePreview() { stop(); }

void LivePreview::stop() {
  *stop_ = true;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const auto& weak : projectors_)
      if (auto p = weak.lock()) p->Interrupt();
    projectors_.clear();
  }
  if (worker_.joinable()) worker_.join();
  running_ = false;
  fps_ = 0;
}

std::shared_ptr<PreviewFrame> MakePreviewFrame(const cv::Mat& camera, const decode::DecodeResult& dec, bool copy) {
  auto frame = std::make_shared<PreviewFrame>();
  const decode::DirectionMaps& d = dec.vertical.present ? dec.vertical : dec.horizontal;
  auto take = [copy](const cv::Mat& m) { return copy ? m.clone() : m; };
  frame->camera = camera;
  // Masked pixels are NaN (drawn black) in the wrapped phase and γ too: unlit noise there means nothing.
  auto masked = [&](const cv::Mat& m) {
    if (m.empty() || dec.mask.size() != m.size() || m.type() != CV_32F) return take(m);
    cv::Mat out = m.clone();
    out.setTo(std::numeric_limits<float>::quiet_NaN(), dec.mask == 0);
    return out;
  };
  frame->wrapped = masked(d.wrapped);
  frame->relative = d.present && d.relative;
  // The absolute phase is NaN (drawn black) where the decoder's mask rejects the pixel: noise there
  // would otherwise stretch the colour range.
  if (!d.absolute.empty() && dec.mask.size() == d.absolute.size()) {
    frame->unwrapped = d.absolute.clone();
    frame->unwrapped.setTo(std::numeric_limits<float>::quiet_NaN(), dec.mask == 0);
  } else {
    frame->unwrapped = take(d.absolute);
  }
  frame->modulation = take(d.modulation);
  frame->gamma = masked(dec.gamma);
  frame->quality = take(dec.quality);
  if (!d.confident_bits.empty() && d.gray.bits > 0) {
    d.confident_bits.convertTo(frame->confident_bits, CV_32F);
    if (d.gray.lit < d.gray.pixels) {
      // Pixels without contrast have no bits at all: NaN (black), not 0 confident.
      cv::Mat unlit = d.confident_bits == 0;
      frame->confident_bits.setTo(std::numeric_limits<float>::quiet_NaN(), unlit);
    }
    frame->bits = d.gray.bits;
  }
  // A Gray code alone has no phase: its projector coordinate stands in for the unwrapped phase.
  if (d.absolute.empty() && d.gray.used) {
    frame->unwrapped = masked(d.coordinate);
    frame->unwrapped_unit = "projector px";
  }
  frame->valid_fraction = dec.valid_fraction;
  return frame;
}

void LivePreview::requestStop() {
  *stop_ = true;
  running_ = false;
  fps_ = 0;
}

void LivePreview::start(std::function<base::StatusOr<devices::DeviceSet>()> open_devices,
                        patterns::PatternSequence sequence, decode::DecodeOptions options) {
  *stop_ = true;  // the previous worker, if any, finishes its frame and ends
  std::thread previous = std::move(worker_);
  stop_ = std::make_shared<std::atomic<bool>>(false);
  running_ = true;
  auto stop = stop_;
  worker_ = std::thread([this, previous = std::move(previous), open_devices = std::move(open_devices),
                         sequence = std::move(sequence), options, stop]() mutable {
    if (previous.joinable()) previous.join();
    Run(std::move(open_devices), std::move(sequence), options, stop);
  });
}

std::shared_ptr<const PreviewFrame> LivePreview::takeLatest() {
  std::lock_guard<std::mutex> lock(mutex_);
  notified_ = false;
  return std::move(latest_);
}

void LivePreview::Run(std::function<base::StatusOr<devices::DeviceSet>()> open_devices,
                      patterns::PatternSequence seq, decode::DecodeOptions opt,
                      std::shared_ptr<std::atomic<bool>> stop) {
  auto opened = open_devices();
  if (!opened.ok()) {
    const QString m = QString::fromStdString(opened.status().ToString());
    QMetaObject::invokeMethod(this, [this, m] { emit failed(m); }, Qt::QueuedConnection);
    return;
  }
  devices::DeviceSet dev = *opened;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (*stop) return;  // stopped while the devices opened: stop() has interrupted the others
    projectors_.erase(std::remove_if(projectors_.begin(), projectors_.end(), [](const auto& w) { return w.expired(); }),
                      projectors_.end());
    projectors_.push_back(dev.projector);
  }
  const int n = seq.FrameCount();
  std::vector<cv::Mat> frames(n);
  std::vector<bool> have(n, false);
  decode::DecodeResult dec;
  std::deque<std::chrono::steady_clock::time_point> stamps;
  long number = 0;
  for (int i = 0; !*stop; i = (i + 1) % n) {
    base::Status s = dev.projector->Show(seq, i);
    cv::Mat f;
    if (s.ok()) s = dev.camera->Capture(&f);
    if (!s.ok()) {
      if (*stop) break;  // interrupted by stop(): not a failure
      running_ = false;
      const QString m = QString::fromStdString(s.ToString());
      QMetaObject::invokeMethod(this, [this, m] { emit failed(m); }, Qt::QueuedConnection);
      break;
    }
    frames[i] = f;
    have[i] = true;
    if (std::find(have.begin(), have.end(), false) != have.end()) continue;
    std::shared_ptr<PreviewFrame> frame;
    if (decode::DecodeSequence(seq, frames, opt, &dec).ok()) {
      frame = MakePreviewFrame(f, dec, true);
    } else {
      frame = std::make_shared<PreviewFrame>();
      frame->camera = f;
    }
    frame->number = ++number;
    const auto now = std::chrono::steady_clock::now();
    stamps.push_back(now);
    while (!stamps.empty() && now - stamps.front() > std::chrono::seconds(1)) stamps.pop_front();
    if (stamps.size() > 1)
      fps_ = (stamps.size() - 1) / std::chrono::duration<double>(stamps.back() - stamps.front()).count();
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (latest_) ++dropped_;  // the GUI has not taken the previous one: replace it
      latest_ = frame;
    }
    if (*stop) break;  // a newer worker owns the snapshot slot now
    if (!notified_.exchange(true))
      QMetaObject::invokeMethod(this, [this] { emit frameReady(); }, Qt::QueuedConnection);
  }
}

}  // namespace fringe::ui
