#pragma once
// Live preview: a Worker (ui/worker.h) captures frame after frame (cycling through the
// sequence), keeps the latest capture of every frame index and decodes the whole set after each
// new capture, so the maps refresh at the camera's rate. The newest snapshot replaces an unread
// one in a LatestSlot: when the GUI is slower than the camera, frames are dropped, never queued.

#include <QObject>

#include <atomic>
#include <functional>
#include <memory>
#include <mutex>
#include <vector>

#include "core/decode/decoder.h"
#include "core/devices/device.h"
#include "ui/worker.h"

namespace fringe::ui {

struct PreviewFrame {
  cv::Mat camera;      ///< the latest capture
  cv::Mat wrapped;     ///< finest wrapped phase (rad)
  cv::Mat unwrapped;   ///< absolute phase (rad, NaN invalid); a Gray code alone: projector columns
  const char* unwrapped_unit = "rad";  ///< "rad", or "projector px" for a Gray code alone
  cv::Mat modulation;  ///< I'' (DN)
  cv::Mat gamma;       ///< I''/I'
  cv::Mat quality;     ///< 0..1, 0 where masked
  cv::Mat confident_bits;  ///< a Gray code alone: confident bits per pixel (CV_32F, NaN unlit); else empty
  int bits = 0;            ///< … out of this many
  double valid_fraction = 0;
  /// The phase is relative: spatially unwrapped with nothing giving its fringe order (no cue, no
  /// markers found — a marker pattern previewed without the rig's calibration would be).
  bool relative = false;
  long number = 0;     ///< counts decoded previews
};

/// The maps of `dec` (its vertical direction when present) as a frame; `copy` deep-copies the
/// buffers (for decoders that reuse them), otherwise the frame shares them.
std::shared_ptr<PreviewFrame> MakePreviewFrame(const cv::Mat& camera, const decode::DecodeResult& dec, bool copy);

class LivePreview : public QObject {
  Q_OBJECT
 public:
  explicit LivePreview(QObject* parent = nullptr);
  ~LivePreview() override;

  /// (Re)starts with new devices/sequence/options; stops a running preview first.
  /// `open_devices` runs on the worker (setting up a virtual rig must not stall the GUI).
  void start(std::function<base::StatusOr<devices::DeviceSet>()> open_devices,
             patterns::PatternSequence sequence, decode::DecodeOptions options);
  /// Stops and waits for the worker (on close, before the camera is used by something else).
  /// A worker waiting for its projector (a window frame that the GUI thread, now waiting here,
  /// would present) is interrupted, so this never waits for the projector's timeout.
  void stop();
  /// Asks the worker to stop after its current frame and returns at once (the GUI never waits
  /// for a frame to finish: the next start() joins the old worker on its own thread).
  void requestStop();
  bool running() const { return running_.load(); }
  /// The newest snapshot not yet taken (nullptr if none): the GUI calls this on frameReady.
  std::shared_ptr<const PreviewFrame> takeLatest();
  /// Previews decoded per second over the last second.
  double fps() const { return fps_.load(); }
  long dropped() const { return slot_.dropped(); }

 signals:
  void frameReady();
  void failed(const QString& message);

 private:
  base::Status Run(const std::function<base::StatusOr<devices::DeviceSet>()>& open_devices,
                   const patterns::PatternSequence& sequence, const decode::DecodeOptions& options,
                   base::JobContext* job);

  Worker* worker_;
  LatestSlot<std::shared_ptr<const PreviewFrame>> slot_;
  std::atomic<bool> running_{false};
  std::atomic<double> fps_{0};
};

}  // namespace fringe::ui
