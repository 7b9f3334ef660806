// The studio's session model without a window (ui/studio_session.h): the plan and sequence it
// makes from the panels' choices are what `fringe scan` runs, calibrations go where their kind
// serves, bad files are refused naming them.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "core/devices/factory.h"
#include "core/geometry/sensor.h"
#include "core/pipeline/scan.h"
#include "core/sim/presets.h"
#include "ui/studio_session.h"

namespace fringe::ui {
namespace {

namespace fs = std::filesystem;

StudioSession VirtualSession(const std::string& preset) {
  devices::DeviceOptions o;
  o.source = preset;
  auto about = devices::DescribeDevice(o);
  EXPECT_TRUE(about.ok()) << about.status().ToString();
  StudioSession s;
  s.SetDescribedDevice("virtual", QString::fromStdString(preset), *about);
  return s;
}

ScanChoices Choices(const std::string& design) {
  ScanChoices c;
  auto d = patterns::PatternDesign::Parse(design);
  EXPECT_TRUE(d.ok()) << d.status().ToString();
  c.design = *d;
  c.virtual_device.camera_width = 320;
  c.virtual_device.camera_height = 256;
  return c;
}

// The session's plan for a design scans as the CLI's plan with the same fields does.
TEST(StudioSession, ItsPlanIsTheCommandLinesPlan) {
  StudioSession s = VirtualSession("plane500");
  EXPECT_FALSE(s.RealCamera());
  ASSERT_TRUE(s.device_rig);
  const ScanChoices c = Choices("cue:steps=4:periods=16");
  const pipeline::ScanPlan plan = s.Plan(c);
  EXPECT_EQ(plan.device.backend, "virtual");
  EXPECT_EQ(plan.device.source, "plane500");
  EXPECT_EQ(plan.pattern, c.design.ToString());
  EXPECT_FALSE(plan.sensor.has_value());
  EXPECT_FALSE(plan.calibration.has_value());  // the device's own
  auto prepared = pipeline::PrepareScan(plan);
  ASSERT_TRUE(prepared.ok()) << prepared.status().ToString();
  pipeline::ScanPlan cli;
  cli.device.backend = "virtual";
  cli.device.source = "plane500";
  cli.device.camera_width = 320;
  cli.device.camera_height = 256;
  cli.pattern = c.design.ToString();
  auto from_cli = pipeline::PrepareScan(cli);
  ASSERT_TRUE(from_cli.ok()) << from_cli.status().ToString();
  pipeline::ScanResult a, b;
  ASSERT_TRUE(pipeline::RunPreparedScan(*prepared, nullptr, &a).ok());
  ASSERT_TRUE(pipeline::RunPreparedScan(*from_cli, nullptr, &b).ok());
  EXPECT_GT(a.points, 50000u);
  EXPECT_EQ(a.points, b.points);
  // The sequence the projector shows is the plan's, at the device's projector size.
  const patterns::PatternSequence seq = s.Sequence(c, 0, 0);
  EXPECT_EQ(seq.ToJson(), prepared->setup.sequence.ToJson());
  // The preset's own pattern when asked for: no design in the plan.
  ScanChoices own = c;
  own.own_pattern = true;
  EXPECT_TRUE(s.Plan(own).pattern.empty());
  EXPECT_EQ(s.Sequence(own, 0, 0).FrameCount(), s.own_sequence->FrameCount());
}

// A camera rig serves two-camera scans, any other kind one-camera scans; each is named in the
// status bar text by its kind and saved as such.
TEST(StudioSession, CalibrationsGoWhereTheirKindServes) {
  StudioSession s = VirtualSession("plane500");
  EXPECT_TRUE(s.CalibrationText(false).startsWith("camera-projector: "));
  auto rig = sim::MakePreset("plane500");
  ASSERT_TRUE(rig.ok());
  s.SetCalibration({geometry::SensorCalibration::FromRig(rig->rig), "mine.yaml", "RMS 0.3 px"});
  auto stereo = sim::MakeStereoPreset("stereo-plane");
  ASSERT_TRUE(stereo.ok());
  s.SetCalibration({geometry::SensorCalibration::FromStereo(stereo->stereo), "pair.yaml", ""});
  ASSERT_TRUE(s.calibration && s.stereo_calibration);
  EXPECT_EQ(s.calibration->label, "mine.yaml");
  EXPECT_EQ(s.stereo_calibration->label, "pair.yaml");
  EXPECT_EQ(s.CalibrationText(false), "camera-projector: mine.yaml (RMS 0.3 px)");
  EXPECT_EQ(s.CalibrationText(true), "camera rig: pair.yaml");
  ScanChoices two = Choices("cue:steps=4:periods=16");
  two.two_cameras = true;
  const pipeline::ScanPlan plan = s.Plan(two);
  ASSERT_TRUE(plan.sensor && plan.calibration);
  EXPECT_EQ(*plan.sensor, geometry::SensorKind::kCameraRig);
  EXPECT_EQ(plan.calibration->kind, geometry::SensorKind::kCameraRig);
  EXPECT_EQ(s.CalibrationToSave(true)->kind, geometry::SensorKind::kCameraRig);
  EXPECT_EQ(s.CalibrationToSave(false)->kind, geometry::SensorKind::kCameraProjector);
  s.ClearCalibration();
  EXPECT_EQ(s.CalibrationText(false), "camera-projector: virtual scanner: plane500");
}

// The gamma LUT and colour files: a bad one is refused naming it and changes nothing; an empty
// path clears; a loaded LUT pre-compensates the plan and the sequence.
TEST(StudioSession, GammaAndColourFilesAreCheckedAndReachThePlan) {
  StudioSession s = VirtualSession("plane500");
  const fs::path bad = fs::temp_directory_path() / ("fringe_session_bad_" + std::to_string(::getpid()) + ".yaml");
  std::ofstream(bad) << "lut: [0.1, oops\n";
  base::Status st = s.LoadGammaLut(QString::fromStdString(bad.string()));
  EXPECT_FALSE(st.ok());
  EXPECT_NE(st.message().find(bad.filename().string()), std::string::npos) << st.ToString();
  EXPECT_TRUE(s.gamma_lut.empty() && s.gamma_file.isEmpty());
  st = s.LoadColourCalibration(QString::fromStdString(bad.string()));
  EXPECT_FALSE(st.ok());
  EXPECT_FALSE(s.colour.has_value());
  fs::remove(bad);
  s.gamma_lut = {0.0, 0.25, 1.0};
  s.gamma_file = "lut.yaml";
  const ScanChoices c = Choices("cue:steps=4:periods=16");
  EXPECT_EQ(s.Plan(c).gamma_lut, s.gamma_lut);
  EXPECT_EQ(s.Sequence(c, 0, 0).precompensation, s.gamma_lut);
  EXPECT_TRUE(s.CalibrationText(false).contains("gamma LUT lut.yaml"));
  EXPECT_TRUE(s.LoadGammaLut("").ok());
  EXPECT_TRUE(s.gamma_lut.empty());
}

// Scan names continue after a reopened project's, skipping the names its scans (also the ones
// that could not be opened) already have.
TEST(StudioSession, ScanNamesNeverRepeat) {
  StudioSession s;
  pipeline::ProjectScan gone;
  gone.name = "scan 2";
  s.unopened_scans.push_back(gone);
  auto taken = [](const QString& n) { return n == "scan 1" || n == "scan 3"; };
  EXPECT_EQ(s.NextScanName(taken), "scan 4");
  EXPECT_EQ(s.NextScanName(taken), "scan 5");
}

}  // namespace
}  // namespace fringe::ui
