#pragma once
// Runs a scan job on a Worker (ui/worker.h): progress is throttled to ~10 Hz and delivered
// queued; the result arrives as an immutable snapshot together with its VTK poly data (built on
// the worker so the GUI thread never converts millions of points). Cancel stops at the next poll;
// destroying the controller cancels and joins.

#include <QObject>
#include <vtkSmartPointer.h>

#include <atomic>
#include <functional>
#include <memory>

#include "core/devices/device.h"
#include "core/pipeline/scan.h"

class vtkPolyData;

namespace fringe::ui {

class Worker;

/// Opens the devices on the worker thread (a virtual rig takes ~0.5 s to set up).
using DeviceOpener = std::function<base::StatusOr<devices::DeviceSet>()>;

struct ScanRequest {
  /// What to scan with: prepared (devices opened, sequence and calibration resolved) on the
  /// worker by pipeline::PrepareScan, as `fringe scan` does.
  pipeline::ScanPlan plan;
  /// Wraps the prepared projector (e.g. mirroring its patterns onto the projector window).
  std::function<std::shared_ptr<devices::Projector>(std::shared_ptr<devices::Projector>)> wrap_projector;
  double settle_ms = 0;  ///< wait between showing a pattern and capturing it
  int color_mode = 0;    ///< viz::ColorMode the 3D view will show the result in
  QString name;
};

struct ScanSnapshot {
  QString name;
  std::shared_ptr<const pipeline::ScanResult> result;
  vtkSmartPointer<vtkPolyData> poly;     ///< the mesh (or cloud) ready for the 3D view
  vtkSmartPointer<vtkPolyData> colored;  ///< `poly` coloured for `color_mode`
  int color_mode = 0;                    ///< viz::ColorMode of `colored`
};

class ScanController : public QObject {
  Q_OBJECT
 public:
  explicit ScanController(QObject* parent = nullptr);
  ~ScanController() override;

  /// Starts a scan; false when one is already running.
  bool start(ScanRequest request);
  void cancel();
  bool busy() const;
  /// Blocks until the worker has finished (used on close).
  void join();

 signals:
  void progress(double fraction, const QString& stage);
  void finished(std::shared_ptr<const ScanSnapshot> snapshot);
  void failed(const QString& message);
  void cancelled();

 private:
  Worker* worker_;
};

}  // namespace fringe::ui
