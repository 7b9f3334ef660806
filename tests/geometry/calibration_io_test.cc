#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <opencv2/core/persistence.hpp>
#include <unistd.h>

#include "core/geometry/calibration_io.h"

namespace fringe::geometry {
namespace {
namespace fs = std::filesystem;

class CalibrationIoTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("fringe_calib_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
    rig_.camera.width = 1280;
    rig_.camera.height = 1024;
    rig_.camera.fx = 2001.5;
    rig_.camera.fy = 1999.25;
    rig_.camera.cx = 640.1;
    rig_.camera.cy = 512.3;
    rig_.camera.distortion = {-0.1, 0.02, 0.001, 0.0005, 0.003};
    rig_.projector.width = 1024;
    rig_.projector.height = 768;
    rig_.projector.fx = rig_.projector.fy = 1500;
    rig_.projector.cx = 511.5;
    rig_.projector.cy = 700;
    rig_.projector_from_camera = Rigid3::LookAt({200, 0, 0}, {0, 0, 500});
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string Write(const std::string& name, const std::string& text) {
    const std::string p = (dir_ / name).string();
    std::ofstream(p) << text;
    return p;
  }
  fs::path dir_;
  RigCalibration rig_;
};

TEST_F(CalibrationIoTest, RoundTripAndOpenCvReadsTheFields) {
  const std::string path = (dir_ / "rig.yaml").string();
  ASSERT_TRUE(WriteRigCalibration(path, rig_).ok());
  auto back = ReadRigCalibration(path);
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_DOUBLE_EQ(back->camera.fx, rig_.camera.fx);
  EXPECT_DOUBLE_EQ(back->camera.distortion[4], rig_.camera.distortion[4]);
  EXPECT_DOUBLE_EQ(back->projector.cy, 700);
  EXPECT_NEAR((back->projector_from_camera.rotation - rig_.projector_from_camera.rotation).norm(), 0, 1e-12);
  // Plain OpenCV can read it with the documented node names.
  cv::FileStorage fs(path, cv::FileStorage::READ);
  ASSERT_TRUE(fs.isOpened());
  cv::Mat k, t;
  fs["camera"]["camera_matrix"] >> k;
  fs["projector_from_camera"]["translation"] >> t;
  EXPECT_EQ(static_cast<int>(fs["camera"]["image_width"]), 1280);
  EXPECT_DOUBLE_EQ(k.at<double>(0, 0), 2001.5);
  EXPECT_EQ(t.rows, 3);
  EXPECT_NEAR(t.at<double>(0), rig_.projector_from_camera.translation.x(), 1e-12);
}

TEST_F(CalibrationIoTest, MalformedYamlNamesTheFile) {
  const std::string p = Write("broken.yaml", "%YAML:1.0\n---\ncamera: [ {\n  oops");
  auto r = ReadRigCalibration(p);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), base::StatusCode::kBadInput);
  EXPECT_NE(r.status().message().find("broken.yaml"), std::string::npos) << r.status().message();
}

TEST_F(CalibrationIoTest, BinaryDataIsRefusedBeforeOpenCvParsesIt) {
  // A NUL inside an XML attribute made OpenCV's parser read past the text (found by fuzzing).
  std::string xml = "<?xml version=\"1.0\"?>\n<opencv_storage>\n<camera><m type_id=";
  xml += std::string(4, '\0') + "\"opencv-matrix\"></m></camera>\n</opencv_storage>\n";
  const std::string p = Write("nul.xml", xml);
  auto r = ReadRigCalibration(p);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), base::StatusCode::kBadInput);
  EXPECT_NE(r.status().message().find("nul.xml: byte 58 is NUL"), std::string::npos) << r.status().message();
}

TEST_F(CalibrationIoTest, MissingAndWrongFieldsAreNamed) {
  ASSERT_TRUE(WriteRigCalibration((dir_ / "ok.yaml").string(), rig_).ok());
  std::ifstream in(dir_ / "ok.yaml");
  std::string text((std::istreambuf_iterator<char>(in)), {});
  std::string no_proj = text.substr(0, text.find("projector:"));
  auto r = ReadRigCalibration(Write("noproj.yaml", no_proj));
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("projector"), std::string::npos) << r.status().message();

  auto missing = ReadRigCalibration((dir_ / "absent.yaml").string());
  EXPECT_NE(missing.status().message().find("does not exist"), std::string::npos);

  const std::string bad_k =
      "%YAML:1.0\n---\nimage_width: 10\nimage_height: 10\ncamera_matrix: !!opencv-matrix\n"
      "  rows: 2\n  cols: 2\n  dt: d\n  data: [1, 0, 0, 1]\n";
  auto k = ReadCameraCalibration(Write("k.yaml", bad_k));
  ASSERT_FALSE(k.ok());
  EXPECT_NE(k.status().message().find("camera_matrix: expected 3x3"), std::string::npos) << k.status().message();
}

}  // namespace
}  // namespace fringe::geometry
