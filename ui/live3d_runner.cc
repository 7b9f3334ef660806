#include "ui/live3d_runner.h"

#include "ui/viz/poly_data.h"

#include <chrono>
#include <deque>

namespace fringe::ui {

Live3dRunner::Live3dRunner(QObject* parent)
    : QObject(parent), worker_(new Worker(this)), slot_(this, [this] { emit frameReady(); }) {}

Live3dRunner::~Live3dRunner() { stop(); }

void Live3dRunner::start(std::string preset, int width, int height, pipeline::ScanOptions scan, int cycles) {
  stop();
  stop_ = false;
  running_ = true;
  fps_ = 0;
  latency_ms_ = 0;
  frames_ = 0;
  dropped_ = 0;
  slot_.clear();
  // RunLive polls a flag of its own: the worker's cancel sets it.
  worker_->start(
      [this, preset = std::move(preset), width, height, scan = std::move(scan), cycles](base::JobContext* job) {
        worker_->onCancel([this] { stop_ = true; });
        // Rendering the cycles takes seconds: stop() cancels it through the job.
        auto session = pipeline::MakeVirtualLiveSession(preset, width, height, cycles, job);
        if (!session.ok()) return session.status();
        if (job->Cancelled()) return base::Status::Cancelled();
        const pipeline::LiveOptions options =
            pipeline::LiveSessionOptions(scan, session->sequence, 60, 86400, /*show_relative=*/true);  // until stop()
        pipeline::LiveStats stats;
        std::deque<std::chrono::steady_clock::time_point> recent;
        base::Status s = pipeline::RunLive(*session->source, session->sequence, session->rig, options,
                                           [&](const pipeline::LiveFrame& f) {
          auto cloud = std::make_shared<geometry::PointCloud>(*f.cloud);
          // Converted here, off the GUI thread, every frame.
          Live3dFrame frame{cloud, viz::ToPolyData(geometry::TriangleMesh{*cloud, {}, {}})};
          const auto now = std::chrono::steady_clock::now();
          recent.push_back(now);
          while (!recent.empty() && now - recent.front() > std::chrono::seconds(1)) recent.pop_front();
          fps_ = static_cast<double>(recent.size());
          latency_ms_ = f.latency_ms;
          ++frames_;
          slot_.publish(std::move(frame));
        }, &stop_, &stats);
        dropped_ = stats.dropped;
        return stop_ ? base::Status::Cancelled() : s;
      },
      [this](const base::Status& s) {
        running_ = false;
        if (!s.ok() && s.code() != base::StatusCode::kCancelled) emit failed(QString::fromStdString(s.ToString()));
      });
}

void Live3dRunner::stop() {
  stop_ = true;
  worker_->cancel();
  worker_->join();
  running_ = false;
}

Live3dFrame Live3dRunner::takeLatest() { return slot_.take().value_or(Live3dFrame{}); }

}  // namespace fringe::ui
