#include "ui/live_preview.h"

#include "core/pipeline/preview.h"

#include <QMetaObject>
#include <algorithm>
#include <chrono>
#include <deque>
#include <limits>

namespace fringe::ui {

LivePreview::LivePreview(QObject* parent)
    : QObject(parent), worker_(new Worker(this)), slot_(this, [this] { emit frameReady(); }) {}

LivePreview::~LivePreview() { stop(); }

void LivePreview::stop() {
  worker_->cancel();  // interrupts a Show waiting for the window (Run's onCancel)
  worker_->join();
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
  worker_->cancel();
  running_ = false;
  fps_ = 0;
}

void LivePreview::start(std::function<base::StatusOr<devices::DeviceSet>()> open_devices,
                        patterns::PatternSequence sequence, decode::DecodeOptions options) {
  running_ = true;
  slot_.clear();
  // The previous run, if any, finishes its frame and ends; this one starts after it.
  worker_->restart(
      [this, open_devices = std::move(open_devices), sequence = std::move(sequence), options](base::JobContext* job) {
        return Run(open_devices, sequence, options, job);
      },
      [this](const base::Status& s) {
        if (s.ok() || s.code() == base::StatusCode::kCancelled) return;
        running_ = false;
        fps_ = 0;
        emit failed(QString::fromStdString(s.ToString()));
      });
}

std::shared_ptr<const PreviewFrame> LivePreview::takeLatest() { return slot_.take().value_or(nullptr); }

base::Status LivePreview::Run(const std::function<base::StatusOr<devices::DeviceSet>()>& open_devices,
                              const patterns::PatternSequence& seq, const decode::DecodeOptions& opt,
                              base::JobContext* job) {
  auto opened = open_devices();
  if (!opened.ok()) return opened.status();
  devices::DeviceSet dev = *opened;
  std::weak_ptr<devices::Projector> projector = dev.projector;
  worker_->onCancel([projector] {
    if (auto p = projector.lock()) p->Interrupt();
  });
  if (job->Cancelled()) return base::Status::Cancelled();  // stopped while the devices opened
  pipeline::PreviewLoop loop(seq, opt);  // the sliding window (core/pipeline/preview.h)
  std::deque<std::chrono::steady_clock::time_point> stamps;
  while (!job->Cancelled()) {
    const base::Status s = loop.Step(dev);
    if (!s.ok()) return job->Cancelled() ? base::Status::Cancelled() : s;  // interrupted by stop(): not a failure
    if (!loop.fresh()) continue;
    std::shared_ptr<PreviewFrame> frame;
    if (loop.decode_ok()) {
      frame = MakePreviewFrame(loop.latest(), loop.decoded(), true);
    } else {
      frame = std::make_shared<PreviewFrame>();
      frame->camera = loop.latest();
    }
    frame->number = loop.decodes();
    const auto now = std::chrono::steady_clock::now();
    stamps.push_back(now);
    while (!stamps.empty() && now - stamps.front() > std::chrono::seconds(1)) stamps.pop_front();
    if (stamps.size() > 1)
      fps_ = (stamps.size() - 1) / std::chrono::duration<double>(stamps.back() - stamps.front()).count();
    if (job->Cancelled()) break;  // a newer run owns the slot now
    slot_.publish(std::move(frame));
  }
  return base::Status::Cancelled();
}

}  // namespace fringe::ui
