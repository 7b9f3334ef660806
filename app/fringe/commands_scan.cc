#include <sys/resource.h>

#include <filesystem>
#include <iostream>

#include "app/fringe/cli.h"
#include "core/devices/factory.h"
#include "core/devices/folder_camera.h"
#include "core/devices/virtual_devices.h"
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
    std::string device = "virtual", preset = "plane500", source, calib, out = "scan.ply";
    std::string method = "nonlinear", project, gamma_lut;
    bool json = false, ascii = false, no_mesh = false, no_filter = false, progress = false;
    double noise = -1, projector_gamma = -1;
  };
  auto a = std::make_shared<Args>();
  app->add_option("--device", a->device, "virtual | folder");
  app->add_option("--preset", a->preset, "virtual scanner scenario (fringe simulate --list)");
  app->add_option("--source", a->source, "capture folder for --device folder");
  app->add_option("--calib", a->calib,
                  "rig calibration YAML (virtual: the preset's exact rig; folder: SOURCE/calibration.yaml)");
  app->add_option("--out", a->out, "output mesh or cloud (.ply/.obj)");
  app->add_option("--method", a->method, "linear | nonlinear | eight-image | iterative | cubic");
  app->add_option("--project", a->project, "also save a project folder (captures, calibration, scan)");
  app->add_option("--noise", a->noise, "virtual: camera noise sigma (8-bit DN)");
  app->add_option("--gamma-lut", a->gamma_lut, "pre-compensate the patterns with this gamma YAML (fringe calibrate gamma)");
  app->add_option("--projector-gamma", a->projector_gamma, "virtual: the simulated projector's gamma");
  app->add_flag("--no-mesh", a->no_mesh, "write the point cloud only");
  app->add_flag("--no-filter", a->no_filter, "keep statistical outliers");
  app->add_flag("--ascii", a->ascii, "ASCII PLY");
  app->add_flag("--progress", a->progress, "print progress to stderr");
  app->add_flag("--json", a->json, "print a JSON summary");
  return [a]() {
    pipeline::ScanOptions opt;
    if (!reconstruct::ParseMethod(a->method, &opt.triangulation.method))
      return Fail(Status::InvalidArgument("--method: unknown '" + a->method +
                                          "' (linear, nonlinear, eight-image, iterative, cubic)"));
    opt.make_mesh = !a->no_mesh;
    opt.filter_outliers = !a->no_filter;
    devices::DeviceSet dev;
    patterns::PatternSequence sequence;
    geometry::RigCalibration rig;
    std::string source;
    if (a->device == "virtual") {
      auto sc = sim::MakePreset(a->preset);
      if (!sc.ok()) return Fail(sc.status());
      if (a->noise >= 0) sc->render.noise_sigma = a->noise;
      if (a->projector_gamma > 0) sc->render.gamma = a->projector_gamma;
      dev = devices::MakeVirtualDevices(*sc);
      sequence = sc->sequence;
      rig = sc->rig;
      source = a->preset;
    } else if (a->device == "folder") {
      if (a->source.empty()) return Fail(Status::InvalidArgument("scan: --device folder needs --source DIR"));
      auto d = devices::OpenDevices("folder", a->source);
      if (!d.ok()) return Fail(d.status());
      dev = *d;
      auto folder = devices::OpenCaptureFolder(a->source);
      if (!folder.ok()) return Fail(folder.status());
      sequence = folder->sequence;
      source = a->source;
      if (a->calib.empty()) a->calib = (fs::path(a->source) / "calibration.yaml").string();
    } else {
      return Fail(Status::InvalidArgument("--device: unknown '" + a->device + "' (virtual, folder)"));
    }
    if (!a->calib.empty()) {
      auto r = geometry::ReadRigCalibration(a->calib);
      if (!r.ok()) return Fail(r.status());
      rig = *r;
    }
    const auto info = dev.camera->Info();
    if (info.width && (info.width != rig.camera.width || info.height != rig.camera.height))
      return Fail(Status::BadInput((a->calib.empty() ? std::string("calibration") : a->calib) +
                                   ": calibration is for a " + std::to_string(rig.camera.width) + "x" +
                                   std::to_string(rig.camera.height) + " camera, the camera gives " +
                                   std::to_string(info.width) + "x" + std::to_string(info.height)));
    base::JobContext job([&](const base::Progress& p) {
      if (a->progress) std::fprintf(stderr, "\r%-12s %5.1f%%", p.stage.c_str(), 100 * p.fraction);
      return true;
    });
    job.SetPlan({{"capture", 6}, {"decode", 1}, {"triangulate", 1}, {"filter", 1}, {"mesh", 1}});
    pipeline::ScanResult r;
    if (!a->gamma_lut.empty()) {
      auto lut = pipeline::ReadGammaLut(a->gamma_lut);
      if (!lut.ok()) return Fail(lut.status());
      sequence.precompensation = *lut;
    }
    Status s = pipeline::RunScan(dev, sequence, rig, opt, &job, &r);
    if (a->progress) std::fprintf(stderr, "\n");
    if (!s.ok()) return Fail(s);
    mesh::WriteOptions wo;
    wo.binary = !a->ascii;
    s = opt.make_mesh ? mesh::WriteMesh(a->out, r.mesh, wo) : mesh::WritePointCloud(a->out, r.cloud, wo);
    if (!s.ok()) return Fail(s);
    if (!a->project.empty()) {
      pipeline::Project project;
      auto existing = pipeline::LoadProject(a->project);
      if (existing.ok()) project = *existing;
      project.name = fs::path(a->project).filename().string();
      project.device = a->device;
      project.source = source;
      s = pipeline::SaveProject(a->project, &project, rig, sequence, r,
                                "scan_" + std::to_string(project.scans.size() + 1));
      if (!s.ok()) return Fail(s);
    }
    rusage usage{};
    getrusage(RUSAGE_SELF, &usage);
    const double peak_rss_mb = usage.ru_maxrss / 1024.0;
    if (a->json) {
      PrintJson({{"points", r.points}, {"faces", r.mesh.faces.size()}, {"peak_rss_mb", peak_rss_mb},
                 {"valid_fraction", r.decoded.valid_fraction}, {"out", a->out},
                 {"capture_ms", r.timings.capture_ms},
                 {"process_ms", r.timings.total_ms - r.timings.capture_ms}});
    } else {
      std::cout << "scan (" << dev.description << "): " << r.BriefReport() << " -> " << a->out << "\n";
    }
    return 0;
  };
}

}  // namespace fringe::cli
