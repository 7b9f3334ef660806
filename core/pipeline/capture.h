#pragma once
// Capturing a pattern sequence: show each frame, capture it with every camera of the rig at
// once, and check that each frame shows the pattern it must.
//
// Timing alone decides which pattern a camera sees: a projector that presents late (a busy GUI
// thread, a loaded machine, a latency never measured) leaves a frame showing the previous
// pattern, and the scan decodes it as the new one. The frame check compares each frame's
// change from the previous one with the change the patterns make (the sequence's own ratio of
// the two is the yardstick); a frame that changed too little is shown and captured again after
// a longer wait, and kept when the retake differs from it. The first frame has no predecessor:
// it is always confirmed by a retake, and a first frame that was late means the whole run was
// (a latency longer than the sync wait), so the sequence is captured again with the longer wait.
//
//   CaptureOptions o;
//   o.cameras = 2;
//   std::vector<std::vector<cv::Mat>> frames;   // one list per camera
//   CaptureReport report;
//   Status s = CaptureSequence(devices, sequence, o, &frames, &job, &report);
//   if (!report.retaken.empty()) LOG << report.Describe();

#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "core/base/job.h"
#include "core/base/status.h"
#include "core/devices/device.h"
#include "core/patterns/sequence.h"

namespace fringe::pipeline {

struct FrameCheckOptions {
  bool enabled = true;
  /// The extra wait before a retake (after the projector's own Show and sync waits): long enough
  /// for any projector to have presented the pattern.
  double retake_wait_ms = 150;
  /// A frame whose change from the previous frame, per unit of pattern change, is below this
  /// share of the sequence's median is retaken (a frame showing the previous pattern: ~0).
  double min_change = 0.5;
  /// Retakes of one frame before the capture fails naming it.
  int max_retakes = 3;
  bool Check(std::string* why) const;
};

struct CaptureOptions {
  int cameras = 1;  ///< the first `cameras` cameras of the device set, captured together
  /// When set, each frame is written there as it arrives (the sequence's file names, PNG,
  /// atomically; several cameras: keep_dir/left and /right for two, keep_dir/camN for more) and
  /// sequence.json after the last: a capture folder. A retaken frame is written again.
  std::string keep_dir;
  FrameCheckOptions check;
};

/// What the frame check did.
struct CaptureReport {
  std::vector<int> retaken;      ///< frames replaced by a retake (0-based, ascending)
  int false_alarms = 0;          ///< suspect frames whose retake showed the same
  bool sequence_retaken = false; ///< the first frame was late: the whole sequence was taken again
  double added_wait_ms = 0;      ///< the extra wait every frame got after that
  bool checked = false;          ///< false: check off, or a projector whose Show is already visible
  int captures = 0;              ///< frames captured per camera in all: passes, confirmations, retakes
  /// "frames 4, 9 of 24 showed the previous pattern and were retaken" (empty when nothing was).
  std::string Describe() const;
};

/// The change between two frames per unit of pattern change: mean |a − b| as a fraction of
/// full scale on a reduced copy (FrameThumbnail). Exposed for tests.
cv::Mat FrameThumbnail(const cv::Mat& frame);
double FrameChange(const cv::Mat& thumbnail_a, const cv::Mat& thumbnail_b);

/// Shows every frame of `sequence` on `dev`'s projector and captures it with the first
/// `options.cameras` cameras at once (devices::CaptureTogether), checking each frame as above
/// unless the projector is immediate (the virtual scanner) or the check is off. `frames` gets
/// one list per camera. Errors name the device and the frame, and with `keep_dir` how many
/// frames are kept where ("camera, frame 4/18 (3 frames captured so far are in DIR): …"); a
/// frame still wrong after max_retakes fails naming it and the sync wait. The job steps once per
/// frame; its stage is the caller's.
base::Status CaptureSequence(const devices::DeviceSet& dev, const patterns::PatternSequence& sequence,
                             const CaptureOptions& options, std::vector<std::vector<cv::Mat>>* frames,
                             base::JobContext* job = nullptr, CaptureReport* report = nullptr);

}  // namespace fringe::pipeline
