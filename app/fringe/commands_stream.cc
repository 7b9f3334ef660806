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
    std::string device = "virtual", preset = "sphere-moving", source, calib;
    int width = 0, height = 0;
    double seconds = 10, rate = 120;
    int cycles = 24, queue = 1;
    bool json = false;
    UnwrapFlags unwrap;
  };
  auto a = std::make_shared<Args>();
  app->add_option("--device", a->device, "virtual (a moving scene, pre-rendered) | folder (--source, replayed)");
  app->add_option("--preset", a->preset, "virtual: the scenario (sphere-moving, sphere-moving-rgb, ...)");
  app->add_option("--source", a->source, "folder: a capture folder (one pattern cycle, replayed)");
  AddSizeOption(app, "--size", 16, &a->width, &a->height, "virtual: camera size WxH (e.g. 640x480; default the preset's)");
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
    decode::DecodeOptions decode;
    if (Status u = ApplyUnwrapOptions(a->unwrap, &decode); !u.ok()) return Fail(u);
    base::StatusOr<pipeline::LiveSession> session = Status::InvalidArgument("");
    if (a->device == "virtual") {
      session = pipeline::MakeVirtualLiveSession(a->preset, a->width, a->height, a->cycles);
    } else if (a->device == "folder") {
      if (a->source.empty()) return Fail(Status::InvalidArgument("stream --device folder needs --source DIR"));
      session = pipeline::MakeFolderLiveSession(a->source, a->calib);
    } else {
      return Fail(Status::InvalidArgument("--device: unknown '" + a->device + "' (virtual, folder)"));
    }
    if (!session.ok()) return Fail(session.status());
    pipeline::ScanOptions scan;
    scan.decode = decode;
    pipeline::LiveOptions opt = pipeline::LiveSessionOptions(scan, session->sequence, a->rate, a->seconds, /*show_relative=*/false);
    opt.queue_capacity = a->queue;
    std::unique_ptr<pipeline::LiveSource>& source = session->source;
    const std::string size = a->device == "virtual" && session->size == "native"
                                 ? std::to_string(session->rig.camera.width) + "x" + std::to_string(session->rig.camera.height)
                                 : session->size;
    pipeline::LiveStats st;
    Status s = pipeline::RunLive(*source, session->sequence, session->rig, opt, nullptr, nullptr, &st);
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
