#include "core/pipeline/project.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <map>
#include <set>
#include <thread>

#include "core/base/structure_check.h"
#include "core/base/atomic_file.h"
#include "core/devices/folder_camera.h"
#include "core/mesh/mesh_io.h"
#include "core/pipeline/colour_calibration.h"
#include "core/pipeline/maps_io.h"
#include "core/pipeline/options_schema.h"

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

constexpr int kVersion = 3;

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

// Why `folder` cannot name a scan's own folder under scans/ ("" when it can): one plain name, not
// "." or "..", not hidden (this program's own temporary names start with a dot).
std::string FolderProblem(const std::string& folder) {
  if (folder.empty()) return "is empty";
  if (folder.find('/') != std::string::npos) return "is not one folder name";
  if (folder[0] == '.') return "is '.', '..' or a hidden name";
  return "";
}

// The record a scan folder carries from its creation: clean-up removes a folder no manifest
// names only when it carries one (a killed writer's), never a folder the user put there.
constexpr char kScanRecord[] = ".fringe-scan";

// A count from the manifest: absent (0) or a whole number >= 0 (a float such as 1e30 would not
// convert to size_t; found by fuzzing).
bool Count(const json& o, const char* key, size_t* out) {
  *out = 0;
  if (!o.contains(key)) return true;
  if (!o.at(key).is_number_unsigned()) return false;
  *out = o.at(key).get<size_t>();
  return true;
}

bool IsSymlink(const fs::path& p) {
  std::error_code ec;
  return fs::is_symlink(fs::symlink_status(p, ec));
}

// Inside a project nothing is written through a symbolic link: its manifest, lock and scans/.
Status NoLinksInProject(const fs::path& root) {
  for (const char* name : {"project.json", ".fringe-lock", "scans"})
    if (IsSymlink(root / name))
      return Status::BadInput((root / name).string() + ": is a symbolic link; a project's own files are not followed "
                              "through links (the project is left as it is)");
  return Status::Ok();
}

json ScanJson(const ProjectScan& s) {
  if (s.imported)
    return {{"name", s.name}, {"folder", s.folder}, {"file", s.file}, {"imported", true}, {"points", s.points},
            {"faces", s.faces}};
  json j = {{"name", s.name},         {"folder", s.folder},     {"file", s.file},
            {"captures", s.captures}, {"sequence", s.sequence}, {"calibration", s.calibration},
            {"device", s.device},     {"source", s.source},     {"pattern", s.pattern},
            {"method", s.method},     {"points", s.points},     {"faces", s.faces},
            {"latency_ms", s.latency_ms}, {"settle_ms", s.settle_ms},
            {"sensor", geometry::SensorKindName(s.sensor)}, {"cameras", s.cameras}, {"options", s.options}};
  if (!s.colour_calibration.empty()) j["colour_calibration"] = s.colour_calibration;
  return j;
}

Status WriteManifest(const fs::path& root, const Project& p) {
  json j;
  j["format"] = "fringe-project";
  j["version"] = kVersion;
  j["name"] = p.name;
  j["device"] = p.device;
  j["source"] = p.source;
  if (p.sync) j["sync"] = {{"latency_ms", p.sync->latency_ms}, {"settle_ms", p.sync->settle_ms}};
  j["scans"] = json::array();
  for (const auto& s : p.scans) j["scans"].push_back(ScanJson(s));
  return base::WriteTextFileAtomically((root / "project.json").string(), j.dump(2) + "\n");
}

// An exclusive lock on a project folder for as long as it lives (flock: released by the kernel
// when the holder dies, so a killed writer never blocks the next one).
class ProjectLock {
 public:
  static base::StatusOr<std::unique_ptr<ProjectLock>> Take(const fs::path& root, bool wait) {
    const std::string path = (root / ".fringe-lock").string();
    // Never through a symbolic link: that would create or lock a file outside the project.
    const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC | O_NOFOLLOW, 0644);
    if (fd < 0 && errno == ELOOP)
      return Status::BadInput(path + ": is a symbolic link; a project's lock must be a file of its own (remove the link)");
    if (fd < 0) return Status::IoError(path + ": cannot create the project lock: " + std::strerror(errno));
    const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(wait ? 120 : 0);
    while (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
      if (errno != EWOULDBLOCK || std::chrono::steady_clock::now() >= until) {
        ::close(fd);
        return Status::IoError(root.string() + ": the project is being written by another program; try again when it is done");
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return std::unique_ptr<ProjectLock>(new ProjectLock(fd));
  }
  ~ProjectLock() { ::close(fd_); }  // closing releases the flock

 private:
  explicit ProjectLock(int fd) : fd_(fd) {}
  int fd_;
};

// Creates the project folders when needed and takes the writer's lock (waiting for another
// writer). `existed` tells whether the folder was there before.
base::StatusOr<std::unique_ptr<ProjectLock>> LockForWriting(const fs::path& root, bool* existed) {
  std::error_code ec;
  *existed = fs::exists(root, ec);
  if (*existed && !fs::is_directory(root, ec)) return Status::BadInput(root.string() + ": exists and is not a folder");
  FRINGE_RETURN_IF_ERROR(NoLinksInProject(root));
  fs::create_directories(root / "scans", ec);
  if (ec) return Status::IoError(root.string() + ": cannot create project folders: " + ec.message());
  return ProjectLock::Take(root, true);
}

// Removes what a killed writer of this program left, and nothing else: its temporary files at the
// top (base::IsTemporaryName) and scan folders that `manifest` does not name and that carry the
// scan record. Only in a folder with a manifest (never in a folder that is not a project); call
// with the lock held and `manifest` read under it.
void RemoveDebris(const fs::path& root, const Project* manifest) {
  if (!manifest) return;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(root, ec))
    if (!IsSymlink(e.path()) && e.is_regular_file(ec) && base::IsTemporaryName(e.path().filename().string()))
      fs::remove(e.path(), ec);
  if (manifest->version < 2 || IsSymlink(root / "scans")) return;
  std::set<std::string> named;
  for (const auto& s : manifest->scans) named.insert(s.folder);
  for (const auto& e : fs::directory_iterator(root / "scans", ec)) {
    const std::string name = e.path().filename().string();
    if (IsSymlink(e.path()) || !e.is_directory(ec) || named.count(name)) continue;
    if (base::IsTemporaryName(name)) {  // a scan folder still being made when the writer died
      fs::remove_all(e.path(), ec);
      continue;
    }
    const fs::path record = e.path() / kScanRecord;
    if (!IsSymlink(record) && fs::is_regular_file(record, ec)) fs::remove_all(e.path(), ec);
  }
}

// Creates `scans/<folder>` holding its scan record.
Status MakeScanFolder(const fs::path& scans, const std::string& folder, const std::string& name) {
  std::error_code ec;
  const fs::path temp = scans / base::TemporaryName("");
  fs::create_directory(temp, ec);
  if (ec) return Status::IoError(temp.string() + ": cannot create folder: " + ec.message());
  Status st = base::WriteTextFileAtomically((temp / kScanRecord).string(), "written by Fringe Studio for scan '" + name + "'\n");
  if (st.ok()) {
    fs::rename(temp, scans / folder, ec);
    if (ec) st = Status::IoError((scans / folder).string() + ": cannot create folder: " + ec.message());
  }
  if (!st.ok()) fs::remove_all(temp, ec);
  return st;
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
  ps.cameras = {ps.captures};
  return ps;
}

// The capture folders of a sensor's cameras: captures/, then captures_right/ (a pair) or
// captures_<i>/.
void SetCameraFolders(ProjectScan* ps, size_t cameras) {
  const std::string base = "scans/" + ps->folder;
  ps->cameras = {ps->captures};
  for (size_t i = 1; i < cameras; ++i)
    ps->cameras.push_back(base + (cameras == 2 ? std::string("/captures_right") : "/captures_" + std::to_string(i)));
}

// Writes an imported mesh (or merged model) alone into `root/scans/<folder>`.
Status WriteMeshOnly(const fs::path& root, const ScanResult& scan, ProjectScan* ps) {
  std::error_code ec;
  fs::create_directories(root / "scans" / ps->folder, ec);
  if (ec) return Status::IoError((root / "scans" / ps->folder).string() + ": cannot create folder: " + ec.message());
  ps->imported = true;
  ps->captures = ps->sequence = ps->calibration = "";
  ps->cameras.clear();
  if (!scan.mesh.faces.empty()) FRINGE_RETURN_IF_ERROR(mesh::WriteMesh((root / ps->file).string(), scan.mesh));
  else FRINGE_RETURN_IF_ERROR(mesh::WritePointCloud((root / ps->file).string(), scan.cloud));
  ps->points = scan.mesh.faces.empty() ? scan.cloud.CountValid() : scan.mesh.vertices.size();
  ps->faces = scan.mesh.faces.size();
  return Status::Ok();
}

// Writes an in-memory scan into `root/scans/<folder>`.
Status WriteScan(const fs::path& root, const ScanResult& scan, ProjectScan* ps) {
  std::error_code ec;
  std::vector<const std::vector<cv::Mat>*> frames;
  for (const auto& camera : scan.cameras) frames.push_back(&camera.captures);
  if (frames.empty()) return Status::InvalidArgument(ps->name + ": the scan holds no captures");
  ps->sensor = scan.setup.sensor.kind;
  SetCameraFolders(ps, frames.size());
  for (const auto& dir : ps->cameras) {
    fs::create_directories(root / dir, ec);
    if (ec) return Status::IoError((root / dir).string() + ": cannot create folder: " + ec.message());
  }
  patterns::PatternSequence seq = scan.setup.sequence;
  if (seq.groups.empty()) return Status::InvalidArgument(ps->name + ": the scan does not record its pattern sequence");
  for (size_t c = 0; c < frames.size(); ++c)
    if (static_cast<int>(frames[c]->size()) != seq.FrameCount())
      return Status::InvalidArgument(ps->name + ": camera " + std::to_string(c + 1) + " has " +
                                     std::to_string(frames[c]->size()) + " captures but its sequence has " +
                                     std::to_string(seq.FrameCount()) + " frames");
  seq.NameFiles();
  int i = 0;
  for (const auto& g : seq.groups)
    for (const auto& file : g.files) {
      for (size_t c = 0; c < frames.size(); ++c)
        FRINGE_RETURN_IF_ERROR(WriteImageAtomically((root / ps->cameras[c] / file).string(), (*frames[c])[i]));
      ++i;
    }
  for (const auto& dir : ps->cameras) FRINGE_RETURN_IF_ERROR(seq.Save((root / dir / "sequence.json").string()));
  FRINGE_RETURN_IF_ERROR(geometry::WriteSensorCalibration((root / ps->calibration).string(), scan.setup.sensor));
  if (scan.setup.options.decode.colour) {
    ps->colour_calibration = "scans/" + ps->folder + "/colour.yaml";
    ColourCalibration c;
    c.compensation = *scan.setup.options.decode.colour;
    FRINGE_RETURN_IF_ERROR(WriteColourCalibration((root / ps->colour_calibration).string(), c));
  }
  if (!scan.mesh.faces.empty()) FRINGE_RETURN_IF_ERROR(mesh::WriteMesh((root / ps->file).string(), scan.mesh));
  else FRINGE_RETURN_IF_ERROR(mesh::WritePointCloud((root / ps->file).string(), scan.cloud));
  ps->device = scan.setup.device;
  ps->source = scan.setup.source;
  ps->pattern = scan.setup.pattern;
  ps->method = scan.setup.sensor.kind == geometry::SensorKind::kCameraRig
                   ? StereoMethodName(scan.setup.sequence)
                   : reconstruct::MethodName(scan.setup.options.triangulation.method);
  ps->options = OptionValues({scan.setup.options, scan.setup.sync});
  ps->points = scan.points;
  ps->faces = scan.mesh.faces.size();
  ps->latency_ms = scan.setup.sync.latency_ms;
  ps->settle_ms = scan.setup.sync.settle_ms;
  return Status::Ok();
}

Status CopyFile(const fs::path& from, const fs::path& to) {
  std::error_code ec;
  fs::create_directories(to.parent_path(), ec);
  const fs::path temp = to.parent_path() / base::TemporaryName(to.extension().string());
  fs::copy_file(from, temp, fs::copy_options::overwrite_existing, ec);
  if (!ec) fs::rename(temp, to, ec);
  if (ec) {
    fs::remove(temp, ec);
    return Status::IoError(from.string() + " -> " + to.string() + ": cannot copy: " + ec.message());
  }
  return Status::Ok();
}

// Copies one capture folder (frames keep their own format: 16-bit TIFF stays TIFF).
Status CopyCaptures(const fs::path& from, const fs::path& to, const std::string& scan_name) {
  auto folder = devices::OpenCaptureFolder(from.string());
  if (!folder.ok()) return folder.status().WithContext("copying " + scan_name);
  patterns::PatternSequence seq = folder->sequence;
  seq.NameFiles();
  size_t i = 0;
  for (auto& g : seq.groups)
    for (auto& file : g.files) {
      const std::string own = base::LowerExtension(folder->files[i]);
      if (!own.empty()) file = fs::path(file).replace_extension("." + own).string();
      FRINGE_RETURN_IF_ERROR(CopyFile(folder->files[i++], to / file));
    }
  return seq.Save((to / "sequence.json").string());
}

// Copies a scan stored in another project folder (or a version 1 scan) into a new folder.
Status CopyScan(const fs::path& from_root, const ProjectScan& from, const fs::path& root, ProjectScan* ps) {
  if (from.imported) {
    const std::string ext = base::LowerExtension(from.file);
    ps->imported = true;
    ps->captures = ps->sequence = ps->calibration = "";
    ps->cameras.clear();
    ps->file = "scans/" + ps->folder + "/scan." + (ext.empty() ? std::string("ply") : ext);
    ps->points = from.points;
    ps->faces = from.faces;
    return CopyFile(from_root / from.file, root / ps->file);
  }
  ps->sensor = from.sensor;
  SetCameraFolders(ps, from.cameras.size());
  for (size_t c = 0; c < from.cameras.size(); ++c)
    FRINGE_RETURN_IF_ERROR(CopyCaptures(from_root / from.cameras[c], root / ps->cameras[c], from.name));
  FRINGE_RETURN_IF_ERROR(CopyFile(from_root / from.calibration, root / ps->calibration));
  if (!from.colour_calibration.empty()) {
    ps->colour_calibration = "scans/" + ps->folder + "/colour.yaml";
    FRINGE_RETURN_IF_ERROR(CopyFile(from_root / from.colour_calibration, root / ps->colour_calibration));
  }
  ps->options = from.options;
  const std::string mesh_ext = base::LowerExtension(from.file);
  ps->file = "scans/" + ps->folder + "/scan." + (mesh_ext.empty() ? std::string("ply") : mesh_ext);
  FRINGE_RETURN_IF_ERROR(CopyFile(from_root / from.file, root / ps->file));
  ps->device = from.device;
  ps->source = from.source;
  ps->pattern = from.pattern;
  ps->method = from.method;
  ps->points = from.points;
  ps->faces = from.faces;
  ps->latency_ms = from.latency_ms;
  ps->settle_ms = from.settle_ms;
  return Status::Ok();
}

}  // namespace

base::StatusOr<Project> LoadProjectUnlocked(const std::string& dir);
Status SaveProjectLocked(const fs::path& root, const std::vector<ScanToSave>& scans, Project* project,
                         base::JobContext* job, bool existed);

Status SaveProject(const std::string& dir, const std::vector<ScanToSave>& scans, Project* project,
                   base::JobContext* job) {
  if (scans.empty()) return Status::InvalidArgument("save project: there are no scans to save");
  const fs::path root(dir);
  std::error_code ec;
  bool existed = false;
  auto lock = LockForWriting(root, &existed);
  if (!lock.ok()) return lock.status();
  return SaveProjectLocked(root, scans, project, job, existed);
}

Status SaveProjectLocked(const fs::path& root, const std::vector<ScanToSave>& scans, Project* project,
                         base::JobContext* job, bool existed) {
  const std::string dir = root.string();
  std::error_code ec;
  // What the current manifest refers to is never written over; one that cannot be read is
  // refused (it may be a project of a newer version, or the user's to repair).
  std::set<std::string> taken;
  Project previous;
  bool had_previous = false;
  if (fs::exists(root / "project.json", ec)) {
    auto old = LoadProjectUnlocked(dir);
    if (!old.ok())
      return Status::BadInput(old.status().message() + " (the project is left as it is; repair or move it)");
    previous = *old;
    had_previous = true;
    for (const auto& s : previous.scans)
      if (!s.folder.empty()) taken.insert(s.folder);
  }
  RemoveDebris(root, had_previous ? &previous : nullptr);
  auto fail = [&](Status st) {
    // A new project that failed leaves no half-written folder behind.
    if (!existed) fs::remove_all(root, ec);
    return st;
  };
  if (job) job->BeginStage("save", static_cast<int>(scans.size()), "saving the project");
  Project out;
  out.name = project->name;
  out.device = project->device;
  out.source = project->source;
  out.sync = project->sync ? project->sync : previous.sync;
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
      // The folder appears with its record in it (made under a temporary name, then renamed): a
      // kill at any moment leaves nothing the clean-up could not tell for ours.
      Status st = MakeScanFolder(root / "scans", folder, s.name);
      if (st.ok())
        st = s.result && s.mesh_only ? WriteMeshOnly(root, *s.result, &ps)
                  : s.result           ? WriteScan(root, *s.result, &ps)
                           : !s.stored_in.empty() ? CopyScan(fs::path(s.stored_in), s.stored, root, &ps)
                                                  : Status::InvalidArgument(s.name + ": nothing to save");
      if (!st.ok()) {
        fs::remove_all(root / "scans" / folder, ec);  // not referenced by any manifest
        return fail(st);
      }
      out.scans.push_back(ps);
    }
    if (job && !job->Step(s.name)) {
      RemoveDebris(root, had_previous ? &previous : nullptr);
      return fail(Status::Cancelled());
    }
  }
  Status written = WriteManifest(root, out);
  if (!written.ok()) {
    RemoveDebris(root, had_previous ? &previous : nullptr);
    return fail(written);
  }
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
  const fs::path root(dir);
  std::error_code ec;
  bool existed = false;
  // One lock from reading the manifest to switching it: a concurrent scan waits, then adds to ours.
  auto lock = LockForWriting(root, &existed);
  if (!lock.ok()) return lock.status();
  Project project;
  std::vector<ScanToSave> scans;
  if (fs::exists(root / "project.json", ec)) {
    auto existing = LoadProjectUnlocked(dir);
    if (!existing.ok()) return existing.status();
    project = *existing;
    for (const auto& s : project.scans) scans.push_back({s.name, nullptr, dir, s});
  }
  project.name = fs::path(dir).filename().string();
  project.device = scan->setup.device;
  project.source = scan->setup.source;
  // Name clashes are resolved here, where the scans already stored are known.
  std::string unique = name;
  for (int k = 2;; ++k) {
    bool clash = false;
    for (const auto& s : scans) clash |= s.name == unique;
    if (!clash) break;
    unique = name + "-" + std::to_string(k);
  }
  scans.push_back({unique, std::move(scan), "", {}});
  return SaveProjectLocked(root, scans, &project, job, existed);
}

Status SetProjectSync(const std::string& dir, const devices::SyncOptions& sync) {
  std::string why;
  if (!sync.Check(&why)) return Status::InvalidArgument("sync: " + why);
  const fs::path root(dir);
  std::error_code ec;
  bool existed = false;
  auto lock = LockForWriting(root, &existed);
  if (!lock.ok()) return lock.status();
  Project p;
  p.name = root.filename().string();
  if (fs::exists(root / "project.json", ec)) {
    auto existing = LoadProjectUnlocked(dir);
    if (!existing.ok()) return existing.status();
    p = *existing;
  }
  p.sync = sync;
  Status st = WriteManifest(root, p);
  if (!st.ok() && !existed) fs::remove_all(root, ec);
  return st;
}

base::StatusOr<Project> LoadProject(const std::string& dir) {
  auto p = LoadProjectUnlocked(dir);
  if (!p.ok()) return p;
  // Tidy what a killed writer left, unless a writer is at work right now. The manifest is read
  // again under the lock: the copy above may be older than a scan another writer added since,
  // and tidying from it would take that scan's folder for debris.
  auto lock = ProjectLock::Take(fs::path(dir), false);
  if (!lock.ok()) return p;
  auto current = LoadProjectUnlocked(dir);
  if (!current.ok()) return current;
  RemoveDebris(fs::path(dir), &current.value());
  return current;
}

base::StatusOr<std::optional<Project>> CheckProjectFolder(const std::string& dir) {
  const fs::path root(dir);
  std::error_code ec;
  if (!fs::exists(fs::symlink_status(root, ec))) return std::optional<Project>();
  if (!fs::is_directory(root, ec)) return Status::BadInput(dir + ": exists and is not a folder");
  FRINGE_RETURN_IF_ERROR(NoLinksInProject(root));
  if (!fs::exists(root / "project.json", ec)) return std::optional<Project>();
  auto p = LoadProjectUnlocked(dir);
  if (!p.ok()) return p.status();
  return std::optional<Project>(*p);
}

base::StatusOr<Project> LoadProjectUnlocked(const std::string& dir) {
  const std::string path = (fs::path(dir) / "project.json").string();
  if (IsSymlink(path))
    return Status::BadInput(path + ": is a symbolic link; a project's manifest must be a file of its own (the project "
                            "is left as it is)");
  auto text = base::ReadTextFile(path, 16u << 20);
  if (!text.ok()) return text.status();
  FRINGE_RETURN_IF_ERROR(base::CheckStructure(path, *text, {16}));
  Project p;
  std::string field = "(top level)";
  try {
    const json j = json::parse(*text);
    if (!j.is_object()) return Status::BadInput(path + ": not a JSON object");
    field = "format";
    if (j.value("format", "") != "fringe-project") return Status::BadInput(path + ": format: not a fringe-project");
    field = "version";
    if (j.contains("version") && !j["version"].is_number_integer())
      return Status::BadInput(path + ": version: " + j["version"].dump() + " is not a whole number (1 to 3)");
    p.version = j.value("version", 1);
    if (p.version < 1 || p.version > kVersion)
      return Status::BadInput(path + ": version: " + std::to_string(p.version) + " is not supported (1 to 3)");
    field = "name";
    p.name = j.value("name", p.name);
    field = "device";
    p.device = j.value("device", p.device);
    field = "source";
    p.source = j.value("source", p.source);
    field = "sync";
    if (j.contains("sync")) {
      devices::SyncOptions sync;
      sync.latency_ms = j.at("sync").at("latency_ms").get<double>();
      sync.settle_ms = j.at("sync").value("settle_ms", 0.0);
      std::string why;
      if (!sync.Check(&why)) return Status::BadInput(path + ": sync." + why);
      p.sync = sync;
    }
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
      if (p.version >= 3 && s.value("imported", false)) {  // a mesh alone
        ps.imported = true;
        ps.folder = s.at("folder").get<std::string>();
        if (!Count(s, "points", &ps.points) || !Count(s, "faces", &ps.faces))
          return Status::BadInput(path + ": " + field + ".points/faces: must be whole numbers >= 0");
        if (!InsideProject(ps.file))
          return Status::BadInput(path + ": " + field + ".file: '" + ps.file + "' is not a path inside the project");
        if (const std::string why = FolderProblem(ps.folder); !why.empty())
          return Status::BadInput(path + ": " + field + ".folder: '" + ps.folder + "' " + why);
        if (ps.file.rfind("scans/" + ps.folder + "/", 0) != 0)
          return Status::BadInput(path + ": " + field + ".file: '" + ps.file + "' is not inside the scan's folder scans/" +
                                  ps.folder);
        p.scans.push_back(ps);
        continue;
      }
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
      if (!Count(s, "points", &ps.points) || !Count(s, "faces", &ps.faces))
        return Status::BadInput(path + ": " + field + ".points/faces: must be whole numbers >= 0");
      ps.latency_ms = s.value("latency_ms", 0.0);
      ps.settle_ms = s.value("settle_ms", 0.0);
      const std::string at = "scans[" + std::to_string(i) + "]";
      ps.cameras = {ps.captures};
      if (p.version >= 3) {
        field = at + ".sensor";
        auto kind = geometry::ParseSensorKind(s.at("sensor").get<std::string>());
        if (!kind.ok()) return Status::BadInput(path + ": " + field + ": " + kind.status().message());
        ps.sensor = *kind;
        field = at + ".cameras";
        const json& cams = s.at("cameras");
        // The list's length comes from the file: bounded before anything is kept for it.
        if (!cams.is_array() || cams.empty() || cams.size() > 64)
          return Status::BadInput(path + ": " + field + ": expected a list of 1 to 64 capture folders");
        ps.cameras = cams.get<std::vector<std::string>>();
        if (ps.cameras[0] != ps.captures)
          return Status::BadInput(path + ": " + field + "[0]: '" + ps.cameras[0] + "' is not the scan's captures '" +
                                  ps.captures + "'");
        field = at + ".options";
        const json& opts = s.value("options", json::object());
        if (!opts.is_object()) return Status::BadInput(path + ": " + field + ": expected an object");
        for (const auto& [k, v] : opts.items()) ps.options[k] = v.get<std::string>();
        field = at + ".colour_calibration";
        ps.colour_calibration = s.value("colour_calibration", std::string());
      } else if (s.value("stereo", false)) {  // version 2's two cameras
        field = at + ".right_captures";
        ps.sensor = geometry::SensorKind::kCameraRig;
        ps.cameras.push_back(s.at("right_captures").get<std::string>());
      }
      field = at;
      if (ps.sensor == geometry::SensorKind::kCameraRig && ps.cameras.size() != 2)
        return Status::BadInput(path + ": " + field + ".cameras: a two-camera scan lists 2 capture folders, not " +
                                std::to_string(ps.cameras.size()));
      std::vector<std::pair<std::string, std::string>> paths = {
          {"file", ps.file}, {"captures", ps.captures}, {"calibration", ps.calibration}};
      for (size_t c = 1; c < ps.cameras.size(); ++c) paths.push_back({"cameras[" + std::to_string(c) + "]", ps.cameras[c]});
      if (!ps.colour_calibration.empty()) paths.push_back({"colour_calibration", ps.colour_calibration});
      for (const auto& [what, rel] : paths)
        if (!InsideProject(rel))
          return Status::BadInput(path + ": " + field + "." + what + ": '" + rel + "' is not a path inside the project");
      if (p.version >= 2) {
        // Each scan describes its own folder: a plain name, and every file of the scan inside it
        // (a manifest that named "." or another scan's folder would have the next save delete it).
        if (const std::string why = FolderProblem(ps.folder); !why.empty())
          return Status::BadInput(path + ": " + field + ".folder: '" + ps.folder + "' " + why);
        paths.push_back({"sequence", ps.sequence});
        for (const auto& [what, rel] : paths)
          if (rel.rfind("scans/" + ps.folder + "/", 0) != 0)
            return Status::BadInput(path + ": " + field + "." + what + ": '" + rel + "' is not inside the scan's folder scans/" +
                                    ps.folder);
      }
      p.scans.push_back(ps);
    }
  } catch (const json::exception& e) {
    return Status::BadInput(path + ": " + field + ": " + e.what());
  }
  std::map<std::string, size_t> owner;
  for (size_t i = 0; i < p.scans.size(); ++i) {
    const std::string& folder = p.scans[i].folder;
    if (folder.empty()) continue;
    if (const auto [at, fresh] = owner.emplace(folder, i); !fresh)
      return Status::BadInput(path + ": scans[" + std::to_string(i) + "].folder: '" + folder + "' is scans[" +
                              std::to_string(at->second) + "]'s folder too (each scan has its own)");
  }
  return p;
}

namespace {

// The scan's mesh, or its cloud when the file has no faces.
Status ReadScanMesh(const fs::path& root, const ProjectScan& scan, ScanResult* out) {
  ScanResult& r = *out;
    auto m = mesh::ReadMesh((root / scan.file).string());
    if (!m.ok()) return m.status().WithContext(scan.name);
    r.mesh = std::move(m).value();
    if (r.mesh.faces.empty()) {
      r.cloud = r.mesh.vertices;
      r.mesh = {};
    }
    r.points = r.mesh.faces.empty() ? r.cloud.size() : r.mesh.vertices.size();
  return Status::Ok();
}

// The stored setup of a scan: sensor, options, colour compensation, sync.
Status LoadSetup(const fs::path& root, const ProjectScan& scan, ScanSetup* setup) {
  setup->device = scan.device;
  setup->source = scan.source;
  setup->pattern = scan.pattern;
  setup->calibration = (root / scan.calibration).string();
  auto sensor = geometry::ReadSensorCalibration(setup->calibration, scan.sensor);
  if (!sensor.ok()) return sensor.status().WithContext(scan.name);
  setup->sensor = *sensor;
  ScanSettings settings;
  if (scan.options.empty()) {  // versions 1–2: the defaults, but for the method
    reconstruct::ParseMethod(scan.method, &settings.scan.triangulation.method);
  } else {
    FRINGE_RETURN_IF_ERROR(ApplyOptionValues(scan.options, &settings, scan.name + ": options"));
  }
  settings.sync.latency_ms = scan.latency_ms;
  settings.sync.settle_ms = scan.settle_ms;
  if (!scan.colour_calibration.empty()) {
    auto colour = ReadColourCalibration((root / scan.colour_calibration).string());
    if (!colour.ok()) return colour.status().WithContext(scan.name);
    settings.scan.decode.colour = *colour;
  }
  setup->options = settings.scan;
  setup->sync = settings.sync;
  return Status::Ok();
}

}  // namespace

base::StatusOr<ScanResult> LoadProjectScan(const std::string& dir, const ProjectScan& scan,
                                           const LoadScanOptions& options) {
  const fs::path root(dir);
  ScanResult r;
  if (scan.imported) {  // a mesh alone: nothing else to read
    if (options.mesh) FRINGE_RETURN_IF_ERROR(ReadScanMesh(root, scan, &r));
    return r;
  }
  FRINGE_RETURN_IF_ERROR(LoadSetup(root, scan, &r.setup));
  std::vector<devices::CaptureFolder> folders;
  for (const auto& c : scan.cameras) {
    auto folder = devices::OpenCaptureFolder((root / c).string());
    if (!folder.ok()) return folder.status().WithContext(scan.name);
    if (!folders.empty() && folder->sequence.FrameCount() != folders[0].sequence.FrameCount())
      return Status::BadInput(scan.name + ": " + c + " holds " + std::to_string(folder->sequence.FrameCount()) +
                              " frames, " + scan.captures + " " + std::to_string(folders[0].sequence.FrameCount()));
    folders.push_back(std::move(*folder));
  }
  r.setup.sequence = folders[0].sequence;
  if (options.mesh) FRINGE_RETURN_IF_ERROR(ReadScanMesh(root, scan, &r));
  if (options.captures) {
    // A version 3 scan decodes with its own options (and its calibration, for markers).
    decode::DecodeOptions dopt = scan.options.empty() ? options.decode_options : r.setup.options.decode;
    if (!scan.colour_calibration.empty()) dopt.colour = r.setup.options.decode.colour;
    auto rig = r.setup.sensor.CameraProjector();
    if (rig.ok()) dopt.rig = *rig;
    r.cameras.resize(folders.size());
    for (size_t c = 0; c < folders.size(); ++c) {
      FRINGE_RETURN_IF_ERROR(devices::LoadCaptures(folders[c], &r.cameras[c].captures).WithContext(scan.name));
      if (options.decode) {
        Status s = decode::DecodeSequence(folders[c].sequence, r.cameras[c].captures, dopt, &r.cameras[c].decoded);
        if (!s.ok()) return s.WithContext(c == 0 ? scan.name : scan.name + " (camera " + std::to_string(c + 1) + ")");
      }
    }
  }
  return r;
}

base::StatusOr<ScanResult> ReprocessProjectScan(const std::string& dir, const ProjectScan& scan, base::JobContext* job) {
  if (scan.imported)
    return Status::BadInput(scan.name + ": an imported mesh: it has no captures to process again");
  LoadScanOptions lo;
  lo.mesh = false;
  auto loaded = LoadProjectScan(dir, scan, lo);
  if (!loaded.ok()) return loaded.status();
  auto kind = SensorScanFor(loaded->setup.sensor.kind);
  if (!kind.ok()) return kind.status().WithContext(scan.name);
  std::vector<std::vector<cv::Mat>> frames;
  for (auto& camera : loaded->cameras) frames.push_back(std::move(camera.captures));
  if (frames.size() != static_cast<size_t>((*kind)->cameras))
    return Status::BadInput(scan.name + ": " + std::to_string(frames.size()) + " cameras' captures, a " +
                            geometry::SensorKindName(loaded->setup.sensor.kind) + " scan takes " +
                            std::to_string((*kind)->cameras));
  ScanResult r;
  FRINGE_RETURN_IF_ERROR((*kind)->process(frames, loaded->setup.sequence, loaded->setup.sensor, loaded->setup.options,
                                          job, &r)
                             .WithContext(scan.name));
  ScanSetup setup = loaded->setup;
  setup.sequence = r.setup.sequence;
  r.setup = std::move(setup);
  return r;
}

}  // namespace fringe::pipeline
