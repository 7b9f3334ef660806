#pragma once
// Live 3D (phase_shifting.md §7): three pipelined stages on their own threads,
//   acquire (one pattern cycle = one 3D frame's captures) → wrap + unwrap → triangulate + display,
// so that frame n is shown while n + 1 is decoded and n + 2 acquired. Between the stages are
// bounded queues of work items from a fixed pool. The source delivers whole cycles at its own
// rate. When the decoder is behind, the cycle waiting for it is dropped for the fresher one, and
// counted. A cycle is never split or mixed with another. The later stages wait for each other
// (back-pressure), so only acquisition drops. Dropping the older cycle keeps the latency at
// about one decode plus one triangulation.
//
// Latency of a 3D frame: from the time its last capture arrived to the time its points are ready
// for display. Sources: the virtual scanner (pre-rendered cycles of a moving scene, delivered at
// `rate_3d_hz` like a camera), or a capture folder replayed at that rate.
//
//   auto source = MakeVirtualLiveSource(scenario, 30);
//   LiveStats stats;
//   Status s = RunLive(**source, scenario.sequence, scenario.rig, {}, on_frame, nullptr, &stats);

#include <atomic>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "core/base/job.h"
#include "core/base/status.h"
#include "core/pipeline/scan.h"
#include "core/sim/presets.h"

namespace fringe::pipeline {

/// Delivers the captures of pattern cycle `index` (in sequence order; cyclic sources repeat).
class LiveSource {
 public:
  virtual ~LiveSource() = default;
  virtual base::Status Capture(long index, std::vector<cv::Mat>* frames) = 0;
  virtual std::string Name() const = 0;
};

/// `cycles` pattern cycles of the scenario pre-rendered, its objects moving by
/// motion_mm_per_frame per capture, forward for half of them and back for the rest (a loop
/// without a jump; LiveCycleCentre). A colour single shot is one capture per cycle.
base::StatusOr<std::unique_ptr<LiveSource>> MakeVirtualLiveSource(const sim::Scenario& scenario, int cycles,
                                                                  base::JobContext* job = nullptr);
/// Where MakeVirtualLiveSource puts the objects for the middle of cycle `cycle` of `cycles`, in
/// motion steps (times motion_mm_per_frame): a triangle wave, `captures` steps per cycle.
double LiveCycleCentre(long cycle, int cycles, int captures);
/// A capture folder's one cycle, replayed (each delivery is the same captures).
base::StatusOr<std::unique_ptr<LiveSource>> MakeFolderLiveSource(const std::string& dir,
                                                                 patterns::PatternSequence* sequence);

/// The scenario with its camera resized to width × height (focal length scaled with the width,
/// the view cropped symmetrically in height).
sim::Scenario ResizeCamera(const sim::Scenario& scenario, int width, int height);

struct LiveOptions {
  double rate_3d_hz = 120;  ///< cycles per second the source delivers (> 0)
  double seconds = 10;      ///< how long to run (> 0)
  int queue_capacity = 2;   ///< work items waiting between stages (≥ 1)
  ScanOptions scan;         ///< decode and triangulation (meshing and filtering are not used)
  bool Check(std::string* why) const;
};

/// One displayed 3D frame (valid during the callback only).
struct LiveFrame {
  long index = 0;  ///< cycle index
  double latency_ms = 0;
  const decode::DecodeResult* decoded = nullptr;
  const geometry::PointCloud* cloud = nullptr;
  size_t points = 0;
};

struct LiveStats {
  long frames = 0;   ///< 3D frames completed
  long dropped = 0;  ///< cycles the source delivered that no stage could take
  long failed = 0;   ///< cycles whose decode failed (e.g. the object left the view)
  double seconds = 0;
  double fps_3d = 0;  ///< frames / seconds
  double latency_ms_median = 0, latency_ms_p95 = 0;
  double decode_ms_median = 0, triangulate_ms_median = 0;
  double points_median = 0;
  std::string last_error;  ///< of the last failed cycle
};

/// A live 3D session's source with what it is triangulated with, set up the same way for the
/// studio's Live 3D and `fringe stream`.
struct LiveSession {
  std::unique_ptr<LiveSource> source;
  patterns::PatternSequence sequence;
  geometry::RigCalibration rig;
  std::string size = "native";  ///< "640x480" when the camera was resized
};
/// The virtual scanner's `preset` moving: the camera resized to width × height (0 × 0: the
/// preset's own; ResizeCamera), `cycles` cycles pre-rendered (cancellable through `job`).
base::StatusOr<LiveSession> MakeVirtualLiveSession(const std::string& preset, int width, int height, int cycles,
                                                   base::JobContext* job = nullptr);
/// A capture folder replayed, with its calibration (`calibration_file`, default DIR/calibration.yaml).
base::StatusOr<LiveSession> MakeFolderLiveSession(const std::string& dir, const std::string& calibration_file);
/// The options a live session runs with: `scan`'s decode and triangulation, one cloud per cycle
/// (no mesh, no outlier filter, no normals). With `show_relative`, a sequence with nothing giving
/// its absolute phase (one fringe set) shows the relative shape with its unknown offset instead
/// of being refused, unless an absolute method was chosen (the studio's live view; `fringe
/// stream` refuses unless --absolute none accepts it, as a scan does).
LiveOptions LiveSessionOptions(const ScanOptions& scan, const patterns::PatternSequence& sequence, double rate_3d_hz,
                               double seconds, bool show_relative);

/// Runs the pipeline until `options.seconds` pass or `stop` is set. `on_frame` runs on the
/// display stage's thread. Fails for bad options, a calibration the triangulator refuses, or a
/// source that cannot deliver; a cycle that does not decode is counted in `failed`.
base::Status RunLive(LiveSource& source, const patterns::PatternSequence& sequence,
                     const geometry::RigCalibration& rig, const LiveOptions& options,
                     const std::function<void(const LiveFrame&)>& on_frame, const std::atomic<bool>* stop,
                     LiveStats* stats);

}  // namespace fringe::pipeline
