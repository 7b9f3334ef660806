#include "core/sim/presets.h"

#include <cstdlib>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>

#include "core/base/image_probe.h"
#include "core/base/atomic_file.h"
#include "core/mesh/mesh_io.h"
#include "core/patterns/design.h"
#include "core/registration/poses_io.h"

#ifndef FRINGE_SOURCE_RESOURCE_DIR
#define FRINGE_SOURCE_RESOURCE_DIR ""
#endif
#ifndef FRINGE_INSTALL_RESOURCE_DIR
#define FRINGE_INSTALL_RESOURCE_DIR ""
#endif

namespace fringe::sim {
namespace fs = std::filesystem;
using base::Status;
using patterns::Direction;
using patterns::PatternSequence;

geometry::RigCalibration StandardRig() {
  geometry::RigCalibration rig;
  rig.camera = geometry::PinholeCamera::FromFov(1280, 1024, 0);
  rig.camera.fx = rig.camera.fy = 2000.0;
  rig.camera.cx = 641.3;
  rig.camera.cy = 509.7;
  rig.camera.distortion = {-0.08, 0.05, 0.0, 0.0, 0.0};
  rig.projector.width = 1024;
  rig.projector.height = 768;
  rig.projector.fx = rig.projector.fy = 1500.0;
  rig.projector.cx = 511.5;
  rig.projector.cy = 383.5;
  rig.projector_from_camera =
      geometry::Rigid3::LookAt(Eigen::Vector3d(200, 0, 0), Eigen::Vector3d(0, 0, 500));
  return rig;
}

namespace {

PlaneObject Wall(double z, double albedo = 0.9, bool background = false) {
  PlaneObject p;
  p.center = Eigen::Vector3d(0, 0, z);
  p.albedo = albedo;
  p.background = background;
  return p;
}

// One 3-step set of 16 periods across the projector and nothing else.
PatternSequence SingleFringeSet() {
  PatternSequence s;
  s.projector_width = 1024;
  s.projector_height = 768;
  s.AddPhaseShift(Direction::kVertical, 1024.0 / 16.0, 3);
  return s;
}

// The relief mesh (resources/meshes/relief.ply, centred at 0) at 520 mm before a wall at 600 mm.
Status AddRelief(Scene* scene) {
  scene->planes.push_back(Wall(600, 0.6, true));
  auto mesh = mesh::ReadPly(ResourceDir() + "/meshes/relief.ply");
  if (!mesh.ok()) return mesh.status();
  geometry::TriangleMesh m = std::move(mesh).value();
  for (auto& p : m.vertices.points) p += Eigen::Vector3f(0, 0, 520);
  scene->meshes.push_back(std::make_shared<MeshObject>(std::move(m), 0.8));
  return Status::Ok();
}

// A colour camera under a colour projector (rows: camera R, G, B; columns: projector R, G, B):
// green strongest, strong G–R and G–B coupling, weak R–B (phase_shifting.md §10).
cv::Matx33d ColourCameraMixing() {
  return cv::Matx33d(0.80, 0.22, 0.03,
                     0.18, 1.00, 0.20,
                     0.03, 0.25, 0.75);
}

void AddStep(Scene* scene) {
  PlaneObject low = Wall(500);
  PlaneObject high = Wall(480);
  // The raised half: x in (0, 1000) at z = 480, and the vertical face of the step at x = 0.
  high.center = Eigen::Vector3d(500, 0, 480);
  high.half_u = 500;
  scene->planes.push_back(high);
  PlaneObject face;
  face.center = Eigen::Vector3d(0, 0, 490);
  face.axis_u = Eigen::Vector3d::UnitZ();
  face.axis_v = Eigen::Vector3d::UnitY();
  face.half_u = 10;
  scene->planes.push_back(face);
  scene->planes.push_back(low);  // infinite; the raised half is nearer, so it wins where both hit
}

PatternSequence StandardFringes(Direction dir = Direction::kVertical) {
  // 16 periods + a 1-period cue across the projector (64 px and 1024 px pitch).
  PatternSequence s;
  s.projector_width = 1024;
  s.projector_height = 768;
  const double extent = dir == Direction::kVertical ? 1024 : 768;
  s.AddMultiFrequency(dir, {extent / 16.0, extent}, 3);
  return s;
}

// The Tardif–Roy scene (graycode_mrf.md §7) for camera `index` of a row `baseline_mm` apart:
// camera 0 at the origin, camera i at x = −i·baseline (parallel axes, the same intrinsics), the
// projector fixed 150 mm to camera 0's right. Two fronto-parallel planes with random colour
// checkerboards: a back plane at 800 mm and a front one at 700 mm over the left of the view.
Scenario PlanesGrayScenario(int index, double baseline_mm) {
  Scenario s;
  s.name = "planes-gray";
  s.rig.camera = geometry::PinholeCamera::FromFov(1008, 1018, 0);
  s.rig.camera.fx = s.rig.camera.fy = 1500.0;
  s.rig.camera.cx = 503.5;
  s.rig.camera.cy = 508.5;
  s.rig.camera.distortion = {0, 0, 0, 0, 0};
  s.rig.projector.width = 1024;
  s.rig.projector.height = 768;
  s.rig.projector.fx = s.rig.projector.fy = 1500.0;
  s.rig.projector.cx = 511.5;
  s.rig.projector.cy = 383.5;
  const geometry::Rigid3 projector_from_camera0 =
      geometry::Rigid3::LookAt(Eigen::Vector3d(150, 0, 0), Eigen::Vector3d(0, 0, 750));
  const Eigen::Vector3d at(-index * baseline_mm, 0, 0);  // camera i's centre in camera 0's frame
  geometry::Rigid3 camera0_from_camera;
  camera0_from_camera.translation = at;
  s.rig.projector_from_camera = projector_from_camera0 * camera0_from_camera;
  PlaneObject back = Wall(800, 0.9);
  back.checker_mm = 24;
  back.checker_albedo = 0.1;
  back.checker_seed = 11;
  PlaneObject front = Wall(700, 0.9);
  front.center = Eigen::Vector3d(-160, 0, 700);
  front.half_u = 170;  // x from −330 to +10 mm
  front.half_v = 400;
  front.checker_mm = 21;
  front.checker_albedo = 0.1;
  front.checker_seed = 23;
  s.scene.planes = {front, back};
  for (auto& p : s.scene.planes) p.center -= at;
  s.sequence.projector_width = 1024;
  s.sequence.projector_height = 768;
  s.sequence.AddGrayCode(Direction::kVertical, 1, true);
  s.sequence.AddGrayCode(Direction::kHorizontal, 1, true);
  s.render.supersampling = 3;
  s.render.noise_sigma = 2;
  s.render.ambient = 0.05;
  return s;
}

// The two-camera rig: the left camera is StandardRig's; the right one, with its own intrinsics and
// distortion, 160 mm to its right, both toed in towards (0, 0, 500); the projector between them
// and above. Vertical + horizontal 3-step fringes of 16 periods, unwrapped through 4 and 1 periods
// (18 images), an uncompensated projector (γ = 2.2), a flat board at 500 mm.
StereoScenario StereoPlane(const std::string& name) {
  StereoScenario s;
  s.name = name;
  geometry::PinholeCamera left = StandardRig().camera;
  geometry::PinholeCamera right = left;
  right.fx = 1985.0;
  right.fy = 1988.0;
  right.cx = 636.8;
  right.cy = 514.2;
  right.distortion = {-0.06, 0.03, 0.0, 0.0, 0.0};
  geometry::PinholeCamera projector = StandardRig().projector;
  const geometry::Rigid3 projector_from_left =
      geometry::Rigid3::LookAt(Eigen::Vector3d(80, -40, 0), Eigen::Vector3d(0, 0, 500));
  const geometry::Rigid3 right_from_left =
      geometry::Rigid3::LookAt(Eigen::Vector3d(160, 0, 0), Eigen::Vector3d(0, 0, 500));
  // Three frequencies (1, 4, 16 periods) per direction: the uncompensated γ's phase error, times
  // 16 through a 1-period cue, would exceed what temporal unwrapping accepts; times 4 it does not.
  PatternSequence seq;
  seq.projector_width = 1024;
  seq.projector_height = 768;
  const bool vm = name == "stereo-relief-vm" || name == "stereo-plane-vm";
  if (vm) {
    // The visibility-modulated set (§9): 16 periods of vertical fringes with 30° jump lines, the
    // visibility a triangle wave of 96 projector rows (8 periods down the image), 3 images.
    seq.AddPhaseShift(Direction::kVertical, 64.0, 3);
    seq.groups.back().jump_positions_px = patterns::ReferenceLinePositions(1024, 64);
    seq.groups.back().visibility_period_px = 96;
    seq.groups.back().visibility_depth = 0.5;
  } else {
    seq.AddMultiFrequency(Direction::kVertical, {1024.0, 256.0, 64.0}, 3);
    seq.AddMultiFrequency(Direction::kHorizontal, {768.0, 192.0, 48.0}, 3);
  }
  seq.NameFiles();
  RenderOptions render;
  render.gamma = 2.2;
  if (name == "stereo-plane-distorted") render.step_gain = {0.8, 0.6, 1.0};
  Scene scene;
  if (name == "stereo-relief-vm") {
    (void)AddRelief(&scene);  // the relief mesh at 520 mm before a wall at 600 mm
    // One world for both cameras: the wall moves into the right camera's frame with the rest.
    for (auto& p : scene.planes) p.background = false;
  } else {
    scene.planes.push_back(Wall(500));
  }
  s.left.rig.camera = left;
  s.left.rig.projector = projector;
  s.left.rig.projector_from_camera = projector_from_left;
  s.left.scene = scene;
  s.left.sequence = seq;
  s.left.render = render;
  s.right = s.left;
  s.right.rig.camera = right;
  s.right.rig.projector_from_camera = projector_from_left * right_from_left.Inverse();
  TransformScene(right_from_left, &s.right.scene);
  s.right.render.seed = render.seed + 1000;  // its own noise
  s.stereo.left = left;
  s.stereo.right = right;
  s.stereo.right_from_left = right_from_left;
  return s;
}

}  // namespace

bool IsStereoPreset(const std::string& name) {
  return name == "stereo-plane" || name == "stereo-plane-distorted" || name == "stereo-relief-vm" || name == "stereo-plane-vm";
}

base::StatusOr<StereoScenario> MakeStereoPreset(const std::string& name) {
  if (!IsStereoPreset(name))
    return Status::InvalidArgument("'" + name + "' is not a stereo preset (stereo-plane, stereo-plane-distorted, stereo-relief-vm, "
                                   "stereo-plane-vm)");
  StereoScenario s = StereoPlane(name);
  if (name == "stereo-relief-vm" && s.left.scene.meshes.empty())
    return Status::IoError(ResourceDir() + "/meshes/relief.ply: cannot read the relief mesh");
  for (const auto& p : ListPresets())
    if (p.name == name) s.description = p.description;
  s.left.name = s.right.name = name;
  s.left.description = s.right.description = s.description;
  return s;
}

Status WriteStereoScenario(const StereoScenario& sc, const std::string& dir, base::JobContext* job) {
  std::error_code ec;
  if (dir.empty()) return Status::InvalidArgument("simulate: the output folder name is empty");
  const bool existed = fs::exists(dir, ec);
  if (existed && !fs::is_directory(dir, ec)) return Status::BadInput(dir + ": exists and is not a folder");
  fs::create_directories(dir, ec);
  if (ec) return Status::IoError(dir + ": cannot create folder: " + ec.message());
  Status st = WriteScenario(sc.left, (fs::path(dir) / "left").string(), job);
  if (st.ok()) st = WriteScenario(sc.right, (fs::path(dir) / "right").string(), job);
  if (st.ok()) st = geometry::WriteSensorCalibration((fs::path(dir) / "stereo.yaml").string(),
                                                      geometry::SensorCalibration::FromStereo(sc.stereo));
  if (!st.ok() && !existed) fs::remove_all(dir, ec);
  return st;
}

bool IsMultiViewPreset(const std::string& name) { return name == "views-relief"; }

base::StatusOr<MultiViewScenario> MakeMultiViewPreset(const std::string& name, int views, double pixel_scale) {
  if (!IsMultiViewPreset(name)) return Status::InvalidArgument("'" + name + "' is not a multi-view preset (views-relief)");
  if (views < 2 || views > 36) return Status::InvalidArgument("views-relief: --views must be 2..36 (got " + std::to_string(views) + ")");
  if (!(pixel_scale >= 0.1 && pixel_scale <= 2)) return Status::InvalidArgument("views-relief: pixel scale must be in [0.1, 2]");
  auto mesh = mesh::ReadPly(ResourceDir() + "/meshes/relief.ply");
  if (!mesh.ok()) return mesh.status();
  MultiViewScenario mv;
  mv.name = name;
  for (const auto& p : ListPresets())
    if (p.name == name) mv.description = p.description;
  // Object frame: the relief centred at the origin, its face towards -z.
  const geometry::Rigid3 projector_from_object =
      geometry::Rigid3::LookAt(Eigen::Vector3d(0, 0, -560), Eigen::Vector3d::Zero());
  geometry::PinholeCamera camera = StandardRig().camera;
  camera.fx *= pixel_scale;
  camera.fy *= pixel_scale;
  camera.width = static_cast<int>(std::lround(camera.width * pixel_scale));
  camera.height = static_cast<int>(std::lround(camera.height * pixel_scale));
  camera.cx = (camera.cx + 0.5) * pixel_scale - 0.5;
  camera.cy = (camera.cy + 0.5) * pixel_scale - 0.5;
  PatternSequence seq;
  seq.projector_width = 1024;
  seq.projector_height = 768;
  seq.AddMultiFrequency(Direction::kVertical, {1024.0 / 16.0, 1024.0}, 3);
  seq.AddMultiFrequency(Direction::kHorizontal, {768.0 / 16.0, 768.0}, 3);
  seq.NameFiles();
  const double cone = 25.0 * M_PI / 180.0, distance = 520.0;
  geometry::Rigid3 camera0_from_object;
  for (int i = 0; i < views; ++i) {
    const double azimuth = 2.0 * M_PI * i / views + M_PI / 6.0;
    const Eigen::Vector3d at = distance * Eigen::Vector3d(std::sin(cone) * std::cos(azimuth), std::sin(cone) * std::sin(azimuth),
                                                          -std::cos(cone));
    const geometry::Rigid3 camera_from_object = geometry::Rigid3::LookAt(at, Eigen::Vector3d::Zero());
    if (i == 0) camera0_from_object = camera_from_object;
    Scenario s;
    s.name = name;
    s.description = mv.description;
    s.rig.camera = camera;
    s.rig.projector = StandardRig().projector;
    s.rig.projector_from_camera = projector_from_object * camera_from_object.Inverse();
    geometry::TriangleMesh m = *mesh;
    for (auto& p : m.vertices.points) p = (camera_from_object * p.cast<double>()).cast<float>();
    s.scene.meshes.push_back(std::make_shared<MeshObject>(std::move(m), 0.8));
    s.sequence = seq;
    s.render.seed = 1 + 1000u * static_cast<unsigned>(i);
    mv.views.push_back(std::move(s));
    mv.view_names.push_back("view" + std::to_string(i));
    mv.world_from_view.push_back(camera0_from_object * camera_from_object.Inverse());
  }
  return mv;
}

Status WriteMultiViewScenario(const MultiViewScenario& sc, const std::string& dir, base::JobContext* job) {
  std::error_code ec;
  if (dir.empty()) return Status::InvalidArgument("simulate: the output folder name is empty");
  const bool existed = fs::exists(dir, ec);
  if (existed && !fs::is_directory(dir, ec)) return Status::BadInput(dir + ": exists and is not a folder");
  fs::create_directories(dir, ec);
  if (ec) return Status::IoError(dir + ": cannot create folder: " + ec.message());
  Status st;
  std::vector<registration::NamedPose> poses;
  for (size_t i = 0; i < sc.views.size() && st.ok(); ++i) {
    st = WriteScenario(sc.views[i], (fs::path(dir) / sc.view_names[i]).string(), job);
    poses.push_back({sc.view_names[i], true, sc.world_from_view[i], {}});
  }
  if (st.ok()) st = registration::WritePoses((fs::path(dir) / "poses.json").string(), poses);
  if (!st.ok() && !existed) fs::remove_all(dir, ec);
  return st;
}

base::StatusOr<Scenario> PlanesGrayCamera(int index, double baseline_mm, cv::Size sensor, double pixel_scale) {
  if (index < 0 || index > 64) return Status::InvalidArgument("planes-gray camera index must be in 0..64");
  if (!(baseline_mm >= 0 && baseline_mm <= 200)) return Status::InvalidArgument("planes-gray baseline must be in [0, 200] mm");
  if (!(pixel_scale >= 0.1 && pixel_scale <= 4)) return Status::InvalidArgument("planes-gray pixel scale must be in [0.1, 4]");
  Scenario s = PlanesGrayScenario(index, baseline_mm);
  geometry::PinholeCamera& c = s.rig.camera;
  c.fx *= pixel_scale;
  c.fy *= pixel_scale;
  int w = static_cast<int>(std::lround(c.width * pixel_scale)), h = static_cast<int>(std::lround(c.height * pixel_scale));
  if (sensor.width > 0 && sensor.height > 0) {
    if (sensor.width < 16 || sensor.height < 16 || sensor.width > 4096 || sensor.height > 4096)
      return Status::InvalidArgument("planes-gray sensor must be 16..4096 pixels a side");
    w = sensor.width;
    h = sensor.height;
  }
  c.width = w;
  c.height = h;
  c.cx = 0.5 * (w - 1);
  c.cy = 0.5 * (h - 1);
  // Enough samples per projector pixel that stripes finer than a camera pixel really mix.
  s.render.supersampling = std::min(8, std::max(3, static_cast<int>(std::ceil(3.0 / pixel_scale))));
  for (const auto& p : ListPresets())
    if (p.name == s.name) s.description = p.description;
  s.sequence.NameFiles();
  return s;
}

std::shared_ptr<const VirtualRig> MakeVirtualRig(const Scenario& sc, const Scene* scene) {
  const Scene& seen = scene ? *scene : sc.scene;
  if (!sc.lens) return std::make_shared<const VirtualRig>(sc.rig, seen, sc.render);
  const geometry::SensorCamera cam{"camera", *sc.lens, geometry::Rigid3()};
  return std::make_shared<const VirtualRig>(sc.rig, seen, sc.render,
                                            std::shared_ptr<const geometry::CameraModel>(cam.Model()));
}

cv::Size CameraImageSize(const Scenario& sc) {
  return sc.lens ? geometry::LensSize(*sc.lens) : cv::Size(sc.rig.camera.width, sc.rig.camera.height);
}

geometry::SensorCalibration ScenarioSensor(const Scenario& sc) {
  geometry::SensorCalibration s = geometry::SensorCalibration::FromRig(sc.rig);
  if (sc.lens) s.cameras[0].lens = *sc.lens;
  return s;
}

geometry::EquidistantFisheye VirtualFisheyeLens() {
  geometry::EquidistantFisheye f;
  f.width = 960, f.height = 768;
  f.xc = 0.5 * (f.width - 1) + 0.37, f.yc = 0.5 * (f.height - 1) - 0.21;
  f.max_theta = 92.5 * M_PI / 180;
  f.k = 0.48 * f.height / f.max_theta;
  return f;
}

std::vector<PresetInfo> ListPresets() {
  return {
      {"plane500", "flat board at 500 mm filling the view; 3-step, 16 periods + 1-period cue (6 images)"},
      {"sphere", "sphere r = 80 mm centred at 520 mm, nothing behind it; 6 images"},
      {"sphere-fisheye", "the sphere before a wall at 650 mm seen through a 185-degree equidistant fisheye (960x768) "
                         "beside the projector; 6 images"},
      {"step", "20 mm step: a plane at 500 mm and one at 480 mm for x > 0; 6 images"},
      {"mesh", "textured relief mesh (resources/meshes/relief.ply) at ~500 mm in front of a wall; 6 images"},
      {"board", "9x6-square chessboard (25 mm) tilted 20 degrees at 500 mm on a grey wall; 6 images"},
      {"plane500-gray", "plane500 with a 3-step 16-period set + Gray code with inverses (3 + 10 images)"},
      {"plane500-3freq", "plane500 with three frequencies (1, 8, 64 periods), 4 steps each (12 images)"},
      {"plane500-xy", "plane500, vertical + horizontal fringes (12 images), projector lens distortion"},
      {"plane500-clean", "plane500 without noise, 16-bit captures (the maths is exact)"},
      {"step-1freq", "the 20 mm step with one 3-step 16-period set and no cue (3 images: spatial unwrapping, relative)"},
      {"step-markers", "step-1freq with 20 crosshair markers embedded in the fringes (3 images, absolute by markers)"},
      {"step-centerline", "step-1freq + a reference-line image: the centre line and two more (4 images)"},
      {"step-phase-jump", "step-1freq whose fringes jump 30 degrees at the centre line and two more lines (3 images)"},
      {"relief-markers", "the relief mesh in front of a wall, one 3-step set with 20 embedded markers (3 images)"},
      {"sphere-moving", "the sphere moving 2 mm along x between the 3 sequential B/W exposures of a 3-step set "
                        "(30-degree jump lines); the truth is the middle exposure"},
      {"sphere-moving-rgb", "the same sphere and motion in one colour shot (3 steps in R, G, B; the colour camera of "
                            "plane500-rgb): no motion within the exposure"},
      {"sphere-colour", "an orange sphere (r = 80 mm, 520 mm) before a light-blue wall at 650 mm, the 6 images taken by "
                        "the colour camera of plane500-rgb: grey phase, colour texture"},
      {"relief-gray", "the relief mesh before its wall, Gray code alone without inverses: white + black + 10 column "
                      "bits (12 images)"},
      {"planes-gray", "Tardif-Roy scene: planes at 700 and 800 mm with random colour checkerboards, a 1008x1018 "
                      "camera, x and y Gray code with inverses, T = 10 (40 images); truth has the projector codes"},
      {"stereo-plane", "two cameras (each with its own distortion) + a projector with gamma 2.2, uncompensated, a board "
                       "at 500 mm; vertical + horizontal 3-step fringes at 1, 4, 16 periods (18 images per camera): DIR/left, DIR/right, "
                       "DIR/stereo.yaml"},
      {"stereo-plane-distorted", "stereo-plane with the distorted patterns (0.8 I1, 0.6 I2, I3) of the source"},
      {"stereo-relief-vm", "the relief mesh before a wall seen by the two cameras of stereo-plane, the visibility-modulated "
                           "pattern: 3 images of vertical fringes with 30-degree jump lines, visibility a triangle wave "
                           "down the rows (period 96 projector px); projector gamma 2.2 uncompensated"},
      {"stereo-plane-vm", "stereo-relief-vm on the flat board at 500 mm (the flat-board comparison)"},
      {"views-relief", "the relief mesh seen from --views (6) camera poses on a 25-degree cone, the projector fixed to it: "
                       "DIR/view0.. capture folders (12 images each, with calibration.yaml) and the true poses in "
                       "DIR/poses.json"},
      {"plane500-rgb", "plane500 as one colour image: the 3 steps in R, G, B, a colour camera with channel crosstalk and "
                       "imbalance (green strongest), 30-degree jump lines for the absolute phase"},
  };
}

base::StatusOr<Scenario> MakePreset(const std::string& name) {
  Scenario s;
  s.name = name;
  s.rig = StandardRig();
  s.sequence = StandardFringes();
  for (const auto& p : ListPresets())
    if (p.name == name) s.description = p.description;
  if (name == "plane500" || name == "plane500-clean") {
    s.scene.planes.push_back(Wall(500));
    if (name == "plane500-clean") {
      s.render.noise_sigma = 0;
      s.render.bit_depth = 16;
    }
  } else if (name == "plane500-gray") {
    s.scene.planes.push_back(Wall(500));
    s.sequence.groups.clear();
    s.sequence.AddPhaseShift(Direction::kVertical, 64, 3);
    s.sequence.AddGrayCodeForPitch(Direction::kVertical, 64);
  } else if (name == "plane500-3freq") {
    s.scene.planes.push_back(Wall(500));
    s.sequence.groups.clear();
    s.sequence.AddMultiFrequency(Direction::kVertical, {1024, 128, 16}, 4);
  } else if (name == "plane500-xy") {
    s.scene.planes.push_back(Wall(500));
    s.rig.projector.distortion = {0.06, -0.02, 0.0, 0.0, 0.0};
    s.sequence.AddMultiFrequency(Direction::kHorizontal, {768.0 / 16.0, 768.0}, 3);
  } else if (name == "sphere-fisheye") {
    SphereObject sp;
    sp.center = Eigen::Vector3d(0, 0, 520);
    sp.radius = 80;
    sp.albedo = 0.9;
    s.scene.spheres.push_back(sp);
    s.scene.planes.push_back(Wall(650));
    const geometry::EquidistantFisheye lens = VirtualFisheyeLens();
    s.lens = lens;  // the image and its rays come from the lens (sim::MakeVirtualRig)
  } else if (name == "sphere") {
    SphereObject sp;
    sp.center = Eigen::Vector3d(0, 0, 520);
    sp.radius = 80;
    sp.albedo = 0.9;
    s.scene.spheres.push_back(sp);
  } else if (name == "step") {
    AddStep(&s.scene);
  } else if (name == "step-1freq" || name == "step-markers" || name == "step-centerline" ||
             name == "step-phase-jump") {
    AddStep(&s.scene);
    s.sequence = SingleFringeSet();
    patterns::PatternGroup& fringes = s.sequence.groups[0];
    if (name == "step-markers") fringes.markers = patterns::ReferenceMarkers(1024, 768);
    if (name == "step-phase-jump") fringes.jump_positions_px = patterns::ReferenceLinePositions(1024, 64);
    if (name == "step-centerline") {
      patterns::PatternGroup lines;
      lines.type = patterns::GroupType::kLines;
      lines.direction = Direction::kVertical;
      lines.positions_px = patterns::ReferenceLinePositions(1024, 64);
      lines.width_px = 2;
      s.sequence.groups.push_back(lines);
    }
  } else if (name == "sphere-moving" || name == "sphere-moving-rgb") {
    SphereObject sp;
    sp.center = Eigen::Vector3d(0, 0, 520);
    sp.radius = 80;
    sp.albedo = 0.9;
    s.scene.spheres.push_back(sp);
    s.motion_mm_per_frame = Eigen::Vector3d(2, 0, 0);
    s.sequence = SingleFringeSet();
    s.sequence.groups[0].jump_positions_px = patterns::ReferenceLinePositions(1024, 64);
    if (name == "sphere-moving-rgb") {
      s.sequence.groups[0].rgb_packed = true;
      s.render.colour_camera = true;
      s.render.colour_mixing = ColourCameraMixing();
    }
  } else if (name == "sphere-colour") {
    SphereObject sp;
    sp.center = Eigen::Vector3d(0, 0, 520);
    sp.radius = 80;
    sp.albedo = 0.5;  // its red is 0.5 × 1.67: no channel clips
    sp.colour = Eigen::Vector3d(1.0, 0.55, 0.25);
    s.scene.spheres.push_back(sp);
    PlaneObject wall = Wall(650, 0.55, true);
    wall.colour = Eigen::Vector3d(0.45, 0.75, 1.0);
    s.scene.planes.push_back(wall);
    s.render.colour_camera = true;
    s.render.colour_mixing = ColourCameraMixing();
  } else if (name == "plane500-rgb") {
    s.scene.planes.push_back(Wall(500));
    s.sequence = SingleFringeSet();
    s.sequence.groups[0].rgb_packed = true;
    s.sequence.groups[0].jump_positions_px = patterns::ReferenceLinePositions(1024, 64);
    s.render.colour_camera = true;
    s.render.colour_mixing = ColourCameraMixing();
  } else if (name == "relief-markers") {
    FRINGE_RETURN_IF_ERROR(AddRelief(&s.scene));
    s.sequence = SingleFringeSet();
    s.sequence.groups[0].markers = patterns::ReferenceMarkers(1024, 768);
  } else if (name == "board") {
    s.scene.planes.push_back(Wall(560, 0.5, true));
    PlaneObject board;
    const double a = 20.0 * M_PI / 180.0;
    board.center = Eigen::Vector3d(0, 0, 500);
    board.axis_u = Eigen::Vector3d(std::cos(a), 0, std::sin(a));
    board.axis_v = Eigen::Vector3d::UnitY();
    board.checker_mm = 25;
    board.checker_cols = 9;
    board.checker_rows = 6;
    board.half_u = 0.5 * 9 * 25 + 15;
    board.half_v = 0.5 * 6 * 25 + 15;
    board.albedo = 0.9;
    board.checker_albedo = 0.15;
    s.scene.planes.push_back(board);
  } else if (name == "mesh") {
    FRINGE_RETURN_IF_ERROR(AddRelief(&s.scene));
  } else if (name == "relief-gray") {
    FRINGE_RETURN_IF_ERROR(AddRelief(&s.scene));
    s.sequence.groups.clear();
    patterns::PatternGroup white, black;
    white.type = patterns::GroupType::kWhite;
    black.type = patterns::GroupType::kBlack;
    s.sequence.groups = {white, black};
    s.sequence.AddGrayCode(Direction::kVertical, 1, false);
  } else if (IsMultiViewPreset(name)) {
    auto mv = MakeMultiViewPreset(name);
    if (!mv.ok()) return mv.status();
    s = mv->views[0];  // the first view; `fringe simulate` writes them all
  } else if (IsStereoPreset(name)) {
    const std::string description = s.description;
    s = StereoPlane(name).left;  // the left camera's view; `fringe simulate` writes both
    s.name = name;
    s.description = description;
  } else if (name == "planes-gray") {
    const std::string description = s.description;
    s = PlanesGrayScenario(0, 0);
    s.description = description;
  } else {
    std::string names;
    for (const auto& p : ListPresets()) names += (names.empty() ? "" : ", ") + p.name;
    return Status::InvalidArgument("unknown preset '" + name + "' (known: " + names + ")");
  }
  s.sequence.NameFiles();
  // A colour camera takes an rgb_packed set in one shot.
  for (auto& g : s.sequence.groups)
    if (g.rgb_packed && s.render.colour_camera) g.files.resize(1);
  return s;
}

std::string ResourceDir() {
  if (const char* env = std::getenv("FRINGE_RESOURCE_DIR"); env && *env) return env;
  std::error_code ec;
  if (*FRINGE_SOURCE_RESOURCE_DIR && fs::exists(FRINGE_SOURCE_RESOURCE_DIR, ec))
    return FRINGE_SOURCE_RESOURCE_DIR;
  return FRINGE_INSTALL_RESOURCE_DIR;
}

namespace {

Status WriteImage(const std::string& path, const cv::Mat& image) {
  // Encoded in memory, then written with every write checked (imwrite does not report a full disk).
  std::vector<uchar> bytes;
  std::string ext = base::LowerExtension(path);
  try {
    if (!cv::imencode("." + (ext.empty() ? std::string("png") : ext), image, bytes))
      return Status::IoError(path + ": cannot encode image");
  } catch (const cv::Exception& e) {
    return Status::IoError(path + ": cannot encode image: " + e.err);
  }
  return base::WriteTextFileAtomically(path, std::string(bytes.begin(), bytes.end()));
}

}  // namespace

namespace {
Status WriteScenarioInto(const Scenario& sc, const std::string& dir, base::JobContext* job);
}  // namespace

Status WriteScenario(const Scenario& sc, const std::string& dir, base::JobContext* job) {
  std::error_code ec;
  if (dir.empty()) return Status::InvalidArgument("simulate: the output folder name is empty");
  const bool existed = fs::exists(dir, ec);
  if (existed && !fs::is_directory(dir, ec)) return Status::BadInput(dir + ": exists and is not a folder");
  Status st = WriteScenarioInto(sc, dir, job);
  // A folder this call created is removed again when it could not be completed.
  if (!st.ok() && !existed) fs::remove_all(dir, ec);
  return st;
}

namespace {
Status WriteScenarioInto(const Scenario& sc, const std::string& dir, base::JobContext* job) {
  std::error_code ec;
  fs::create_directories(fs::path(dir) / "truth", ec);
  if (ec) return Status::IoError(dir + ": cannot create folder: " + ec.message());
  const std::shared_ptr<const VirtualRig> shared = MakeVirtualRig(sc);  // through the scenario's lens
  const VirtualRig& rig = *shared;
  const int n = sc.sequence.FrameCount();
  if (job && !job->BeginStage("render", n + 1)) return Status::Cancelled();
  // Exposures (captures): a moving scene is rendered again for each.
  int exposures = 0;
  for (const auto& g : sc.sequence.groups) exposures += static_cast<int>(g.files.size());
  const bool moving = sc.motion_mm_per_frame.norm() > 0;
  int frame = 0, exposure = 0;
  auto rig_for = [&](int e) {
    const Scene moved = sc.scene.Moved((e - 0.5 * (exposures - 1)) * sc.motion_mm_per_frame);
    return MakeVirtualRig(sc, &moved);
  };
  for (size_t gi = 0; gi < sc.sequence.groups.size(); ++gi) {
    const auto& g = sc.sequence.groups[gi];
    if (g.rgb_packed && g.files.size() == 1) {  // one colour shot of the three steps
      const cv::Mat shot = moving ? rig_for(exposure)->RenderRgbPacked(sc.sequence, static_cast<int>(gi))
                                  : rig.RenderRgbPacked(sc.sequence, static_cast<int>(gi));
      FRINGE_RETURN_IF_ERROR(WriteImage((fs::path(dir) / g.files[0]).string(), shot));
      frame += g.FrameCount();
      ++exposure;
      if (job && !job->Step()) return Status::Cancelled();
      continue;
    }
    for (const auto& file : g.files) {
      const cv::Mat image = moving ? rig_for(exposure)->RenderFrame(sc.sequence, frame) : rig.RenderFrame(sc.sequence, frame);
      FRINGE_RETURN_IF_ERROR(WriteImage((fs::path(dir) / file).string(), image));
      ++frame;
      ++exposure;
      if (job && !job->Step()) return Status::Cancelled();
    }
  }
  const GroundTruth t = rig.Truth();
  std::vector<cv::Mat> uv;
  cv::split(t.projector, uv);
  FRINGE_RETURN_IF_ERROR(WriteImage((fs::path(dir) / "truth/depth.tiff").string(), t.depth));
  FRINGE_RETURN_IF_ERROR(WriteImage((fs::path(dir) / "truth/projector_u.tiff").string(), uv[0]));
  FRINGE_RETURN_IF_ERROR(WriteImage((fs::path(dir) / "truth/projector_v.tiff").string(), uv[1]));
  FRINGE_RETURN_IF_ERROR(WriteImage((fs::path(dir) / "truth/mask.png").string(), t.mask));
  // Gray-code sequences: the stripe index each pixel centre sees (the projector's code), NaN where
  // the pixel has no truth.
  for (const auto& g : sc.sequence.groups) {
    if (g.type != patterns::GroupType::kGrayCode) continue;
    const bool vertical = g.direction == Direction::kVertical;
    cv::Mat code(t.mask.size(), CV_32F);
    for (int y = 0; y < code.rows; ++y)
      for (int x = 0; x < code.cols; ++x) {
        const float c = uv[vertical ? 0 : 1].ptr<float>(y)[x];
        code.ptr<float>(y)[x] = std::isfinite(c) && t.mask.ptr<uint8_t>(y)[x]
                                    ? static_cast<float>(std::floor((std::floor(c + 0.5) + 0.5) / g.stripe_px))
                                    : NAN;
      }
    FRINGE_RETURN_IF_ERROR(WriteImage((fs::path(dir) / (vertical ? "truth/code_u.tiff" : "truth/code_v.tiff")).string(), code));
  }
  // The sensor with the camera's own lens (a fisheye preset's too).
  const geometry::SensorCalibration sensor = ScenarioSensor(sc);
  FRINGE_RETURN_IF_ERROR(geometry::WriteSensorCalibration((fs::path(dir) / "calibration.yaml").string(), sensor));
  FRINGE_RETURN_IF_ERROR(geometry::WriteSensorCalibration((fs::path(dir) / "truth/calibration.yaml").string(), sensor));
  // sequence.json last: a folder with it is complete.
  FRINGE_RETURN_IF_ERROR(sc.sequence.Save((fs::path(dir) / "sequence.json").string()));
  if (job) job->Step();
  return Status::Ok();
}
}  // namespace

base::StatusOr<GroundTruth> ReadGroundTruth(const std::string& dir) {
  GroundTruth t;
  const fs::path d(dir);
  auto read = [&](const char* name, int flags, cv::Mat* out) -> Status {
    const std::string p = (d / name).string();
    std::error_code ec;
    if (!fs::exists(p, ec)) return Status::BadInput(p + ": missing (not a ground-truth folder?)");
    auto image = base::ReadImageFile(p, flags);  // a regular, whole file (never a FIFO)
    if (!image.ok()) return image.status();
    *out = std::move(image).value();
    return Status::Ok();
  };
  FRINGE_RETURN_IF_ERROR(read("depth.tiff", cv::IMREAD_UNCHANGED, &t.depth));
  FRINGE_RETURN_IF_ERROR(read("mask.png", cv::IMREAD_GRAYSCALE, &t.mask));
  cv::Mat u, v;
  FRINGE_RETURN_IF_ERROR(read("projector_u.tiff", cv::IMREAD_UNCHANGED, &u));
  FRINGE_RETURN_IF_ERROR(read("projector_v.tiff", cv::IMREAD_UNCHANGED, &v));
  if (t.depth.type() != CV_32F || t.depth.size() != t.mask.size())
    return Status::BadInput(dir + ": depth.tiff must be float and match mask.png");
  cv::merge(std::vector<cv::Mat>{u, v}, t.projector);
  return t;
}

}  // namespace fringe::sim
