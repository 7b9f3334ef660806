#include "core/geometry/sensor.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <opencv2/core/persistence.hpp>

namespace fringe::geometry {
namespace {
namespace fs = std::filesystem;

PinholeCamera Pinhole(int w, int h, double f) {
  PinholeCamera c;
  c.width = w, c.height = h, c.fx = f, c.fy = f * 1.001, c.cx = w / 2.0 - 0.3, c.cy = h / 2.0 + 0.2;
  c.distortion = {-0.08, 0.01, 0.0007, -0.0004, 0.002};
  return c;
}

TaylorOmniCamera Taylor() {
  TaylorOmniCamera t;
  t.width = 960, t.height = 768, t.xc = 481.2, t.yc = 383.9, t.c = 1.0003, t.d = 0.0002, t.e = -0.0001;
  t.poly = {-250.0, 0.0, 8.1e-4, -1.2e-7, 3.0e-10};
  return t;
}

class SensorTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("fringe_sensor_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string Path(const std::string& name) const { return (dir_ / name).string(); }
  std::string Write(const std::string& name, const std::string& text) const {
    std::ofstream(Path(name)) << text;
    return Path(name);
  }
  fs::path dir_;
};

void ExpectSamePinhole(const PinholeCamera& a, const PinholeCamera& b) {
  EXPECT_EQ(a.width, b.width);
  EXPECT_EQ(a.height, b.height);
  EXPECT_DOUBLE_EQ(a.fx, b.fx);
  EXPECT_DOUBLE_EQ(a.fy, b.fy);
  EXPECT_DOUBLE_EQ(a.cx, b.cx);
  EXPECT_DOUBLE_EQ(a.cy, b.cy);
  for (int i = 0; i < 5; ++i) EXPECT_DOUBLE_EQ(a.distortion[i], b.distortion[i]);
}

void ExpectSamePose(const Rigid3& a, const Rigid3& b) {
  EXPECT_LT((a.rotation - b.rotation).norm(), 1e-12);
  EXPECT_LT((a.translation - b.translation).norm(), 1e-9);
}

// Every kind of the table round-trips through its file, with every lens a camera can hold.
TEST_F(SensorTest, EveryKindRoundTripsWithEveryLens) {
  const Rigid3 p_from_c = Rigid3::LookAt({180, 10, -5}, {0, 0, 500});
  for (const auto& info : SensorKinds()) {
    for (int lens = 0; lens < 4; ++lens) {
      SensorCalibration s;
      s.kind = info.kind;
      Lens l;
      if (lens == 0) l = Pinhole(1280, 1024, 2000);
      if (lens == 1) l = Taylor();
      if (lens == 2) l = EquidistantFisheye{};
      if (lens == 3) l = CatadioptricUnified{};
      s.cameras.push_back({"cam0", l, Rigid3()});
      if (info.kind == SensorKind::kCameraRig) {
        s.cameras.push_back({"cam1", Pinhole(640, 480, 700), Rigid3::LookAt({-120, 0, 0}, {0, 0, 600})});
        s.cameras.push_back({"cam2", Taylor(), Rigid3::LookAt({0, 90, 0}, {0, 0, 600})});
      }
      s.has_projector = info.kind == SensorKind::kCameraProjector || lens % 2 == 0;
      s.projector = Pinhole(1024, 768, 1500);
      s.projector_from_reference = p_from_c;
      const std::string path = Path(std::string(info.name) + std::to_string(lens) + ".yaml");
      ASSERT_TRUE(WriteSensorCalibration(path, s).ok()) << info.name << " lens " << lens;
      auto back = ReadSensorCalibration(path);
      ASSERT_TRUE(back.ok()) << back.status().ToString();
      EXPECT_EQ(back->kind, info.kind);
      ASSERT_EQ(back->cameras.size(), s.cameras.size());
      EXPECT_EQ(back->has_projector, s.has_projector);
      for (size_t i = 0; i < s.cameras.size(); ++i) {
        const SensorCamera& a = s.cameras[i];
        const SensorCamera& b = back->cameras[i];
        EXPECT_STREQ(LensName(a.lens), LensName(b.lens));
        EXPECT_EQ(LensSize(a.lens), LensSize(b.lens));
        if (info.kind == SensorKind::kCameraRig) EXPECT_EQ(a.name, b.name);
        ExpectSamePose(a.camera_from_reference, b.camera_from_reference);
        if (a.Pinhole()) ExpectSamePinhole(*a.Pinhole(), *b.Pinhole());
        // The same rays: the lens's numbers came back.
        auto ma = a.Model(), mb = b.Model();
        const cv::Size sz = LensSize(a.lens);
        // Away from the centre: the mirror camera's central disc shows the camera itself.
        for (const Eigen::Vector2d px : {Eigen::Vector2d(sz.width * 0.25, sz.height * 0.45),
                                          Eigen::Vector2d(sz.width * 0.7, sz.height * 0.3)}) {
          Eigen::Vector3d ra, rb;
          ASSERT_TRUE(ma->PixelToRay(px, &ra)) << LensName(a.lens) << " at " << px.transpose();
          ASSERT_TRUE(mb->PixelToRay(px, &rb));
          EXPECT_LT((ra - rb).norm(), 1e-9) << LensName(a.lens);
        }
      }
      if (s.has_projector) {
        ExpectSamePinhole(back->projector, s.projector);
        ExpectSamePose(back->projector_from_reference, p_from_c);
      }
    }
  }
}

TEST_F(SensorTest, CameraProjectorKeepsTheOldLayoutForOldReaders) {
  const RigCalibration rig{Pinhole(1280, 1024, 2000), Pinhole(1024, 768, 1500), Rigid3::LookAt({200, 0, 0}, {0, 0, 500})};
  const std::string path = Path("rig.yaml");
  ASSERT_TRUE(WriteRigCalibration(path, rig).ok());
  cv::FileStorage fs(path, cv::FileStorage::READ);
  EXPECT_EQ(static_cast<std::string>(fs["sensor"]), "camera-projector");
  EXPECT_EQ(static_cast<int>(fs["camera"]["image_width"]), 1280);
  EXPECT_TRUE(fs["camera"]["model"].empty());  // an old reader's camera node, unchanged
  cv::Mat t;
  fs["projector_from_camera"]["translation"] >> t;
  EXPECT_EQ(t.rows, 3);
}

// Files written before the sensor: key: calibration.yaml is a camera + projector, stereo.yaml (by
// name, or by the stereo_rms_px that `fringe calibrate stereo` wrote) a two-camera rig.
TEST_F(SensorTest, OldFilesReadAsTheirKind) {
  const RigCalibration pun{Pinhole(1280, 1024, 2000), Pinhole(1280, 1024, 2010), Rigid3::LookAt({150, 0, 0}, {0, 0, 600})};
  auto old_layout = [&](const std::string& path, bool rms) {
    cv::FileStorage out(path, cv::FileStorage::WRITE);
    out << "camera" << "{";
    WritePinholeNode(out, pun.camera);
    out << "}" << "projector" << "{";
    WritePinholeNode(out, pun.projector);
    out << "}";
    WritePoseNode(out, "projector_from_camera", pun.projector_from_camera);
    if (rms) out << "stereo_rms_px" << 0.21;
  };
  old_layout(Path("calibration.yaml"), false);
  fs::create_directories(dir_ / "p");
  old_layout(Path("p/stereo.yaml"), false);
  old_layout(Path("pair.yaml"), true);

  auto rig = ReadSensorCalibration(Path("calibration.yaml"));
  ASSERT_TRUE(rig.ok()) << rig.status().ToString();
  EXPECT_EQ(rig->kind, SensorKind::kCameraProjector);
  ASSERT_TRUE(rig->CameraProjector().ok());
  ExpectSamePinhole(rig->CameraProjector()->projector, pun.projector);

  for (const char* name : {"p/stereo.yaml", "pair.yaml"}) {
    auto st = ReadSensorCalibration(Path(name));
    ASSERT_TRUE(st.ok()) << st.status().ToString();
    EXPECT_EQ(st->kind, SensorKind::kCameraRig) << name;
    EXPECT_FALSE(st->has_projector);
    auto pair = st->Stereo();
    ASSERT_TRUE(pair.ok()) << pair.status().ToString();
    ExpectSamePinhole(pair->left, pun.camera);
    ExpectSamePinhole(pair->right, pun.projector);
    ExpectSamePose(pair->right_from_left, pun.projector_from_camera);
  }
  // Told the kind it needs, a reader takes an old file as that kind.
  auto as_rig = ReadSensorCalibration(Path("calibration.yaml"), SensorKind::kCameraRig);
  ASSERT_TRUE(as_rig.ok());
  EXPECT_EQ(as_rig->cameras.size(), 2u);
  EXPECT_TRUE(ReadRigCalibration(Path("p/stereo.yaml")).ok());
}

TEST_F(SensorTest, AReaderNamesTheKindItNeededAndTheKindItGot) {
  SensorCalibration s = SensorCalibration::FromStereo({Pinhole(1280, 1024, 2000), Pinhole(1280, 1024, 2000),
                                                       Rigid3::LookAt({150, 0, 0}, {0, 0, 600})});
  ASSERT_TRUE(WriteSensorCalibration(Path("stereo_rig.yaml"), s).ok());
  auto r = ReadRigCalibration(Path("stereo_rig.yaml"));
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("stereo_rig.yaml: is a camera-rig calibration (2 cameras"), std::string::npos)
      << r.status().ToString();
  EXPECT_NE(r.status().message().find("needs a camera-projector calibration"), std::string::npos);

  ASSERT_TRUE(WriteRigCalibration(Path("rig.yaml"), *SensorCalibration::FromRig(
      {Pinhole(1280, 1024, 2000), Pinhole(1024, 768, 1500), Rigid3::LookAt({200, 0, 0}, {0, 0, 500})}).CameraProjector()).ok());
  auto st = ReadSensorCalibration(Path("rig.yaml"), SensorKind::kCameraRig);
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.status().message().find("is a camera-projector calibration"), std::string::npos) << st.status().ToString();
  EXPECT_NE(st.status().message().find("needs a camera-rig calibration"), std::string::npos);

  // A camera-projector sensor with a fisheye is no pinhole pair; a rig of one camera no stereo pair.
  SensorCalibration fish = SensorCalibration::FromRig({Pinhole(1280, 1024, 2000), Pinhole(1024, 768, 1500),
                                                       Rigid3::LookAt({200, 0, 0}, {0, 0, 500})});
  fish.cameras[0].lens = EquidistantFisheye{};
  EXPECT_NE(fish.CameraProjector().status().message().find("equidistant-fisheye"), std::string::npos);
  SensorCalibration one;
  one.kind = SensorKind::kCameraRig;
  one.cameras.push_back({"c", Pinhole(640, 480, 600), Rigid3()});
  EXPECT_TRUE(one.Check(nullptr));
  EXPECT_FALSE(one.Stereo().ok());
}

TEST_F(SensorTest, BadFieldsAreNamed) {
  const std::string head = "%YAML:1.0\n---\nsensor: camera-rig\n";
  const std::string cam =
      "{ model: pinhole, image_width: 640, image_height: 480, camera_matrix: !!opencv-matrix { rows: 3, cols: 3, dt: d, "
      "data: [ 600., 0., 320., 0., 600., 240., 0., 0., 1. ] } }";
  const std::string pose =
      "camera_from_reference: { rotation: !!opencv-matrix { rows: 3, cols: 3, dt: d, data: [1., 0., 0., 0., 1., 0., 0., "
      "0., 1.] }, translation: !!opencv-matrix { rows: 3, cols: 1, dt: d, data: [ 100., 0., 0. ] } }";
  std::string second = cam;
  second.insert(second.size() - 2, ", name: right, " + pose);
  struct Case {
    std::string text, expected;
  };
  const std::vector<Case> cases = {
      {"%YAML:1.0\n---\nsensor: laser-turret\n", "sensor: unknown kind \"laser-turret\" (camera-projector, camera-rig)"},
      {head, "cameras: missing"},
      {head + "cameras: 3\n", "cameras: expected a list"},
      {head + "cameras: []\n", "cameras: 0 cameras (1 to 64)"},
      {head + "cameras: [ " + cam + ", " + cam + " ]\n", "cameras[1].camera_from_reference: missing"},
      {head + "cameras: [ { model: mirror, image_width: 4 } ]\n", "cameras[0].model: unknown lens \"mirror\""},
      {head + "cameras: [ { model: pinhole, image_width: 640 } ]\n", "cameras[0].image_height: missing"},
      {head + "cameras: [ " + cam + ", " + second + " ]\nprojector: " + cam + "\n", "projector_from_reference: missing"},
      {head + "cameras: [ { model: unified, image_width: 640, image_height: 480, fx: 200, fy: 200, cx: 320, cy: 240, "
              "xi: 0.9 } ]\n",
       "cameras[0].min_theta_deg: missing"},
  };
  for (const auto& c : cases) {
    auto r = ReadSensorCalibration(Write("bad.yaml", c.text));
    ASSERT_FALSE(r.ok()) << c.text;
    EXPECT_NE(r.status().message().find("bad.yaml: " + c.expected), std::string::npos)
        << "got: " << r.status().ToString() << "\nexpected: " << c.expected;
  }
  // And the good one of the same pieces reads.
  auto ok = ReadSensorCalibration(Write("good.yaml", head + "cameras: [ " + cam + ", " + second + " ]\n"));
  ASSERT_TRUE(ok.ok()) << ok.status().ToString();
  EXPECT_EQ(ok->cameras[1].name, "right");
  EXPECT_NEAR(ok->Stereo()->right_from_left.translation.x(), 100, 1e-12);
}

TEST_F(SensorTest, WriteRefusesAnInconsistentSensor) {
  SensorCalibration s;
  s.kind = SensorKind::kCameraProjector;
  s.cameras.push_back({"camera", Pinhole(1280, 1024, 2000), Rigid3()});
  EXPECT_FALSE(WriteSensorCalibration(Path("x.yaml"), s).ok());  // no projector
  s.has_projector = true;
  s.projector = Pinhole(1024, 768, 1500);
  s.projector_from_reference = Rigid3::LookAt({200, 0, 0}, {0, 0, 500});
  s.cameras.push_back(s.cameras[0]);
  const base::Status two = WriteSensorCalibration(Path("x.yaml"), s);
  EXPECT_NE(two.message().find("exactly one camera"), std::string::npos) << two.ToString();
  EXPECT_FALSE(fs::exists(Path("x.yaml")));
}

}  // namespace
}  // namespace fringe::geometry
