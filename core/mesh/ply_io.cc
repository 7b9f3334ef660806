// PLY (Turk 1994) reader and writer.
#include <cctype>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>

#include "core/base/numbers.h"
#include "core/base/atomic_file.h"
#include "core/mesh/mesh_io.h"

namespace fringe::mesh {
namespace {

using base::Status;
using geometry::PointCloud;
using geometry::TriangleMesh;

enum class Scalar { kInt8, kUInt8, kInt16, kUInt16, kInt32, kUInt32, kFloat32, kFloat64, kNone };

Scalar ParseScalar(const std::string& s) {
  if (s == "char" || s == "int8") return Scalar::kInt8;
  if (s == "uchar" || s == "uint8") return Scalar::kUInt8;
  if (s == "short" || s == "int16") return Scalar::kInt16;
  if (s == "ushort" || s == "uint16") return Scalar::kUInt16;
  if (s == "int" || s == "int32") return Scalar::kInt32;
  if (s == "uint" || s == "uint32") return Scalar::kUInt32;
  if (s == "float" || s == "float32") return Scalar::kFloat32;
  if (s == "double" || s == "float64") return Scalar::kFloat64;
  return Scalar::kNone;
}

int ScalarSize(Scalar s) {
  switch (s) {
    case Scalar::kInt8: case Scalar::kUInt8: return 1;
    case Scalar::kInt16: case Scalar::kUInt16: return 2;
    case Scalar::kInt32: case Scalar::kUInt32: case Scalar::kFloat32: return 4;
    case Scalar::kFloat64: return 8;
    case Scalar::kNone: return 0;
  }
  return 0;
}

struct Property {
  std::string name;
  Scalar type = Scalar::kNone;
  bool is_list = false;
  Scalar count_type = Scalar::kNone;
};

struct Element {
  std::string name;
  size_t count = 0;
  std::vector<Property> props;
};

enum class Format { kAscii, kBinaryLE, kBinaryBE };

// Reads scalars from a binary or ASCII body with bounds checks.
class BodyReader {
 public:
  BodyReader(const std::string& data, size_t pos, Format format)
      : data_(data), pos_(pos), format_(format) {
    if (format_ == Format::kAscii) ascii_.str(data_.substr(pos_));
  }
  bool Read(Scalar type, double* value) {
    if (format_ == Format::kAscii) {
      std::string tok;
      if (!(ascii_ >> tok)) return false;
      return base::ParseDouble(tok, value);  // the same in any locale
    }
    const int n = ScalarSize(type);
    if (pos_ + n > data_.size()) return false;
    unsigned char b[8];
    std::memcpy(b, data_.data() + pos_, n);
    pos_ += n;
    if (format_ == Format::kBinaryBE) std::reverse(b, b + n);
    switch (type) {
      case Scalar::kInt8: *value = static_cast<int8_t>(b[0]); break;
      case Scalar::kUInt8: *value = b[0]; break;
      case Scalar::kInt16: { int16_t v; std::memcpy(&v, b, 2); *value = v; break; }
      case Scalar::kUInt16: { uint16_t v; std::memcpy(&v, b, 2); *value = v; break; }
      case Scalar::kInt32: { int32_t v; std::memcpy(&v, b, 4); *value = v; break; }
      case Scalar::kUInt32: { uint32_t v; std::memcpy(&v, b, 4); *value = v; break; }
      case Scalar::kFloat32: { float v; std::memcpy(&v, b, 4); *value = v; break; }
      case Scalar::kFloat64: { double v; std::memcpy(&v, b, 8); *value = v; break; }
      case Scalar::kNone: return false;
    }
    return true;
  }
  /// Bytes of the body not read yet.
  size_t remaining() {
    if (format_ != Format::kAscii) return data_.size() - pos_;
    const std::streamoff at = ascii_.tellg();
    const size_t body = data_.size() - pos_;
    return at < 0 ? 0 : body - std::min<size_t>(body, static_cast<size_t>(at));
  }

 private:
  const std::string& data_;
  size_t pos_;
  Format format_;
  std::istringstream ascii_;
};

// The unit a header comment declares ("comment units: mm", "comment ... (units: m)",
// "comment unit meters"): "mm", "cm", "m" or "in", or empty.
std::string DeclaredUnit(const std::string& comment) {
  std::string lower;
  for (char c : comment) lower += (c == ':' || c == '(' || c == ')' || c == '=' || c == ',') ? ' ' : std::tolower(static_cast<unsigned char>(c));
  std::istringstream ss(lower);
  std::string word, prev;
  while (ss >> word) {
    if (prev == "units" || prev == "unit") {
      if (word == "mm" || word == "millimeter" || word == "millimeters" || word == "millimetre" || word == "millimetres") return "mm";
      if (word == "cm" || word == "centimeter" || word == "centimeters" || word == "centimetre" || word == "centimetres") return "cm";
      if (word == "m" || word == "meter" || word == "meters" || word == "metre" || word == "metres") return "m";
      if (word == "in" || word == "inch" || word == "inches") return "in";
    }
    prev = word;
  }
  return "";
}

Status ParseHeader(const std::string& data, Format* format, std::vector<Element>* elements,
                   size_t* body, std::string* units) {
  if (data.compare(0, 3, "ply") != 0 || (data.size() > 3 && data[3] != '\n' && data[3] != '\r'))
    return Status::BadInput("not a PLY file (no 'ply' magic line)");
  const size_t end = data.find("end_header");
  if (end == std::string::npos) return Status::BadInput("header: no end_header line");
  size_t eol = data.find('\n', end);
  if (eol == std::string::npos) return Status::BadInput("header: end_header not followed by a newline");
  *body = eol + 1;
  std::istringstream header(data.substr(0, end));
  std::string line;
  int line_no = 0;
  bool have_format = false;
  while (std::getline(header, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::istringstream ls(line);
    std::string key;
    ls >> key;
    const std::string where = "header line " + std::to_string(line_no) + ": ";
    if (key == "comment" && units->empty()) *units = DeclaredUnit(line.substr(7));
    if (key.empty() || key == "ply" || key == "comment" || key == "obj_info") continue;
    if (key == "format") {
      std::string f, version;
      ls >> f >> version;
      if (f == "ascii") *format = Format::kAscii;
      else if (f == "binary_little_endian") *format = Format::kBinaryLE;
      else if (f == "binary_big_endian") *format = Format::kBinaryBE;
      else return Status::BadInput(where + "unknown format '" + f + "'");
      have_format = true;
    } else if (key == "element") {
      Element e;
      long long count = -1;
      ls >> e.name >> count;
      if (e.name.empty() || count < 0 || ls.fail())
        return Status::BadInput(where + "malformed element line '" + line + "'");
      e.count = static_cast<size_t>(count);
      elements->push_back(e);
    } else if (key == "property") {
      if (elements->empty()) return Status::BadInput(where + "property before any element");
      Property p;
      std::string t;
      ls >> t;
      if (t == "list") {
        std::string ct, it;
        ls >> ct >> it >> p.name;
        p.is_list = true;
        p.count_type = ParseScalar(ct);
        p.type = ParseScalar(it);
        if (p.count_type == Scalar::kNone || p.type == Scalar::kNone || p.count_type == Scalar::kFloat32 ||
            p.count_type == Scalar::kFloat64)
          return Status::BadInput(where + "bad list property types in '" + line + "'");
      } else {
        p.type = ParseScalar(t);
        ls >> p.name;
        if (p.type == Scalar::kNone) return Status::BadInput(where + "unknown property type '" + t + "'");
      }
      if (p.name.empty()) return Status::BadInput(where + "property without a name");
      elements->back().props.push_back(p);
    } else {
      return Status::BadInput(where + "unknown keyword '" + key + "'");
    }
  }
  if (!have_format) return Status::BadInput("header: no format line");
  return Status::Ok();
}

}  // namespace

base::StatusOr<TriangleMesh> ReadPly(const std::string& path) {
  auto text = base::ReadTextFile(path, size_t{8} << 30);  // meshes of any honest size; counts are checked
  if (!text.ok()) return text.status();
  const std::string& data = *text;
  Format format = Format::kAscii;
  std::vector<Element> elements;
  size_t body = 0;
  std::string units;
  Status s = ParseHeader(data, &format, &elements, &body, &units);
  if (!s.ok()) return s.WithContext(path);

  // One vertex and at most one face element (attributes of a second one would mix with the first).
  int vertex_elements = 0, face_elements = 0;
  for (const Element& e : elements) {
    vertex_elements += e.name == "vertex";
    face_elements += e.name == "face";
  }
  if (vertex_elements > 1 || face_elements > 1)
    return Status::BadInput(path + ": header declares more than one '" + (vertex_elements > 1 ? "vertex" : "face") +
                            "' element");

  TriangleMesh mesh;
  mesh.units = units;
  PointCloud& v = mesh.vertices;
  BodyReader reader(data, body, format);
  for (const Element& e : elements) {
    // An element without properties has nothing to read: its count (any number) is skipped, not
    // looped over (found by fuzzing: 4.9e17 entries of nothing).
    if (e.props.empty()) continue;
    // Guard allocations against absurd counts in a corrupt header.
    size_t min_bytes = 0;
    for (const auto& p : e.props) min_bytes += p.is_list ? ScalarSize(p.count_type) : ScalarSize(p.type);
    if (format != Format::kAscii && min_bytes > 0 && e.count > reader.remaining() / min_bytes)
      return Status::BadInput(path + ": element '" + e.name + "' declares " + std::to_string(e.count) +
                              " entries but the file is too short (truncated?)");
    // ASCII too: each value takes at least a character and a separator, so the body left bounds
    // the count before anything is allocated for it.
    if (format == Format::kAscii && e.count > reader.remaining() / (2 * e.props.size()))
      return Status::BadInput(path + ": element '" + e.name + "' declares " + std::to_string(e.count) +
                              " entries but the rest of the file holds at most " +
                              std::to_string(reader.remaining() / (2 * e.props.size())) + " (truncated?)");
    const bool is_vertex = e.name == "vertex";
    const bool is_face = e.name == "face";
    int ix = -1, iy = -1, iz = -1, inx = -1, iny = -1, inz = -1, ir = -1, ig = -1, ib = -1, iq = -1, ipu = -1, ipv = -1;
    int ifaces = -1;
    for (size_t k = 0; k < e.props.size(); ++k) {
      const std::string& n = e.props[k].name;
      const int kk = static_cast<int>(k);
      if (n == "x") ix = kk; else if (n == "y") iy = kk; else if (n == "z") iz = kk;
      else if (n == "nx") inx = kk; else if (n == "ny") iny = kk; else if (n == "nz") inz = kk;
      else if (n == "red" || n == "r") ir = kk; else if (n == "green" || n == "g") ig = kk;
      else if (n == "blue" || n == "b") ib = kk;
      else if (n == "quality" || n == "confidence" || n == "scalar_quality") iq = kk;
      else if (n == "proj_u") ipu = kk; else if (n == "proj_v") ipv = kk;
      else if (n == "vertex_indices" || n == "vertex_index") ifaces = kk;
    }
    if (is_vertex) {
      if (ix < 0 || iy < 0 || iz < 0)
        return Status::BadInput(path + ": vertex element lacks x, y or z");
      v.points.resize(e.count);
      if (inx >= 0 && iny >= 0 && inz >= 0) v.normals.resize(e.count);
      if (ir >= 0 && ig >= 0 && ib >= 0) v.colors.resize(e.count);
      if (iq >= 0) v.quality.resize(e.count);
      if (ipu >= 0 && ipv >= 0) v.projector.resize(e.count);
    }
    if (is_face && ifaces < 0) return Status::BadInput(path + ": face element lacks vertex_indices");
    std::vector<double> vals(e.props.size());
    for (size_t i = 0; i < e.count; ++i) {
      for (size_t k = 0; k < e.props.size(); ++k) {
        const Property& p = e.props[k];
        if (!p.is_list) {
          if (!reader.Read(p.type, &vals[k]))
            return Status::BadInput(path + ": " + e.name + " " + std::to_string(i) +
                                    ": truncated or malformed value for '" + p.name + "'");
          continue;
        }
        double count_d = 0;
        if (!reader.Read(p.count_type, &count_d) || count_d < 0 || count_d > 1e6)
          return Status::BadInput(path + ": " + e.name + " " + std::to_string(i) +
                                  ": bad list length for '" + p.name + "'");
        const int count = static_cast<int>(count_d);
        std::vector<int> idx(count);
        for (int c = 0; c < count; ++c) {
          double iv = 0;
          if (!reader.Read(p.type, &iv))
            return Status::BadInput(path + ": " + e.name + " " + std::to_string(i) +
                                    ": truncated list '" + p.name + "'");
          // Any value outside int (a float list, a huge uint) cannot be an index: -1 is refused below.
          idx[c] = iv >= 0 && iv <= std::numeric_limits<int>::max() ? static_cast<int>(iv) : -1;
        }
        if (is_face && static_cast<int>(k) == ifaces) {
          if (count < 3)
            return Status::BadInput(path + ": face " + std::to_string(i) + " has fewer than 3 vertices");
          for (int c = 1; c + 1 < count; ++c) mesh.faces.push_back({idx[0], idx[c], idx[c + 1]});
        }
      }
      if (is_vertex) {
        // Doubles beyond float's range cannot be stored (NaN, ±inf pass: NaN marks invalid points).
        for (const double d : vals) {
          if (std::isfinite(d) && std::abs(d) > std::numeric_limits<float>::max())
            return Status::BadInput(path + ": vertex " + std::to_string(i) + ": value " + base::ShortNumber(d) +
                                    " is beyond single precision");
        }
        v.points[i] = Eigen::Vector3f(vals[ix], vals[iy], vals[iz]);
        if (!v.normals.empty()) v.normals[i] = Eigen::Vector3f(vals[inx], vals[iny], vals[inz]);
        if (!v.colors.empty()) {
          const bool is_float = e.props[ir].type == Scalar::kFloat32 || e.props[ir].type == Scalar::kFloat64;
          auto to8 = [&](double c) {
            return static_cast<uint8_t>(std::clamp(is_float ? c * 255.0 : c, 0.0, 255.0) + 0.5);
          };
          v.colors[i] = {to8(vals[ir]), to8(vals[ig]), to8(vals[ib])};
        }
        if (!v.quality.empty()) v.quality[i] = static_cast<float>(vals[iq]);
        if (!v.projector.empty()) v.projector[i] = Eigen::Vector2f(vals[ipu], vals[ipv]);
      }
    }
  }
  v.width = static_cast<int>(v.points.size());
  v.height = 1;
  for (size_t f = 0; f < mesh.faces.size(); ++f) {
    for (int idx : mesh.faces[f]) {
      if (idx < 0 || idx >= v.width)
        return Status::BadInput(path + ": face " + std::to_string(f) + " refers to vertex " +
                                std::to_string(idx) + " of " + std::to_string(v.width));
    }
  }
  return mesh;
}

Status WritePly(const std::string& path, const TriangleMesh& mesh, const WriteOptions& opt) {
  const PointCloud& v = mesh.vertices;
  const bool has_n = opt.normals && v.normals.size() == v.size() && !v.normals.empty();
  const bool has_c = opt.colors && v.colors.size() == v.size() && !v.colors.empty();
  const bool has_q = opt.quality && v.quality.size() == v.size() && !v.quality.empty();
  const bool has_p = opt.projector && v.projector.size() == v.size() && !v.projector.empty();
  return base::WriteFileAtomically(path, [&](const std::string& temp) {
    std::ofstream out(temp, std::ios::binary);
    if (!out) return Status::IoError("cannot open for writing");
    out << "ply\nformat " << (opt.binary ? "binary_little_endian" : "ascii") << " 1.0\n";
    out << "comment written by Fringe Studio (units: mm)\n";
    out << "element vertex " << v.size() << "\n";
    out << "property float x\nproperty float y\nproperty float z\n";
    if (has_n) out << "property float nx\nproperty float ny\nproperty float nz\n";
    if (has_c) out << "property uchar red\nproperty uchar green\nproperty uchar blue\n";
    if (has_q) out << "property float quality\n";
    if (has_p) out << "property float proj_u\nproperty float proj_v\n";
    out << "element face " << mesh.faces.size() << "\n";
    out << "property list uchar int vertex_indices\nend_header\n";
    if (opt.binary) {
      std::vector<char> buf;
      const size_t stride = 12 + (has_n ? 12 : 0) + (has_c ? 3 : 0) + (has_q ? 4 : 0) + (has_p ? 8 : 0);
      buf.resize(stride * v.size());
      char* p = buf.data();
      for (size_t i = 0; i < v.size(); ++i) {
        std::memcpy(p, v.points[i].data(), 12);
        p += 12;
        if (has_n) { std::memcpy(p, v.normals[i].data(), 12); p += 12; }
        if (has_c) { std::memcpy(p, v.colors[i].data(), 3); p += 3; }
        if (has_q) { std::memcpy(p, &v.quality[i], 4); p += 4; }
        if (has_p) { std::memcpy(p, v.projector[i].data(), 8); p += 8; }
      }
      out.write(buf.data(), static_cast<std::streamsize>(buf.size()));
      buf.assign(13 * mesh.faces.size(), 0);
      p = buf.data();
      for (const auto& f : mesh.faces) {
        *p++ = 3;
        std::memcpy(p, f.data(), 12);
        p += 12;
      }
      out.write(buf.data(), static_cast<std::streamsize>(buf.size()));
    } else {
      out.precision(9);
      for (size_t i = 0; i < v.size(); ++i) {
        out << v.points[i].x() << ' ' << v.points[i].y() << ' ' << v.points[i].z();
        if (has_n) out << ' ' << v.normals[i].x() << ' ' << v.normals[i].y() << ' ' << v.normals[i].z();
        if (has_c) out << ' ' << int(v.colors[i][0]) << ' ' << int(v.colors[i][1]) << ' ' << int(v.colors[i][2]);
        if (has_q) out << ' ' << v.quality[i];
        if (has_p) out << ' ' << v.projector[i].x() << ' ' << v.projector[i].y();
        out << '\n';
      }
      for (const auto& f : mesh.faces) out << "3 " << f[0] << ' ' << f[1] << ' ' << f[2] << '\n';
    }
    out.close();
    if (!out) return Status::IoError("write failed (disk full?)");
    return Status::Ok();
  });
}

}  // namespace fringe::mesh
