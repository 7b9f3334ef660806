#include "core/geometry/omni_io.h"

#include "core/base/numbers.h"

#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/base/atomic_file.h"
#include "core/base/structure_check.h"

namespace fringe::geometry {
using base::Status;

namespace {

constexpr int kMaxCount = 64;

// Splits a line into numbers; false when a token is not a finite number.
bool Numbers(const std::string& line, std::vector<double>* out) {
  std::istringstream in(line);
  std::string tok;
  out->clear();
  while (in >> tok) {
    double v = 0;
    if (!base::ParseDouble(tok, &v) || !std::isfinite(v)) return false;
    out->push_back(v);
  }
  return true;
}

Status Finish(const std::string& path, TaylorOmniCamera* cam) {
  std::string why;
  if (!cam->Check(&why)) return Status::BadInput(path + ": " + why);
  if (cam->inverse.empty()) {
    const Status s = cam->FitInverse();
    if (!s.ok()) return Status::BadInput(path + ": " + s.message());
  }
  return Status::Ok();
}

}  // namespace

base::StatusOr<TaylorOmniCamera> ReadOcamCalibResults(const std::string& path) {
  auto text = base::ReadTextFile(path, 1u << 20);
  if (!text.ok()) return text.status();
  static const char* kLines[5] = {"the direct polynomial (count, a0 ... aN)", "the inverse polynomial (count, p0 ...)",
                                  "the centre (row column)", "the affine parameters (c d e)", "the image size (height width)"};
  std::vector<std::vector<double>> data;
  std::istringstream in(*text);
  std::string line;
  int line_no = 0;
  std::vector<int> where;
  while (std::getline(in, line) && data.size() < 5) {
    ++line_no;
    const size_t first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    std::vector<double> v;
    if (!Numbers(line, &v))
      return Status::BadInput(path + ":" + std::to_string(line_no) + ": " + kLines[data.size()] + ": not a list of numbers");
    data.push_back(v);
    where.push_back(line_no);
  }
  if (data.size() < 5)
    return Status::BadInput(path + ": missing " + kLines[data.size()] + " (OCamCalib's calib_results.txt has 5 data lines; found " +
                            std::to_string(data.size()) + ")");
  auto counted = [&](int k, std::vector<double>* out) -> Status {
    const auto& v = data[k];
    const std::string at = path + ":" + std::to_string(where[k]) + ": " + kLines[k];
    if (v.empty() || v[0] != std::floor(v[0]) || v[0] < 1 || v[0] > kMaxCount)
      return Status::BadInput(at + ": the count must be a whole number from 1 to " + std::to_string(kMaxCount));
    const int n = static_cast<int>(v[0]);
    if (static_cast<int>(v.size()) - 1 != n)
      return Status::BadInput(at + ": the count says " + std::to_string(n) + " but the line has " +
                              std::to_string(v.size() - 1) + " coefficients");
    out->assign(v.begin() + 1, v.end());
    return Status::Ok();
  };
  TaylorOmniCamera cam;
  FRINGE_RETURN_IF_ERROR(counted(0, &cam.poly));
  FRINGE_RETURN_IF_ERROR(counted(1, &cam.inverse));
  auto fixed = [&](int k, size_t n) -> Status {
    if (data[k].size() != n)
      return Status::BadInput(path + ":" + std::to_string(where[k]) + ": " + kLines[k] + ": expected " + std::to_string(n) +
                              " numbers, found " + std::to_string(data[k].size()));
    return Status::Ok();
  };
  FRINGE_RETURN_IF_ERROR(fixed(2, 2));
  FRINGE_RETURN_IF_ERROR(fixed(3, 3));
  FRINGE_RETURN_IF_ERROR(fixed(4, 2));
  cam.yc = data[2][0];
  cam.xc = data[2][1];
  cam.c = data[3][0];
  cam.d = data[3][1];
  cam.e = data[3][2];
  if (data[4][0] != std::floor(data[4][0]) || data[4][1] != std::floor(data[4][1]) || data[4][0] < 1 || data[4][1] < 1 ||
      data[4][0] > kMaxImageSide || data[4][1] > kMaxImageSide)
    return Status::BadInput(path + ":" + std::to_string(where[4]) + ": the image size must be whole numbers from 1 to " +
                            std::to_string(kMaxImageSide));
  cam.height = static_cast<int>(data[4][0]);
  cam.width = static_cast<int>(data[4][1]);
  // OCamCalib's inverse polynomial holds over its θ range; ours is refitted to know its bound.
  cam.inverse.clear();
  FRINGE_RETURN_IF_ERROR(Finish(path, &cam));
  return cam;
}

Status WriteOcamCalibResults(const std::string& path, const TaylorOmniCamera& camera) {
  TaylorOmniCamera cam = camera;
  if (cam.inverse.empty()) FRINGE_RETURN_IF_ERROR(cam.FitInverse());
  std::ostringstream o;
  char buf[64];
  o << "#polynomial coefficients for the DIRECT mapping function (ocam_model.ss in MATLAB). These are used by cam2world\n\n";
  o << cam.poly.size() << ' ';
  for (double a : cam.poly) std::snprintf(buf, sizeof buf, "%.12e ", a), o << buf;
  o << "\n\n#polynomial coefficients for the inverse mapping function (ocam_model.invpol in MATLAB). These are used by "
       "world2cam\n\n";
  o << cam.inverse.size() << ' ';
  for (double a : cam.inverse) std::snprintf(buf, sizeof buf, "%.12f ", a), o << buf;
  o << "\n\n#center: \"row\" and \"column\", starting from 0 (C convention)\n\n";
  std::snprintf(buf, sizeof buf, "%.9f %.9f", cam.yc, cam.xc);
  o << buf << "\n\n#affine parameters \"c\", \"d\", \"e\"\n\n";
  std::snprintf(buf, sizeof buf, "%.9f %.9f %.9f", cam.c, cam.d, cam.e);
  o << buf << "\n\n#image size: \"height\" and \"width\"\n\n" << cam.height << ' ' << cam.width << "\n\n";
  return base::WriteTextFileAtomically(path, o.str());
}

base::StatusOr<TaylorOmniCamera> ReadPyOcamCalibJson(const std::string& path) {
  auto text = base::ReadTextFile(path, 16u << 20);
  if (!text.ok()) return text.status();
  FRINGE_RETURN_IF_ERROR(base::CheckStructure(path, *text, {16}));
  nlohmann::json j = nlohmann::json::parse(*text, nullptr, false);  // a byte-order mark is skipped
  if (j.is_discarded() || !j.is_object()) return Status::BadInput(path + ": not a JSON object");
  if (!j.contains("taylor_coefficient"))
    return Status::BadInput(path + ": not a py-OCamCalib model (no taylor_coefficient)");
  auto numbers = [&](const nlohmann::json& a, const char* key, size_t lo, size_t hi, std::vector<double>* out) -> Status {
    if (!a.is_array() || a.size() < lo || a.size() > hi)
      return Status::BadInput(path + ": " + key + ": expected " + std::to_string(lo) + " to " + std::to_string(hi) + " numbers");
    out->clear();
    for (const auto& v : a) {
      if (!v.is_number() || !std::isfinite(v.get<double>())) return Status::BadInput(path + ": " + key + ": not a finite number");
      out->push_back(v.get<double>());
    }
    return Status::Ok();
  };
  for (const char* k : {"taylor_coefficient", "distortion_center", "stretch_matrix"})
    if (!j.contains(k)) return Status::BadInput(path + ": missing \"" + k + "\" (is it py-OCamCalib's calibration JSON?)");
  std::vector<double> taylor, centre, s0, s1;
  FRINGE_RETURN_IF_ERROR(numbers(j["taylor_coefficient"], "taylor_coefficient", 2, 16, &taylor));
  FRINGE_RETURN_IF_ERROR(numbers(j["distortion_center"], "distortion_center", 2, 2, &centre));
  const auto& sm = j["stretch_matrix"];
  if (!sm.is_array() || sm.size() != 2) return Status::BadInput(path + ": stretch_matrix: expected [[c, d], [e, 1]]");
  FRINGE_RETURN_IF_ERROR(numbers(sm[0], "stretch_matrix", 2, 2, &s0));
  FRINGE_RETURN_IF_ERROR(numbers(sm[1], "stretch_matrix", 2, 2, &s1));
  const double c = s0[0], d = s0[1], e = s1[0];
  if (!(std::abs(c) > 1e-6)) return Status::BadInput(path + ": stretch_matrix: c must not be 0");
  // Its (x, y) = column, row with (col, row) = [[c, d], [e, 1]]·(x'', y'') + centre: in the
  // toolbox's (row, col) order the matrix is [[1, e], [d, c]]; with the sensor plane scaled by c
  // it is [[1/c, e/c], [d/c, 1]], and f_toolbox(ρ) = −c·f_py(ρ/c) (its axis +z is ours, −z_t).
  TaylorOmniCamera cam;
  cam.xc = centre[0];
  cam.yc = centre[1];
  cam.c = 1 / c;
  cam.d = e / c;
  cam.e = d / c;
  cam.poly.resize(taylor.size());
  for (size_t i = 0; i < taylor.size(); ++i) cam.poly[i] = -taylor[i] * std::pow(c, 1.0 - static_cast<double>(i));
  // The file has no image size: the smallest image that holds the centre symmetrically, unless given.
  if (j.contains("image_size") && j["image_size"].is_array() && j["image_size"].size() == 2 &&
      j["image_size"][0].is_number_integer() && j["image_size"][1].is_number_integer()) {
    cam.height = j["image_size"][0].get<int>();
    cam.width = j["image_size"][1].get<int>();
  } else {
    cam.width = static_cast<int>(std::ceil(2 * cam.xc + 1));
    cam.height = static_cast<int>(std::ceil(2 * cam.yc + 1));
  }
  FRINGE_RETURN_IF_ERROR(Finish(path, &cam));
  return cam;
}

Status ReadOmniNode(const cv::FileNode& root, const std::string& where, TaylorOmniCamera* out) {
  TaylorOmniCamera cam;
  auto list = [&](const char* key, size_t lo, size_t hi, std::vector<double>* out) -> Status {
    const cv::FileNode n = root[key];
    if (n.empty() || !n.isSeq() || n.size() < lo || n.size() > hi)
      return Status::BadInput(where + key + ": expected a list of " + std::to_string(lo) + " to " + std::to_string(hi) +
                              " numbers");
    out->clear();
    for (const auto& v : n) {
      if (!v.isReal() && !v.isInt()) return Status::BadInput(where + key + ": not a number");
      out->push_back(static_cast<double>(v));
    }
    return Status::Ok();
  };
  for (const char* k : {"image_width", "image_height"})
    if (root[k].empty() || !root[k].isInt()) return Status::BadInput(where + k + ": missing or not a whole number");
  cam.width = static_cast<int>(root["image_width"]);
  cam.height = static_cast<int>(root["image_height"]);
  std::vector<double> centre, affine, range;
  FRINGE_RETURN_IF_ERROR(list("center", 2, 2, &centre));
  FRINGE_RETURN_IF_ERROR(list("affine", 3, 3, &affine));
  FRINGE_RETURN_IF_ERROR(list("taylor", 2, 16, &cam.poly));
  cam.xc = centre[0], cam.yc = centre[1];
  cam.c = affine[0], cam.d = affine[1], cam.e = affine[2];
  if (!root["inverse"].empty()) {
    FRINGE_RETURN_IF_ERROR(list("inverse", 1, kMaxCount, &cam.inverse));
    FRINGE_RETURN_IF_ERROR(list("inverse_theta_range", 2, 2, &range));
    cam.inverse_theta_min = range[0], cam.inverse_theta_max = range[1];
    if (!(range[0] < range[1])) return Status::BadInput(where + "inverse_theta_range: must be [min, max] with min < max");
    const cv::FileNode e = root["inverse_max_error_px"];
    if (!e.empty() && !e.isReal() && !e.isInt()) return Status::BadInput(where + "inverse_max_error_px: not a number");
    cam.inverse_max_error_px = e.empty() ? 0 : static_cast<double>(e);
  }
  std::string why;
  if (!cam.Check(&why)) return Status::BadInput(where + why);
  if (cam.inverse.empty()) {
    const Status s = cam.FitInverse();
    if (!s.ok()) return Status::BadInput(where + s.message());
  }
  *out = std::move(cam);
  return Status::Ok();
}

Status WriteOmniNode(cv::FileStorage& fs, const TaylorOmniCamera& camera) {
  TaylorOmniCamera cam = camera;
  std::string why;
  if (!cam.Check(&why)) return Status::InvalidArgument("omni model: " + why);
  if (cam.inverse.empty()) FRINGE_RETURN_IF_ERROR(cam.FitInverse());
  fs << "model" << "taylor-omni";
  fs << "image_width" << cam.width << "image_height" << cam.height;
  fs << "center" << std::vector<double>{cam.xc, cam.yc};
  fs << "affine" << std::vector<double>{cam.c, cam.d, cam.e};
  fs << "taylor" << cam.poly;
  fs << "inverse" << cam.inverse;
  fs << "inverse_theta_range" << std::vector<double>{cam.inverse_theta_min, cam.inverse_theta_max};
  fs << "inverse_max_error_px" << cam.inverse_max_error_px;
  return Status::Ok();
}

base::StatusOr<TaylorOmniCamera> ReadOmniYaml(const std::string& path) {
  TaylorOmniCamera cam;
  FRINGE_RETURN_IF_ERROR(ReadStorage(path, [&](const cv::FileNode& root) -> Status {
    if (root["model"].empty() || !root["model"].isString() || static_cast<std::string>(root["model"]) != "taylor-omni")
      return Status::BadInput("model: expected \"taylor-omni\" (is it an omni calibration?)");
    return ReadOmniNode(root, "", &cam);
  }));
  return cam;
}

Status WriteOmniYaml(const std::string& path, const TaylorOmniCamera& camera, const ExtraNodes& extra) {
  TaylorOmniCamera cam = camera;
  std::string why;
  if (!cam.Check(&why)) return Status::InvalidArgument("omni model: " + why);
  if (cam.inverse.empty()) FRINGE_RETURN_IF_ERROR(cam.FitInverse());
  Status written;
  FRINGE_RETURN_IF_ERROR(WriteStorage(path, [&](cv::FileStorage& fs) {
    written = WriteOmniNode(fs, cam);
    if (extra) extra(fs);
  }));
  return written;
}

base::StatusOr<TaylorOmniCamera> ReadOmniCalibration(const std::string& path) {
  auto text = base::ReadTextFile(path, 16u << 20);
  if (!text.ok()) return text.status();
  // The format from the text: JSON (after an optional UTF-8 byte-order mark) is py-OCamCalib's,
  // whatever its top level; YAML is ours; anything else OCamCalib's calib_results.txt.
  const size_t bom = text->compare(0, 3, "\xEF\xBB\xBF") == 0 ? 3 : 0;
  const size_t first = text->find_first_not_of(" \t\r\n", bom);
  const char c = first == std::string::npos ? 0 : (*text)[first];
  if (c == '{' || c == '[') {
    if (c == '[') return Status::BadInput(path + ": a JSON array; a py-OCamCalib model is a JSON object");
    return ReadPyOcamCalibJson(path);
  }
  if (text->find("taylor-omni") != std::string::npos) return ReadOmniYaml(path);
  if (text->find("%YAML") != std::string::npos)
    return Status::BadInput(path + ": not an omni calibration (no model: taylor-omni, no taylor_coefficient)");
  return ReadOcamCalibResults(path);
}

}  // namespace fringe::geometry
