// fringe stream: the live 3D pipeline (core/pipeline/live3d.h) from the virtual scanner or a
// capture folder, for a given time, with its frame rate, latency and drops.
#include <cstdio>
#include <iostream>

#include "app/fringe/cli.h"
#include "core/pipeline/live3d.h"

namespace fringe::cli {
using base::Status;
using nlohmann::json;

std::function<int()> SetupStream(CLI::App* app) {
  struct Args {
    std::string device = "virtual", preset = "sphere-moving", source, size, calib;
    double seconds = 10, rate = 120;
    int cycles = 24, queue = 1;
    bool json = false;
    UnwrapFlags unwrap;
  };
  auto a = std::make_shared<Args>();
  app->add_option("--device", a->device, "virtual (a moving scene, pre-rendered) | folder (--source, replayed)");
  app->add_option("--preset", a->preset, "virtual: the scenario (sphere-moving, sphere-moving-rgb, ...)");
  app->add_option("--source", a->source, "folder: a capture folder (one pattern cycle, replayed)");
  app->add_option("--size", a->size, "virtual: camera size WxH (e.g. 640x480; default the preset's)");
  app->add_option("--seconds", a->seconds, "how long to run")->check(FiniteIn(0.01, 86400));
  app->add_option("--fps", a->rate, "3D frames per second the source delivers (a camera at 3x that for 3 images)")
      ->check(FiniteIn(0.1, 10000));
  app->add_option("--cycles", a->cycles, "virtual: pattern cycles pre-rendered (the loop of the motion)")
      ->check(CLI::Range(1, 1000));
  app->add_option("--queue", a->queue, "work items that may wait between stages")->check(CLI::Range(1, 64));
  app->add_option("--calib", a->calib, "folder: rig calibration (default SOURCE/calibration.yaml)");
  AddUnwrapOptions(app, &a->unwrap);
  app->add_flag("--json", a->json, "print a JSON summary");
  return [a]() {
    pipeline::LiveOptions opt;
    opt.seconds = a->seconds;
    opt.rate_3d_hz = a->rate;
    opt.queue_capacity = a->queue;
    opt.scan.make_mesh = false;
    opt.scan.filter_outliers = false;
    opt.scan.triangulation.compute_normals = false;
    if (Status u = ApplyUnwrapOptions(a->unwrap, &opt.scan.decode); !u.ok()) return Fail(u);
    std::unique_ptr<pipeline::LiveSource> source;
    patterns::PatternSequence sequence;
    geometry::RigCalibration rig;
    std::string size = "native";
    if (a->device == "virtual") {
      auto sc = sim::MakePreset(a->preset);
      if (!sc.ok()) return Fail(sc.status());
      sim::Scenario scenario = *sc;
      if (!a->size.empty()) {
        int w = 0, h = 0;
        char x = 0;
        if (std::sscanf(a->size.c_str(), "%d%c%d", &w, &x, &h) != 3 || x != 'x' || w < 16 || h < 16 || w > 8192 ||
            h > 8192)
          return Fail(Status::InvalidArgument("--size: expected WxH within 16..8192, got '" + a->size + "'"));
        scenario = pipeline::ResizeCamera(scenario, w, h);
      }
      auto s = pipeline::MakeVirtualLiveSource(scenario, a->cycles);
      if (!s.ok()) return Fail(s.status());
      source = std::move(*s);
      sequence = scenario.sequence;
      rig = scenario.rig;
      size = std::to_string(rig.camera.width) + "x" + std::to_string(rig.camera.height);
    } else if (a->device == "folder") {
      if (a->source.empty()) return Fail(Status::InvalidArgument("stream --device folder needs --source DIR"));
      auto s = pipeline::MakeFolderLiveSource(a->source, &sequence);
      if (!s.ok()) return Fail(s.status());
      source = std::move(*s);
      auto r = geometry::ReadRigCalibration(a->calib.empty() ? a->source + "/calibration.yaml" : a->calib);
      if (!r.ok()) return Fail(r.status());
      rig = *r;
    } else {
      return Fail(Status::InvalidArgument("--device: unknown '" + a->device + "' (virtual, folder)"));
    }
    pipeline::LiveStats st;
    Status s = pipeline::RunLive(*source, sequence, rig, opt, nullptr, nullptr, &st);
    if (!s.ok()) return Fail(s);
    if (st.frames == 0)
      return Fail(Status::NoSignal("stream: no 3D frame completed" +
                                   (st.last_error.empty() ? std::string() : ": " + st.last_error)));
    if (a->json) {
      PrintJson({{"fps_3d", st.fps_3d}, {"latency_ms_median", st.latency_ms_median},
                 {"latency_ms_p95", st.latency_ms_p95}, {"frames", st.frames}, {"dropped", st.dropped},
                 {"failed", st.failed}, {"requested_fps", a->rate}, {"seconds", st.seconds},
                 {"decode_ms_median", st.decode_ms_median}, {"triangulate_ms_median", st.triangulate_ms_median},
                 {"points_median", st.points_median}, {"size", size}, {"source", source->Name()}});
    } else {
      std::printf("%s %s: %ld 3D frames in %.2f s = %.1f fps (asked %.0f), %ld dropped, %ld failed; latency median "
                  "%.1f ms, p95 %.1f ms; decode %.1f ms, triangulate %.1f ms, %.0f points\n",
                  source->Name().c_str(), size.c_str(), st.frames, st.seconds, st.fps_3d, a->rate, st.dropped,
                  st.failed, st.latency_ms_median, st.latency_ms_p95, st.decode_ms_median, st.triangulate_ms_median,
                  st.points_median);
    }
    if (st.failed > 0) std::cerr << "fringe: note: " << st.failed << " cycles did not decode: " << st.last_error << "\n";
    return 0;
  };
}

}  // namespace fringe::cli
