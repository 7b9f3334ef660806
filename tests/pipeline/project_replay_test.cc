// Every kind of scan the CLI and the studio make, saved in a project and processed again from it
// (pipeline::ReprocessProjectScan: what `fringe reconstruct --project` and the studio's reopen
// do), gives the same points: the project stores the whole setup (sensor, sequence, every schema
// option, colour compensation, sync).
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

#include "core/pipeline/options_schema.h"
#include "core/pipeline/project.h"
#include "core/pipeline/scan.h"

namespace fringe::pipeline {
namespace {
namespace fs = std::filesystem;
using base::Status;

struct ReplayCase {
  const char* name;
  const char* preset;
  /// Schema options that differ from the defaults, as the CLI's flags or the panel give them.
  std::vector<std::pair<const char*, const char*>> options;
  bool two_cameras = false;
  bool colour = false;
  bool small = true;  ///< at 320 x 256 (where the full size proves nothing more)
};

std::string PrintName(const ::testing::TestParamInfo<ReplayCase>& info) { return info.param.name; }
// The case by its name (ctest lists each case's parameter).
void PrintTo(const ReplayCase& c, std::ostream* os) { *os << c.name; }

class ProjectReplay : public ::testing::TestWithParam<ReplayCase> {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("fringe_replay_" + std::to_string(::getpid()) + "_" + GetParam().name);
    fs::remove_all(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_P(ProjectReplay, ReopenedScanGivesTheSamePoints) {
  const ReplayCase& c = GetParam();
  ScanPlan plan;
  plan.device.source = c.preset;
  if (c.small) plan.device.camera_width = 320, plan.device.camera_height = 256;
  if (c.two_cameras) plan.sensor = geometry::SensorKind::kCameraRig;
  ScanSettings settings;
  for (const auto& [name, value] : c.options) ASSERT_TRUE(SetOption(name, value, &settings).ok()) << name;
  settings.sync.settle_ms = 1.5;  // stored and given back, whoever wrote the project
  plan.options = settings.scan;
  plan.sync = settings.sync;
  if (c.colour) {
    decode::ColourCompensation k;
    k.mixing = cv::Matx33d(1.0, 0.12, 0.03, 0.1, 0.9, 0.08, 0.02, 0.15, 0.7);
    k.black = cv::Vec3d(2, 3, 1);
    plan.options.decode.colour = k;
  }
  auto prepared = PrepareScan(plan);
  ASSERT_TRUE(prepared.ok()) << prepared.status().ToString();
  auto original = std::make_shared<ScanResult>();
  Status s = RunPreparedScan(*prepared, nullptr, original.get());
  ASSERT_TRUE(s.ok()) << s.ToString();
  ASSERT_GT(original->points, 1000u);
  ASSERT_TRUE(AppendScanToProject(dir_.string(), "scan 1", original).ok());

  auto project = LoadProject(dir_.string());
  ASSERT_TRUE(project.ok()) << project.status().ToString();
  ASSERT_EQ(project->scans.size(), 1u);
  const ProjectScan& stored = project->scans[0];
  EXPECT_EQ(stored.sensor, c.two_cameras ? geometry::SensorKind::kCameraRig : geometry::SensorKind::kCameraProjector);
  EXPECT_EQ(stored.cameras.size(), c.two_cameras ? 2u : 1u);
  EXPECT_EQ(stored.options.size(), ScanOptionSchema().size());
  for (const auto& [name, value] : c.options) EXPECT_EQ(stored.options.at(name), value) << name;
  EXPECT_EQ(stored.colour_calibration.empty(), !c.colour);

  auto again = ReprocessProjectScan(dir_.string(), stored);
  ASSERT_TRUE(again.ok()) << again.status().ToString();
  EXPECT_EQ(again->points, original->points);
  EXPECT_EQ(again->mesh.faces.size(), original->mesh.faces.size());
  ASSERT_EQ(again->cloud.points.size(), original->cloud.points.size());
  // The same points, not only as many (PNG frames are lossless).
  size_t differ = 0;
  for (size_t i = 0; i < again->cloud.points.size(); ++i) {
    const auto& a = again->cloud.points[i];
    const auto& b = original->cloud.points[i];
    const bool va = geometry::PointCloud::IsValid(a), vb = geometry::PointCloud::IsValid(b);
    differ += va != vb || (va && (a - b).norm() > 1e-4f);
  }
  EXPECT_EQ(differ, 0u);
  // Its setup came back: every option, the sync and the colour compensation.
  EXPECT_EQ(OptionValues({again->setup.options, again->setup.sync}), OptionValues({original->setup.options, original->setup.sync}));
  EXPECT_EQ(again->setup.sync.settle_ms, 1.5);
  EXPECT_EQ(again->setup.options.decode.colour.has_value(), c.colour);
  if (c.colour) EXPECT_NEAR(again->setup.options.decode.colour->mixing(2, 1), 0.15, 1e-12);
  EXPECT_EQ(again->setup.sensor.Describe(), original->setup.sensor.Describe());
}

// An imported mesh (or a merged model) is kept in the project as a mesh alone, beside scans with
// captures; it reads back and is copied with the project, and is not processed again.
TEST(ProjectMeshOnly, AnImportedMeshIsKeptAsAMeshAlone) {
  const fs::path dir = fs::temp_directory_path() / ("fringe_meshonly_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  ScanPlan plan;
  plan.device.source = "sphere";
  plan.device.camera_width = 320, plan.device.camera_height = 256;
  auto prepared = PrepareScan(plan);
  ASSERT_TRUE(prepared.ok());
  auto scan = std::make_shared<ScanResult>();
  ASSERT_TRUE(RunPreparedScan(*prepared, nullptr, scan.get()).ok());
  auto imported = std::make_shared<ScanResult>();
  imported->mesh = scan->mesh;  // as read from a file: no captures, no setup
  Project p;
  ASSERT_TRUE(SaveProject(dir.string(), {{"scan 1", scan, "", {}}, {"relief", imported, "", {}, true}}, &p).ok());
  ASSERT_EQ(p.scans.size(), 2u);
  EXPECT_FALSE(p.scans[0].imported);
  EXPECT_TRUE(p.scans[1].imported);
  EXPECT_TRUE(p.scans[1].cameras.empty() && p.scans[1].captures.empty());
  auto back = LoadProject(dir.string());
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  ASSERT_TRUE(back->scans[1].imported);
  EXPECT_EQ(back->scans[1].faces, scan->mesh.faces.size());
  auto mesh = LoadProjectScan(dir.string(), back->scans[1]);
  ASSERT_TRUE(mesh.ok()) << mesh.status().ToString();
  EXPECT_EQ(mesh->mesh.faces.size(), scan->mesh.faces.size());
  EXPECT_TRUE(mesh->cameras.empty());
  auto again = ReprocessProjectScan(dir.string(), back->scans[1]);
  ASSERT_FALSE(again.ok());
  EXPECT_NE(again.status().message().find("an imported mesh"), std::string::npos) << again.status().ToString();
  // Copied into another project along with the scan.
  Project copy;
  const fs::path other = dir.string() + "_copy";
  ASSERT_TRUE(SaveProject(other.string(), {{"scan 1", nullptr, dir.string(), back->scans[0]},
                                           {"relief", nullptr, dir.string(), back->scans[1]}}, &copy).ok());
  auto copied = LoadProjectScan(other.string(), copy.scans[1]);
  ASSERT_TRUE(copied.ok()) << copied.status().ToString();
  EXPECT_EQ(copied->mesh.faces.size(), scan->mesh.faces.size());
  fs::remove_all(dir);
  fs::remove_all(other);
}

INSTANTIATE_TEST_SUITE_P(
    EveryScanKind, ProjectReplay,
    ::testing::Values(
        ReplayCase{"TemporalWithCue", "plane500", {}},
        ReplayCase{"LinearAndOwnThresholds", "plane500",
                   {{"triangulation.method", "linear"}, {"decode.min_modulation", "6.5"}, {"decode.min_gamma", "0.12"}}},
        ReplayCase{"QualityGuidedRelative", "step-1freq", {{"decode.unwrap", "quality"}, {"decode.absolute", "none"}}},
        ReplayCase{"AbsoluteByMarkers", "step-markers", {{"decode.absolute", "markers"}}, false, false, false},
        ReplayCase{"AbsoluteByCentreLine", "step-centerline", {{"decode.absolute", "centerline"}}},
        ReplayCase{"AbsoluteByPhaseJumps", "step-phase-jump", {{"decode.absolute", "phase-jump"}}},
        ReplayCase{"GrayCodeAssisted", "plane500-gray", {{"decode.unwrap", "gray"}}},
        ReplayCase{"GrayCodeAlone", "relief-gray", {{"decode.gray_code_only", "true"}, {"decode.gray.labeling", "m2"}}},
        ReplayCase{"EightImage", "plane500-xy", {{"triangulation.method", "eight-image"}}},
        ReplayCase{"ColourCamera", "sphere-colour", {}, false, true},
        ReplayCase{"FisheyeCameraAndProjector", "sphere-fisheye", {}, false, false, false},
        ReplayCase{"TwoCamerasByPhase", "stereo-plane", {{"decode.max_unwrap_residual", "2"}}, true},
        ReplayCase{"TwoCamerasVisibilityModulated", "stereo-plane-vm", {}, true, false, false}),
    PrintName);

}  // namespace
}  // namespace fringe::pipeline
