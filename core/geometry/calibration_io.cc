#include "core/geometry/calibration_io.h"

#include <filesystem>
#include <opencv2/core/persistence.hpp>

#include "core/base/structure_check.h"
#include "core/base/atomic_file.h"

namespace fringe::geometry {
namespace {

using base::Status;

}  // namespace

Status ReadMatrixNode(const cv::FileNode& parent, const std::string& name, int rows, int cols,
                      cv::Mat* out, const std::string& where) {
  const cv::FileNode node = parent[name];
  if (node.empty()) return Status::BadInput(where + name + ": missing");
  // The header's size is untrusted: OpenCV would allocate rows × cols before reading the data.
  if (node.isMap()) {
    const cv::FileNode r = node["rows"], c = node["cols"], d = node["data"];
    if (!r.isInt() || !c.isInt()) return Status::BadInput(where + name + ": rows/cols: expected integers");
    const long long nr = static_cast<int>(r), nc = static_cast<int>(c);
    if (nr < 0 || nc < 0 || nr * nc > 4096 || (rows > 0 && (nr != rows || nc != cols)))
      return Status::BadInput(where + name + ": " +
                              (rows > 0 ? "expected " + std::to_string(rows) + "x" + std::to_string(cols) + ", got "
                                        : std::string("too large: ")) +
                              std::to_string(nr) + "x" + std::to_string(nc));
    if (!d.isSeq() || static_cast<long long>(d.size()) != nr * nc)
      return Status::BadInput(where + name + ": data: expected " + std::to_string(nr * nc) + " numbers");
  }
  cv::Mat m;
  try {
    node >> m;
  } catch (const cv::Exception&) {
    return Status::BadInput(where + name + ": not a matrix (expected !!opencv-matrix)");
  }
  if (m.empty()) return Status::BadInput(where + name + ": not a matrix (expected !!opencv-matrix)");
  // Geometry is real-valued: an integer type would read silently changed (fx 1523.7 as 8-bit 255).
  if (m.depth() != CV_32F && m.depth() != CV_64F) {
    const std::string dt = node.isMap() && node["dt"].isString() ? static_cast<std::string>(node["dt"]) : "?";
    return Status::BadInput(where + name + ".dt: '" + dt + "' is an integer type; a calibration's matrices are " +
                            "f (float) or d (double)");
  }
  m.convertTo(m, CV_64F);
  if (rows > 0 && cols > 0 && (m.rows != rows || m.cols != cols)) {
    return Status::BadInput(where + name + ": expected " + std::to_string(rows) + "x" +
                            std::to_string(cols) + ", got " + std::to_string(m.rows) + "x" +
                            std::to_string(m.cols));
  }
  for (int i = 0; i < m.rows * m.cols; ++i) {
    if (!std::isfinite(m.at<double>(i))) return Status::BadInput(where + name + ": not finite");
  }
  *out = m;
  return Status::Ok();
}

namespace {

Status ReadInt(const cv::FileNode& parent, const std::string& name, int* value,
               const std::string& where) {
  const cv::FileNode node = parent[name];
  if (node.empty()) return Status::BadInput(where + name + ": missing");
  if (!node.isInt()) return Status::BadInput(where + name + ": expected an integer");
  *value = static_cast<int>(node);
  return Status::Ok();
}

}  // namespace

Status ReadPinholeNode(const cv::FileNode& node, const std::string& where, PinholeCamera* cam) {
  FRINGE_RETURN_IF_ERROR(ReadInt(node, "image_width", &cam->width, where));
  FRINGE_RETURN_IF_ERROR(ReadInt(node, "image_height", &cam->height, where));
  cv::Mat k;
  FRINGE_RETURN_IF_ERROR(ReadMatrixNode(node, "camera_matrix", 3, 3, &k, where));
  cam->fx = k.at<double>(0, 0);
  cam->skew = k.at<double>(0, 1);
  cam->cx = k.at<double>(0, 2);
  cam->fy = k.at<double>(1, 1);
  cam->cy = k.at<double>(1, 2);
  if (k.at<double>(1, 0) != 0 || k.at<double>(2, 0) != 0 || k.at<double>(2, 1) != 0 ||
      k.at<double>(2, 2) != 1) {
    return Status::BadInput(where + "camera_matrix: not of the form [fx s cx; 0 fy cy; 0 0 1]");
  }
  cam->distortion = {0, 0, 0, 0, 0};
  if (!node["distortion_coefficients"].empty()) {
    cv::Mat d;
    FRINGE_RETURN_IF_ERROR(ReadMatrixNode(node, "distortion_coefficients", 0, 0, &d, where));
    const int n = d.rows * d.cols;
    if (n != 4 && n != 5 && n != 0) {
      // Extra rational/thin-prism terms must be zero: the model has k1,k2,p1,p2,k3.
      for (int i = 5; i < n; ++i) {
        if (d.at<double>(i) != 0.0) {
          return Status::BadInput(where + "distortion_coefficients: " + std::to_string(n) +
                                  " coefficients with non-zero terms beyond k3 are not supported");
        }
      }
    }
    for (int i = 0; i < std::min(n, 5); ++i) cam->distortion[i] = d.at<double>(i);
  }
  std::string why;
  if (!cam->Check(&why)) return Status::BadInput(where + why);
  return Status::Ok();
}

void WritePinholeNode(cv::FileStorage& fs, const PinholeCamera& cam) {
  fs << "image_width" << cam.width << "image_height" << cam.height;
  fs << "camera_matrix" << cam.CameraMatrix();
  fs << "distortion_coefficients" << cam.DistortionCoefficients();
}

Status ReadPoseNode(const cv::FileNode& parent, const std::string& name, const std::string& where, Rigid3* pose) {
  const cv::FileNode node = parent[name];
  if (node.empty()) return Status::BadInput(where + name + ": missing");
  cv::Mat r, t;
  FRINGE_RETURN_IF_ERROR(ReadMatrixNode(node, "rotation", 3, 3, &r, where + name + "."));
  FRINGE_RETURN_IF_ERROR(ReadMatrixNode(node, "translation", 3, 1, &t, where + name + "."));
  for (int i = 0; i < 3; ++i) {
    pose->translation(i) = t.at<double>(i);
    for (int j = 0; j < 3; ++j) pose->rotation(i, j) = r.at<double>(i, j);
  }
  return Status::Ok();
}

void WritePoseNode(cv::FileStorage& fs, const std::string& name, const Rigid3& pose) {
  cv::Mat r(3, 3, CV_64F), t(3, 1, CV_64F);
  for (int i = 0; i < 3; ++i) {
    t.at<double>(i) = pose.translation(i);
    for (int j = 0; j < 3; ++j) r.at<double>(i, j) = pose.rotation(i, j);
  }
  fs << name << "{" << "rotation" << r << "translation" << t << "}";
}

bool CheckPose(const Rigid3& pose, bool baseline, std::string* why) {
  const double det = pose.rotation.determinant();
  if (!pose.rotation.allFinite() || !pose.translation.allFinite() || std::abs(det - 1.0) > 1e-6 ||
      (pose.rotation * pose.rotation.transpose() - Eigen::Matrix3d::Identity()).norm() > 1e-6) {
    if (why) *why = "rotation is not orthonormal";
    return false;
  }
  if (!(pose.translation.norm() <= 1e6)) {
    if (why) *why = "translation beyond 1 km (not in millimetres?)";
    return false;
  }
  if (baseline && pose.translation.norm() < 1e-9) {
    if (why) *why = "zero baseline, nothing can be triangulated";
    return false;
  }
  return true;
}

Status ReadStorage(const std::string& path, const std::function<Status(const cv::FileNode&)>& fn) {
  auto text = base::ReadTextFile(path, 16u << 20);
  if (!text.ok()) return text.status();
  if (text->find_first_not_of(" \t\r\n") == std::string::npos)
    return Status::BadInput(path + ": is empty (expected an OpenCV YAML/XML calibration)");
  // A text format: NUL bytes mean binary data, and OpenCV's parsers read past them (a crash).
  if (const size_t nul = text->find('\0'); nul != std::string::npos)
    return Status::BadInput(path + ": byte " + std::to_string(nul) + " is NUL: not a text file (expected an OpenCV "
                            "YAML/XML/JSON calibration)");
  // Depth, size, aliases and duplicate keys checked by parsers that never recurse (FileStorage's do).
  FRINGE_RETURN_IF_ERROR(base::CheckStructure(path, *text));
  try {
    cv::FileStorage fs(*text, cv::FileStorage::READ | cv::FileStorage::MEMORY | cv::FileStorage::FORMAT_AUTO);
    if (!fs.isOpened()) return Status::BadInput(path + ": cannot read as OpenCV YAML/XML/JSON");
    return fn(fs.root()).WithContext(path);
  } catch (const cv::Exception& e) {
    std::string what = e.err.empty() ? e.what() : e.err;
    return Status::BadInput(path + ": not a valid OpenCV YAML/XML/JSON file: " + what);
  } catch (const std::exception& e) {
    // OpenCV's parsers also throw standard exceptions on some malformed input (found by fuzzing:
    // std::length_error from a YAML key of negative length).
    return Status::BadInput(path + ": not a valid OpenCV YAML/XML/JSON file (" + e.what() + ")");
  }
}

Status WriteStorage(const std::string& path, const std::function<void(cv::FileStorage&)>& fn) {
  std::string text;
  try {
    cv::FileStorage fs(".yaml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY);
    if (!fs.isOpened()) return Status::IoError(path + ": cannot prepare the YAML output");
    fn(fs);
    text = fs.releaseAndGetString();
  } catch (const cv::Exception& e) {
    return Status::IoError(path + ": cannot write YAML: " + e.err);
  }
  return base::WriteTextFileAtomically(path, text);
}

bool RigCalibration::Check(std::string* why) const {
  std::string w;
  if (!camera.Check(&w)) {
    if (why) *why = "camera: " + w;
    return false;
  }
  if (!projector.Check(&w)) {
    if (why) *why = "projector: " + w;
    return false;
  }
  if (!CheckPose(projector_from_camera, true, &w)) {
    if (why) *why = "projector_from_camera: " + w;
    return false;
  }
  return true;
}

base::StatusOr<PinholeCamera> ReadCameraCalibration(const std::string& path) {
  PinholeCamera cam;
  Status s = ReadStorage(path, [&](const cv::FileNode& root) {
    return ReadPinholeNode(root, "", &cam);
  });
  if (!s.ok()) return s;
  return cam;
}

base::Status WriteCameraCalibration(const std::string& path, const PinholeCamera& camera, const ExtraNodes& extra) {
  return WriteStorage(path, [&](cv::FileStorage& fs) {
    WritePinholeNode(fs, camera);
    if (extra) extra(fs);
  });
}

}  // namespace fringe::geometry
