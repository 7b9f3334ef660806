#include "core/mesh/mesh_io.h"

#include "core/base/atomic_file.h"

namespace fringe::mesh {

using base::Status;

Status WriteMesh(const std::string& path, const geometry::TriangleMesh& mesh,
                 const WriteOptions& options) {
  const std::string ext = base::LowerExtension(path);
  if (ext == "ply") return WritePly(path, mesh, options);
  if (ext == "obj") return WriteObj(path, mesh, options);
  return Status::InvalidArgument(path + ": unknown mesh format '." + ext + "' (use .ply or .obj)");
}

Status WritePointCloud(const std::string& path, const geometry::PointCloud& cloud,
                       const WriteOptions& options) {
  geometry::TriangleMesh mesh;
  mesh.vertices = cloud.Compacted();
  return WriteMesh(path, mesh, options);
}

double MillimetresPer(const std::string& unit) {
  if (unit == "m") return 1000.0;
  if (unit == "cm") return 10.0;
  if (unit == "in") return 25.4;
  return 1.0;  // "mm" or undeclared
}

base::StatusOr<geometry::TriangleMesh> ReadMeshInMillimetres(const std::string& path, std::string* note) {
  if (note) note->clear();
  auto m = ReadMesh(path);
  if (!m.ok()) return m;
  const double scale = MillimetresPer(m->units);
  if (scale != 1.0) {
    for (auto& p : m->vertices.points) p *= static_cast<float>(scale);
    if (note) *note = path + ": declared in " + m->units + ", converted to mm";
    m->units = "mm";
  }
  return m;
}

base::StatusOr<geometry::TriangleMesh> ReadMesh(const std::string& path) {
  const std::string ext = base::LowerExtension(path);
  if (ext == "ply") return ReadPly(path);
  if (ext == "obj") return ReadObj(path);
  return Status::BadInput(path + ": unknown mesh format '." + ext + "' (use .ply or .obj)");
}

}  // namespace fringe::mesh
