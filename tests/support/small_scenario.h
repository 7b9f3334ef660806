#pragma once
// A preset of the virtual scanner with the camera scaled down to 320 x 256 (f = 500 px), so unit
// tests render in milliseconds; the projector, scene and noise stay as in the preset.

#include <gtest/gtest.h>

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

}  // namespace fringe::testing_support
