#include <sys/resource.h>

#include <filesystem>
#include <iostream>

#include "app/fringe/cli.h"
#include "core/base/atomic_file.h"
#include "core/devices/factory.h"
#include "core/patterns/design.h"
#include "core/mesh/mesh_io.h"
#include "core/pipeline/calibrate.h"
#include "core/pipeline/project.h"
#include "core/pipeline/scan.h"
#include "core/sim/presets.h"

namespace fringe::cli {
namespace fs = std::filesystem;
using base::Status;
using nlohmann::json;

std::function<int()> SetupScan(CLI::App* app) {
  struct Args {
    std::string preset = "plane500", out = "scan.ply", gamma_lut, project, device = "virtual";
    std::optional<double> exposure_us, gain;
    std::string pixel_format, trigger;
    bool json = false, ascii = false, no_mesh = false, no_filter = false, progress = false, stereo = false;
    double epipolar_band_px = 0;  // 0: each matcher's default
    pipeline::ScanPlan plan;
    UnwrapFlags unwrap;
  };
  auto a = std::make_shared<Args>();
  a->plan.device.source.clear();
  std::string backends;
  for (const auto& b : devices::Backends())
    backends += std::string(backends.empty() ? "" : " | ") + b.name + "[:SOURCE] (" + b.source + ")";
  app->add_option("--device", a->device, backends + "; `fringe devices` lists what is attached");
  app->add_option("--preset", a->preset, "virtual scanner scenario (fringe simulate --list)");
  app->add_option("--source", a->plan.device.source, "capture folder for --device folder");
  app->add_option("--pattern", a->plan.pattern,
                  "pattern design (the studio's pattern panel shows it): " + patterns::PatternDesign::Syntax() +
                      "; default: the preset's pattern, or the folder's recording");
  app->add_option("--calib", a->plan.calibration_file,
                  "sensor calibration YAML, any kind a scan uses: a camera + projector (virtual: the preset's exact "
                  "rig; folder: SOURCE/calibration.yaml) or a two-camera rig (fringe calibrate stereo; virtual: "
                  "exact; folder: SOURCE/stereo.yaml), which scans with both cameras");
  app->add_flag("--stereo", a->stereo,
                "two cameras, the projector uncalibrated: both cameras capture each pattern together and are matched "
                "by phase (a stereo preset such as stereo-plane, a stereo folder with left/ and right/, or "
                "--second-camera); the calibration must be a camera rig");
  app->add_option("--epipolar-band", a->epipolar_band_px,
                  "two cameras: width of the epipolar band for either matcher (rows; sets --phase-band and "
                  "--visibility-band)")
      ->check(FiniteIn(0.1, 50));
  app->add_option("--out", a->out, "output mesh or cloud (.ply/.obj)");
  app->add_option("--project", a->project, "also add the scan (captures, sequence, calibration, mesh) to this project folder");
  app->add_option("--noise", a->plan.device.noise_sigma, "virtual: camera noise sigma (8-bit DN)")->check(FiniteIn(0, 50));
  AddSizeOption(app, "--camera-size", 16, &a->plan.device.camera_width, &a->plan.device.camera_height,
                "virtual: the camera's sensor WxH, the same lens scaled to it (e.g. 320x256 for a quick scan; default "
                "the preset's)");
  app->add_option("--gamma-lut", a->gamma_lut, "pre-compensate the patterns with this gamma YAML (fringe calibrate gamma)");
  app->add_option("--projector-gamma", a->plan.device.projector_gamma, "virtual: the simulated projector's gamma")
      ->check(FiniteIn(0.05, 5));
  AddCameraOptions(app, &a->plan.device, nullptr);  // the waits are schema options (--latency-ms, --settle-ms)
  AddOptionFlags(app, &a->unwrap, {});
  app->add_option("--keep-captures", a->plan.options.keep_captures_dir,
                  "write each frame to this folder as it arrives (kept when the camera is lost mid-scan)");
  app->add_flag("--no-mesh", a->no_mesh, "write the point cloud only (--make-mesh false)");
  app->add_flag("--no-filter", a->no_filter, "keep statistical outliers (--filter-outliers false)");
  app->add_flag("--ascii", a->ascii, "ASCII PLY");
  app->add_flag("--progress", a->progress, "print progress to stderr");
  app->add_flag("--json", a->json, "print a JSON summary");
  return [a]() {
    pipeline::ScanPlan plan = a->plan;
    Status parsed = devices::ParseDeviceId(a->device, &plan.device);
    if (!parsed.ok()) return Fail(parsed);
    if (a->stereo) plan.sensor = geometry::SensorKind::kCameraRig;
    if (a->epipolar_band_px > 0)
      plan.options.stereo_phase.epipolar_band_px = plan.options.stereo_visibility.epipolar_band_px = a->epipolar_band_px;
    if (a->no_mesh) plan.options.make_mesh = false;
    if (a->no_filter) plan.options.filter_outliers = false;
    pipeline::ScanSettings settings{plan.options, plan.sync};
    if (Status u = ApplyOptionFlags(a->unwrap, &settings); !u.ok()) return Fail(u);
    plan.options = settings.scan;
    plan.sync = settings.sync;
    const bool sync_given = a->unwrap.given.count("sync.latency_ms") || a->unwrap.given.count("sync.settle_ms");
    if (plan.device.backend == "virtual") {
      if (!plan.device.source.empty() && plan.device.source != a->preset && a->preset != "plane500")
        return Fail(Status::InvalidArgument("scan: give the virtual scenario with --preset (not --source)"));
      if (plan.device.source.empty()) plan.device.source = a->preset;
    } else if (plan.device.backend == "folder" && plan.device.source.empty()) {
      return Fail(Status::InvalidArgument("scan: --device folder needs --source DIR"));
    }
    if (!a->project.empty()) {
      // The project is checked before the scan is made (a scan that cannot be kept is not made);
      // its measured latency, when `fringe latency --project` stored one, is the sync.
      auto project = pipeline::CheckProjectFolder(a->project);
      if (!project.ok()) return Fail(project.status());
      if (!sync_given && *project && (*project)->sync) plan.sync = *(*project)->sync;
    }
    if (!a->gamma_lut.empty()) {
      auto lut = pipeline::ReadGammaLut(a->gamma_lut);
      if (!lut.ok()) return Fail(lut.status());
      plan.gamma_lut = *lut;
    }
    auto prepared = pipeline::PrepareScan(plan);
    if (!prepared.ok()) return Fail(prepared.status());
    base::JobContext job([&](const base::Progress& p) {
      if (a->progress) std::fprintf(stderr, "\r%-12s %5.1f%%", p.stage.c_str(), 100 * p.fraction);
      return true;
    });
    job.SetPlan({{"capture", 6}, {"decode", 1}, {"triangulate", 1}, {"filter", 1}, {"mesh", 1}});
    auto r = std::make_shared<pipeline::ScanResult>();
    Status s = pipeline::RunPreparedScan(*prepared, &job, r.get());
    if (a->progress) std::fprintf(stderr, "\n");
    if (!s.ok()) return Fail(s);
    mesh::WriteOptions wo;
    wo.binary = !a->ascii;
    if (plan.options.make_mesh && base::LowerExtension(a->out) == "obj") {
      // OBJ meshes carry the fringe-free texture: OUT.obj + OUT.mtl + OUT.png.
      s = mesh::WriteTexturedObj(a->out, r->mesh, pipeline::ScanTexture(*r), wo);
    } else {
      s = plan.options.make_mesh ? mesh::WriteMesh(a->out, r->mesh, wo) : mesh::WritePointCloud(a->out, r->cloud, wo);
    }
    if (!s.ok()) return Fail(s);
    if (!a->project.empty()) {
      auto project = pipeline::LoadProject(a->project);
      const size_t n = project.ok() ? project->scans.size() : 0;
      s = pipeline::AppendScanToProject(a->project, "scan_" + std::to_string(n + 1), r);
      if (!s.ok()) return Fail(s);
    }
    const bool two = r->setup.sensor.kind == geometry::SensorKind::kCameraRig;
    rusage usage{};
    getrusage(RUSAGE_SELF, &usage);
    const double peak_rss_mb = usage.ru_maxrss / 1024.0;
    if (a->json) {
      PrintJson({{"points", r->points}, {"faces", r->mesh.faces.size()}, {"peak_rss_mb", peak_rss_mb},
                 {"valid_fraction", r->decoded().valid_fraction}, {"out", a->out},
                 {"pattern", r->setup.pattern}, {"frames", r->setup.sequence.FrameCount()},
                 {"calibration", r->setup.calibration},
                 {"capture_ms", r->timings.capture_ms},
                 {"process_ms", r->timings.total_ms - r->timings.capture_ms},
                 {"method", two ? pipeline::StereoMethodName(r->setup.sequence)
                                : reconstruct::MethodName(plan.options.triangulation.method)},
                 {"stereo", two}, {"sensor", r->setup.sensor.KindName()},
                 {"frames_retaken", r->capture.retaken.size()}, {"sequence_retaken", r->capture.sequence_retaken}});
    } else {
      std::cout << "scan (" << prepared->devices.description << "): " << r->BriefReport() << " -> " << a->out << "\n";
      if (const std::string retakes = r->capture.Describe(); !retakes.empty()) std::cout << "  " << retakes << "\n";
    }
    return 0;
  };
}

}  // namespace fringe::cli
