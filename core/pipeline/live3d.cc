#include "core/pipeline/live3d.h"

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <mutex>
#include <thread>

#include "core/devices/folder_camera.h"
#include "core/sim/renderer.h"

namespace fringe::pipeline {
namespace {

using base::Status;
using Clock = std::chrono::steady_clock;

double MsSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

double Percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const size_t i = std::min(v.size() - 1, static_cast<size_t>(p * (v.size() - 1) + 0.5));
  return v[i];
}

// A blocking FIFO of work-item indices; `Close` wakes every waiter.
class IndexQueue {
 public:
  void Push(int i) {
    {
      std::lock_guard<std::mutex> l(m_);
      q_.push_back(i);
    }
    cv_.notify_one();
  }
  bool TryPop(int* i) {
    std::lock_guard<std::mutex> l(m_);
    if (q_.empty()) return false;
    *i = q_.front();
    q_.pop_front();
    return true;
  }
  /// False once closed and empty.
  bool Pop(int* i) {
    std::unique_lock<std::mutex> l(m_);
    cv_.wait(l, [&] { return closed_ || !q_.empty(); });
    if (q_.empty()) return false;
    *i = q_.front();
    q_.pop_front();
    return true;
  }
  void Close() {
    {
      std::lock_guard<std::mutex> l(m_);
      closed_ = true;
    }
    cv_.notify_all();
  }

 private:
  std::mutex m_;
  std::condition_variable cv_;
  std::deque<int> q_;
  bool closed_ = false;
};

struct Work {
  long index = 0;
  Clock::time_point acquired;
  std::vector<cv::Mat> frames;
  decode::DecodeResult decoded;
  geometry::PointCloud cloud;
  cv::Mat depth;
  bool ok = false;
  std::string error;
  double decode_ms = 0;
};

class MemorySource : public LiveSource {
 public:
  MemorySource(std::vector<std::vector<cv::Mat>> cycles, std::string name)
      : cycles_(std::move(cycles)), name_(std::move(name)) {}
  Status Capture(long index, std::vector<cv::Mat>* frames) override {
    *frames = cycles_[static_cast<size_t>(index % static_cast<long>(cycles_.size()))];  // headers only
    return Status::Ok();
  }
  std::string Name() const override { return name_; }

 private:
  std::vector<std::vector<cv::Mat>> cycles_;
  std::string name_;
};

}  // namespace

double LiveCycleCentre(long cycle, int cycles, int captures) {
  const long c = cycle % cycles;
  const double tri = 2 * c < cycles ? static_cast<double>(c) : static_cast<double>(cycles - c);
  return (tri - 0.25 * cycles) * captures;
}

sim::Scenario ResizeCamera(const sim::Scenario& scenario, int width, int height) {
  sim::Scenario s = scenario;
  s.rig.camera = s.rig.camera.ScaledTo(width, height);
  return s;
}

base::StatusOr<std::unique_ptr<LiveSource>> MakeVirtualLiveSource(const sim::Scenario& sc, int cycles,
                                                                  base::JobContext* job) {
  if (cycles < 1) return Status::InvalidArgument("live source: at least one cycle");
  // Captures per cycle: an rgb_packed set with one file is one colour shot.
  struct Capture {
    int group;
    int frame;  // first frame index of the group for a packed shot
    bool packed;
  };
  std::vector<Capture> plan;
  int frame = 0;
  for (size_t g = 0; g < sc.sequence.groups.size(); ++g) {
    const auto& grp = sc.sequence.groups[g];
    if (grp.rgb_packed && grp.files.size() == 1) {
      plan.push_back({static_cast<int>(g), frame, true});
      frame += grp.FrameCount();
    } else {
      for (int k = 0; k < grp.FrameCount(); ++k) plan.push_back({static_cast<int>(g), frame++, false});
    }
  }
  const long total = static_cast<long>(cycles) * static_cast<long>(plan.size());
  if (job && !job->BeginStage("render", static_cast<int>(total))) return Status::Cancelled();
  std::vector<std::vector<cv::Mat>> out(cycles);
  const bool moving = sc.motion_mm_per_frame.norm() > 0;
  const std::shared_ptr<const sim::VirtualRig> still_rig = sim::MakeVirtualRig(sc);
  const sim::VirtualRig& still = *still_rig;
  const long n = static_cast<long>(plan.size());
  for (long e = 0; e < total; ++e) {
    // Cycle c is centred at LiveCycleCentre(c) and its captures advance by one motion step each,
    // forward in the first half of the loop and back in the second.
    const long cycle = e / n, k = e % n;
    const double direction = 2 * cycle < cycles ? 1.0 : -1.0;
    const Eigen::Vector3d offset =
        (LiveCycleCentre(cycle, cycles, static_cast<int>(n)) + direction * (k - 0.5 * (n - 1))) * sc.motion_mm_per_frame;
    const Capture& c = plan[static_cast<size_t>(k)];
    cv::Mat image;
    if (moving) {
      const sim::Scene moved_scene = sc.scene.Moved(offset);
      const auto rig = sim::MakeVirtualRig(sc, &moved_scene);
      image = c.packed ? rig->RenderRgbPacked(sc.sequence, c.group) : rig->RenderFrame(sc.sequence, c.frame);
    } else {
      image = c.packed ? still.RenderRgbPacked(sc.sequence, c.group) : still.RenderFrame(sc.sequence, c.frame);
    }
    out[static_cast<size_t>(e / static_cast<long>(plan.size()))].push_back(image);
    if (job && !job->Step()) return Status::Cancelled();
  }
  return std::unique_ptr<LiveSource>(new MemorySource(std::move(out), "virtual:" + sc.name));
}

base::StatusOr<std::unique_ptr<LiveSource>> MakeFolderLiveSource(const std::string& dir,
                                                                 patterns::PatternSequence* sequence) {
  auto folder = devices::OpenCaptureFolder(dir);
  if (!folder.ok()) return folder.status();
  std::vector<cv::Mat> frames;
  FRINGE_RETURN_IF_ERROR(devices::LoadCaptures(*folder, &frames));
  *sequence = folder->sequence;
  return std::unique_ptr<LiveSource>(new MemorySource({frames}, "folder:" + dir));
}

bool LiveOptions::Check(std::string* why) const {
  auto fail = [&](const char* m) {
    if (why) *why = m;
    return false;
  };
  if (!(rate_3d_hz > 0 && rate_3d_hz <= 10000)) return fail("rate: must be in (0, 10000] 3D frames per second");
  if (!(seconds > 0 && seconds <= 86400)) return fail("seconds: must be in (0, 86400]");
  if (queue_capacity < 1 || queue_capacity > 64) return fail("queue_capacity: must be in [1, 64]");
  return scan.Check(why);
}

Status RunLive(LiveSource& source, const patterns::PatternSequence& sequence, const geometry::RigCalibration& rig,
               const LiveOptions& options, const std::function<void(const LiveFrame&)>& on_frame,
               const std::atomic<bool>* stop, LiveStats* stats) {
  std::string why;
  if (!options.Check(&why)) return Status::InvalidArgument("live 3D: " + why);
  auto tri = reconstruct::Triangulator::Create(rig, options.scan.triangulation);
  if (!tri.ok()) return tri.status();
  decode::DecodeOptions dopt = options.scan.decode;
  if (!dopt.rig) dopt.rig = rig;
  // The first cycle must decode: a wrong sequence or calibration is an error, not a drop.
  {
    std::vector<cv::Mat> first;
    FRINGE_RETURN_IF_ERROR(source.Capture(0, &first));
    decode::DecodeResult d;
    const Status s = decode::DecodeSequence(sequence, first, dopt, &d);
    // A cycle without signal (the object moved out, its references smeared) is counted later;
    // captures the sequence does not describe, or methods it cannot serve, are errors now.
    if (!s.ok() && s.code() != base::StatusCode::kNoSignal) return s.WithContext(source.Name());
    if (s.ok() && ((d.vertical.present && d.vertical.relative) || (d.horizontal.present && d.horizontal.relative))) {
      if (dopt.absolute != decode::AbsoluteMethod::kNone)
        return Status::Unsupported("live 3D: the fringes carry no absolute reference (markers, jump lines or a cue); "
                                   "pass --absolute none to accept an unknown offset per region");
    }
  }
  // Pool: queue_capacity items may wait before each stage, one is in each stage, and one is
  // being filled: the rest are free.
  const int pool_size = 2 * options.queue_capacity + 3;
  std::vector<Work> pool(pool_size);
  IndexQueue free_items, to_decode, to_display;
  for (int i = 0; i < pool_size; ++i) free_items.Push(i);
  std::atomic<int> waiting_decode{0}, waiting_display{0};
  std::mutex stats_mutex;
  std::vector<double> latencies, decode_ms, tri_ms, points;
  long failed = 0, dropped = 0;
  std::string last_error;

  const Clock::time_point start = Clock::now();
  Clock::time_point last_done = start;
  std::thread decoder([&] {
    int i;
    while (to_decode.Pop(&i)) {
      --waiting_decode;
      Work& w = pool[i];
      const Clock::time_point t0 = Clock::now();
      Status s = decode::DecodeSequence(sequence, w.frames, dopt, &w.decoded);
      w.decode_ms = MsSince(t0);
      w.ok = s.ok();
      w.error = s.ok() ? std::string() : s.ToString();
      // Back-pressure: wait while the display stage has its queue full.
      while (waiting_display.load() >= options.queue_capacity) std::this_thread::sleep_for(std::chrono::microseconds(200));
      ++waiting_display;
      to_display.Push(i);
    }
    to_display.Close();
  });
  std::thread display([&] {
    int i;
    while (to_display.Pop(&i)) {
      --waiting_display;
      Work& w = pool[i];
      if (w.ok) {
        const Clock::time_point t0 = Clock::now();
        Status s = (*tri)->Triangulate(w.decoded, &w.cloud, &w.depth);
        const double t = MsSince(t0);
        if (s.ok()) {
          LiveFrame f;
          f.index = w.index;
          f.decoded = &w.decoded;
          f.cloud = &w.cloud;
          f.points = w.cloud.CountValid();
          f.latency_ms = std::chrono::duration<double, std::milli>(Clock::now() - w.acquired).count();
          if (on_frame) on_frame(f);
          std::lock_guard<std::mutex> l(stats_mutex);
          latencies.push_back(f.latency_ms);
          decode_ms.push_back(w.decode_ms);
          tri_ms.push_back(t);
          points.push_back(static_cast<double>(f.points));
          last_done = Clock::now();
        } else {
          std::lock_guard<std::mutex> l(stats_mutex);
          ++failed;
          last_error = s.ToString();
        }
      } else {
        std::lock_guard<std::mutex> l(stats_mutex);
        ++failed;
        last_error = w.error;
      }
      free_items.Push(i);
    }
  });
  // Acquisition on this thread: cycle n is complete at start + (n + 1)/rate.
  Status source_status;
  const double period_ms = 1000.0 / options.rate_3d_hz;
  for (long n = 0;; ++n) {
    const Clock::time_point due = start + std::chrono::microseconds(static_cast<long>((n + 1) * period_ms * 1000));
    if (std::chrono::duration<double>(due - start).count() > options.seconds) break;
    if (stop && stop->load()) break;
    std::this_thread::sleep_until(due);
    // The decoder is behind: the waiting cycle is dropped for this fresher one (whole cycles
    // only, never split or mixed), which keeps the latency at about one decode.
    if (waiting_decode.load() >= options.queue_capacity) {
      int old = -1;
      if (to_decode.TryPop(&old)) {
        --waiting_decode;
        free_items.Push(old);
        ++dropped;
      }
    }
    int i = -1;
    if (!free_items.TryPop(&i)) {
      ++dropped;
      continue;
    }
    Work& w = pool[i];
    w.index = n;
    source_status = source.Capture(n, &w.frames);
    w.acquired = Clock::now();
    if (!source_status.ok()) {
      free_items.Push(i);
      break;
    }
    ++waiting_decode;
    to_decode.Push(i);
  }
  to_decode.Close();
  decoder.join();
  display.join();
  FRINGE_RETURN_IF_ERROR(source_status);

  LiveStats st;
  st.frames = static_cast<long>(latencies.size());
  st.dropped = dropped;
  st.failed = failed;
  st.seconds = std::chrono::duration<double>(last_done - start).count();
  st.fps_3d = st.seconds > 0 ? st.frames / st.seconds : 0;
  st.latency_ms_median = Percentile(latencies, 0.5);
  st.latency_ms_p95 = Percentile(latencies, 0.95);
  st.decode_ms_median = Percentile(decode_ms, 0.5);
  st.triangulate_ms_median = Percentile(tri_ms, 0.5);
  st.points_median = Percentile(points, 0.5);
  st.last_error = last_error;
  *stats = st;
  return Status::Ok();
}

base::StatusOr<LiveSession> MakeVirtualLiveSession(const std::string& preset, int width, int height, int cycles,
                                                   base::JobContext* job) {
  auto sc = sim::MakePreset(preset);
  if (!sc.ok()) return sc.status();
  sim::Scenario scenario = *sc;
  if ((width == 0) != (height == 0) || width < 0 || height < 0 || (width > 0 && (width < 16 || height < 16)) ||
      width > 8192 || height > 8192)
    return base::Status::InvalidArgument("live camera size: expected WxH within 16..8192, got " +
                                         std::to_string(width) + "x" + std::to_string(height));
  LiveSession session;
  if (width > 0) {
    scenario = ResizeCamera(scenario, width, height);
    session.size = std::to_string(width) + "x" + std::to_string(height);
  }
  auto source = MakeVirtualLiveSource(scenario, cycles, job);
  if (!source.ok()) return source.status();
  session.source = std::move(*source);
  session.sequence = scenario.sequence;
  session.rig = scenario.rig;
  return session;
}

base::StatusOr<LiveSession> MakeFolderLiveSession(const std::string& dir, const std::string& calibration_file) {
  LiveSession session;
  auto source = MakeFolderLiveSource(dir, &session.sequence);
  if (!source.ok()) return source.status();
  session.source = std::move(*source);
  auto rig = geometry::ReadRigCalibration(calibration_file.empty() ? dir + "/calibration.yaml" : calibration_file);
  if (!rig.ok()) return rig.status();
  session.rig = *rig;
  return session;
}

LiveOptions LiveSessionOptions(const ScanOptions& scan, const patterns::PatternSequence& sequence, double rate_3d_hz,
                               double seconds, bool show_relative) {
  LiveOptions o;
  o.rate_3d_hz = rate_3d_hz;
  o.seconds = seconds;
  o.scan = scan;
  o.scan.make_mesh = false;
  o.scan.filter_outliers = false;
  o.scan.triangulation.compute_normals = false;
  if (show_relative && o.scan.decode.absolute == decode::AbsoluteMethod::kAuto && !decode::HasAbsoluteReference(sequence))
    o.scan.decode.absolute = decode::AbsoluteMethod::kNone;
  return o;
}

}  // namespace fringe::pipeline
