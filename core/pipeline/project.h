#pragma once
// A project folder: project.json (the manifest), captures/, calibration.yaml and scans/.
// Every file is written atomically and project.json last, so a crash leaves either the previous
// project or the new one — never a manifest pointing at half-written files.
//
//   project.json: { "format": "fringe-project", "version": 1, "name": ..., "device": ...,
//                   "source": ..., "calibration": "calibration.yaml",
//                   "captures": "captures", "scans": [ {"name", "file", "points", "faces"} ] }

#include <string>
#include <vector>

#include "core/base/status.h"
#include "core/geometry/calibration_io.h"
#include "core/pipeline/scan.h"

namespace fringe::pipeline {

struct ProjectScan {
  std::string name;
  std::string file;  ///< relative to the project folder
  size_t points = 0;
  size_t faces = 0;
};

struct Project {
  std::string name = "untitled";
  std::string device = "virtual";
  std::string source = "plane500";
  std::string calibration_file = "calibration.yaml";
  std::string captures_dir = "captures";
  std::vector<ProjectScan> scans;
};

/// Writes the calibration, the captures of `scan` (lossless PNG, 16-bit kept) with their
/// sequence.json, the scan's mesh as scans/<name>.ply, then project.json.
base::Status SaveProject(const std::string& dir, Project* project,
                         const geometry::RigCalibration& rig,
                         const patterns::PatternSequence& sequence, const ScanResult& scan,
                         const std::string& scan_name = "scan_001");

/// Reads project.json; errors name the field.
base::StatusOr<Project> LoadProject(const std::string& dir);

}  // namespace fringe::pipeline
