// fringe register: several scans of one object -> their poses and one merged model.
#include <cstdio>
#include <filesystem>
#include <iostream>

#include "app/fringe/cli.h"
#include "core/base/atomic_file.h"
#include "core/mesh/mesh_io.h"
#include "core/registration/poses_io.h"
#include "core/registration/registration.h"

namespace fringe::cli {
using base::Status;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {

}  // namespace

std::function<int()> SetupRegister(CLI::App* app) {
  struct Args {
    std::vector<std::string> scans;
    std::string method = "phase", out, poses, surface;
    double voxel = 0, min_overlap = 0.1, icp_voxel = 1.0, feature_voxel = 3.0, projector_radius = 1.5;
    int poisson_depth = 9;
    size_t min_pairs = 300;
    bool json = false, no_global = false, no_icp = false;
  };
  auto a = std::make_shared<Args>();
  app->add_option("--scans", a->scans, "the scans (PLY/OBJ, each in its own frame; the first one's frame is the world)")
      ->required()
      ->expected(2, 1000);
  app->add_option("--method", a->method,
                  "phase: pairs by projector coordinate (the projector fixed to the object; scans need proj_u/proj_v) | "
                  "icp: the scans roughly aligned already | features: FPFH + RANSAC, then ICP (arbitrary scans)");
  app->add_option("--out", a->out, "merged model (PLY/OBJ): one averaged point per voxel");
  app->add_option("--poses", a->poses, "write the estimated poses (world_from_view) as poses.json");
  app->add_option("--surface", a->surface, "also a Poisson surface of the merged points (PLY/OBJ)");
  app->add_option("--poisson-depth", a->poisson_depth, "Poisson octree depth")->check(CLI::Range(4, 12));
  app->add_option("--voxel", a->voxel, "merge voxel in mm (0 = twice the first scan's point spacing)")->check(FiniteIn(0, 1000));
  app->add_option("--min-overlap", a->min_overlap, "a view pair counts when this fraction of the smaller view overlaps")
      ->check(FiniteIn(0, 1));
  app->add_option("--min-pairs", a->min_pairs, "and it has at least this many point pairs");
  app->add_option("--icp-voxel", a->icp_voxel, "ICP runs on clouds thinned to this voxel (mm)")->check(FiniteIn(0.01, 1000));
  app->add_option("--feature-voxel", a->feature_voxel, "features: FPFH on clouds thinned to this voxel (mm)")
      ->check(FiniteIn(0.01, 1000));
  app->add_option("--projector-radius", a->projector_radius, "phase: neighbours within this projector distance (px)")
      ->check(FiniteIn(0.1, 20));
  app->add_flag("--no-global", a->no_global, "pairwise poses only (no global alignment of all views)");
  app->add_flag("--no-icp", a->no_icp, "phase: Umeyama on the phase pairs without the ICP pass");
  app->add_flag("--json", a->json, "print a JSON summary");
  return [a]() {
    auto method = registration::ParseMethod(a->method);
    if (!method.ok()) return Fail(method.status());
    if (a->out.empty() && a->poses.empty() && a->surface.empty())
      return Fail(Status::InvalidArgument("register: give --out, --poses or --surface (nothing would be written)"));
    // Load; declared units become mm.
    std::vector<registration::ScanView> scans;
    std::vector<std::string> unit_notes;
    for (const auto& path : a->scans) {
      std::string note;
      auto m = mesh::ReadMeshInMillimetres(path, &note);
      if (!m.ok()) return Fail(m.status());
      registration::ScanView v;
      v.name = fs::path(path).stem().string();
      v.cloud = std::move(m->vertices);
      if (!note.empty()) unit_notes.push_back(note);
      for (const auto& s : scans)
        if (s.name == v.name) v.name = fs::path(path).string();  // two files of one stem: the full paths tell them apart
      scans.push_back(std::move(v));
    }
    for (const auto& n : unit_notes) std::cerr << "fringe: " << n << "\n";
    registration::RegistrationOptions opt;
    opt.method = *method;
    opt.min_overlap = a->min_overlap;
    opt.min_pairs = a->min_pairs;
    opt.icp_voxel_mm = a->icp_voxel;
    opt.feature_voxel_mm = a->feature_voxel;
    opt.projector_radius_px = a->projector_radius;
    opt.global = !a->no_global;
    opt.refine_icp = !a->no_icp;
    auto r = registration::RegisterViews(scans, opt);
    if (!r.ok()) return Fail(r.status());
    size_t registered = 0;
    for (const auto& v : r->views) {
      registered += v.registered;
      if (!v.registered) std::cerr << "fringe: register: '" << v.name << "' left unregistered: " << v.reason << "\n";
    }
    // Nothing is written for a failed registration; what is written, is written as one set.
    if (registered < 2)
      return Fail(Status::NoSignal("register: no view overlaps the first one enough to be registered"));
    base::AtomicFileSet outputs;
    registration::MergeOptions mo;
    mo.voxel_mm = a->voxel;
    mo.poisson = !a->surface.empty();
    mo.poisson_depth = a->poisson_depth;
    size_t merged_points = 0, surface_faces = 0;
    double voxel = 0;
    if (!a->out.empty() || !a->surface.empty()) {
      auto merged = registration::MergeViews(scans, r->views, mo);
      if (!merged.ok()) return Fail(merged.status());
      merged_points = merged->points.size();
      voxel = merged->voxel_mm;
      if (!a->out.empty()) {
        Status s = outputs.Add(a->out, [&](const std::string& t) { return mesh::WritePointCloud(t, merged->points); });
        if (!s.ok()) return Fail(s);
      }
      if (!a->surface.empty()) {
        surface_faces = merged->surface.faces.size();
        Status s = outputs.Add(a->surface, [&](const std::string& t) { return mesh::WriteMesh(t, merged->surface); });
        if (!s.ok()) return Fail(s);
      }
    }
    if (!a->poses.empty()) {
      std::vector<registration::NamedPose> poses;
      for (const auto& v : r->views)
        poses.push_back({v.name, v.registered, v.world_from_view, {{"rms_mm", v.rms_mm}, {"overlap", v.overlap}}});
      Status s = outputs.Add(a->poses, [&](const std::string& t) { return registration::WritePoses(t, poses); });
      if (!s.ok()) return Fail(s);
    }
    if (Status s = outputs.Commit(); !s.ok()) return Fail(s);
    if (a->json) {
      json views = json::array();
      for (const auto& v : r->views) {
        json j = {{"name", v.name}, {"registered", v.registered}};
        if (v.registered) j.update(PoseJson(v.world_from_view));
        else j["rotation"] = nullptr, j["translation"] = nullptr, j["reason"] = v.reason;
        j["rms_mm"] = v.rms_mm;
        j["overlap"] = v.overlap;
        j["pairs"] = v.pairs;
        j["anchor"] = v.anchor >= 0 ? json(r->views[v.anchor].name) : json(nullptr);
        views.push_back(j);
      }
      PrintJson({{"method", registration::MethodName(*method)}, {"views", views}, {"registered", registered},
                 {"edges", r->edges.size()}, {"merged_points", merged_points}, {"voxel_mm", voxel},
                 {"surface_faces", surface_faces}, {"seconds", r->seconds}});
    } else {
      for (const auto& v : r->views) {
        if (!v.registered) {
          std::printf("%-12s unregistered\n", v.name.c_str());
          continue;
        }
        const auto& t = v.world_from_view;
        std::printf("%-12s rotation %7.3f deg  translation (%9.3f, %9.3f, %9.3f) mm  rms %.4f mm  overlap %3.0f %%\n",
                    v.name.c_str(), registration::RotationAngleDeg(t.rotation), t.translation.x(), t.translation.y(),
                    t.translation.z(), v.rms_mm, 100 * v.overlap);
      }
      std::printf("%zu of %zu views registered (%s, %zu view pairs, %.2f s); merged: %zu points (voxel %.3f mm)\n",
                  registered, r->views.size(), registration::MethodName(*method), r->edges.size(), r->seconds,
                  merged_points, voxel);
    }
    return 0;
  };
}

}  // namespace fringe::cli
