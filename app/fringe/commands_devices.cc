// fringe devices, fringe latency, and the camera/sync options fringe scan shares with them.
#include <cstdio>
#include <cmath>
#include <iostream>

#include "app/fringe/cli.h"
#include "core/devices/aravis_camera.h"
#include "core/devices/factory.h"
#include "core/devices/sync.h"
#include "core/pipeline/project.h"

namespace fringe::cli {
using base::Status;
using nlohmann::json;

CLI::Validator FiniteIn(double lo, double hi) {
  return CLI::Validator(
      [lo, hi](std::string& text) -> std::string {
        double v = 0;
        try {
          size_t used = 0;
          v = std::stod(text, &used);
          if (used != text.size()) return "'" + text + "' is not a number";
        } catch (const std::exception&) {
          return "'" + text + "' is not a number";
        }
        if (!std::isfinite(v) || v < lo || v > hi)
          return "'" + text + "' must be a number in [" + CLI::detail::to_string(lo) + ", " + CLI::detail::to_string(hi) + "]";
        return "";
      },
      "in [" + CLI::detail::to_string(lo) + ", " + CLI::detail::to_string(hi) + "]", "FiniteIn");
}

void AddCameraOptions(CLI::App* app, devices::DeviceOptions* device, devices::SyncOptions* sync) {
  app->add_option_function<double>("--exposure-us", [device](double v) { device->camera.exposure_us = v; },
                                   "real camera: exposure time, µs (clamped to the camera's range, reported)")
      ->check(FiniteIn(0, 1e8));
  app->add_option_function<double>("--gain", [device](double v) { device->camera.gain = v; },
                                   "real camera: analog gain (clamped, reported)")
      ->check(FiniteIn(-100, 1000));
  app->add_option_function<std::string>("--pixel-format", [device](const std::string& v) { device->camera.pixel_format = v; },
                                        "real camera: Mono8 | Mono12 | Mono12Packed | Mono16 … (fringe devices lists them)");
  app->add_option_function<std::string>("--trigger", [device](const std::string& v) { device->camera.trigger = v; },
                                        "real camera: free | software | a hardware line (Line0)");
  app->add_option("--refresh-hz", device->refresh_hz,
                  "real camera: the projector's refresh rate; the exposure is rounded up to whole periods of it")
      ->check(FiniteIn(1, 1000));
  app->add_option("--projector", device->projector,
                  "real camera: external = a projector that runs its own sequence and triggers the camera");
  app->add_option("--second-camera", device->second_camera,
                  "real camera: the right camera of a two-camera rig (aravis:ID, v4l2:/dev/videoN) for --stereo; "
                  "opened with the same settings");
  AddSizeOption(app, "--projector-size", 1, &device->projector_width, &device->projector_height,
                "real camera: the projector's size WxH (default: from the calibration; needed for an external "
                "projector with --stereo, whose calibration holds two cameras)");
  app->add_option("--fake-scene", device->fake_scene,
                  "aravis: start Aravis's fake GigE camera in process, seeing this virtual scene (needs a "
                  "loopback-only network: unshare -n)");
  app->add_option("--fake-delay-ms", device->fake_delay_ms, "aravis fake: the simulated projector is this late")
      ->check(FiniteIn(0, 5000));
  if (!sync) return;
  app->add_option("--latency-ms", sync->latency_ms, "projector->camera delay (fringe latency measures it)")
      ->check(FiniteIn(0, 10000));
  app->add_option("--settle-ms", sync->settle_ms, "extra wait after each pattern")->check(FiniteIn(0, 10000));
}

namespace {

int RunDevices(bool as_json) {
  const auto list = devices::ListAttachedDevices();
  if (as_json) {
    json j = json::array();
    for (const auto& d : list) {
      json e = {{"id", d.id}, {"kind", d.kind}, {"name", d.name}, {"formats", d.formats}};
      if (d.width > 0) e["width"] = d.width, e["height"] = d.height;
      if (!d.note.empty()) e["note"] = d.note;
      j.push_back(e);
    }
    PrintJson(j);
    return 0;
  }
  for (const auto& d : list) {
    std::cout << d.id << "  [" << d.kind << "]  " << d.name;
    if (d.width > 0) std::cout << "  " << d.width << "x" << d.height;
    if (!d.formats.empty()) {
      std::cout << "  formats:";
      for (const auto& f : d.formats) std::cout << " " << f;
    }
    if (!d.note.empty()) std::cout << "  (" << d.note << ")";
    std::cout << "\n";
  }
  if (!devices::AravisAvailable()) std::cout << "(this build has no Aravis: GenICam cameras are not listed)\n";
  return 0;
}

}  // namespace

std::function<int()> SetupDevices(CLI::App* app) {
  auto as_json = std::make_shared<bool>(false);
  app->add_flag("--json", *as_json, "one JSON array: id, kind (virtual|folder|aravis|v4l2), name, formats");
  return [as_json]() { return RunDevices(*as_json); };
}

std::function<int()> SetupLatency(CLI::App* app) {
  struct Args {
    std::string device = "virtual", project, calib;
    devices::DeviceOptions options;
    devices::SyncOptions unused;
    devices::LatencyOptions latency;
    bool json = false;
  };
  auto a = std::make_shared<Args>();
  a->options.source.clear();
  app->add_option("--device", a->device, "the camera (as fringe scan --device)");
  AddCameraOptions(app, &a->options, &a->unused);
  app->add_option("--calib", a->calib, "rig calibration YAML (gives the projector size)");
  app->add_option("--step-ms", a->latency.step_ms, "resolution of the measurement")->check(FiniteIn(0.1, 100));
  app->add_option("--max-ms", a->latency.max_ms, "longest delay tried")->check(FiniteIn(1, 5000));
  app->add_option("--transitions", a->latency.transitions, "flashes that must all be seen in time")->check(CLI::Range(2, 1000));
  app->add_option("--project", a->project, "store the result in this project (fringe scan --project uses it)");
  app->add_flag("--json", a->json, "print a JSON summary");
  return [a]() {
    devices::DeviceOptions o = a->options;
    Status st = devices::ParseDeviceId(a->device, &o);
    if (!st.ok()) return Fail(st);
    if (o.backend == "virtual" && o.source.empty()) o.source = "plane500";
    if (!a->calib.empty()) {
      auto rig = geometry::ReadRigCalibration(a->calib);
      if (!rig.ok()) return Fail(rig.status());
      o.projector_width = rig->projector.width;
      o.projector_height = rig->projector.height;
    }
    auto opened = devices::OpenDevices(o);
    if (!opened.ok()) return Fail(opened.status());
    if (!opened->devices.projector)
      return Fail(Status::InvalidArgument("latency: the " + o.backend + " camera needs a projector the CLI can drive "
                                          "(measure it in the studio: Devices > Measure latency)"));
    base::JobContext job;
    auto r = devices::MeasureLatency(*opened->devices.projector, *opened->devices.camera, a->latency, &job);
    if (!r.ok()) return Fail(r.status());
    const double wait = r->RecommendedWaitMs(a->latency);
    if (!a->project.empty()) {
      st = pipeline::SetProjectSync(a->project, r->Sync(a->latency));
      if (!st.ok()) return Fail(st);
    }
    if (a->json) {
      PrintJson({{"latency_ms", r->latency_ms}, {"recommended_wait_ms", wait}, {"bound_ms", r->bound_ms}, {"captures", r->captures},
                 {"dark_level", r->dark_level}, {"bright_level", r->bright_level}, {"device", opened->description}});
    } else {
      std::cout << "latency (" << opened->description << "): " << r->latency_ms << " ms; wait " << wait
                << " ms after each pattern (" << r->captures << " captures)\n";
    }
    return 0;
  };
}

}  // namespace fringe::cli
