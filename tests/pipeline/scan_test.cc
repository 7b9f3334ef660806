// End-to-end acceptance on the virtual rig (1280x1024 camera, 1024x768 projector, 200 mm baseline,
// σ = 1 DN, 3-step fringes with 16 periods + a 1-period cue).
//
// Expected noise: I'' ≈ 100 DN gives σ_φ = sqrt(2/3)/100 ≈ 0.0082 rad, σ_u = σ_φ·64/2π ≈ 0.083
// projector px; with du^p/dZ ≈ 1500·sin(21.8°)/540 ≈ 1.03 px/mm that is σ_Z ≈ 0.08 mm at 500 mm.
// The bounds (RMS ≤ 0.10 mm, |mean| ≤ 0.02 mm, ≥ 99 %) leave ~20 % for the sample and
// for the steeper parts of the sphere.
#include <gtest/gtest.h>

#include <atomic>
#include <filesystem>
#include <unistd.h>

#include "core/devices/folder_camera.h"
#include "core/devices/virtual_devices.h"
#include "core/mesh/mesh_io.h"
#include "core/pipeline/evaluate.h"
#include "core/pipeline/project.h"
#include "core/pipeline/scan.h"
#include "core/sim/presets.h"

namespace fringe::pipeline {
namespace {
namespace fs = std::filesystem;

struct Scanned {
  sim::Scenario scenario;
  ScanResult result;
  sim::GroundTruth truth;
};

Scanned ScanPreset(const std::string& name, ScanOptions opt = {}) {
  Scanned s;
  auto sc = sim::MakePreset(name);
  EXPECT_TRUE(sc.ok());
  s.scenario = *sc;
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
  EXPECT_TRUE(r.captures.empty());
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

TEST_F(ProjectTest, SaveReloadAndReplayFromTheFolderCamera) {
  const Scanned s = ScanPreset("plane500");
  Project p;
  p.name = "demo";
  ASSERT_TRUE(SaveProject(dir_.string(), &p, s.scenario.rig, s.scenario.sequence, s.result).ok());
  auto back = LoadProject(dir_.string());
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_EQ(back->name, "demo");
  ASSERT_EQ(back->scans.size(), 1u);
  EXPECT_EQ(back->scans[0].points, s.result.points);
  auto mesh = mesh::ReadMesh((dir_ / back->scans[0].file).string());
  ASSERT_TRUE(mesh.ok());
  EXPECT_EQ(mesh->faces.size(), s.result.mesh.faces.size());
  // The saved captures replay through the folder camera to the same scan.
  auto folder = devices::OpenCaptureFolder((dir_ / "captures").string());
  ASSERT_TRUE(folder.ok()) << folder.status().ToString();
  devices::DeviceSet dev;
  dev.camera = std::make_shared<devices::FolderCamera>(*folder);
  dev.projector = std::make_shared<devices::ReplayProjector>(1024, 768);
  auto rig = geometry::ReadRigCalibration((dir_ / "calibration.yaml").string());
  ASSERT_TRUE(rig.ok());
  ScanResult replay;
  ASSERT_TRUE(RunScan(dev, folder->sequence, *rig, {}, nullptr, &replay).ok());
  EXPECT_EQ(replay.points, s.result.points);
  // Nothing half-written is left behind.
  for (const auto& e : fs::recursive_directory_iterator(dir_))
    EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();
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
