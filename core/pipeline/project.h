#pragma once
// A project folder: project.json (the manifest) and one folder per scan.
//
//   project.json (version 2):
//     { "format": "fringe-project", "version": 2, "name": ..., "device": ..., "source": ...,
//       "sync": { "latency_ms", "settle_ms" },            (optional: fringe latency --project)
//       "scans": [ { "name", "folder", "file", "captures", "sequence", "calibration",
//                    "device", "source", "pattern", "method", "points", "faces",
//                    "latency_ms", "settle_ms" } ] }
//   scans/<folder>/scan.ply            the mesh (or the cloud when the scan has no faces)
//   scans/<folder>/captures/           the frames (lossless PNG, 16-bit kept) + sequence.json
//   scans/<folder>/calibration.yaml    the rig calibration the scan was made with
// A two-camera scan (phase_shifting.md §8) has "stereo": true and "right_captures" in its entry:
//   scans/<folder>/captures/           the left camera's frames + sequence.json
//   scans/<folder>/captures_right/     the right camera's frames + sequence.json
//   scans/<folder>/stereo.yaml         the two cameras' calibration ("calibration" names it)
// Paths in project.json are relative to the project folder.
//
// Saving never overwrites what the current project.json refers to: a new scan goes into a folder
// name no manifest has used, files are written atomically, and project.json is switched last
// (atomically), so a crash mid-save leaves the previous project intact. Folders that only the
// previous manifest referred to are removed after the switch. Writers hold a lock on the folder
// (.fringe-lock, flock), so concurrent scans into one project queue up instead of losing one; a
// writer first removes what a killed writer left (temporary files, scan folders no manifest
// names). A project.json that cannot be read is refused, never replaced.
// Version 1 projects (one shared captures/ and calibration.yaml) are still read.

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
  std::string calibration;  ///< rig calibration YAML (a two-camera scan: the two cameras')
  bool stereo = false;         ///< two cameras: `captures` is the left camera's, this the right's
  std::string right_captures;  ///< folder with the right camera's frames (two cameras only)
  std::string device, source, pattern, method;
  size_t points = 0;
  size_t faces = 0;
  double latency_ms = 0, settle_ms = 0;
};

struct Project {
  std::string name = "untitled";
  std::string device = "virtual";  ///< the device the session last used
  std::string source = "plane500";
  int version = 2;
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

struct LoadScanOptions {
  bool mesh = true;      ///< read the mesh/cloud file
  bool captures = true;  ///< read the frames (and decode them when `decode` is set)
  bool decode = false;   ///< decode the frames for the map views
  decode::DecodeOptions decode_options;
};

/// Reads one scan of a loaded project: its mesh, sequence, calibration and (optionally) frames.
base::StatusOr<ScanResult> LoadProjectScan(const std::string& dir, const ProjectScan& scan,
                                           const LoadScanOptions& options = {});

/// "scan 1" -> "scan_1": a name usable as a file or folder name.
std::string SafeFileName(const std::string& name);

}  // namespace fringe::pipeline
