// The live preview's loop (pipeline/preview.h): the studio's preview and fringe bench's
// live_preview_frame run this one copy.
#include <gtest/gtest.h>

#include "core/devices/virtual_devices.h"
#include "core/pipeline/preview.h"
#include "tests/support/small_scenario.h"

namespace fringe::pipeline {
namespace {

// The first full window decodes after one capture per frame index, then every capture decodes
// the window again: the same maps as decoding the sequence's frames directly.
TEST(PreviewLoop, DecodesTheSlidingWindowAfterEveryCaptureOnceFull) {
  const sim::Scenario sc = testing_support::SmallScenario("plane500");
  devices::DeviceSet dev = devices::MakeVirtualDevices(sc);
  PreviewLoop loop(sc.sequence, {});
  const int n = sc.sequence.FrameCount();
  std::vector<cv::Mat> direct;
  for (int i = 0; i < n; ++i) {
    ASSERT_TRUE(loop.Step(dev).ok());
    EXPECT_EQ(loop.fresh(), i == n - 1) << "step " << i;
    direct.push_back(loop.latest());
  }
  ASSERT_TRUE(loop.decode_ok());
  decode::DecodeResult expected;
  ASSERT_TRUE(decode::DecodeSequence(sc.sequence, direct, {}, &expected).ok());
  EXPECT_EQ(cv::norm(loop.decoded().vertical.absolute, expected.vertical.absolute, cv::NORM_INF), 0.0);
  EXPECT_DOUBLE_EQ(loop.decoded().valid_fraction, expected.valid_fraction);
  EXPECT_GT(expected.valid_fraction, 0.9);
  for (int k = 0; k < 3; ++k) {
    ASSERT_TRUE(loop.Step(dev).ok());
    EXPECT_TRUE(loop.fresh() && loop.decode_ok());
  }
  EXPECT_EQ(loop.decodes(), 4);
}

class BrokenCamera : public devices::Camera {
 public:
  devices::CameraInfo Info() const override { return {"broken", 320, 256, 8}; }
  base::Status Capture(cv::Mat*) override { return base::Status::IoError("broken: cable pulled"); }
};

// A primed window decodes at the first capture; device errors come back named; a window of the
// wrong size is refused.
TEST(PreviewLoop, PrimedWindowDecodesAtOnceAndErrorsAreNamed) {
  const sim::Scenario sc = testing_support::SmallScenario("plane500");
  devices::DeviceSet dev = devices::MakeVirtualDevices(sc);
  const int n = sc.sequence.FrameCount();
  std::vector<cv::Mat> frames;
  for (int i = 0; i < n; ++i) {
    ASSERT_TRUE(dev.projector->Show(sc.sequence, i).ok());
    cv::Mat f;
    ASSERT_TRUE(dev.camera->Capture(&f).ok());
    frames.push_back(f);
  }
  PreviewLoop loop(sc.sequence, {});
  EXPECT_FALSE(loop.Prime({frames[0]}).ok());
  ASSERT_TRUE(loop.Prime(frames).ok());
  ASSERT_TRUE(loop.Step(dev).ok());
  EXPECT_TRUE(loop.fresh() && loop.decode_ok());
  devices::DeviceSet broken = dev;
  broken.camera = std::make_shared<BrokenCamera>();
  const base::Status s = loop.Step(broken);
  EXPECT_NE(s.message().find("cable pulled"), std::string::npos) << s.ToString();
  EXPECT_FALSE(loop.fresh());
}

}  // namespace
}  // namespace fringe::pipeline
