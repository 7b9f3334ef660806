#include "core/geometry/sensor.h"

#include <filesystem>
#include <memory>

#include "core/geometry/omni_io.h"

namespace fringe::geometry {
namespace {

using base::Status;

// A camera rig holds at most this many cameras (bounds what a file can make us allocate).
constexpr size_t kMaxCameras = 64;

template <class... F>
struct Overload : F... {
  using F::operator()...;
};
template <class... F>
Overload(F...) -> Overload<F...>;

Status ReadNumber(const cv::FileNode& node, const char* key, const std::string& where, double* out) {
  const cv::FileNode n = node[key];
  if (n.empty()) return Status::BadInput(where + key + ": missing");
  if (!n.isReal() && !n.isInt()) return Status::BadInput(where + key + ": expected a number");
  *out = static_cast<double>(n);
  if (!std::isfinite(*out)) return Status::BadInput(where + key + ": not finite");
  return Status::Ok();
}

Status ReadSize(const cv::FileNode& node, const std::string& where, int* w, int* h) {
  for (const char* k : {"image_width", "image_height"})
    if (node[k].empty() || !node[k].isInt()) return Status::BadInput(where + k + ": missing or not a whole number");
  *w = static_cast<int>(node["image_width"]);
  *h = static_cast<int>(node["image_height"]);
  if (*w < 1 || *h < 1 || *w > kMaxImageSide || *h > kMaxImageSide)
    return Status::BadInput(where + "image_width/image_height: " + std::to_string(*w) + "x" + std::to_string(*h) +
                            " is not an image size (1 to " + std::to_string(kMaxImageSide) + ")");
  return Status::Ok();
}

// A camera node: `model:` (default pinhole) and the lens's own fields.
Status ReadLensNode(const cv::FileNode& node, const std::string& where, Lens* lens) {
  if (!node.isMap()) return Status::BadInput(where.substr(0, where.size() - 1) + ": expected a map of the camera's fields");
  std::string model = "pinhole";
  if (!node["model"].empty()) {
    if (!node["model"].isString()) return Status::BadInput(where + "model: expected a name");
    model = static_cast<std::string>(node["model"]);
  }
  if (model == "pinhole") {
    PinholeCamera cam;
    FRINGE_RETURN_IF_ERROR(ReadPinholeNode(node, where, &cam));
    *lens = cam;
  } else if (model == "taylor-omni") {
    TaylorOmniCamera cam;
    FRINGE_RETURN_IF_ERROR(ReadOmniNode(node, where, &cam));
    *lens = std::move(cam);
  } else if (model == "equidistant-fisheye") {
    EquidistantFisheye cam;
    FRINGE_RETURN_IF_ERROR(ReadSize(node, where, &cam.width, &cam.height));
    double max_theta_deg = 0;
    FRINGE_RETURN_IF_ERROR(ReadNumber(node, "cx", where, &cam.xc));
    FRINGE_RETURN_IF_ERROR(ReadNumber(node, "cy", where, &cam.yc));
    FRINGE_RETURN_IF_ERROR(ReadNumber(node, "px_per_rad", where, &cam.k));
    FRINGE_RETURN_IF_ERROR(ReadNumber(node, "max_theta_deg", where, &max_theta_deg));
    cam.max_theta = max_theta_deg * M_PI / 180;
    *lens = cam;
  } else if (model == "unified") {
    CatadioptricUnified cam;
    FRINGE_RETURN_IF_ERROR(ReadSize(node, where, &cam.width, &cam.height));
    double min_theta_deg = 0;
    FRINGE_RETURN_IF_ERROR(ReadNumber(node, "fx", where, &cam.fx));
    FRINGE_RETURN_IF_ERROR(ReadNumber(node, "fy", where, &cam.fy));
    FRINGE_RETURN_IF_ERROR(ReadNumber(node, "cx", where, &cam.cx));
    FRINGE_RETURN_IF_ERROR(ReadNumber(node, "cy", where, &cam.cy));
    FRINGE_RETURN_IF_ERROR(ReadNumber(node, "xi", where, &cam.xi));
    FRINGE_RETURN_IF_ERROR(ReadNumber(node, "min_theta_deg", where, &min_theta_deg));
    cam.min_theta = min_theta_deg * M_PI / 180;
    *lens = cam;
  } else {
    return Status::BadInput(where + "model: unknown lens \"" + model +
                            "\" (pinhole, taylor-omni, equidistant-fisheye, unified)");
  }
  std::string why;
  if (!CheckLens(*lens, &why)) return Status::BadInput(where + why);
  return Status::Ok();
}

Status WriteLensNode(cv::FileStorage& fs, const Lens& lens) {
  return std::visit(Overload{[&](const PinholeCamera& c) {
                               fs << "model" << "pinhole";
                               WritePinholeNode(fs, c);
                               return Status::Ok();
                             },
                             [&](const TaylorOmniCamera& c) { return WriteOmniNode(fs, c); },
                             [&](const EquidistantFisheye& c) {
                               fs << "model" << "equidistant-fisheye" << "image_width" << c.width << "image_height"
                                  << c.height << "cx" << c.xc << "cy" << c.yc << "px_per_rad" << c.k << "max_theta_deg"
                                  << c.max_theta * 180 / M_PI;
                               return Status::Ok();
                             },
                             [&](const CatadioptricUnified& c) {
                               fs << "model" << "unified" << "image_width" << c.width << "image_height" << c.height
                                  << "fx" << c.fx << "fy" << c.fy << "cx" << c.cx << "cy" << c.cy << "xi" << c.xi
                                  << "min_theta_deg" << c.min_theta * 180 / M_PI;
                               return Status::Ok();
                             }},
                    lens);
}

// A file without `sensor:`: camera / projector / projector_from_camera read as `kind`.
Status ReadLegacy(const cv::FileNode& root, SensorKind kind, SensorCalibration* out) {
  if (root["camera"].empty()) return Status::BadInput("camera: missing (not a sensor calibration: no sensor: key either)");
  if (root["projector"].empty())
    return Status::BadInput("projector: missing (not a rig calibration: no sensor: key either)");
  PinholeCamera a, b;
  Rigid3 b_from_a;
  FRINGE_RETURN_IF_ERROR(ReadPinholeNode(root["camera"], "camera.", &a));
  FRINGE_RETURN_IF_ERROR(ReadPinholeNode(root["projector"], "projector.", &b));
  FRINGE_RETURN_IF_ERROR(ReadPoseNode(root, "projector_from_camera", "", &b_from_a));
  *out = kind == SensorKind::kCameraRig ? SensorCalibration::FromStereo({a, b, b_from_a})
                                        : SensorCalibration::FromRig({a, b, b_from_a});
  return Status::Ok();
}

Status ReadTyped(const cv::FileNode& root, SensorKind kind, SensorCalibration* out) {
  SensorCalibration s;
  s.kind = kind;
  if (kind == SensorKind::kCameraProjector) {
    if (root["camera"].empty()) return Status::BadInput("camera: missing (a camera-projector sensor has one camera)");
    if (root["projector"].empty()) return Status::BadInput("projector: missing (a camera-projector sensor needs it)");
    SensorCamera cam;
    cam.name = "camera";
    FRINGE_RETURN_IF_ERROR(ReadLensNode(root["camera"], "camera.", &cam.lens));
    s.cameras.push_back(std::move(cam));
    s.has_projector = true;
    FRINGE_RETURN_IF_ERROR(ReadPinholeNode(root["projector"], "projector.", &s.projector));
    FRINGE_RETURN_IF_ERROR(ReadPoseNode(root, "projector_from_camera", "", &s.projector_from_reference));
  } else {
    const cv::FileNode cams = root["cameras"];
    if (cams.empty()) return Status::BadInput("cameras: missing (a camera-rig sensor lists its cameras)");
    if (!cams.isSeq()) return Status::BadInput("cameras: expected a list of cameras");
    // The list's length comes from the file: bounded before anything is allocated for it.
    if (cams.size() < 1 || cams.size() > kMaxCameras)
      return Status::BadInput("cameras: " + std::to_string(cams.size()) + " cameras (1 to " +
                              std::to_string(kMaxCameras) + ")");
    for (size_t i = 0; i < cams.size(); ++i) {
      const std::string where = "cameras[" + std::to_string(i) + "].";
      const cv::FileNode c = cams[static_cast<int>(i)];
      SensorCamera cam;
      FRINGE_RETURN_IF_ERROR(ReadLensNode(c, where, &cam.lens));
      if (!c["name"].empty()) {
        if (!c["name"].isString()) return Status::BadInput(where + "name: expected a text");
        cam.name = static_cast<std::string>(c["name"]);
      } else {
        cam.name = "camera " + std::to_string(i);
      }
      if (!c["camera_from_reference"].empty())
        FRINGE_RETURN_IF_ERROR(ReadPoseNode(c, "camera_from_reference", where, &cam.camera_from_reference));
      else if (i > 0)
        return Status::BadInput(where + "camera_from_reference: missing (every camera after the first needs its pose)");
      s.cameras.push_back(std::move(cam));
    }
    if (!root["projector"].empty()) {
      s.has_projector = true;
      FRINGE_RETURN_IF_ERROR(ReadPinholeNode(root["projector"], "projector.", &s.projector));
      FRINGE_RETURN_IF_ERROR(ReadPoseNode(root, "projector_from_reference", "", &s.projector_from_reference));
    }
  }
  *out = std::move(s);
  return Status::Ok();
}

bool LooksLikeOldStereo(const std::string& path, const cv::FileNode& root) {
  return !root["stereo_rms_px"].empty() || std::filesystem::path(path).filename() == "stereo.yaml";
}

base::StatusOr<SensorCalibration> Read(const std::string& path, const SensorKind* needed) {
  SensorCalibration out;
  Status s = ReadStorage(path, [&](const cv::FileNode& root) -> Status {
    const cv::FileNode k = root["sensor"];
    if (k.empty()) {
      const SensorKind kind = needed ? *needed
                                     : (LooksLikeOldStereo(path, root) ? SensorKind::kCameraRig
                                                                       : SensorKind::kCameraProjector);
      FRINGE_RETURN_IF_ERROR(ReadLegacy(root, kind, &out));
    } else {
      if (!k.isString()) return Status::BadInput("sensor: expected a kind's name");
      auto kind = ParseSensorKind(static_cast<std::string>(k));
      if (!kind.ok()) return kind.status();
      FRINGE_RETURN_IF_ERROR(ReadTyped(root, *kind, &out));
    }
    std::string why;
    if (!out.Check(&why)) return Status::BadInput(why);
    return Status::Ok();
  });
  if (!s.ok()) return s;
  if (needed && out.kind != *needed)
    return Status::InvalidArgument(path + ": is a " + out.Describe() + "; this needs a " + SensorKindName(*needed) +
                                   " calibration");
  return out;
}

}  // namespace

const std::vector<SensorKindInfo>& SensorKinds() {
  static const std::vector<SensorKindInfo> kinds = {
      {SensorKind::kCameraProjector, "camera-projector", "Camera + projector",
       "one camera (any lens) and a calibrated projector: phase shifting, Gray code, colour"},
      {SensorKind::kCameraRig, "camera-rig", "Camera rig",
       "N cameras with their poses and an optional projector; two cameras without one match by phase (stereo)"},
  };
  return kinds;
}

const char* SensorKindName(SensorKind kind) {
  for (const auto& k : SensorKinds())
    if (k.kind == kind) return k.name;
  return "unknown";
}

base::StatusOr<SensorKind> ParseSensorKind(const std::string& name) {
  std::string known;
  for (const auto& k : SensorKinds()) {
    if (name == k.name) return k.kind;
    known += (known.empty() ? "" : ", ") + std::string(k.name);
  }
  return Status::BadInput("sensor: unknown kind \"" + name + "\" (" + known + ")");
}

const char* LensName(const Lens& lens) {
  return std::visit(Overload{[](const PinholeCamera&) { return "pinhole"; },
                             [](const TaylorOmniCamera&) { return "taylor-omni"; },
                             [](const EquidistantFisheye&) { return "equidistant-fisheye"; },
                             [](const CatadioptricUnified&) { return "unified"; }},
                    lens);
}

cv::Size LensSize(const Lens& lens) {
  return std::visit(Overload{[](const PinholeCamera& c) { return cv::Size(c.width, c.height); },
                             [](const CameraModel& c) { return c.ImageSize(); }},
                    lens);
}

bool CheckLens(const Lens& lens, std::string* why) {
  auto fail = [&](const std::string& w) {
    if (why) *why = w;
    return false;
  };
  return std::visit(
      Overload{[&](const PinholeCamera& c) { return c.Check(why); },
               [&](const TaylorOmniCamera& c) { return c.Check(why); },
               [&](const EquidistantFisheye& c) {
                 if (c.width < 1 || c.height < 1 || c.width > kMaxImageSide || c.height > kMaxImageSide)
                   return fail("image_width/image_height: not an image size");
                 if (!(c.k > 0)) return fail("px_per_rad: must be positive");
                 if (!(c.max_theta > 0 && c.max_theta <= M_PI)) return fail("max_theta_deg: must be in (0, 180]");
                 if (!(c.xc >= 0 && c.xc < c.width && c.yc >= 0 && c.yc < c.height))
                   return fail("cx/cy: the centre lies outside the image");
                 return true;
               },
               [&](const CatadioptricUnified& c) {
                 if (c.width < 1 || c.height < 1 || c.width > kMaxImageSide || c.height > kMaxImageSide)
                   return fail("image_width/image_height: not an image size");
                 if (!(c.fx > 0 && c.fy > 0)) return fail("fx/fy: must be positive");
                 if (!(c.xi >= 0 && c.xi <= 10)) return fail("xi: must be in [0, 10]");
                 if (!(c.min_theta >= 0 && c.min_theta < M_PI)) return fail("min_theta_deg: must be in [0, 180)");
                 if (!(c.cx >= 0 && c.cx < c.width && c.cy >= 0 && c.cy < c.height))
                   return fail("cx/cy: the centre lies outside the image");
                 return true;
               }},
      lens);
}

std::unique_ptr<CameraModel> SensorCamera::Model() const {
  return std::visit(Overload{[](const PinholeCamera& c) -> std::unique_ptr<CameraModel> {
                               return std::make_unique<PinholeModel>(c);
                             },
                             [](const auto& c) -> std::unique_ptr<CameraModel> {
                               return std::make_unique<std::decay_t<decltype(c)>>(c);
                             }},
                    lens);
}

SensorCalibration SensorCalibration::FromRig(const RigCalibration& rig) {
  SensorCalibration s;
  s.kind = SensorKind::kCameraProjector;
  s.cameras.push_back({"camera", rig.camera, Rigid3()});
  s.has_projector = true;
  s.projector = rig.projector;
  s.projector_from_reference = rig.projector_from_camera;
  return s;
}

SensorCalibration SensorCalibration::FromStereo(const StereoPair& pair) {
  SensorCalibration s;
  s.kind = SensorKind::kCameraRig;
  s.cameras.push_back({"left", pair.left, Rigid3()});
  s.cameras.push_back({"right", pair.right, pair.right_from_left});
  return s;
}

bool SensorCalibration::Check(std::string* why) const {
  auto fail = [&](const std::string& w) {
    if (why) *why = w;
    return false;
  };
  if (kind == SensorKind::kCameraProjector && cameras.size() != 1)
    return fail("cameras: a camera-projector sensor has exactly one camera, not " + std::to_string(cameras.size()));
  if (kind == SensorKind::kCameraProjector && !has_projector)
    return fail("projector: missing (a camera-projector sensor needs it)");
  if (cameras.empty()) return fail("cameras: none");
  if (cameras.size() > kMaxCameras) return fail("cameras: more than " + std::to_string(kMaxCameras));
  const bool one = kind == SensorKind::kCameraProjector;
  std::string w;
  for (size_t i = 0; i < cameras.size(); ++i) {
    const std::string where = one ? "camera." : "cameras[" + std::to_string(i) + "].";
    if (!CheckLens(cameras[i].lens, &w)) return fail(where + w);
    if (i == 0 && (!cameras[0].camera_from_reference.rotation.isIdentity(1e-12) ||
                   !cameras[0].camera_from_reference.translation.isZero(1e-12)))
      return fail(where + "camera_from_reference: the first camera's frame is the rig's (identity)");
    if (i > 0 && !CheckPose(cameras[i].camera_from_reference, true, &w))
      return fail(where + "camera_from_reference: " + w);
  }
  if (has_projector) {
    if (!projector.Check(&w)) return fail("projector." + w);
    if (!CheckPose(projector_from_reference, true, &w))
      return fail(std::string(one ? "projector_from_camera: " : "projector_from_reference: ") + w);
  }
  return true;
}

std::string SensorCalibration::Describe() const {
  auto lens = [](const SensorCamera& c) {
    const cv::Size s = LensSize(c.lens);
    return std::string(LensName(c.lens)) + " " + std::to_string(s.width) + "x" + std::to_string(s.height);
  };
  std::string out = std::string(KindName()) + " calibration (";
  if (kind == SensorKind::kCameraProjector) {
    out += lens(cameras.at(0));
  } else {
    out += std::to_string(cameras.size()) + (cameras.size() == 1 ? " camera: " : " cameras: ");
    for (size_t i = 0; i < cameras.size(); ++i) out += (i ? ", " : "") + lens(cameras[i]);
  }
  if (has_projector)
    out += " + projector " + std::to_string(projector.width) + "x" + std::to_string(projector.height);
  else
    out += ", no projector";
  return out + ")";
}

base::StatusOr<RigCalibration> SensorCalibration::CameraProjector() const {
  if (kind != SensorKind::kCameraProjector)
    return Status::InvalidArgument("a " + Describe() + " is not a camera-projector calibration");
  const PinholeCamera* pin = cameras.at(0).Pinhole();
  if (!pin)
    return Status::InvalidArgument(std::string("the camera's lens is ") + LensName(cameras[0].lens) +
                                   ": this needs a pinhole camera");
  return RigCalibration{*pin, projector, projector_from_reference};
}

base::StatusOr<StereoPair> SensorCalibration::Stereo(int a, int b) const {
  if (kind != SensorKind::kCameraRig)
    return Status::InvalidArgument("a " + Describe() + " is not a camera rig: two cameras need a camera-rig calibration");
  const int n = static_cast<int>(cameras.size());
  if (a < 0 || b < 0 || a >= n || b >= n || a == b)
    return Status::InvalidArgument("a " + Describe() + " has no camera pair " + std::to_string(a) + ", " +
                                   std::to_string(b) + " (two cameras needed)");
  const PinholeCamera* l = cameras[a].Pinhole();
  const PinholeCamera* r = cameras[b].Pinhole();
  if (!l || !r)
    return Status::InvalidArgument("cameras[" + std::to_string(l ? b : a) + "]: the lens is " +
                                   LensName(cameras[l ? b : a].lens) + ": stereo matching needs pinhole cameras");
  return StereoPair{*l, *r, cameras[b].camera_from_reference * cameras[a].camera_from_reference.Inverse()};
}

base::StatusOr<SensorCalibration> ReadSensorCalibration(const std::string& path) { return Read(path, nullptr); }

base::StatusOr<SensorCalibration> ReadSensorCalibration(const std::string& path, SensorKind kind) {
  return Read(path, &kind);
}

base::Status WriteSensorCalibration(const std::string& path, const SensorCalibration& given, const ExtraNodes& extra) {
  std::string why;
  if (!given.Check(&why)) return Status::InvalidArgument(path + ": " + why);
  // A Taylor lens is written with its inverse polynomial: fitted here, before anything is written.
  SensorCalibration sensor = given;
  for (auto& c : sensor.cameras)
    if (auto* t = std::get_if<TaylorOmniCamera>(&c.lens); t && t->inverse.empty())
      FRINGE_RETURN_IF_ERROR(t->FitInverse().WithContext(path + ": " + c.name));
  Status written;
  FRINGE_RETURN_IF_ERROR(WriteStorage(path, [&](cv::FileStorage& fs) {
    fs << "sensor" << sensor.KindName();
    fs << "units" << "mm";
    if (sensor.kind == SensorKind::kCameraProjector) {
      fs << "camera" << "{";
      if (const PinholeCamera* p = sensor.cameras[0].Pinhole())
        WritePinholeNode(fs, *p);  // the old layout (no model: key), which older readers take
      else
        written = WriteLensNode(fs, sensor.cameras[0].lens);
      fs << "}";
      fs << "projector" << "{";
      WritePinholeNode(fs, sensor.projector);
      fs << "}";
      WritePoseNode(fs, "projector_from_camera", sensor.projector_from_reference);
    } else {
      fs << "cameras" << "[";
      for (size_t i = 0; i < sensor.cameras.size() && written.ok(); ++i) {
        fs << "{" << "name" << sensor.cameras[i].name;
        written = WriteLensNode(fs, sensor.cameras[i].lens);
        WritePoseNode(fs, "camera_from_reference", sensor.cameras[i].camera_from_reference);
        fs << "}";
      }
      fs << "]";
      if (sensor.has_projector) {
        fs << "projector" << "{";
        WritePinholeNode(fs, sensor.projector);
        fs << "}";
        WritePoseNode(fs, "projector_from_reference", sensor.projector_from_reference);
      }
    }
    if (extra) extra(fs);
  }));
  return written;
}

base::StatusOr<RigCalibration> ReadRigCalibration(const std::string& path) {
  auto sensor = ReadSensorCalibration(path, SensorKind::kCameraProjector);
  if (!sensor.ok()) return sensor.status();
  auto rig = sensor->CameraProjector();
  if (!rig.ok()) return rig.status().WithContext(path);
  return *rig;
}

base::Status WriteRigCalibration(const std::string& path, const RigCalibration& rig, const ExtraNodes& extra) {
  return WriteSensorCalibration(path, SensorCalibration::FromRig(rig), extra);
}

}  // namespace fringe::geometry
