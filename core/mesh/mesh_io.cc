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

base::StatusOr<geometry::TriangleMesh> ReadMesh(const std::string& path) {
  const std::string ext = base::LowerExtension(path);
  if (ext == "ply") return ReadPly(path);
  if (ext == "obj") return ReadObj(path);
  return Status::BadInput(path + ": unknown mesh format '." + ext + "' (use .ply or .obj)");
}

}  // namespace fringe::mesh
