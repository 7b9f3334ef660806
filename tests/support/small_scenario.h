#pragma once
// A preset of the virtual scanner with the camera scaled down to 320 x 256 (f = 500 px), so unit
// tests render in milliseconds; the projector, scene and noise stay as in the preset.

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "core/sim/presets.h"

namespace fringe::testing_support {

inline sim::Scenario SmallScenario(const std::string& preset) {
  auto s = sim::MakePreset(preset);
  EXPECT_TRUE(s.ok()) << s.status().ToString();
  sim::Scenario sc = *s;
  auto& c = sc.rig.camera;
  c.width = 320;
  c.height = 256;
  c.fx = c.fy = 500;
  c.cx = 160.3;
  c.cy = 127.4;
  return sc;
}

/// A camera model seen through a sensor `scale` times as large a side (pixel centres kept).
inline geometry::PinholeCamera ScaledCamera(const geometry::PinholeCamera& c, double scale) {
  return c.ScaledTo(static_cast<int>(std::lround(c.width * scale)), static_cast<int>(std::lround(c.height * scale)));
}

/// A two-camera preset with both cameras scaled by `scale` (0.25: 320 x 256), the projector,
/// scene and pattern as in the preset, one sample per pixel: a two-camera scan in a second.
inline sim::StereoScenario SmallStereoScenario(const std::string& preset, double scale = 0.25) {
  auto s = sim::MakeStereoPreset(preset);
  EXPECT_TRUE(s.ok()) << s.status().ToString();
  sim::StereoScenario st = *s;
  for (sim::Scenario* c : {&st.left, &st.right}) {
    c->rig.camera = ScaledCamera(c->rig.camera, scale);
    c->render.supersampling = 1;
  }
  st.stereo.left = st.left.rig.camera;
  st.stereo.right = st.right.rig.camera;
  return st;
}

}  // namespace fringe::testing_support
