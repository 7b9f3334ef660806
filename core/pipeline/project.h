#pragma once
// A project folder: project.json (the manifest) and one folder per scan.
//
//   project.json (version 3, docs/file-formats.md):
//     { "format": "fringe-project", "version": 3, "name": ..., "device": ..., "source": ...,
//       "sync": { "latency_ms", "settle_ms" },            (optional: fringe latency --project)
//       "scans": [ { "name", "folder", "file", "sensor", "calibration", "cameras": [captures…],
//                    "captures", "sequence", "options": { schema name: value… },
//                    "colour_calibration" (optional), "device", "source", "pattern", "method",
//                    "points", "faces", "latency_ms", "settle_ms" } ] }
//   scans/<folder>/scan.ply            the mesh (or the cloud when the scan has no faces)
//   scans/<folder>/captures/           the (first) camera's frames (lossless PNG, 16-bit kept) +
//                                      sequence.json (with the gamma pre-compensation LUT)
//   scans/<folder>/captures_right/     a two-camera rig's second camera ("cameras" lists all)
//   scans/<folder>/calibration.yaml    the sensor calibration (sensor.h) the scan was made with
//   scans/<folder>/colour.yaml         the colour compensation a colour scan was decoded with
// An imported mesh or merged model is an entry { "name", "folder", "file", "imported": true,
// "points", "faces" } with its scans/<folder>/scan.ply (or .obj) alone.
// "options" holds every option of the schema (options_schema.h): reopening a scan decodes and
// triangulates it again exactly as it was made. latency_ms is the measured projector->camera
// delay and settle_ms the extra wait after it, whoever wrote the file (devices/sync.h).
// Paths in project.json are relative to the project folder. Versions 1 and 2 still read (a v2
// two-camera scan's "stereo": true and "right_captures" become a camera-rig entry; their options
// are the defaults but for "method").
//
// Saving never overwrites what the current project.json refers to: a new scan goes into a folder
// name no manifest has used, files are written atomically, and project.json is switched last
// (atomically), so a crash mid-save leaves the previous project intact. Folders that only the
// previous manifest referred to are removed after the switch. Writers hold a lock on the folder
// (.fringe-lock, flock), so concurrent scans into one project queue up instead of losing one; a
// writer first removes what a killed writer left (temporary files, scan folders no manifest
// names). A project.json that cannot be read is refused, never replaced.
// Version 1 projects (one shared captures/ and calibration.yaml) are still read.

#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/base/job.h"
#include "core/base/status.h"
#include "core/geometry/calibration_io.h"
#include "core/pipeline/scan.h"

namespace fringe::pipeline {

struct ProjectScan {
  std::string name;
  std::string folder;       ///< scans/<folder>, relative to the project (empty in version 1)
  std::string file;         ///< mesh or cloud, relative to the project folder
  std::string captures;     ///< folder with sequence.json and the frames
  std::string sequence;     ///< sequence.json of the captures
  std::string calibration;  ///< sensor calibration YAML
  geometry::SensorKind sensor = geometry::SensorKind::kCameraProjector;
  /// Every camera's capture folder, in the sensor's camera order (cameras[0] == captures).
  std::vector<std::string> cameras;
  /// Every schema option the scan was made with (OptionValues); empty for versions 1–2 (the
  /// defaults, but for `method`).
  std::map<std::string, std::string> options;
  std::string colour_calibration;  ///< colour compensation YAML, empty when none
  /// A mesh or cloud without captures (imported, or a merged model): only `file` (and `folder`).
  bool imported = false;
  std::string device, source, pattern, method;
  size_t points = 0;
  size_t faces = 0;
  double latency_ms = 0, settle_ms = 0;
};

struct Project {
  std::string name = "untitled";
  std::string device = "virtual";  ///< the device the session last used
  std::string source = "plane500";
  int version = 3;
  std::optional<devices::SyncOptions> sync;  ///< the rig's measured latency (fringe latency)
  std::vector<ProjectScan> scans;
};

/// One scan of a project to be written: a result in memory (with its captures and setup), or a
/// scan already stored in a project folder (`stored_in` + `stored`), which is kept as it is when
/// that folder is the one being saved and copied otherwise.
struct ScanToSave {
  std::string name;
  std::shared_ptr<const ScanResult> result;
  std::string stored_in;
  ProjectScan stored;
  /// Only the result's mesh (or cloud) is kept: an imported mesh or a merged model, which has no
  /// captures or calibration (its entry is `imported`).
  bool mesh_only = false;
};

/// Writes `dir` so that it holds exactly `scans`, in order (see the header comment for the
/// guarantees). `project` gives name/device/source and receives the written manifest.
/// Fails with kIoError naming the file; kCancelled when the job is stopped (the previous
/// project.json is then still in force).
base::Status SaveProject(const std::string& dir, const std::vector<ScanToSave>& scans, Project* project,
                         base::JobContext* job = nullptr);

/// Appends one scan to the project in `dir` (created if needed), keeping the scans it has:
/// what `fringe scan --project` does.
base::Status AppendScanToProject(const std::string& dir, const std::string& name, std::shared_ptr<const ScanResult> scan,
                                 base::JobContext* job = nullptr);

/// Stores the rig's latency and settle time in the project (created when missing).
base::Status SetProjectSync(const std::string& dir, const devices::SyncOptions& sync);

/// Reads project.json; errors name the file and field. Paths are checked to stay inside `dir`.
base::StatusOr<Project> LoadProject(const std::string& dir);

/// Whether `dir` can take a scan, checked before one is made: a folder (or nothing yet), no
/// symbolic link where the project's own files go, and a manifest (when there is one) that reads.
/// The manifest when there is one, std::nullopt otherwise.
base::StatusOr<std::optional<Project>> CheckProjectFolder(const std::string& dir);

struct LoadScanOptions {
  bool mesh = true;      ///< read the mesh/cloud file
  bool captures = true;  ///< read the frames (and decode them when `decode` is set)
  bool decode = false;   ///< decode the frames for the map views
  decode::DecodeOptions decode_options;
};

/// Reads one scan of a loaded project: its mesh, sequence, sensor calibration, options (with its
/// colour compensation) and (optionally) every camera's frames, decoded with the scan's own options
/// when `decode` is set (options.decode_options is then only the fallback of a version 1–2 scan).
base::StatusOr<ScanResult> LoadProjectScan(const std::string& dir, const ProjectScan& scan,
                                           const LoadScanOptions& options = {});

/// Processes a stored scan again with its stored setup (sensor, sequence, options, colour
/// compensation): what `fringe reconstruct --project DIR --scan NAME` and the studio's reopen do.
/// The result holds the same points as the original scan. Errors name the scan and the file.
base::StatusOr<ScanResult> ReprocessProjectScan(const std::string& dir, const ProjectScan& scan,
                                                base::JobContext* job = nullptr);

/// "scan 1" -> "scan_1": a name usable as a file or folder name.
std::string SafeFileName(const std::string& name);

}  // namespace fringe::pipeline
