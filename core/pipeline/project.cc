#include "core/pipeline/project.h"

#include <filesystem>
#include <nlohmann/json.hpp>
#include <set>

#include "core/base/atomic_file.h"
#include "core/devices/folder_camera.h"
#include "core/mesh/mesh_io.h"
#include "core/pipeline/maps_io.h"

namespace fringe::pipeline {
namespace fs = std::filesystem;
using base::Status;
using nlohmann::json;

std::string SafeFileName(const std::string& name) {
  std::string out = name;
  for (char& c : out)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '-' && c != '_') c = '_';
  if (out.empty()) out = "scan";
  return out;
}

namespace {

constexpr int kVersion = 2;

bool SameFolder(const std::string& a, const std::string& b) {
  std::error_code ec;
  if (a.empty() || b.empty()) return false;
  return fs::equivalent(a, b, ec) && !ec;
}

// A path from project.json must stay inside the project folder.
bool InsideProject(const std::string& rel) {
  if (rel.empty()) return false;
  const fs::path p(rel);
  if (p.is_absolute()) return false;
  for (const auto& part : p)
    if (part == "..") return false;
  return true;
}

json ScanJson(const ProjectScan& s) {
  return {{"name", s.name},         {"folder", s.folder},     {"file", s.file},
          {"captures", s.captures}, {"sequence", s.sequence}, {"calibration", s.calibration},
          {"device", s.device},     {"source", s.source},     {"pattern", s.pattern},
          {"method", s.method},     {"points", s.points},     {"faces", s.faces}};
}

ProjectScan EntryFor(const std::string& name, const std::string& folder) {
  ProjectScan ps;
  ps.name = name;
  ps.folder = folder;
  const std::string base = "scans/" + folder;
  ps.file = base + "/scan.ply";
  ps.captures = base + "/captures";
  ps.sequence = ps.captures + "/sequence.json";
  ps.calibration = base + "/calibration.yaml";
  return ps;
}

// Writes an in-memory scan into `root/scans/<folder>`.
Status WriteScan(const fs::path& root, const ScanResult& scan, ProjectScan* ps) {
  std::error_code ec;
  fs::create_directories(root / ps->captures, ec);
  if (ec) return Status::IoError((root / ps->captures).string() + ": cannot create folder: " + ec.message());
  patterns::PatternSequence seq = scan.setup.sequence;
  if (seq.groups.empty()) return Status::InvalidArgument(ps->name + ": the scan does not record its pattern sequence");
  if (static_cast<int>(scan.captures.size()) != seq.FrameCount())
    return Status::InvalidArgument(ps->name + ": " + std::to_string(scan.captures.size()) + " captures but its sequence has " +
                                   std::to_string(seq.FrameCount()) + " frames");
  seq.NameFiles();
  int i = 0;
  for (const auto& g : seq.groups)
    for (const auto& file : g.files)
      FRINGE_RETURN_IF_ERROR(WriteImageAtomically((root / ps->captures / file).string(), scan.captures[i++]));
  FRINGE_RETURN_IF_ERROR(seq.Save((root / ps->sequence).string()));
  FRINGE_RETURN_IF_ERROR(geometry::WriteRigCalibration((root / ps->calibration).string(), scan.setup.rig));
  if (!scan.mesh.faces.empty()) FRINGE_RETURN_IF_ERROR(mesh::WriteMesh((root / ps->file).string(), scan.mesh));
  else FRINGE_RETURN_IF_ERROR(mesh::WritePointCloud((root / ps->file).string(), scan.cloud));
  ps->device = scan.setup.device;
  ps->source = scan.setup.source;
  ps->pattern = scan.setup.pattern;
  ps->method = reconstruct::MethodName(scan.setup.options.triangulation.method);
  ps->points = scan.points;
  ps->faces = scan.mesh.faces.size();
  return Status::Ok();
}

Status CopyFile(const fs::path& from, const fs::path& to) {
  std::error_code ec;
  fs::create_directories(to.parent_path(), ec);
  const fs::path temp = to.string() + ".part";
  fs::copy_file(from, temp, fs::copy_options::overwrite_existing, ec);
  if (!ec) fs::rename(temp, to, ec);
  if (ec) {
    fs::remove(temp, ec);
    return Status::IoError(from.string() + " -> " + to.string() + ": cannot copy: " + ec.message());
  }
  return Status::Ok();
}

// Copies a scan stored in another project folder (or a version 1 scan) into a new folder.
Status CopyScan(const fs::path& from_root, const ProjectScan& from, const fs::path& root, ProjectScan* ps) {
  auto folder = devices::OpenCaptureFolder((from_root / from.captures).string());
  if (!folder.ok()) return folder.status().WithContext("copying " + from.name);
  patterns::PatternSequence seq = folder->sequence;
  seq.NameFiles();
  size_t i = 0;
  for (auto& g : seq.groups)
    for (auto& file : g.files) {
      // Keep each frame's own format (16-bit TIFF stays TIFF).
      const std::string own = base::LowerExtension(folder->files[i]);
      if (!own.empty()) file = fs::path(file).replace_extension("." + own).string();
      FRINGE_RETURN_IF_ERROR(CopyFile(folder->files[i++], root / ps->captures / file));
    }
  FRINGE_RETURN_IF_ERROR(seq.Save((root / ps->sequence).string()));
  FRINGE_RETURN_IF_ERROR(CopyFile(from_root / from.calibration, root / ps->calibration));
  const std::string mesh_ext = base::LowerExtension(from.file);
  ps->file = "scans/" + ps->folder + "/scan." + (mesh_ext.empty() ? std::string("ply") : mesh_ext);
  FRINGE_RETURN_IF_ERROR(CopyFile(from_root / from.file, root / ps->file));
  ps->device = from.device;
  ps->source = from.source;
  ps->pattern = from.pattern;
  ps->method = from.method;
  ps->points = from.points;
  ps->faces = from.faces;
  return Status::Ok();
}

}  // namespace

Status SaveProject(const std::string& dir, const std::vector<ScanToSave>& scans, Project* project,
                   base::JobContext* job) {
  if (scans.empty()) return Status::InvalidArgument("save project: there are no scans to save");
  const fs::path root(dir);
  std::error_code ec;
  fs::create_directories(root / "scans", ec);
  if (ec) return Status::IoError(dir + ": cannot create project folders: " + ec.message());
  // What the current manifest refers to is never written over.
  std::set<std::string> taken;
  Project previous;
  bool had_previous = false;
  if (fs::exists(root / "project.json", ec)) {
    auto old = LoadProject(dir);
    if (old.ok()) {
      previous = *old;
      had_previous = true;
      for (const auto& s : previous.scans)
        if (!s.folder.empty()) taken.insert(s.folder);
    }
  }
  if (job) job->BeginStage("save", static_cast<int>(scans.size()), "saving the project");
  Project out;
  out.name = project->name;
  out.device = project->device;
  out.source = project->source;
  std::set<std::string> kept;
  for (const auto& s : scans) {
    const bool here = SameFolder(s.stored_in, dir) && !s.stored.folder.empty() && taken.count(s.stored.folder);
    if (here) {
      ProjectScan ps = s.stored;
      ps.name = s.name;
      kept.insert(ps.folder);
      out.scans.push_back(ps);
    } else {
      std::string folder = SafeFileName(s.name);
      for (int k = 2; taken.count(folder) || fs::exists(root / "scans" / folder, ec); ++k)
        folder = SafeFileName(s.name) + "-" + std::to_string(k);
      taken.insert(folder);
      ProjectScan ps = EntryFor(s.name, folder);
      Status st = s.result ? WriteScan(root, *s.result, &ps)
                           : !s.stored_in.empty() ? CopyScan(fs::path(s.stored_in), s.stored, root, &ps)
                                                  : Status::InvalidArgument(s.name + ": nothing to save");
      if (!st.ok()) {
        fs::remove_all(root / "scans" / folder, ec);  // not referenced by any manifest
        return st;
      }
      out.scans.push_back(ps);
    }
    if (job && !job->Step(s.name)) return Status::Cancelled();
  }
  json j;
  j["format"] = "fringe-project";
  j["version"] = kVersion;
  j["name"] = out.name;
  j["device"] = out.device;
  j["source"] = out.source;
  j["scans"] = json::array();
  for (const auto& s : out.scans) j["scans"].push_back(ScanJson(s));
  FRINGE_RETURN_IF_ERROR(base::WriteTextFileAtomically((root / "project.json").string(), j.dump(2) + "\n"));
  // The new manifest is in force: folders only the previous one used can go.
  if (had_previous) {
    for (const auto& s : previous.scans)
      if (!s.folder.empty() && !kept.count(s.folder) && InsideProject("scans/" + s.folder))
        fs::remove_all(root / "scans" / s.folder, ec);
  }
  *project = out;
  return Status::Ok();
}

Status AppendScanToProject(const std::string& dir, const std::string& name, std::shared_ptr<const ScanResult> scan,
                           base::JobContext* job) {
  Project project;
  std::vector<ScanToSave> scans;
  std::error_code ec;
  if (fs::exists(fs::path(dir) / "project.json", ec)) {
    auto existing = LoadProject(dir);
    if (!existing.ok()) return existing.status();
    project = *existing;
    for (const auto& s : project.scans) scans.push_back({s.name, nullptr, dir, s});
  }
  project.name = fs::path(dir).filename().string();
  project.device = scan->setup.device;
  project.source = scan->setup.source;
  scans.push_back({name, std::move(scan), "", {}});
  return SaveProject(dir, scans, &project, job);
}

base::StatusOr<Project> LoadProject(const std::string& dir) {
  const std::string path = (fs::path(dir) / "project.json").string();
  auto text = base::ReadTextFile(path);
  if (!text.ok()) return text.status();
  Project p;
  std::string field = "(top level)";
  try {
    const json j = json::parse(*text);
    if (!j.is_object()) return Status::BadInput(path + ": not a JSON object");
    field = "format";
    if (j.value("format", "") != "fringe-project") return Status::BadInput(path + ": format: not a fringe-project");
    field = "version";
    p.version = j.value("version", 1);
    if (p.version < 1 || p.version > kVersion)
      return Status::BadInput(path + ": version: " + std::to_string(p.version) + " is not supported (1 or 2)");
    field = "name";
    p.name = j.value("name", p.name);
    field = "device";
    p.device = j.value("device", p.device);
    field = "source";
    p.source = j.value("source", p.source);
    // Version 1: one captures folder and calibration for the project (the last scan's).
    field = "captures";
    const std::string v1_captures = j.value("captures", std::string("captures"));
    field = "calibration";
    const std::string v1_calibration = j.value("calibration", std::string("calibration.yaml"));
    field = "scans";
    const json scans = j.value("scans", json::array());
    if (!scans.is_array()) return Status::BadInput(path + ": scans: must be an array");
    for (size_t i = 0; i < scans.size(); ++i) {
      field = "scans[" + std::to_string(i) + "]";
      const json& s = scans[i];
      ProjectScan ps;
      ps.name = s.at("name").get<std::string>();
      ps.file = s.at("file").get<std::string>();
      if (p.version >= 2) {
        ps.folder = s.at("folder").get<std::string>();
        ps.captures = s.at("captures").get<std::string>();
        ps.sequence = s.value("sequence", ps.captures + "/sequence.json");
        ps.calibration = s.at("calibration").get<std::string>();
      } else {
        ps.captures = v1_captures;
        ps.sequence = v1_captures + "/sequence.json";
        ps.calibration = v1_calibration;
      }
      ps.device = s.value("device", p.device);
      ps.source = s.value("source", p.source);
      ps.pattern = s.value("pattern", std::string());
      ps.method = s.value("method", std::string("nonlinear"));
      ps.points = s.value("points", size_t{0});
      ps.faces = s.value("faces", size_t{0});
      for (const auto& [what, rel] : {std::pair<const char*, const std::string&>{"file", ps.file},
                                      {"captures", ps.captures},
                                      {"calibration", ps.calibration}})
        if (!InsideProject(rel))
          return Status::BadInput(path + ": " + field + "." + what + ": '" + rel + "' is not a path inside the project");
      if (p.version >= 2 && (ps.folder.empty() || !InsideProject(ps.folder) || ps.folder.find('/') != std::string::npos))
        return Status::BadInput(path + ": " + field + ".folder: '" + ps.folder + "' is not a folder name");
      p.scans.push_back(ps);
    }
  } catch (const json::exception& e) {
    return Status::BadInput(path + ": " + field + ": " + e.what());
  }
  return p;
}

base::StatusOr<ScanResult> LoadProjectScan(const std::string& dir, const ProjectScan& scan,
                                           const LoadScanOptions& options) {
  const fs::path root(dir);
  ScanResult r;
  r.setup.device = scan.device;
  r.setup.source = scan.source;
  r.setup.pattern = scan.pattern;
  r.setup.calibration = (root / scan.calibration).string();
  reconstruct::ParseMethod(scan.method, &r.setup.options.triangulation.method);
  auto rig = geometry::ReadRigCalibration((root / scan.calibration).string());
  if (!rig.ok()) return rig.status().WithContext(scan.name);
  r.setup.rig = *rig;
  auto folder = devices::OpenCaptureFolder((root / scan.captures).string());
  if (!folder.ok()) return folder.status().WithContext(scan.name);
  r.setup.sequence = folder->sequence;
  if (options.mesh) {
    auto m = mesh::ReadMesh((root / scan.file).string());
    if (!m.ok()) return m.status().WithContext(scan.name);
    r.mesh = std::move(m).value();
    if (r.mesh.faces.empty()) {
      r.cloud = r.mesh.vertices;
      r.mesh = {};
    }
    r.points = r.mesh.faces.empty() ? r.cloud.size() : r.mesh.vertices.size();
  }
  if (options.captures) {
    FRINGE_RETURN_IF_ERROR(devices::LoadCaptures(*folder, &r.captures).WithContext(scan.name));
    if (options.decode) {
      Status s = decode::DecodeSequence(folder->sequence, r.captures, options.decode_options, &r.decoded);
      if (!s.ok()) return s.WithContext(scan.name);
    }
  }
  return r;
}

}  // namespace fringe::pipeline
