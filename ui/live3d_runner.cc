#include "ui/live3d_runner.h"

#include "ui/viz/poly_data.h"

#include <QMetaObject>

#include <chrono>
#include <deque>

namespace fringe::ui {

Live3dRunner::Live3dRunner(QObject* parent) : QObject(parent) {}

Live3dRunner::~Live3dRunner() { stop(); }

void Live3dRunner::start(sim::Scenario scenario, pipeline::LiveOptions options, int cycles) {
  stop();
  stop_ = false;
  running_ = true;
  fps_ = 0;
  latency_ms_ = 0;
  frames_ = 0;
  dropped_ = 0;
  options.seconds = 86400;  // until stop()
  worker_ = std::thread([this, scenario = std::move(scenario), options, cycles] {
    // Rendering the cycles takes seconds: stop() cancels it.
    base::JobContext job([this](const base::Progress&) { return !stop_.load(); });
    auto source = pipeline::MakeVirtualLiveSource(scenario, cycles, &job);
    base::Status s = source.ok() ? base::Status::Ok() : source.status();
    pipeline::LiveStats stats;
    std::deque<std::chrono::steady_clock::time_point> recent;
    if (s.ok() && !stop_) {
      s = pipeline::RunLive(**source, scenario.sequence, scenario.rig, options, [&](const pipeline::LiveFrame& f) {
        auto cloud = std::make_shared<geometry::PointCloud>(*f.cloud);
        // Converted here, off the GUI thread, every frame.
        Live3dFrame frame{cloud, viz::ToPolyData(geometry::TriangleMesh{*cloud, {}, {}})};
        const auto now = std::chrono::steady_clock::now();
        recent.push_back(now);
        while (!recent.empty() && now - recent.front() > std::chrono::seconds(1)) recent.pop_front();
        fps_ = static_cast<double>(recent.size());
        latency_ms_ = f.latency_ms;
        ++frames_;
        {
          std::lock_guard<std::mutex> l(mutex_);
          latest_ = std::move(frame);
        }
        if (!notified_.exchange(true))
          QMetaObject::invokeMethod(this, [this] { emit frameReady(); }, Qt::QueuedConnection);
      }, &stop_, &stats);
      dropped_ = stats.dropped;
    }
    running_ = false;
    if (!s.ok() && !stop_) {
      const QString message = QString::fromStdString(s.ToString());
      QMetaObject::invokeMethod(this, [this, message] { emit failed(message); }, Qt::QueuedConnection);
    }
  });
}

void Live3dRunner::stop() {
  stop_ = true;
  if (worker_.joinable()) worker_.join();
  running_ = false;
}

Live3dFrame Live3dRunner::takeLatest() {
  std::lock_guard<std::mutex> l(mutex_);
  notified_ = false;
  Live3dFrame out = std::move(latest_);
  latest_ = {};
  return out;
}

}  // namespace fringe::ui
