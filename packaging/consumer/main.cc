// Scans the virtual plane at a small size with the installed core and checks the result.
#include <cstdio>

#include "core/devices/virtual_devices.h"
#include "core/pipeline/evaluate.h"
#include "core/pipeline/scan.h"
#include "core/sim/presets.h"

int main() {
  auto sc = fringe::sim::MakePreset("plane500");
  if (!sc.ok()) return 1;
  auto& c = sc->rig.camera;
  c.width = 160;
  c.height = 128;
  c.fx = c.fy = 250;
  c.cx = 79.5;
  c.cy = 63.5;
  auto dev = fringe::devices::MakeVirtualDevices(*sc);
  fringe::pipeline::ScanResult r;
  auto s = fringe::pipeline::RunScan(dev, sc->sequence, sc->rig, {}, nullptr, &r);
  if (!s.ok()) {
    std::fprintf(stderr, "%s\n", s.ToString().c_str());
    return 1;
  }
  auto plane = fringe::pipeline::EvaluatePlane(r.cloud);
  std::printf("consumer: %zu points, plane RMS %.3f mm\n", r.points, plane.ok() ? plane->rms_mm : -1.0);
  return plane.ok() && r.points > 18000 ? 0 : 1;
}
