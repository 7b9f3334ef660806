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
    std::string preset = "plane500", method = "nonlinear", out = "scan.ply", gamma_lut, project, device = "virtual";
    std::optional<double> exposure_us, gain;
    std::string pixel_format, trigger;
    bool json = false, ascii = false, no_mesh = false, no_filter = false, progress = false;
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
                  "rig calibration YAML (virtual: the preset's exact rig; folder: SOURCE/calibration.yaml); with "
                  "--stereo the two cameras' (fringe calibrate stereo; virtual: exact; folder: SOURCE/stereo.yaml)");
  app->add_flag("--stereo", a->plan.options.stereo,
                "two cameras, the projector uncalibrated: both cameras capture each pattern together and are matched "
                "by phase (a stereo preset such as stereo-plane, a stereo folder with left/ and right/, or "
                "--second-camera)");
  app->add_option("--max-unwrap-residual", a->plan.options.decode.max_unwrap_residual,
                  "largest accepted coarse-to-fine disagreement in temporal unwrapping (rad, < pi; default 1.2; an "
                  "uncompensated projector needs more, and two cameras tolerate it: the epipolar band rejects a wrong "
                  "fringe order)")
      ->check(FiniteIn(0.01, 3.14159));
  app->add_option("--epipolar-band", a->epipolar_band_px,
                  "--stereo: width of the epipolar band searched (rows; default 4 for two phases, 3 for the "
                  "visibility-modulated pattern)")
      ->check(FiniteIn(0.1, 50));
  app->add_option("--out", a->out, "output mesh or cloud (.ply/.obj)");
  app->add_option("--method", a->method, reconstruct::MethodNames());
  app->add_option("--project", a->project, "also add the scan (captures, sequence, calibration, mesh) to this project folder");
  app->add_option("--noise", a->plan.device.noise_sigma, "virtual: camera noise sigma (8-bit DN)")->check(FiniteIn(0, 50));
  app->add_option("--gamma-lut", a->gamma_lut, "pre-compensate the patterns with this gamma YAML (fringe calibrate gamma)");
  app->add_option("--projector-gamma", a->plan.device.projector_gamma, "virtual: the simulated projector's gamma")
      ->check(FiniteIn(0.05, 5));
  AddCameraOptions(app, &a->plan.device, &a->plan.sync);
  AddUnwrapOptions(app, &a->unwrap);
  app->add_option("--keep-captures", a->plan.options.keep_captures_dir,
                  "write each frame to this folder as it arrives (kept when the camera is lost mid-scan)");
  app->add_flag("--no-mesh", a->no_mesh, "write the point cloud only");
  app->add_flag("--no-filter", a->no_filter, "keep statistical outliers");
  app->add_flag("--ascii", a->ascii, "ASCII PLY");
  app->add_flag("--progress", a->progress, "print progress to stderr");
  app->add_flag("--json", a->json, "print a JSON summary");
  return [a]() {
    pipeline::ScanPlan plan = a->plan;
    Status parsed = devices::ParseDeviceId(a->device, &plan.device);
    if (!parsed.ok()) return Fail(parsed);
    if (!reconstruct::ParseMethod(a->method, &plan.options.triangulation.method))
      return Fail(Status::InvalidArgument("--method: unknown '" + a->method + "' (" + reconstruct::MethodNames(", ") + ")"));
    if (a->epipolar_band_px > 0)
      plan.options.stereo_phase.epipolar_band_px = plan.options.stereo_visibility.epipolar_band_px = a->epipolar_band_px;
    plan.options.make_mesh = !a->no_mesh;
    plan.options.filter_outliers = !a->no_filter;
    if (Status u = ApplyUnwrapOptions(a->unwrap, &plan.options.decode); !u.ok()) return Fail(u);
    if (plan.device.backend == "virtual") {
      if (!plan.device.source.empty() && plan.device.source != a->preset && a->preset != "plane500")
        return Fail(Status::InvalidArgument("scan: give the virtual scenario with --preset (not --source)"));
      if (plan.device.source.empty()) plan.device.source = a->preset;
    } else if (plan.device.backend == "folder" && plan.device.source.empty()) {
      return Fail(Status::InvalidArgument("scan: --device folder needs --source DIR"));
    }
    if (!a->project.empty() && plan.sync.latency_ms == 0 && plan.sync.settle_ms == 0) {
      // The rig's measured latency, when `fringe latency --project` stored one.
      std::error_code ec;
      if (fs::exists(fs::path(a->project) / "project.json", ec)) {
        auto project = pipeline::LoadProject(a->project);
        if (!project.ok()) return Fail(project.status());
        if (project->sync) plan.sync = *project->sync;
      }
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
    rusage usage{};
    getrusage(RUSAGE_SELF, &usage);
    const double peak_rss_mb = usage.ru_maxrss / 1024.0;
    if (a->json) {
      PrintJson({{"points", r->points}, {"faces", r->mesh.faces.size()}, {"peak_rss_mb", peak_rss_mb},
                 {"valid_fraction", r->decoded.valid_fraction}, {"out", a->out},
                 {"pattern", r->setup.pattern}, {"frames", r->setup.sequence.FrameCount()},
                 {"calibration", r->setup.calibration},
                 {"capture_ms", r->timings.capture_ms},
                 {"process_ms", r->timings.total_ms - r->timings.capture_ms},
                 {"method", plan.options.stereo ? pipeline::StereoMethodName(r->setup.sequence)
                                                : reconstruct::MethodName(plan.options.triangulation.method)},
                 {"stereo", plan.options.stereo}});
    } else {
      std::cout << "scan (" << prepared->devices.description << "): " << r->BriefReport() << " -> " << a->out << "\n";
    }
    return 0;
  };
}

}  // namespace fringe::cli
