#include "core/devices/factory.h"

#include <cmath>
#include <filesystem>

#include "core/devices/aravis_camera.h"
#include "core/devices/aravis_fake.h"
#include "core/devices/folder_camera.h"
#include "core/devices/sync.h"
#include "core/devices/video_camera.h"
#include "core/devices/virtual_devices.h"

namespace fringe::devices {
using base::Status;

const std::vector<BackendInfo>& Backends() {
  static const std::vector<BackendInfo> table = {
      {"virtual", "Virtual scanner", "a scenario preset (fringe simulate --list)"},
      {"folder", "Image folder…", "a capture folder with sequence.json"},
      {"aravis", "GenICam camera", "an Aravis camera id (fringe devices)"},
      {"v4l2", "Webcam (V4L2)", "a video device node, /dev/videoN"},
  };
  return table;
}

std::vector<std::string> BackendNames() {
  std::vector<std::string> names;
  for (const auto& b : Backends()) names.emplace_back(b.name);
  return names;
}

bool DeviceOptions::Check(std::string* why) const {
  auto fail = [&](const std::string& w) {
    if (why) *why = w;
    return false;
  };
  bool known = false;
  for (const auto& b : Backends()) known |= backend == b.name;
  if (!known) return fail("device: unknown '" + backend + "' (virtual, folder, aravis, v4l2)");
  if (backend == "folder" && source.empty()) return fail("source: the folder device needs a capture folder");
  if ((backend == "aravis" || backend == "v4l2") && source.empty() && fake_scene.empty())
    return fail("source: the " + backend + " device needs a camera (fringe devices lists them)");
  // Negative = the preset's own value; anything else must be a number in range (NaN is not).
  auto unset_or = [](double v, double lo, double hi) { return v == -1 || (std::isfinite(v) && v >= lo && v <= hi); };
  if (!unset_or(noise_sigma, 0, 50)) return fail("noise_sigma: must be in [0, 50] DN");
  if (!(projector_gamma == -1 || (std::isfinite(projector_gamma) && projector_gamma > 0 && projector_gamma <= 5)))
    return fail("projector_gamma: must be in (0, 5]");
  if (!unset_or(ambient, 0, 1)) return fail("ambient: must be in [0, 1]");
  if (!std::isfinite(object_offset_mm) || std::abs(object_offset_mm) > 10000) return fail("object offset: within ±10000 mm");
  if (!projector.empty() && projector != "external") return fail("projector: unknown '" + projector + "' (external)");
  if (!(refresh_hz == 0 || (std::isfinite(refresh_hz) && refresh_hz >= 1 && refresh_hz <= 1000)))
    return fail("refresh_hz: must be 0 (not rounded) or in [1, 1000] Hz");
  if (projector_width < 0 || projector_height < 0 || projector_width > 16384 || projector_height > 16384)
    return fail("projector size: within 1..16384 pixels a side");
  if (!std::isfinite(fake_delay_ms) || fake_delay_ms < 0 || fake_delay_ms > 5000) return fail("fake_delay_ms: must be in [0, 5000]");
  if (camera.exposure_us && !std::isfinite(*camera.exposure_us)) return fail("exposure_us: must be a number");
  if (camera.gain && !std::isfinite(*camera.gain)) return fail("gain: must be a number");
  if (supersampling < 0 || supersampling > 8) return fail("supersampling: must be in [1, 8] (0 = the preset's)");
  if ((camera_width == 0) != (camera_height == 0) || camera_width < 0 || camera_height < 0 || camera_width > 16384 ||
      camera_height > 16384 || (camera_width > 0 && (camera_width < 16 || camera_height < 16)))
    return fail("camera size: 16..16384 pixels a side, both given (0 x 0 = the preset's)");
  if (!(std::abs(object_yaw_deg) <= 90) || !(std::abs(object_pitch_deg) <= 90)) return fail("object yaw/pitch: within ±90°");
  if (std::abs(object_yaw_deg) > 90 || std::abs(object_pitch_deg) > 90) return fail("object yaw/pitch: within ±90°");
  return true;
}

namespace {

// The options' changes to one camera's scenario. The object pose is given in the left (first)
// camera's frame about `pivot`; `camera_from_left` carries it into this camera's frame.
void ApplyVirtualOptions(const DeviceOptions& o, const Eigen::Vector3d& pivot, const geometry::Rigid3& camera_from_left,
                         sim::Scenario* sc) {
  if (o.object_offset_mm != 0 || o.object_yaw_deg != 0 || o.object_pitch_deg != 0) {
    const geometry::Rigid3 pose =
        sim::ObjectPose(pivot, o.object_yaw_deg, o.object_pitch_deg, Eigen::Vector3d(0, 0, o.object_offset_mm));
    sim::TransformScene(camera_from_left * pose * camera_from_left.Inverse(), &sc->scene);
  }
  if (o.noise_sigma >= 0) sc->render.noise_sigma = o.noise_sigma;
  if (o.projector_gamma > 0) sc->render.gamma = o.projector_gamma;
  if (o.ambient >= 0) sc->render.ambient = o.ambient;
  if (o.supersampling > 0) sc->render.supersampling = o.supersampling;
  if (o.camera_width > 0 && !sc->lens) sc->rig.camera = sc->rig.camera.ScaledTo(o.camera_width, o.camera_height);
}

Eigen::Vector3d Pivot(const sim::Scenario& sc) {
  return sc.scene.spheres.empty() ? Eigen::Vector3d(0, 0, 500) : sc.scene.spheres[0].center;
}

}  // namespace

base::StatusOr<sim::Scenario> VirtualScenario(const DeviceOptions& o) {
  auto sc = sim::MakePreset(o.source.empty() ? "plane500" : o.source);
  if (!sc.ok()) return sc.status();
  ApplyVirtualOptions(o, Pivot(*sc), geometry::Rigid3(), &*sc);
  return sc;
}

base::StatusOr<sim::StereoScenario> VirtualStereoScenario(const DeviceOptions& o) {
  auto st = sim::MakeStereoPreset(o.source);
  if (!st.ok()) return st.status();
  const Eigen::Vector3d pivot = Pivot(st->left);
  ApplyVirtualOptions(o, pivot, geometry::Rigid3(), &st->left);
  ApplyVirtualOptions(o, pivot, st->stereo.right_from_left, &st->right);
  st->stereo.left = st->left.rig.camera;
  st->stereo.right = st->right.rig.camera;
  return st;
}

namespace {

// A folder's own calibration.yaml, when it has one.
Status ReadFolderCalibration(const std::string& dir, DeviceDescription* d) {
  const std::string calib = (std::filesystem::path(dir) / "calibration.yaml").string();
  std::error_code ec;
  if (!std::filesystem::exists(calib, ec)) return Status::Ok();
  auto rig = geometry::ReadSensorCalibration(calib, geometry::SensorKind::kCameraProjector);
  if (!rig.ok()) return rig.status();
  d->rig = *rig;
  d->rig_source = calib;
  return Status::Ok();
}

void DescribeScenario(const sim::Scenario& sc, DeviceDescription* d) {
  d->description = "virtual scanner: " + sc.name;
  d->projector_width = sc.rig.projector.width;
  d->projector_height = sc.rig.projector.height;
  d->rig = sim::ScenarioSensor(sc);
  d->rig_source = "virtual scanner: " + sc.name;
  d->own_sequence = sc.sequence;
}

void DescribeFolder(const CaptureFolder& f, DeviceDescription* d) {
  d->description = "folder " + f.dir;
  d->projector_width = f.sequence.projector_width;
  d->projector_height = f.sequence.projector_height;
  d->native_sequence = f.sequence;
}

// A stereo capture folder: DIR/left and DIR/right, each a capture folder of the same sequence.
bool IsStereoFolder(const std::string& dir) {
  std::error_code ec;
  return !std::filesystem::exists(std::filesystem::path(dir) / "sequence.json", ec) &&
         std::filesystem::exists(std::filesystem::path(dir) / "left" / "sequence.json", ec) &&
         std::filesystem::exists(std::filesystem::path(dir) / "right" / "sequence.json", ec);
}

base::StatusOr<OpenedDevices> OpenStereoFolder(const DeviceOptions& o, bool make_devices) {
  const std::filesystem::path root(o.source);
  auto left = OpenCaptureFolder((root / "left").string());
  if (!left.ok()) return left.status();
  auto right = OpenCaptureFolder((root / "right").string());
  if (!right.ok()) return right.status();
  if (left->sequence.FrameCount() != right->sequence.FrameCount() ||
      left->sequence.projector_width != right->sequence.projector_width ||
      left->sequence.projector_height != right->sequence.projector_height)
    return Status::BadInput(o.source + ": left/sequence.json and right/sequence.json describe different sequences (" +
                            std::to_string(left->sequence.FrameCount()) + " and " +
                            std::to_string(right->sequence.FrameCount()) + " frames)");
  OpenedDevices out;
  DescribeFolder(*left, &out);
  out.description = "stereo folder " + o.source;
  out.two_cameras = true;
  FRINGE_RETURN_IF_ERROR(ReadFolderCalibration(left->dir, &out));
  const std::string stereo = (root / "stereo.yaml").string();
  std::error_code ec;
  if (std::filesystem::exists(stereo, ec)) {
    auto rig = geometry::ReadSensorCalibration(stereo, geometry::SensorKind::kCameraRig);
    if (!rig.ok()) return rig.status();
    auto pair = rig->Stereo();
    if (!pair.ok()) return pair.status().WithContext(stereo);
    out.stereo = *pair;
    out.stereo_source = stereo;
  }
  if (make_devices) {
    auto l = std::make_shared<FolderCamera>(*left);
    auto r = std::make_shared<FolderCamera>(*right);
    l->set_loop(o.loop);
    r->set_loop(o.loop);
    out.devices.camera = l;
    out.devices.more_cameras = {r};
    out.devices.projector = std::make_shared<ReplayProjector>(out.projector_width, out.projector_height);
    out.devices.description = out.description;
  }
  return out;
}

// The projector a real camera is paired with: external, or none (the front end adds one).
Status AddProjector(const DeviceOptions& o, OpenedDevices* out) {
  out->projector_width = o.projector_width;
  out->projector_height = o.projector_height;
  if (o.projector == "external") {
    if (o.projector_width <= 0 || o.projector_height <= 0)
      return Status::InvalidArgument("projector: an external projector needs its size (from the calibration)");
    out->devices.projector = std::make_shared<ReplayProjector>(o.projector_width, o.projector_height);
  }
  return Status::Ok();
}

// Aravis's fake GigE camera in process, seeing the virtual scene lit by a timeline projector.
base::StatusOr<OpenedDevices> OpenFakeAravis(const DeviceOptions& o, bool make_devices) {
  DeviceOptions virt = o;
  virt.backend = "virtual";
  virt.source = o.fake_scene;
  auto sc = VirtualScenario(virt);
  if (!sc.ok()) return sc.status();
  OpenedDevices out;
  DescribeScenario(*sc, &out);
  out.description = "aravis fake camera: " + sc->name;
  if (!make_devices) return out;
  auto timeline = std::make_shared<ShownTimeline>(
      std::chrono::microseconds(static_cast<int64_t>(o.fake_delay_ms * 1000)));
  auto feed = std::make_shared<VirtualSceneFeed>(*sc, timeline);
  const std::string serial = o.source.empty() ? "FS01" : o.source;
  auto fake = FakeGigECamera::Start(serial, feed->width(), feed->height(), feed->Source());
  if (!fake.ok()) return fake.status();
  auto cam = AravisCamera::Open(fake.value()->id());
  if (!cam.ok()) return cam.status();
  FRINGE_RETURN_IF_ERROR((*cam)->SetRegion(0, 0, feed->width(), feed->height()));
  CameraSettings settings = o.camera;
  if (!settings.trigger) settings.trigger = kTriggerSoftware;
  RoundExposureToRefresh(o.refresh_hz, &settings, &out.notes);
  FRINGE_RETURN_IF_ERROR((*cam)->Configure(settings, &out.notes));
  struct Alive {
    std::shared_ptr<VirtualSceneFeed> feed;
    std::shared_ptr<FakeGigECamera> fake;
  };
  auto alive = std::make_shared<Alive>();
  alive->feed = feed;
  alive->fake = std::shared_ptr<FakeGigECamera>(std::move(fake).value());
  out.devices.camera = std::shared_ptr<Camera>(std::move(cam).value());
  out.devices.projector = std::make_shared<TimelineProjector>(sc->rig.projector.width, sc->rig.projector.height, timeline);
  out.devices.keep_alive = alive;
  out.devices.description = out.description;
  out.scenario = std::move(sc).value();
  return out;
}

base::StatusOr<std::shared_ptr<Camera>> OpenRealCameraOnly(const std::string& backend, const std::string& source,
                                                           const DeviceOptions& o, std::vector<std::string>* notes) {
  std::shared_ptr<Camera> camera;
  if (backend == "aravis") {
    auto cam = AravisCamera::Open(source);
    if (!cam.ok()) return cam.status();
    camera = std::shared_ptr<Camera>(std::move(cam).value());
  } else {
    auto cam = VideoCamera::OpenV4l2(source);
    if (!cam.ok()) return cam.status();
    camera = std::shared_ptr<Camera>(std::move(cam).value());
  }
  CameraSettings settings = o.camera;
  RoundExposureToRefresh(o.refresh_hz, &settings, notes);
  FRINGE_RETURN_IF_ERROR(camera->Configure(settings, notes));
  return camera;
}

// The second camera's id: aravis:ID or v4l2:NODE (a bare source takes the first camera's backend).
Status ParseSecondCamera(const DeviceOptions& o, DeviceOptions* second) {
  *second = o;
  if (o.second_camera.find(':') == std::string::npos) {
    second->source = o.second_camera;
  } else {
    Status s = ParseDeviceId(o.second_camera, second);
    if (!s.ok()) return Status::InvalidArgument("second camera: " + s.message());
  }
  if (second->backend != "aravis" && second->backend != "v4l2")
    return Status::InvalidArgument("second camera: '" + o.second_camera + "' is not a real camera (aravis:ID or v4l2:/dev/videoN; "
                                   "virtual stereo presets and stereo folders bring their second camera)");
  if (second->source.empty()) return Status::InvalidArgument("second camera: no camera named in '" + o.second_camera + "'");
  if (second->backend == o.backend && second->source == o.source)
    return Status::InvalidArgument("second camera: '" + o.second_camera + "' is the first camera");
  return Status::Ok();
}

base::StatusOr<OpenedDevices> OpenRealCamera(const DeviceOptions& o, bool make_devices) {
  OpenedDevices out;
  out.description = o.backend + ":" + o.source;
  DeviceOptions second;
  if (!o.second_camera.empty()) {
    FRINGE_RETURN_IF_ERROR(ParseSecondCamera(o, &second));
    out.two_cameras = true;
    out.description += " + " + second.backend + ":" + second.source;
  }
  FRINGE_RETURN_IF_ERROR(AddProjector(o, &out));
  if (!make_devices) return out;
  auto camera = OpenRealCameraOnly(o.backend, o.source, o, &out.notes);
  if (!camera.ok()) return camera.status();
  out.devices.camera = *camera;
  out.devices.description = out.description + " (" + (*camera)->Info().name + ")";
  if (out.two_cameras) {
    std::vector<std::string> notes;
    auto right = OpenRealCameraOnly(second.backend, second.source, o, &notes);
    if (!right.ok()) return right.status().WithContext("second camera " + o.second_camera);
    for (auto& n : notes) out.notes.push_back("second camera: " + n);
    out.devices.more_cameras = {*right};
  }
  return out;
}

// Describes the device and, when `make_devices`, sets it up (the virtual rig, the folder camera).
base::StatusOr<OpenedDevices> Open(const DeviceOptions& o, bool make_devices) {
  std::string why;
  if (!o.Check(&why)) return Status::InvalidArgument(why);
  if (o.backend == "aravis" && !o.fake_scene.empty()) {
    if (!o.second_camera.empty())
      return Status::InvalidArgument("second camera: the in-process fake camera (--fake-scene) is one camera");
    return OpenFakeAravis(o, make_devices);
  }
  if (o.backend == "aravis" || o.backend == "v4l2") return OpenRealCamera(o, make_devices);
  OpenedDevices out;
  if (!o.second_camera.empty() && (o.backend == "virtual" || o.backend == "folder"))
    return Status::InvalidArgument("second camera: the " + o.backend + " device brings its own (a stereo preset such as "
                                   "virtual:stereo-plane, a stereo folder with left/ and right/)");
  if (o.backend == "virtual" && sim::IsStereoPreset(o.source)) {
    auto st = VirtualStereoScenario(o);
    if (!st.ok()) return st.status();
    DescribeScenario(st->left, &out);
    out.description = "virtual scanner: " + st->name + " (two cameras)";
    out.two_cameras = true;
    out.stereo = st->stereo;
    out.stereo_source = "virtual scanner: " + st->name + " (two cameras)";
    if (make_devices) out.devices = MakeVirtualStereoDevices(*st);
    out.scenario = std::move(st->left);
    out.second_scenario = std::move(st->right);
    return out;
  }
  if (o.backend == "virtual") {
    auto sc = VirtualScenario(o);
    if (!sc.ok()) return sc.status();
    DescribeScenario(*sc, &out);
    if (make_devices) out.devices = MakeVirtualDevices(*sc);
    out.scenario = std::move(sc).value();
    return out;
  }
  if (IsStereoFolder(o.source)) return OpenStereoFolder(o, make_devices);
  auto folder = OpenCaptureFolder(o.source);
  if (!folder.ok()) return folder.status();
  DescribeFolder(*folder, &out);
  FRINGE_RETURN_IF_ERROR(ReadFolderCalibration(o.source, &out));
  if (make_devices) {
    auto cam = std::make_shared<FolderCamera>(*folder);
    cam->set_loop(o.loop);
    out.devices.camera = cam;
    out.devices.projector = std::make_shared<ReplayProjector>(out.projector_width, out.projector_height);
    out.devices.description = out.description;
  }
  return out;
}

}  // namespace

Status ParseDeviceId(const std::string& text, DeviceOptions* o) {
  const auto colon = text.find(':');
  const std::string backend = text.substr(0, colon);
  bool known = false;
  for (const auto& b : Backends()) known |= backend == b.name;
  if (!known) return Status::InvalidArgument("--device: unknown '" + text + "' (" + [] {
    std::string n;
    for (const auto& b : Backends()) n += (n.empty() ? "" : ", ") + std::string(b.name) + "[:SOURCE]";
    return n;
  }() + ")");
  o->backend = backend;
  if (colon != std::string::npos) o->source = text.substr(colon + 1);
  return Status::Ok();
}

std::vector<AttachedDevice> ListAttachedDevices(const ListOptions& options) {
  std::vector<AttachedDevice> out;
  for (const auto& preset : sim::ListPresets()) {
    const std::string& name = preset.name;
    AttachedDevice d;
    d.id = "virtual:" + name;
    d.kind = "virtual";
    d.name = "virtual scanner: " + name + " (" + preset.description + ")";
    d.formats = {"Mono8"};
    if (options.probe_cameras) {
      auto sc = sim::MakePreset(name);
      if (sc.ok()) {
        const cv::Size size = sim::CameraImageSize(*sc);
        d.width = size.width;
        d.height = size.height;
        if (sc->render.bit_depth == 16) d.formats = {"Mono16"};
      }
    }
    out.push_back(d);
  }
  for (const auto& c : ListAravisCameras()) {
    AttachedDevice d;
    d.id = "aravis:" + c.id;
    d.kind = "aravis";
    d.name = c.vendor + " " + c.model + " " + c.serial + " (" + c.protocol + (c.address.empty() ? "" : " " + c.address) + ")";
    if (!options.probe_cameras) {
      out.push_back(d);
      continue;
    }
    auto cam = AravisCamera::Open(c.id);
    if (cam.ok()) {
      d.formats = (*cam)->Controls().pixel_formats;
      d.width = (*cam)->Info().width;
      d.height = (*cam)->Info().height;
    } else {
      d.note = cam.status().message();
    }
    out.push_back(d);
  }
  for (const auto& v : ListV4l2Devices()) {
    AttachedDevice d;
    d.id = "v4l2:" + v.path;
    d.kind = "v4l2";
    d.name = v.name;
    d.formats = v.formats;
    out.push_back(d);
  }
  return out;
}

std::optional<geometry::SensorCalibration> DeviceDescription::OwnCalibration(geometry::SensorKind kind,
                                                                           std::string* source) const {
  if (kind == geometry::SensorKind::kCameraProjector && rig) {
    if (source) *source = rig_source;
    return *rig;
  }
  if (kind == geometry::SensorKind::kCameraRig && stereo) {
    if (source) *source = stereo_source;
    return geometry::SensorCalibration::FromStereo(*stereo);
  }
  return std::nullopt;
}

base::StatusOr<DeviceDescription> DescribeDevice(const DeviceOptions& o) {
  auto opened = Open(o, false);
  if (!opened.ok()) return opened.status();
  return static_cast<const DeviceDescription&>(*opened);
}

base::StatusOr<OpenedDevices> OpenDevices(const DeviceOptions& o) { return Open(o, true); }

base::StatusOr<DeviceSet> OpenDevices(const std::string& backend, const std::string& source) {
  DeviceOptions o;
  o.backend = backend;
  o.source = source;
  auto opened = OpenDevices(o);
  if (!opened.ok()) return opened.status();
  return opened->devices;
}

}  // namespace fringe::devices
