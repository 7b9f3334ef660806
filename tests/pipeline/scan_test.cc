// End-to-end acceptance on the virtual rig (1280x1024 camera, 1024x768 projector, 200 mm baseline,
// σ = 1 DN, 3-step fringes with 16 periods + a 1-period cue).
//
// Expected noise: I'' ≈ 100 DN gives σ_φ = sqrt(2/3)/100 ≈ 0.0082 rad, σ_u = σ_φ·64/2π ≈ 0.083
// projector px; with du^p/dZ ≈ 1500·sin(21.8°)/540 ≈ 1.03 px/mm that is σ_Z ≈ 0.08 mm at 500 mm.
// The issue's bounds (RMS ≤ 0.10 mm, |mean| ≤ 0.02 mm, ≥ 99 %) leave ~20 % for the sample and
// for the steeper parts of the sphere.
#include <gtest/gtest.h>

#include <atomic>
#include <filesystem>
#include <unistd.h>

#include "core/devices/folder_camera.h"
#include "core/devices/virtual_devices.h"
#include "core/mesh/mesh_io.h"
#include "core/pipeline/live3d.h"
#include "core/pipeline/evaluate.h"
#include "core/base/atomic_file.h"
#include "core/pipeline/project.h"
#include "core/pipeline/scan.h"
#include "core/sim/presets.h"
#include "tests/support/small_scenario.h"

namespace fringe::pipeline {
namespace {
namespace fs = std::filesystem;
using base::Status;

struct Scanned {
  sim::Scenario scenario;
  ScanResult result;
  sim::GroundTruth truth;
};

// `camera`: the preset's lens scaled to that sensor (default its own), for tests of files and
// bookkeeping where the size proves nothing.
Scanned ScanPreset(const std::string& name, ScanOptions opt = {}, cv::Size camera = {}) {
  Scanned s;
  auto sc = sim::MakePreset(name);
  EXPECT_TRUE(sc.ok());
  s.scenario = camera.area() > 0 ? ResizeCamera(*sc, camera.width, camera.height) : *sc;
  devices::DeviceSet dev = devices::MakeVirtualDevices(s.scenario);
  base::Status st = RunScan(dev, s.scenario.sequence, s.scenario.rig, opt, nullptr, &s.result);
  EXPECT_TRUE(st.ok()) << st.ToString();
  s.truth = sim::VirtualRig(s.scenario.rig, s.scenario.scene, s.scenario.render).Truth();
  return s;
}

TruthEvaluation Evaluate(const Scanned& s, int margin) {
  TruthEvaluationOptions o;
  o.edge_margin_px = margin;
  auto ev = EvaluateAgainstTruth(s.result.cloud, s.truth, s.scenario.rig.camera, o);
  EXPECT_TRUE(ev.ok()) << ev.status().ToString();
  return *ev;
}

TEST(Scan, FlatBoardAt500mmMeetsTheAccuracyBounds) {
  const Scanned s = ScanPreset("plane500");
  const TruthEvaluation ev = Evaluate(s, 0);
  EXPECT_LE(ev.rms_mm, 0.10);
  EXPECT_LE(std::abs(ev.mean_mm), 0.02);
  EXPECT_GE(ev.valid_fraction, 0.99);
  EXPECT_GT(ev.rms_mm, 0.04);  // and not suspiciously better than the noise allows
  EXPECT_EQ(ev.outliers, 0u) << "the noise (RMS 0.085 mm) never reaches 1 mm";
  // Every 100th point 10 mm further along its ray (a wrong fringe order): those are the outliers
  // (but for any that fall on no truth pixel, of which there are ev.outside in all).
  geometry::PointCloud moved = s.result.cloud;
  size_t shifted = 0;
  for (size_t i = 0; i < moved.points.size(); i += 100) {
    if (!geometry::PointCloud::IsValid(moved.points[i])) continue;
    moved.points[i] *= 1.0f + 10.0f / moved.points[i].norm();
    ++shifted;
  }
  auto bad = EvaluateAgainstTruth(moved, s.truth, s.scenario.rig.camera, {});
  ASSERT_TRUE(bad.ok());
  EXPECT_GT(shifted, 10000u);
  EXPECT_LE(bad->outliers, shifted);
  EXPECT_GE(bad->outliers + ev.outside, shifted);
  EXPECT_NEAR(bad->outlier_fraction, double(bad->outliers) / bad->points, 1e-12);
  // The flat-board report agrees with the truth comparison.
  auto plane = EvaluatePlane(s.result.cloud);
  ASSERT_TRUE(plane.ok());
  EXPECT_NEAR(plane->plane.d * (plane->plane.normal.z() > 0 ? 1 : -1), -500.0, 0.01);
  EXPECT_LE(plane->rms_mm, 0.10);
  EXPECT_GT(s.result.mesh.faces.size(), 2u * 1200 * 1000);
}

TEST(Scan, SphereMeetsTheSameBoundsAwayFromItsSilhouette) {
  const Scanned s = ScanPreset("sphere");
  const TruthEvaluation ev = Evaluate(s, 10);
  EXPECT_LE(ev.rms_mm, 0.10);
  EXPECT_LE(std::abs(ev.mean_mm), 0.02);
  EXPECT_GE(ev.valid_fraction, 0.99);
}

TEST(Scan, StepMeetsTheBoundsAwayFromTheEdgeAndIsNotBridged) {
  const Scanned s = ScanPreset("step");
  const TruthEvaluation ev = Evaluate(s, 3);
  EXPECT_LE(ev.rms_mm, 0.10);
  EXPECT_LE(std::abs(ev.mean_mm), 0.02);
  EXPECT_GE(ev.valid_fraction, 0.99);
  // No face connects the 480 mm and 500 mm levels.
  const auto& m = s.result.mesh;
  ASSERT_GT(m.faces.size(), 0u);
  size_t bridging = 0;
  for (const auto& f : m.faces) {
    float lo = 1e9f, hi = -1e9f;
    for (int v : f) {
      lo = std::min(lo, m.vertices.points[v].z());
      hi = std::max(hi, m.vertices.points[v].z());
    }
    bridging += (hi - lo) > 5.0f;
  }
  EXPECT_EQ(bridging, 0u);
}

TEST(Scan, OtherEncodingsReachTheSameAccuracy) {
  for (const char* preset : {"plane500-gray", "plane500-3freq"}) {
    const Scanned s = ScanPreset(preset);
    const TruthEvaluation ev = Evaluate(s, 0);
    EXPECT_LE(ev.rms_mm, 0.10) << preset;
    EXPECT_GE(ev.valid_fraction, 0.99) << preset;
  }
  ScanOptions eight;
  eight.triangulation.method = reconstruct::Method::kEightImage;
  const Scanned xy = ScanPreset("plane500-xy", eight);
  EXPECT_LE(Evaluate(xy, 0).rms_mm, 0.10);
}

// Three images with markers (phase_shifting.md §3), searched along epipolar curves of the scan's
// own calibration. Same noise as above, so the same bound; every region of the step (its shadow
// splits the view) must get its fringe order, so no point is a fringe off. (Reference lines and
// phase jumps: decode_test's AbsolutePhase tests, against the projector truth.)
TEST(Scan, ThreeImageScanWithMarkersIsAbsolute) {
  {
    const Scanned s = ScanPreset("step-markers");
    const TruthEvaluation ev = Evaluate(s, 0);
    EXPECT_LE(ev.rms_mm, 0.15);
    EXPECT_LE(ev.outlier_fraction, 0.001);
    EXPECT_GE(ev.valid_fraction, 0.95);
  }
}

// One fringe set and nothing else: the scan refuses (each region a whole number of fringes off
// is 10 mm or more), unless the unknown offset is accepted.
TEST(Scan, RelativePhaseIsRefusedUnlessAccepted) {
  auto sc = sim::MakePreset("step-1freq");
  ASSERT_TRUE(sc.ok());
  devices::DeviceSet dev = devices::MakeVirtualDevices(*sc);
  ScanResult r;
  Status st = RunScan(dev, sc->sequence, sc->rig, {}, nullptr, &r);
  EXPECT_EQ(st.code(), base::StatusCode::kUnsupported);
  EXPECT_NE(st.message().find("--absolute none"), std::string::npos) << st.message();
  ScanOptions accept;
  accept.decode.absolute = decode::AbsoluteMethod::kNone;
  accept.make_mesh = false;
  devices::DeviceSet dev2 = devices::MakeVirtualDevices(*sc);
  st = RunScan(dev2, sc->sequence, sc->rig, accept, nullptr, &r);
  ASSERT_TRUE(st.ok()) << st.ToString();
  EXPECT_TRUE(r.decoded().vertical.relative);
  EXPECT_GT(r.points, 1000000u);
}

TEST(Scan, CancelMidwayLeavesNoPartialResult) {
  auto sc = sim::MakePreset("plane500");
  ASSERT_TRUE(sc.ok());
  devices::DeviceSet dev = devices::MakeVirtualDevices(*sc);
  int frames_seen = 0;
  base::JobContext job([&](const base::Progress& p) {
    if (p.stage == "capture" && ++frames_seen == 4) return false;  // cancel after 3 captures
    return true;
  });
  ScanResult r;
  r.points = 12345;  // a previous result in the same object must not survive half-updated
  base::Status s = RunScan(dev, sc->sequence, sc->rig, {}, &job, &r);
  EXPECT_EQ(s.code(), base::StatusCode::kCancelled);
  EXPECT_EQ(r.points, 0u);
  EXPECT_TRUE(r.cloud.points.empty());
  EXPECT_TRUE(r.captures().empty());
  EXPECT_TRUE(r.mesh.faces.empty());
  // Cancelling during processing (after all captures) also leaves nothing behind.
  base::JobContext late([&](const base::Progress& p) { return p.stage != "mesh"; });
  s = RunScan(dev, sc->sequence, sc->rig, {}, &late, &r);
  EXPECT_EQ(s.code(), base::StatusCode::kCancelled);
  EXPECT_TRUE(r.cloud.points.empty());
  EXPECT_TRUE(r.mesh.faces.empty());
}

TEST(Scan, ProgressIsMonotoneAndReachesTheEnd) {
  auto sc = sim::MakePreset("plane500");
  ASSERT_TRUE(sc.ok());
  devices::DeviceSet dev = devices::MakeVirtualDevices(*sc);
  std::vector<double> f;
  base::JobContext job([&](const base::Progress& p) {
    f.push_back(p.fraction);
    return true;
  });
  job.SetPlan({{"capture", 6}, {"decode", 1}, {"triangulate", 1}, {"filter", 1}, {"mesh", 1}});
  ScanResult r;
  ASSERT_TRUE(RunScan(dev, sc->sequence, sc->rig, {}, &job, &r).ok());
  for (size_t i = 1; i < f.size(); ++i) EXPECT_GE(f[i], f[i - 1]);
  EXPECT_NEAR(f.back(), 1.0, 1e-9);
  EXPECT_TRUE(r.summary.status.ok());
  EXPECT_EQ(r.summary.statistics.at("points"), static_cast<double>(r.points));
  EXPECT_NE(r.summary.BriefReport().find("faces="), std::string::npos);
}

class ProjectTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("fringe_project_" + std::to_string(::getpid()));
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

std::shared_ptr<const ScanResult> Shared(const Scanned& s, const std::string& device = "virtual") {
  auto r = std::make_shared<ScanResult>(s.result);
  r->setup.device = device;
  r->setup.source = s.scenario.name;
  return r;
}

TEST_F(ProjectTest, EachScanKeepsItsOwnCapturesSequenceAndCalibration) {
  const Scanned plane = ScanPreset("plane500", {}, {320, 256});
  // A second scan with another sequence (4 steps, 8 periods) and another rig.
  auto sc = sim::MakePreset("sphere");
  ASSERT_TRUE(sc.ok());
  *sc = ResizeCamera(*sc, 320, 256);
  sc->sequence = patterns::PatternSequence::MultiFrequency(1024, 768, patterns::Direction::kVertical, {128, 1024}, 4);
  sc->sequence.NameFiles();
  Scanned sphere;
  sphere.scenario = *sc;
  devices::DeviceSet dev = devices::MakeVirtualDevices(*sc);
  ASSERT_TRUE(RunScan(dev, sc->sequence, sc->rig, {}, nullptr, &sphere.result).ok());
  Project p;
  p.name = "demo";
  ASSERT_TRUE(SaveProject(dir_.string(), {{"plane", Shared(plane), "", {}}, {"sphere", Shared(sphere), "", {}}}, &p).ok());
  auto back = LoadProject(dir_.string());
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_EQ(back->name, "demo");
  EXPECT_EQ(back->version, 3);
  ASSERT_EQ(back->scans.size(), 2u);
  EXPECT_NE(back->scans[0].captures, back->scans[1].captures);
  const Scanned* made[2] = {&plane, &sphere};
  for (int i = 0; i < 2; ++i) {
    const ProjectScan& ps = back->scans[i];
    EXPECT_EQ(ps.points, made[i]->result.points);
    auto folder = devices::OpenCaptureFolder((dir_ / ps.captures).string());
    ASSERT_TRUE(folder.ok()) << folder.status().ToString();
    EXPECT_EQ(folder->sequence.FrameCount(), made[i]->scenario.sequence.FrameCount());
    EXPECT_EQ(folder->sequence.groups[0].steps, made[i]->scenario.sequence.groups[0].steps);
    // Reconstructing the saved captures with the saved calibration gives the same scan.
    auto loaded = LoadProjectScan(dir_.string(), ps);
    ASSERT_TRUE(loaded.ok()) << loaded.status().ToString();
    EXPECT_EQ(loaded->mesh.faces.size(), made[i]->result.mesh.faces.size());
    ScanResult replay;
    ASSERT_TRUE(ProcessCaptures(loaded->captures(), loaded->setup.sequence, *loaded->setup.sensor.CameraProjector(), {},
                                nullptr, &replay).ok());
    EXPECT_EQ(replay.points, made[i]->result.points);
  }
  // Nothing half-written is left behind.
  for (const auto& e : fs::recursive_directory_iterator(dir_))
    EXPECT_FALSE(base::IsTemporaryName(e.path().filename().string())) << e.path();

  // Saving again with the first scan kept (as stored) and the second dropped: the kept scan's
  // files are untouched, the dropped one's folder goes once the new manifest is in force.
  const auto plane_file = dir_ / back->scans[0].file;
  const auto stamp = fs::last_write_time(plane_file);
  Project again = *back;
  ASSERT_TRUE(SaveProject(dir_.string(), {{"plane renamed", nullptr, dir_.string(), back->scans[0]}}, &again).ok());
  auto third = LoadProject(dir_.string());
  ASSERT_TRUE(third.ok());
  ASSERT_EQ(third->scans.size(), 1u);
  EXPECT_EQ(third->scans[0].name, "plane renamed");
  EXPECT_EQ(fs::last_write_time(plane_file), stamp);
  EXPECT_FALSE(fs::exists(dir_ / "scans" / back->scans[1].folder));

  // Copied into another project folder, the scan arrives whole.
  const fs::path other = dir_.string() + "_copy";
  Project copy;
  ASSERT_TRUE(SaveProject(other.string(), {{"plane", nullptr, dir_.string(), third->scans[0]}}, &copy).ok());
  auto copied = LoadProjectScan(other.string(), copy.scans[0]);
  ASSERT_TRUE(copied.ok()) << copied.status().ToString();
  EXPECT_EQ(copied->captures().size(), plane.result.captures().size());
  fs::remove_all(other);
}

TEST_F(ProjectTest, AnInterruptedSaveLeavesThePreviousProject) {
  const Scanned plane = ScanPreset("plane500", {}, {320, 256});
  Project p;
  ASSERT_TRUE(SaveProject(dir_.string(), {{"first", Shared(plane), "", {}}}, &p).ok());
  const std::string before = *base::ReadTextFile((dir_ / "project.json").string());
  // The save is stopped after its first new scan (as a crash would stop it): project.json is the
  // previous one and still loads with its scan.
  base::JobContext job([](const base::Progress&) { return false; });
  Status s = SaveProject(dir_.string(), {{"first", nullptr, dir_.string(), p.scans[0]}, {"second", Shared(plane), "", {}}},
                         &p, &job);
  EXPECT_EQ(s.code(), base::StatusCode::kCancelled);
  EXPECT_EQ(*base::ReadTextFile((dir_ / "project.json").string()), before);
  auto back = LoadProject(dir_.string());
  ASSERT_TRUE(back.ok());
  ASSERT_EQ(back->scans.size(), 1u);
  EXPECT_TRUE(LoadProjectScan(dir_.string(), back->scans[0]).ok());
}

TEST_F(ProjectTest, BadManifestsAreRefusedNamingTheField) {
  fs::create_directories(dir_);
  auto write = [&](const std::string& text) { ASSERT_TRUE(base::WriteTextFileAtomically((dir_ / "project.json").string(), text).ok()); };
  write(R"({"format":"fringe-project","version":2,"scans":[{"name":"a","folder":"a","file":"../../etc/passwd","captures":"scans/a/captures","calibration":"scans/a/calibration.yaml"}]})");
  auto r = LoadProject(dir_.string());
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("scans[0].file"), std::string::npos) << r.status().message();
  write(R"({"format":"fringe-project","version":7})");
  EXPECT_NE(LoadProject(dir_.string()).status().message().find("version"), std::string::npos);
  write(R"({"format":"fringe-project","version":2,"scans":[{"name":"a"}]})");
  EXPECT_NE(LoadProject(dir_.string()).status().message().find("scans[0]"), std::string::npos);
  write("[1, 2");
  EXPECT_FALSE(LoadProject(dir_.string()).ok());
}

// Two cameras and an uncalibrated projector (phase_shifting.md §8) through the one scan path:
// the virtual two-camera rig captures each pattern with both cameras together; the kept captures
// (DIR/left, DIR/right) open again as a stereo folder device that PrepareScan resolves with its
// stereo.yaml; the cloud is matched by phase and beats one camera on the same left frames (the
// projector's gamma 2.2 cancels); a project keeps both cameras' frames and the calibration.
TEST_F(ProjectTest, TwoCameraScanMatchesByPhaseAndKeepsBothCamerasFrames) {
  const sim::StereoScenario st = testing_support::SmallStereoScenario("stereo-plane");
  const fs::path kept = dir_ / "kept";
  devices::DeviceSet rig = devices::MakeVirtualStereoDevices(st);
  ASSERT_EQ(rig.CameraCount(), 2u);
  const geometry::SensorCalibration pair = geometry::SensorCalibration::FromStereo(st.stereo);
  ScanOptions opt;
  opt.keep_captures_dir = kept.string();
  // The uncompensated gamma's phase error, times 4 from one frequency to the next, exceeds the
  // default 1.2 rad temporal unwrapping accepts at many pixels; allow it (as --max-unwrap-residual).
  opt.decode.max_unwrap_residual = 2.0;
  auto direct = std::make_shared<ScanResult>();
  Status s = RunScan(rig, st.left.sequence, pair, opt, nullptr, direct.get());
  ASSERT_TRUE(s.ok()) << s.ToString();
  ASSERT_EQ(direct->cameras.at(1).captures.size(), direct->captures().size());
  EXPECT_EQ(direct->captures().size(), 18u);
  EXPECT_TRUE(fs::exists(kept / "left" / "sequence.json") && fs::exists(kept / "right" / "sequence.json"));
  ASSERT_TRUE(geometry::WriteSensorCalibration((kept / "stereo.yaml").string(), pair).ok());

  ScanPlan plan;
  plan.device.backend = "folder";
  plan.device.source = kept.string();
  plan.sensor = geometry::SensorKind::kCameraRig;
  plan.options.decode.max_unwrap_residual = 2.0;
  auto prepared = PrepareScan(plan);
  ASSERT_TRUE(prepared.ok()) << prepared.status().ToString();
  EXPECT_EQ(prepared->setup.calibration, (kept / "stereo.yaml").string());
  auto r = std::make_shared<ScanResult>();
  s = RunPreparedScan(*prepared, nullptr, r.get());
  ASSERT_TRUE(s.ok()) << s.ToString();
  EXPECT_EQ(r->points, direct->points);  // the replay is the same frames
  EXPECT_EQ(r->summary.statistics.at("stereo_matched"), static_cast<double>(r->stereo_report.matched));
  EXPECT_GT(r->mesh.faces.size(), r->points);

  // Against the truth: both cameras' board (where both see it), and one camera on the same frames.
  const sim::GroundTruth truth = sim::VirtualRig(st.left.rig, st.left.scene, st.left.render).Truth();
  auto two = EvaluateAgainstTruth(r->cloud, truth, st.left.rig.camera, {});
  ScanResult single;
  ASSERT_TRUE(ProcessCaptures(r->captures(), r->setup.sequence, st.left.rig, {}, nullptr, &single).ok());
  auto one = EvaluateAgainstTruth(single.cloud, truth, st.left.rig.camera, {});
  ASSERT_TRUE(two.ok() && one.ok());
  // The overlap: lit left pixels whose true point the right camera sees lit too.
  const sim::GroundTruth right_truth = sim::VirtualRig(st.right.rig, st.right.scene, st.right.render).Truth();
  long overlap = 0, matched = 0;
  for (int y = 0; y < truth.depth.rows; ++y)
    for (int x = 0; x < truth.depth.cols; ++x) {
      const float z = truth.depth.at<float>(y, x);
      Eigen::Vector2d n, px;
      if (!std::isfinite(z) || !truth.mask.at<uint8_t>(y, x) || !st.left.rig.camera.PixelToNormalized({x, y}, &n)) continue;
      if (!st.stereo.right.Project(st.stereo.right_from_left * Eigen::Vector3d(n.x() * z, n.y() * z, z), &px)) continue;
      const int rx = static_cast<int>(std::lround(px.x())), ry = static_cast<int>(std::lround(px.y()));
      if (rx < 0 || ry < 0 || rx >= right_truth.mask.cols || ry >= right_truth.mask.rows || !right_truth.mask.at<uint8_t>(ry, rx))
        continue;
      ++overlap;
      matched += geometry::PointCloud::IsValid(r->cloud.points[static_cast<size_t>(y) * r->cloud.width + x]);
    }
  std::printf("two cameras (320x256): %.4f mm on %.1f%% of the overlap (%.1f%% of the image), one camera %.4f mm (%.1fx)\n",
              two->rms_mm, 100.0 * matched / std::max(1L, overlap), 100 * two->valid_fraction, one->rms_mm,
              one->rms_mm / two->rms_mm);
  const auto& rep = r->stereo_report;
  std::printf("candidates %ld, no match %ld, off epipolar %ld, inconsistent %ld, ray gap %ld, matched %ld; decoded %.3f / %.3f\n",
              rep.candidates, rep.no_match, rep.off_epipolar, rep.inconsistent, rep.ray_gap, rep.matched,
              r->decoded().valid_fraction, r->cameras.at(1).decoded.valid_fraction);
  EXPECT_GT(one->rms_mm, 3 * two->rms_mm);
  EXPECT_GT(matched, 0.95 * overlap);  // measured 98.3 %
  EXPECT_LT(two->outlier_fraction, 0.002);

  // The project keeps both cameras' frames and their calibration, and reads them back.
  Project p;
  ASSERT_TRUE(SaveProject((dir_ / "proj").string(), {{"pair", r, {}, {}}}, &p).ok());
  ASSERT_EQ(p.scans.size(), 1u);
  EXPECT_EQ(p.scans[0].sensor, geometry::SensorKind::kCameraRig);
  EXPECT_EQ(p.scans[0].method, "stereo-phase");
  ASSERT_EQ(p.scans[0].cameras.size(), 2u);
  EXPECT_TRUE(fs::exists(dir_ / "proj" / p.scans[0].cameras[1] / "sequence.json"));
  auto stored = geometry::ReadSensorCalibration((dir_ / "proj" / p.scans[0].calibration).string());
  ASSERT_TRUE(stored.ok()) << stored.status().ToString();
  EXPECT_EQ(stored->kind, geometry::SensorKind::kCameraRig);
  auto loaded = LoadProject((dir_ / "proj").string());
  ASSERT_TRUE(loaded.ok()) << loaded.status().ToString();
  ASSERT_EQ(loaded->scans[0].sensor, geometry::SensorKind::kCameraRig);
  auto back = LoadProjectScan((dir_ / "proj").string(), loaded->scans[0]);
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_EQ(back->setup.sensor.kind, geometry::SensorKind::kCameraRig);
  EXPECT_EQ(back->setup.options.decode.max_unwrap_residual, 2.0);  // the scan's own options came back
  ASSERT_EQ(back->cameras.at(1).captures.size(), 18u);
  ScanResult again;
  ASSERT_TRUE(ProcessStereoCaptures(back->captures(), back->cameras.at(1).captures, back->setup.sequence, back->setup.sensor,
                                    back->setup.options, nullptr, &again).ok());
  EXPECT_EQ(again.points, r->points);
  auto replayed = ReprocessProjectScan((dir_ / "proj").string(), loaded->scans[0]);
  ASSERT_TRUE(replayed.ok()) << replayed.status().ToString();
  EXPECT_EQ(replayed->points, r->points);
  // Copied into another project (a stored scan, not in memory): both folders go along.
  Project copy;
  ASSERT_TRUE(SaveProject((dir_ / "copy").string(), {{"pair", nullptr, (dir_ / "proj").string(), loaded->scans[0]}}, &copy).ok());
  EXPECT_EQ(copy.scans[0].sensor, geometry::SensorKind::kCameraRig);
  auto copied = LoadProjectScan((dir_ / "copy").string(), copy.scans[0]);
  ASSERT_TRUE(copied.ok()) << copied.status().ToString();
  EXPECT_EQ(copied->cameras.at(1).captures.size(), 18u);

  // Bad input. One camera asked for two:
  ScanPlan one_camera;
  one_camera.device.source = "plane500";
  one_camera.sensor = geometry::SensorKind::kCameraRig;
  auto refused = PrepareScan(one_camera);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.status().message().find("second one"), std::string::npos) << refused.status().ToString();
  // A calibration whose right camera is not the second camera's size:
  geometry::StereoPair wrong = st.stereo;
  wrong.right = testing_support::ScaledCamera(st.right.rig.camera, 2.0);
  plan.calibration = geometry::SensorCalibration::FromStereo(wrong);
  refused = PrepareScan(plan);
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.status().code(), base::StatusCode::kBadInput);
  EXPECT_NE(refused.status().message().find("right camera gives 320x256"), std::string::npos) << refused.status().ToString();
  // Cameras that do not overlap: the right one turned away sees no fringes the left one sees.
  sim::StereoScenario apart = st;
  apart.right.scene.planes[0].center.z() = -500;  // its board behind it
  devices::DeviceSet away = devices::MakeVirtualStereoDevices(apart);
  ScanOptions no_keep;
  ScanResult none;
  s = RunScan(away, st.left.sequence, pair, no_keep, nullptr, &none);
  EXPECT_FALSE(s.ok());
  EXPECT_TRUE(none.cameras.empty());  // never a partial result
  // A stereo folder whose right camera recorded another sequence:
  fs::remove(kept / "right" / "frame_017.png");
  patterns::PatternSequence shorter = st.left.sequence;
  shorter.groups.pop_back();
  shorter.NameFiles();
  ASSERT_TRUE(shorter.Save((kept / "right" / "sequence.json").string()).ok());
  plan.calibration.reset();
  refused = PrepareScan(plan);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.status().message().find("different sequences"), std::string::npos) << refused.status().ToString();
  // A manifest whose right captures leave the project:
  auto manifest = base::ReadTextFile((dir_ / "proj" / "project.json").string());
  ASSERT_TRUE(manifest.ok());
  std::string text = *manifest;
  const std::string from = "\"" + p.scans[0].cameras[1] + "\"";
  ASSERT_NE(text.find(from), std::string::npos);
  text.replace(text.find(from), from.size(), "\"../elsewhere\"");
  ASSERT_TRUE(base::WriteTextFileAtomically((dir_ / "proj" / "project.json").string(), text).ok());
  auto bad = LoadProject((dir_ / "proj").string());
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("cameras[1]"), std::string::npos) << bad.status().ToString();
}

TEST(FolderCamera, MissingFrameAndExhaustionAreReported) {
  const fs::path dir = fs::temp_directory_path() / ("fringe_folder_" + std::to_string(::getpid()));
  auto sc = sim::MakePreset("plane500");
  ASSERT_TRUE(sc.ok());
  ASSERT_TRUE(sim::WriteScenario(*sc, dir.string()).ok());
  auto folder = devices::OpenCaptureFolder(dir.string());
  ASSERT_TRUE(folder.ok());
  devices::FolderCamera cam(*folder);
  EXPECT_EQ(cam.Info().width, 1280);
  cv::Mat f;
  for (int i = 0; i < 6; ++i) ASSERT_TRUE(cam.Capture(&f).ok());
  EXPECT_NE(cam.Capture(&f).message().find("no more frames"), std::string::npos);
  fs::remove(dir / "frame_004.png");
  auto broken = devices::OpenCaptureFolder(dir.string());
  ASSERT_FALSE(broken.ok());
  EXPECT_NE(broken.status().message().find("frame_004.png: missing frame"), std::string::npos)
      << broken.status().message();
  fs::remove_all(dir);
}

}  // namespace
}  // namespace fringe::pipeline

namespace fringe::pipeline {
namespace {

// A camera of any lens scans as a pinhole one does: the virtual 185° fisheye beside the projector
// (sphere-fisheye) is prepared, captured and triangulated through its rays, and its points lie on
// the true surface.
TEST(AnyLens, AFisheyeCameraAndProjectorScanOnTheTrueSurface) {
  ScanPlan plan;
  plan.device.source = "sphere-fisheye";
  auto prepared = PrepareScan(plan);
  ASSERT_TRUE(prepared.ok()) << prepared.status().ToString();
  EXPECT_STREQ(geometry::LensName(prepared->setup.sensor.cameras[0].lens), "equidistant-fisheye");
  ScanResult r;
  const Status s = RunPreparedScan(*prepared, nullptr, &r);
  ASSERT_TRUE(s.ok()) << s.ToString();
  auto sc = sim::MakePreset("sphere-fisheye");
  ASSERT_TRUE(sc.ok());
  const sim::GroundTruth truth = sim::MakeVirtualRig(*sc)->Truth();
  ASSERT_EQ(truth.points.cols, r.cloud.width);
  double ss = 0;
  long n = 0, far = 0;
  const long lit = cv::countNonZero(truth.mask);
  for (int y = 0; y < truth.points.rows; ++y)
    for (int x = 0; x < truth.points.cols; ++x) {
      const auto& p = r.cloud.points[static_cast<size_t>(y) * r.cloud.width + x];
      const cv::Vec3f t = truth.points.at<cv::Vec3f>(y, x);
      if (!geometry::PointCloud::IsValid(p) || !truth.mask.at<uint8_t>(y, x) || !std::isfinite(t[0])) continue;
      const double e = (p - Eigen::Vector3f(t[0], t[1], t[2])).norm();
      far += e > 2.0;
      ss += e * e;
      ++n;
    }
  const double rms = std::sqrt(ss / std::max(1L, n));
  std::printf("fisheye + projector: %zu points, %ld of the %ld lit pixels, RMS %.4f mm, %ld beyond 2 mm\n", r.points, n,
              lit, rms, far);
  // The projector lights the middle of the fisheye's view (~19k of its pixels); every lit pixel
  // but the mixed ones at the sphere's limb and the shadow edges gives a point. Measured: 0.19 mm
  // on 98.5 % of them. A fringe period spans ~9 of the fisheye's pixels (~85 of plane500's
  // pinhole), so each pixel's phase is noisier than a pinhole scan's.
  EXPECT_GT(lit, 15000);
  EXPECT_GT(n, 0.9 * lit);
  EXPECT_LT(rms, 0.4);
  EXPECT_GT(rms, 0.02);  // not a copy of the truth
  EXPECT_LT(far, n / 500);
  EXPECT_GT(r.mesh.faces.size(), r.points);  // meshed on the fisheye's grid
}

}  // namespace
}  // namespace fringe::pipeline

namespace fringe::pipeline {
namespace {

// What the 3D view shows: a dense organized scan thinned on its camera grid to the face budget,
// a small one as it is.
TEST(DisplayMesh, ADenseScanIsThinnedOnItsGridAndASmallOneKept) {
  ScanPlan plan;
  plan.device.source = "plane500";
  auto prepared = PrepareScan(plan);
  ASSERT_TRUE(prepared.ok());
  ScanResult r;
  ASSERT_TRUE(RunPreparedScan(*prepared, nullptr, &r).ok());
  ASSERT_GT(r.mesh.faces.size(), 2000000u);  // 1280 x 1024
  const geometry::TriangleMesh shown = DisplayMesh(r, 400000);
  EXPECT_LE(shown.faces.size(), 400000u);
  EXPECT_GT(shown.faces.size(), 200000u);  // a stride of 3: about 2.6 M / 9
  const geometry::TriangleMesh same = DisplayMesh(r, r.mesh.faces.size());
  EXPECT_EQ(same.faces.size(), r.mesh.faces.size());
  // Its points are scan points (each the first valid one of its block).
  for (size_t i = 0; i < shown.vertices.points.size(); i += 997)
    if (geometry::PointCloud::IsValid(shown.vertices.points[i])) EXPECT_NEAR(shown.vertices.points[i].z(), 500, 2);
}

}  // namespace
}  // namespace fringe::pipeline
