#pragma once
// The live preview's loop, one copy for the studio and `fringe bench`: the patterns are shown and
// captured one after another, cycling through the sequence; the latest capture of every frame
// index is kept, and once each index has one the whole window is decoded after every new
// capture, so the maps refresh at the camera's rate (not once per sequence).
//
//   PreviewLoop loop(sequence, decode_options);
//   while (!stopped) {
//     FRINGE_RETURN_IF_ERROR(loop.Step(devices));
//     if (loop.fresh()) Show(loop.latest(), loop.decoded());
//   }

#include <vector>

#include <opencv2/core.hpp>

#include "core/base/status.h"
#include "core/decode/decoder.h"
#include "core/devices/device.h"
#include "core/patterns/sequence.h"

namespace fringe::pipeline {

class PreviewLoop {
 public:
  PreviewLoop(patterns::PatternSequence sequence, decode::DecodeOptions options);

  /// Fills the window with captures taken before (one per frame index, in order): the next Step
  /// decodes at once. kInvalidArgument when the count is not the sequence's.
  base::Status Prime(const std::vector<cv::Mat>& frames);
  /// Shows the next pattern on `dev`'s projector, captures it with its camera and, when every
  /// index has a capture, decodes the window. A device error is returned (named by the device);
  /// a decode that fails (no fringe contrast in view) is not an error: fresh() with decode_ok()
  /// false, the camera image still new.
  base::Status Step(const devices::DeviceSet& dev);

  bool fresh() const { return fresh_; }  ///< the last Step decoded a full window
  bool decode_ok() const { return decode_ok_; }
  const decode::DecodeResult& decoded() const { return decoded_; }
  const cv::Mat& latest() const { return latest_; }  ///< the last capture
  long decodes() const { return decodes_; }          ///< full windows decoded so far
  const patterns::PatternSequence& sequence() const { return sequence_; }

 private:
  patterns::PatternSequence sequence_;
  decode::DecodeOptions options_;
  std::vector<cv::Mat> window_;
  std::vector<bool> have_;
  int next_ = 0;
  bool fresh_ = false, decode_ok_ = false;
  long decodes_ = 0;
  decode::DecodeResult decoded_;
  cv::Mat latest_;
};

}  // namespace fringe::pipeline
