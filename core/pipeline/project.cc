#include "core/pipeline/project.h"

#include <filesystem>
#include <nlohmann/json.hpp>

#include "core/base/atomic_file.h"
#include "core/mesh/mesh_io.h"
#include "core/pipeline/maps_io.h"

namespace fringe::pipeline {
namespace fs = std::filesystem;
using base::Status;
using nlohmann::json;

Status SaveProject(const std::string& dir, Project* project, const geometry::RigCalibration& rig,
                   const patterns::PatternSequence& sequence, const ScanResult& scan,
                   const std::string& scan_name) {
  std::error_code ec;
  const fs::path root(dir);
  fs::create_directories(root / project->captures_dir, ec);
  fs::create_directories(root / "scans", ec);
  if (ec) return Status::IoError(dir + ": cannot create project folders: " + ec.message());
  FRINGE_RETURN_IF_ERROR(geometry::WriteRigCalibration((root / project->calibration_file).string(), rig));
  patterns::PatternSequence seq = sequence;
  seq.NameFiles();
  int i = 0;
  for (const auto& g : seq.groups) {
    for (const auto& file : g.files) {
      if (i >= static_cast<int>(scan.captures.size())) break;
      FRINGE_RETURN_IF_ERROR(
          WriteImageAtomically((root / project->captures_dir / file).string(), scan.captures[i++]));
    }
  }
  FRINGE_RETURN_IF_ERROR(seq.Save((root / project->captures_dir / "sequence.json").string()));
  ProjectScan ps;
  ps.name = scan_name;
  ps.file = "scans/" + scan_name + ".ply";
  ps.points = scan.points;
  ps.faces = scan.mesh.faces.size();
  if (!scan.mesh.vertices.points.empty() || !scan.mesh.faces.empty()) {
    FRINGE_RETURN_IF_ERROR(mesh::WriteMesh((root / ps.file).string(), scan.mesh));
  } else {
    FRINGE_RETURN_IF_ERROR(mesh::WritePointCloud((root / ps.file).string(), scan.cloud));
  }
  bool replaced = false;
  for (auto& s : project->scans) {
    if (s.name == ps.name) {
      s = ps;
      replaced = true;
    }
  }
  if (!replaced) project->scans.push_back(ps);

  json j;
  j["format"] = "fringe-project";
  j["version"] = 1;
  j["name"] = project->name;
  j["device"] = project->device;
  j["source"] = project->source;
  j["calibration"] = project->calibration_file;
  j["captures"] = project->captures_dir;
  j["scans"] = json::array();
  for (const auto& s : project->scans)
    j["scans"].push_back({{"name", s.name}, {"file", s.file}, {"points", s.points}, {"faces", s.faces}});
  return base::WriteTextFileAtomically((root / "project.json").string(), j.dump(2) + "\n");
}

base::StatusOr<Project> LoadProject(const std::string& dir) {
  const std::string path = (fs::path(dir) / "project.json").string();
  auto text = base::ReadTextFile(path);
  if (!text.ok()) return text.status();
  Project p;
  std::string field = "(top level)";
  try {
    const json j = json::parse(*text);
    field = "format";
    if (j.value("format", "") != "fringe-project") return Status::BadInput(path + ": format: not a fringe-project");
    field = "name";
    p.name = j.value("name", p.name);
    field = "device";
    p.device = j.value("device", p.device);
    field = "source";
    p.source = j.value("source", p.source);
    field = "calibration";
    p.calibration_file = j.value("calibration", p.calibration_file);
    field = "captures";
    p.captures_dir = j.value("captures", p.captures_dir);
    field = "scans";
    for (const auto& s : j.value("scans", json::array())) {
      ProjectScan ps;
      ps.name = s.at("name").get<std::string>();
      ps.file = s.at("file").get<std::string>();
      ps.points = s.value("points", size_t{0});
      ps.faces = s.value("faces", size_t{0});
      p.scans.push_back(ps);
    }
  } catch (const json::exception& e) {
    return Status::BadInput(path + ": " + field + ": " + e.what());
  }
  return p;
}

}  // namespace fringe::pipeline
