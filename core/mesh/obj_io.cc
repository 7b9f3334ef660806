// Wavefront OBJ reader and writer (v with optional RGB in 0..1, vn, f; other statements ignored).
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>

#include <filesystem>
#include <opencv2/imgcodecs.hpp>

#include "core/base/numbers.h"
#include "core/base/atomic_file.h"
#include "core/mesh/mesh_io.h"

namespace fringe::mesh {

using base::Status;
using geometry::PointCloud;
using geometry::TriangleMesh;

base::StatusOr<TriangleMesh> ReadObj(const std::string& path) {
  auto text = base::ReadTextFile(path, size_t{8} << 30);  // meshes of any honest size; counts are checked
  if (!text.ok()) return text.status();
  std::istringstream in(*text);
  TriangleMesh mesh;
  PointCloud& v = mesh.vertices;
  std::vector<Eigen::Vector3f> vn;
  std::vector<int> normal_of_vertex;
  std::vector<std::array<uint8_t, 3>> colors;
  bool all_colored = true;
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::istringstream ls(line);
    std::string key;
    ls >> key;
    const std::string where = path + ": line " + std::to_string(line_no) + ": ";
    if (key == "v") {
      double x, y, z;
      if (!(ls >> x >> y >> z)) return Status::BadInput(where + "vertex needs 3 numbers");
      for (const double d : {x, y, z}) {
        if (std::isfinite(d) && std::abs(d) > std::numeric_limits<float>::max())
          return Status::BadInput(where + "vertex coordinate " + base::ShortNumber(d) + " is beyond single precision");
      }
      v.points.emplace_back(x, y, z);
      double r, g, b;
      if (ls >> r >> g >> b) {
        auto to8 = [](double c) { return static_cast<uint8_t>(std::clamp(c, 0.0, 1.0) * 255.0 + 0.5); };
        colors.push_back({to8(r), to8(g), to8(b)});
      } else {
        all_colored = false;
        colors.push_back({0, 0, 0});
      }
    } else if (key == "vn") {
      double x, y, z;
      if (!(ls >> x >> y >> z)) return Status::BadInput(where + "normal needs 3 numbers");
      for (const double d : {x, y, z}) {
        if (std::isfinite(d) && std::abs(d) > std::numeric_limits<float>::max())
          return Status::BadInput(where + "normal " + base::ShortNumber(d) + " is beyond single precision");
      }
      vn.emplace_back(x, y, z);
    } else if (key == "f") {
      std::vector<int> idx, nidx;
      std::string tok;
      while (ls >> tok) {
        // v, v/vt, v//vn, v/vt/vn; negative indices count from the end.
        const size_t s1 = tok.find('/');
        const std::string head = tok.substr(0, s1);  // `end` points into it: keep it alive
        char* end = nullptr;
        long vi = std::strtol(head.c_str(), &end, 10);
        if (!end || *end != '\0' || vi == 0) return Status::BadInput(where + "bad face index '" + tok + "'");
        if (vi < 0) vi += static_cast<long>(v.points.size()) + 1;
        if (vi < 1 || vi > static_cast<long>(v.points.size()))
          return Status::BadInput(where + "face refers to vertex " + tok + " of " +
                                  std::to_string(v.points.size()));
        idx.push_back(static_cast<int>(vi - 1));
        long ni = 0;
        if (s1 != std::string::npos) {
          const size_t s2 = tok.find('/', s1 + 1);
          if (s2 != std::string::npos && s2 + 1 < tok.size()) {
            ni = std::strtol(tok.c_str() + s2 + 1, nullptr, 10);
            if (ni < 0) ni += static_cast<long>(vn.size()) + 1;
            if (ni < 1 || ni > static_cast<long>(vn.size()))
              return Status::BadInput(where + "face refers to normal " + tok + " of " + std::to_string(vn.size()));
          }
        }
        nidx.push_back(static_cast<int>(ni - 1));
      }
      if (idx.size() < 3) return Status::BadInput(where + "face has fewer than 3 vertices");
      if (normal_of_vertex.size() < v.points.size()) normal_of_vertex.resize(v.points.size(), -1);
      for (size_t k = 0; k < idx.size(); ++k)
        if (nidx[k] >= 0) normal_of_vertex[idx[k]] = nidx[k];
      for (size_t k = 1; k + 1 < idx.size(); ++k) mesh.faces.push_back({idx[0], idx[k], idx[k + 1]});
    } else if (key.empty() || key[0] == '#' || key == "vt" || key == "o" || key == "g" || key == "s" ||
               key == "mtllib" || key == "usemtl" || key == "l" || key == "p") {
      continue;
    } else {
      return Status::BadInput(where + "unknown statement '" + key + "'");
    }
  }
  v.width = static_cast<int>(v.points.size());
  v.height = 1;
  if (all_colored && !colors.empty()) v.colors = colors;
  if (!vn.empty()) {
    if (vn.size() == v.points.size() && normal_of_vertex.empty()) {
      v.normals = vn;  // point cloud with per-vertex normals and no faces
    } else {
      normal_of_vertex.resize(v.points.size(), -1);
      bool complete = true;
      for (int n : normal_of_vertex) complete &= n >= 0;
      if (complete) {
        v.normals.resize(v.points.size());
        for (size_t i = 0; i < v.points.size(); ++i) v.normals[i] = vn[normal_of_vertex[i]];
      }
    }
  }
  return mesh;
}

Status WriteObj(const std::string& path, const TriangleMesh& mesh, const WriteOptions& opt) {
  const PointCloud& v = mesh.vertices;
  const bool has_n = opt.normals && v.normals.size() == v.size() && !v.normals.empty();
  const bool has_c = opt.colors && v.colors.size() == v.size() && !v.colors.empty();
  return base::WriteFileAtomically(path, [&](const std::string& temp) {
    std::ofstream out(temp, std::ios::binary);
    if (!out) return Status::IoError("cannot open for writing");
    out << "# written by Fringe Studio (units: mm)\n";
    char buf[160];
    for (size_t i = 0; i < v.size(); ++i) {
      const auto& p = v.points[i];
      int n = std::snprintf(buf, sizeof(buf), "v %.6g %.6g %.6g", p.x(), p.y(), p.z());
      if (has_c)
        n += std::snprintf(buf + n, sizeof(buf) - n, " %.4g %.4g %.4g", v.colors[i][0] / 255.0,
                           v.colors[i][1] / 255.0, v.colors[i][2] / 255.0);
      out.write(buf, n);
      out.put('\n');
    }
    if (has_n) {
      for (const auto& nn : v.normals) {
        const int n = std::snprintf(buf, sizeof(buf), "vn %.5g %.5g %.5g\n", nn.x(), nn.y(), nn.z());
        out.write(buf, n);
      }
    }
    for (const auto& f : mesh.faces) {
      int n;
      if (has_n) {
        n = std::snprintf(buf, sizeof(buf), "f %d//%d %d//%d %d//%d\n", f[0] + 1, f[0] + 1, f[1] + 1,
                          f[1] + 1, f[2] + 1, f[2] + 1);
      } else {
        n = std::snprintf(buf, sizeof(buf), "f %d %d %d\n", f[0] + 1, f[1] + 1, f[2] + 1);
      }
      out.write(buf, n);
    }
    out.close();
    if (!out) return Status::IoError("write failed (disk full?)");
    return Status::Ok();
  });
}

std::vector<Eigen::Vector2f> CameraUvs(const TriangleMesh& mesh, const geometry::PinholeCamera& camera) {
  std::vector<Eigen::Vector2f> uv(mesh.vertices.size(), Eigen::Vector2f(NAN, NAN));
  for (size_t i = 0; i < uv.size(); ++i) {
    const Eigen::Vector3f& p = mesh.vertices.points[i];
    Eigen::Vector2d px;
    if (!std::isfinite(p.z()) || !camera.Project(p.cast<double>(), &px)) continue;
    // Pixel centres at integers: the image spans [-0.5, size - 0.5].
    const double u = (px.x() + 0.5) / camera.width, v = 1.0 - (px.y() + 0.5) / camera.height;
    if (u >= 0 && u <= 1 && v >= 0 && v <= 1) uv[i] = Eigen::Vector2f(static_cast<float>(u), static_cast<float>(v));
  }
  return uv;
}

Status WriteTexturedObj(const std::string& path, const TriangleMesh& mesh, const Texture& texture,
                        const WriteOptions& opt) {
  namespace fs = std::filesystem;
  const PointCloud& v = mesh.vertices;
  if (texture.image.empty() || texture.image.depth() != CV_8U ||
      (texture.image.channels() != 1 && texture.image.channels() != 3))
    return Status::InvalidArgument(path + ": the texture must be an 8-bit grey or colour image");
  if (texture.uv.size() != v.size())
    return Status::InvalidArgument(path + ": " + std::to_string(texture.uv.size()) + " UVs for " +
                                   std::to_string(v.size()) + " vertices");
  const fs::path obj(path);
  const std::string stem = obj.stem().string();
  const fs::path png = obj.parent_path() / (stem + ".png"), mtl = obj.parent_path() / (stem + ".mtl");
  std::vector<uchar> bytes;
  if (!cv::imencode(".png", texture.image, bytes)) return Status::IoError(png.string() + ": cannot encode the texture");
  // The three files as one set: the texture, its material, then the OBJ that names them, renamed
  // only when all are written (a full disk leaves the previous three as they were).
  base::AtomicFileSet set;
  FRINGE_RETURN_IF_ERROR(set.AddText(png.string(), std::string(bytes.begin(), bytes.end())));
  FRINGE_RETURN_IF_ERROR(set.AddText(
      mtl.string(), "# written by Fringe Studio\nnewmtl scan\nKa 1 1 1\nKd 1 1 1\nKs 0 0 0\nillum 1\nmap_Kd " +
                        stem + ".png\n"));
  const bool has_n = opt.normals && v.normals.size() == v.size() && !v.normals.empty();
  FRINGE_RETURN_IF_ERROR(set.Add(path, [&](const std::string& temp) {
    std::ofstream out(temp, std::ios::binary);
    if (!out) return Status::IoError("cannot open for writing");
    out << "# written by Fringe Studio (units: mm)\nmtllib " << stem << ".mtl\nusemtl scan\n";
    char buf[200];
    for (const auto& p : v.points) {
      const int n = std::snprintf(buf, sizeof(buf), "v %.6g %.6g %.6g\n", p.x(), p.y(), p.z());
      out.write(buf, n);
    }
    // vt for every vertex (0 0 for one without a UV, which no face then references through it).
    for (const auto& t : texture.uv) {
      const bool ok = std::isfinite(t.x());
      const int n = std::snprintf(buf, sizeof(buf), "vt %.6g %.6g\n", ok ? t.x() : 0.0f, ok ? t.y() : 0.0f);
      out.write(buf, n);
    }
    if (has_n) {
      for (const auto& nn : v.normals) {
        const int n = std::snprintf(buf, sizeof(buf), "vn %.5g %.5g %.5g\n", nn.x(), nn.y(), nn.z());
        out.write(buf, n);
      }
    }
    for (const auto& f : mesh.faces) {
      const bool uv = std::isfinite(texture.uv[f[0]].x()) && std::isfinite(texture.uv[f[1]].x()) &&
                      std::isfinite(texture.uv[f[2]].x());
      int n = std::snprintf(buf, sizeof(buf), "f");
      for (int k = 0; k < 3; ++k) {
        const int i = f[k] + 1;
        if (uv && has_n) n += std::snprintf(buf + n, sizeof(buf) - n, " %d/%d/%d", i, i, i);
        else if (uv) n += std::snprintf(buf + n, sizeof(buf) - n, " %d/%d", i, i);
        else if (has_n) n += std::snprintf(buf + n, sizeof(buf) - n, " %d//%d", i, i);
        else n += std::snprintf(buf + n, sizeof(buf) - n, " %d", i);
      }
      buf[n++] = '\n';
      out.write(buf, n);
    }
    out.close();
    if (!out) return Status::IoError("write failed (disk full?)");
    return Status::Ok();
  }));
  return set.Commit();
}

}  // namespace fringe::mesh
