#include "core/pipeline/preview.h"

#include <algorithm>

namespace fringe::pipeline {

PreviewLoop::PreviewLoop(patterns::PatternSequence sequence, decode::DecodeOptions options)
    : sequence_(std::move(sequence)), options_(std::move(options)) {
  const int n = std::max(0, sequence_.FrameCount());
  window_.resize(n);
  have_.assign(n, false);
}

base::Status PreviewLoop::Prime(const std::vector<cv::Mat>& frames) {
  if (frames.size() != window_.size())
    return base::Status::InvalidArgument("preview: " + std::to_string(frames.size()) + " frames for a sequence of " +
                                         std::to_string(window_.size()));
  window_ = frames;
  have_.assign(window_.size(), true);
  return base::Status::Ok();
}

base::Status PreviewLoop::Step(const devices::DeviceSet& dev) {
  fresh_ = false;
  if (window_.empty()) return base::Status::InvalidArgument("preview: the sequence has no frames");
  if (!dev.projector || !dev.camera) return base::Status::InvalidArgument("preview: no camera or projector");
  const int i = next_;
  FRINGE_RETURN_IF_ERROR(dev.projector->Show(sequence_, i));
  cv::Mat f;
  FRINGE_RETURN_IF_ERROR(dev.camera->Capture(&f));
  if (f.empty()) return base::Status::IoError("preview: the camera gave an empty frame");
  next_ = (next_ + 1) % static_cast<int>(window_.size());
  window_[i] = f;
  have_[i] = true;
  latest_ = f;
  if (std::find(have_.begin(), have_.end(), false) != have_.end()) return base::Status::Ok();
  decode_ok_ = decode::DecodeSequence(sequence_, window_, options_, &decoded_).ok();
  fresh_ = true;
  ++decodes_;
  return base::Status::Ok();
}

}  // namespace fringe::pipeline
