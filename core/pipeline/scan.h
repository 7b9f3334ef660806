#pragma once
// A scan: project the sequence, capture each frame, decode, triangulate, filter, mesh.
// Runs as a Job (progress per stage, cancellable); the same call serves the CLI, tests and GUI.
//
//   auto devices = devices::OpenDevices("virtual", "plane500");
//   ScanResult r;
//   Status s = RunScan(*devices, sequence, rig, ScanOptions{}, &job, &r);

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/base/job.h"
#include "core/base/summary.h"
#include "core/decode/decoder.h"
#include "core/devices/device.h"
#include "core/devices/factory.h"
#include "core/devices/sync.h"
#include "core/geometry/sensor.h"
#include "core/patterns/design.h"
#include "core/mesh/filters.h"
#include "core/mesh/mesh_io.h"
#include "core/mesh/organized_mesh.h"
#include "core/pipeline/capture.h"
#include "core/reconstruct/stereo_phase.h"
#include "core/reconstruct/stereo_visibility.h"
#include "core/reconstruct/triangulator.h"

namespace fringe::pipeline {

struct ScanOptions {
  decode::DecodeOptions decode;
  reconstruct::TriangulationOptions triangulation;
  bool filter_outliers = true;
  mesh::OutlierFilterOptions outliers;
  bool make_mesh = true;
  mesh::OrganizedMeshOptions meshing;  ///< focal_px is filled in from the calibration when 0
  /// When set, each frame is written to this folder as it arrives (frame_NNN.png; sequence.json
  /// once all are in), so a camera lost mid-scan or a crash keeps what was captured.
  std::string keep_captures_dir;
  /// Each captured frame checked against the pattern it must show, and retaken when it shows
  /// the one before (pipeline/capture.h).
  FrameCheckOptions frame_check;
  /// How a camera rig's two cameras are matched (phase_shifting.md §8, §9; a camera-rig sensor).
  reconstruct::StereoPhaseOptions stereo_phase;
  reconstruct::StereoVisibilityOptions stereo_visibility;
  bool Check(std::string* why) const;
};

struct ScanTimings {
  double capture_ms = 0, decode_ms = 0, triangulate_ms = 0, filter_ms = 0, mesh_ms = 0, total_ms = 0;
};

/// What a scan was made with, kept with its result so that it can be saved, reopened and
/// reconstructed again without asking the GUI panel or the command line what they show now.
struct ScanSetup {
  std::string device;       ///< devices::BackendNames(): "virtual", "folder", "aravis", "v4l2"
  std::string source;       ///< preset or capture folder
  std::string pattern;      ///< patterns::PatternDesign text, when the sequence came from one
  /// Where the calibration came from (a file, or "virtual scanner: PRESET").
  std::string calibration;
  patterns::PatternSequence sequence;  ///< exactly what was projected, frame files named
  /// The sensor the scan was made and triangulated with: its kind says how it was captured and
  /// processed (SensorScans()).
  geometry::SensorCalibration sensor;
  ScanOptions options;
  devices::SyncOptions sync;             ///< the waits after each pattern
  std::vector<std::string> camera_notes;  ///< settings the camera clamped or changed
};

/// One camera's part of a scan: its frames and their decode.
struct CameraScan {
  std::vector<cv::Mat> captures;
  decode::DecodeResult decoded;
};

struct ScanResult {
  ScanSetup setup;  ///< filled in by RunScan/ProcessCaptures (sequence, rig, options); callers add the rest
  /// Every camera's frames and decode in the sensor's order (one for a camera + projector; left,
  /// right for two cameras). The first is the reference camera.
  std::vector<CameraScan> cameras;
  /// What the capture's frame check found (frames retaken; pipeline/capture.h). Empty for a
  /// scan of frames captured before (ProcessCaptures).
  CaptureReport capture;
  /// Two-camera scans: how the cameras were matched.
  reconstruct::StereoPhaseReport stereo_report;
  /// In the reference camera's frame, mm. Organized on that camera's grid (cloud.organized(),
  /// the depth map beside it) when the sensor's points come one per pixel of it, as every
  /// fringe scan's do; a sensor whose points do not (a swept laser) gives an unorganized cloud.
  geometry::PointCloud cloud;
  cv::Mat depth;                ///< CV_32F Z (mm), NaN where invalid
  geometry::TriangleMesh mesh;  ///< empty faces when make_mesh is false
  size_t points = 0;            ///< valid points after filtering
  size_t outliers_removed = 0;
  ScanTimings timings;
  /// Status and named statistics (points, faces, valid_fraction, outliers_removed, *_ms).
  base::Summary summary;
  /// Bytes held by the result's buffers (captures, maps, cloud, depth, mesh): the scan's working set.
  size_t MemoryBytes() const;
  /// One line: "1310720 px, 1302211 points (99.35%), 2598532 faces, 54 ms".
  std::string BriefReport() const;
  /// The reference camera's frames and decode (cameras[0]); empty when the scan has none.
  const std::vector<cv::Mat>& captures() const;
  const decode::DecodeResult& decoded() const;
};

/// What a 3D view shows of a scan: its mesh up to `max_faces` triangles; a denser organized scan
/// on every n-th row and column of the camera grid, n chosen to stay under it, each vertex the
/// first valid point of its block (software OpenGL needs ~1 s for the first frame of 2.6 M
/// triangles, ~40 ms for 300k; exports use the full mesh). A cloud without faces is itself.
geometry::TriangleMesh DisplayMesh(const ScanResult& result, size_t max_faces = 400000);

/// The fringe-free texture I' + I'' of a scan (markers and fringes vanish in it) as an 8-bit
/// image — grey, or BGR from a colour camera (DecodeResult::colour_texture) — with the UVs of
/// the scan's mesh vertices in it: for mesh::WriteTexturedObj.
mesh::Texture ScanTexture(const ScanResult& result);

/// Captures with `devices` then processes. Fails with the device's, decoder's or triangulator's
/// status (kCancelled when the job is stopped); on any failure `result` is left empty, never
/// partial.
/// The sensor's kind decides how (SensorScans()): a camera-projector sensor captures one camera
/// and triangulates against the projector; a camera rig of two captures both cameras together
/// and matches them.
base::Status RunScan(devices::DeviceSet& devices, const patterns::PatternSequence& sequence,
                     const geometry::SensorCalibration& sensor, const ScanOptions& options,
                     base::JobContext* job, ScanResult* result);
/// RunScan of a camera + projector pair.
base::Status RunScan(devices::DeviceSet& devices, const patterns::PatternSequence& sequence,
                     const geometry::RigCalibration& rig, const ScanOptions& options,
                     base::JobContext* job, ScanResult* result);

/// Decode + triangulate + filter + mesh of captures already in memory. A triangulator created for
/// the same rig and options may be passed to skip the per-pixel ray set-up, and processing into
/// the same `result` again reuses its buffers (real-time use). On failure `result` is emptied.
base::Status ProcessCaptures(const std::vector<cv::Mat>& frames,
                             const patterns::PatternSequence& sequence,
                             const geometry::RigCalibration& rig, const ScanOptions& options,
                             base::JobContext* job, ScanResult* result,
                             std::shared_ptr<const reconstruct::Triangulator> triangulator = nullptr);

/// ProcessCaptures of a camera-projector sensor whose camera has any lens: a pinhole as above, any
/// other model (a fisheye, a mirror camera, the Taylor omni model) by its pixels' unit rays against
/// the projector's planes (reconstruct::TriangulateRays). kInvalidArgument for another kind.
base::Status ProcessCaptures(const std::vector<cv::Mat>& frames, const patterns::PatternSequence& sequence,
                             const geometry::SensorCalibration& sensor, const ScanOptions& options,
                             base::JobContext* job, ScanResult* result);

/// The two-camera counterpart of ProcessCaptures: `left`/`right` are the two cameras' frames of
/// `sequence`, `stereo` their camera-rig calibration (cameras 0 and 1). Each is decoded, then matched
/// (TriangulateStereoVisibility for a visibility-modulated sequence, else TriangulateStereoPhase);
/// the cloud is organized on the left camera's grid, then filtered and meshed as one camera's.
/// Fails kInvalidArgument for a sensor that is not a rig of two pinhole cameras, kBadInput when
/// the frame counts or sizes disagree with the sequence or calibration,
/// kNoSignal when nothing matches (cameras that do not overlap). On failure `result` is emptied.
base::Status ProcessStereoCaptures(const std::vector<cv::Mat>& left, const std::vector<cv::Mat>& right,
                                   const patterns::PatternSequence& sequence, const geometry::SensorCalibration& stereo,
                                   const ScanOptions& options, base::JobContext* job, ScanResult* result,
                                   const reconstruct::StereoRays* rays = nullptr);

/// "stereo-visibility" for a visibility-modulated sequence (matched by phase + γ), else
/// "stereo-phase": how ProcessStereoCaptures matches it (the CLI's JSON, the project's "method").
std::string StereoMethodName(const patterns::PatternSequence& sequence);

/// Everything a scan is made from, as the CLI's flags and the studio's panels give it. The CLI and
/// the studio both turn one into devices, a sequence and a calibration with PrepareScan(), so the
/// same plan scans the same way from either.
struct ScanPlan {
  devices::DeviceOptions device;
  /// patterns::PatternDesign text; empty = the device's own sequence (a folder's recording, the
  /// preset's pattern). A folder replays its recording and takes no design.
  std::string pattern;
  /// The kind of sensor to scan with. Unset: the calibration's kind, or camera-projector when the
  /// calibration is the device's own. Set with a calibration of another kind: refused naming both.
  std::optional<geometry::SensorKind> sensor;
  /// A calibration in memory (the studio's active one), described by `calibration_label`…
  std::optional<geometry::SensorCalibration> calibration;
  std::string calibration_label;
  /// …or a sensor calibration YAML (any kind; an old file without `sensor:` is read as `sensor`);
  /// neither = the device's own of the kind (DeviceDescription::OwnCalibration: the virtual rig's
  /// exact one, a capture folder's calibration.yaml or a stereo folder's stereo.yaml).
  std::string calibration_file;
  std::vector<double> gamma_lut;  ///< pre-compensation LUT (calib gamma), empty = none
  ScanOptions options;
  /// The projector to drive instead of the device's own (the studio's projector window for a
  /// real camera); a real camera without one needs device.projector = "external".
  std::shared_ptr<devices::Projector> projector;
  /// The camera to use instead of opening `device` (the studio keeps a real camera open between
  /// live preview and scans; its settings are the camera's own, `device.camera` is not applied).
  std::shared_ptr<devices::Camera> camera;
  std::vector<std::shared_ptr<devices::Camera>> more_cameras;  ///< …and its other cameras (a camera rig)
  /// Waits after each pattern: the measured latency and a settle time (devices/sync.h).
  devices::SyncOptions sync;
};

struct PreparedScan {
  devices::DeviceSet devices;
  ScanSetup setup;  ///< sequence, rig, options and where each came from
};

/// The design a scan with `method` projects: both fringe directions when the method reads
/// absolute u and v (eight-image) or the scan matches two cameras by their two phases (a camera rig),
/// the design as given otherwise. The studio's panel shows it.
patterns::PatternDesign DesignForMethod(patterns::PatternDesign design, reconstruct::Method method,
                                        geometry::SensorKind sensor = geometry::SensorKind::kCameraProjector);

/// How each kind of sensor scans: the table PrepareScan and RunScan dispatch on (one row per
/// geometry::SensorKinds() entry that can scan; docs/ARCHITECTURE.md "Adding a sensor").
struct SensorScan {
  geometry::SensorKind kind;
  int cameras;  ///< cameras captured together per pattern
  /// The sensor's fit to the opened devices and the sequence (camera sizes, projector size),
  /// errors naming `label` (where the calibration came from).
  std::function<base::Status(const geometry::SensorCalibration&, const devices::DeviceSet&,
                             const patterns::PatternSequence&, const std::string& label)>
      check;
  /// Frames (one list per camera) -> result, as ProcessCaptures / ProcessStereoCaptures.
  std::function<base::Status(const std::vector<std::vector<cv::Mat>>& frames, const patterns::PatternSequence&,
                             const geometry::SensorCalibration&, const ScanOptions&, base::JobContext*, ScanResult*)>
      process;
};
const std::vector<SensorScan>& SensorScans();
/// The row of `kind`; kUnsupported naming the kinds that scan when it has none.
base::StatusOr<const SensorScan*> SensorScanFor(geometry::SensorKind kind);

/// Opens the devices and resolves sequence and calibration. Fails (kBadInput/kInvalidArgument)
/// naming the field: unknown device or preset, a bad design, a design for a folder, no
/// calibration for a folder without calibration.yaml, a calibration for another camera size;
/// a calibration of another kind than `sensor`; for a camera rig also a device without a
/// second camera and a calibration whose right camera has another size than the second camera.
base::StatusOr<PreparedScan> PrepareScan(const ScanPlan& plan);

/// RunScan with the prepared devices and setup; `result->setup` is the prepared setup.
base::Status RunPreparedScan(PreparedScan& prepared, base::JobContext* job, ScanResult* result);

}  // namespace fringe::pipeline
