#pragma once
// The studio's Live 3D mode: pipeline::RunLive (acquire → wrap/unwrap → triangulate, three
// threads) on a Worker (ui/worker.h), fed by the virtual scanner's moving scene. The newest cloud
// replaces an unread one in a LatestSlot, so a slow view skips frames instead of queueing them;
// fps and latency are those of the pipeline.

#include <QObject>
#include <vtkPolyData.h>
#include <vtkSmartPointer.h>

#include <atomic>
#include <memory>
#include <mutex>

#include "core/pipeline/live3d.h"
#include "ui/worker.h"

namespace fringe::ui {

/// A 3D frame as the view takes it: the cloud, and its vtkPolyData made on the worker (the GUI
/// thread only swaps the actor's data).
struct Live3dFrame {
  std::shared_ptr<const geometry::PointCloud> cloud;
  vtkSmartPointer<vtkPolyData> poly;
};

class Live3dRunner : public QObject {
  Q_OBJECT
 public:
  explicit Live3dRunner(QObject* parent = nullptr);
  ~Live3dRunner() override;

  /// Sets up the virtual scanner's `preset` at width × height on the worker (cycles pre-rendered,
  /// pipeline::MakeVirtualLiveSession), then runs the pipeline with `scan`'s options
  /// (pipeline::LiveSessionOptions) until stop(). A running session is stopped first.
  void start(std::string preset, int width, int height, pipeline::ScanOptions scan, int cycles = 12);
  /// Stops and waits for the worker.
  void stop();
  bool running() const { return running_.load(); }
  /// The newest frame not yet taken (its cloud nullptr if none): the GUI calls this on frameReady.
  Live3dFrame takeLatest();
  double fps() const { return fps_.load(); }              ///< 3D frames over the last second
  double latencyMs() const { return latency_ms_.load(); }  ///< of the newest frame
  long frames() const { return frames_.load(); }
  long dropped() const { return dropped_.load(); }

 signals:
  void frameReady();
  void failed(const QString& message);

 private:
  Worker* worker_;
  LatestSlot<Live3dFrame> slot_;
  std::atomic<bool> stop_{false}, running_{false};
  std::atomic<double> fps_{0}, latency_ms_{0};
  std::atomic<long> frames_{0}, dropped_{0};
};

}  // namespace fringe::ui
