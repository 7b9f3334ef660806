#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <opencv2/core/utils/logger.hpp>

#include "app/fringe/cli.h"
#include "core/base/atomic_file.h"
#include "core/base/logging.h"
#include "core/devices/folder_camera.h"
#include "core/mesh/filters.h"
#include "core/mesh/mesh_io.h"
#include "core/mesh/organized_mesh.h"
#include "core/pipeline/colour_calibration.h"
#include "core/pipeline/evaluate.h"
#include "core/pipeline/maps_io.h"
#include "core/pipeline/options_schema.h"
#include "core/pipeline/project.h"
#include "core/pipeline/scan.h"
#include "core/pipeline/virtual_calibration.h"
#include "core/reconstruct/stereo_phase.h"
#include "core/reconstruct/stereo_visibility.h"
#include "core/sim/presets.h"

namespace fringe::cli {
namespace fs = std::filesystem;
using base::Status;
using nlohmann::json;

std::function<int()> SetupScan(CLI::App* app);       // commands_scan.cc
std::function<int()> SetupCalibrate(CLI::App* app);  // commands_calibrate.cc
std::function<int()> SetupExperiment(CLI::App* app);  // commands_experiment.cc

int Fail(const Status& status) {
  std::cerr << "fringe: " << base::Printable(status.ToString()) << "\n";  // file contents may be quoted
  switch (status.code()) {
    case base::StatusCode::kOk: return 0;
    case base::StatusCode::kCancelled: return 130;
    case base::StatusCode::kInvalidArgument: return 2;
    default: return 1;
  }
}

void PrintJson(const json& j) { std::cout << j.dump() << std::endl; }

CLI::Option* AddSizeOption(CLI::App* app, const std::string& name, int min_side, int* width, int* height,
                           const std::string& help) {
  return app->add_option_function<std::string>(
      name,
      [name, min_side, width, height](const std::string& v) {
        int w = 0, h = 0;
        char x = 0, extra = 0;
        if (std::sscanf(v.c_str(), "%d%c%d%c", &w, &x, &h, &extra) != 3 || (x != 'x' && x != 'X') || w < min_side ||
            h < min_side || w > 16384 || h > 16384)
          throw CLI::ValidationError(name, "'" + v + "' is not WIDTHxHEIGHT in pixels (" + std::to_string(min_side) +
                                               "..16384)");
        *width = w;
        *height = h;
      },
      help);
}

json PoseJson(const geometry::Rigid3& t) {
  json r = json::array();
  for (int i = 0; i < 3; ++i) r.push_back({t.rotation(i, 0), t.rotation(i, 1), t.rotation(i, 2)});
  return {{"rotation", r}, {"translation", {t.translation.x(), t.translation.y(), t.translation.z()}}};
}

void AddOptionFlags(CLI::App* app, UnwrapFlags* f, const std::vector<std::string>& groups) {
  for (const auto& o : pipeline::ScanOptionSchema()) {
    if (!groups.empty() && std::find(groups.begin(), groups.end(), o.group) == groups.end()) continue;
    const std::string name = o.name;
    app->add_option_function<std::string>(
        o.flag, [f, name](const std::string& v) { f->given[name] = v; }, o.LongHelp());
  }
  auto has = [&](const char* g) { return groups.empty() || std::find(groups.begin(), groups.end(), g) != groups.end(); };
  if (has("references"))
    app->add_option("--depth-range", f->depth, "marker search along epipolar curves: MIN,MAX projector depth (mm); "
                                               "the same as --depth-min MIN --depth-max MAX");
  if (has("decode"))
    app->add_option("--colour-calib", f->colour_calib,
                    "colour YAML (fringe calibrate colour): separate the camera's mixed channels of colour single shots");
  if (has("graycode"))
    app->add_flag("--stripe-centres", f->stripe_centres,
                  "Gray code alone: give each pixel its stripe's centre (--refine-edges false)");
}

void AddUnwrapOptions(CLI::App* app, UnwrapFlags* f) { AddOptionFlags(app, f, {"decode", "unwrap", "references", "graycode"}); }

Status ApplyOptionFlags(const UnwrapFlags& f, pipeline::ScanSettings* s) {
  for (const auto& [name, text] : f.given) {
    const Status st = pipeline::SetOption(name, text, s);
    if (!st.ok()) {
      const pipeline::OptionSpec* o = pipeline::FindOption(name);
      return Status::InvalidArgument(o->flag + " (" + st.message() + ")");
    }
  }
  if (!f.depth.empty()) {
    double lo = 0, hi = 0;
    char comma = 0, extra = 0;
    if (std::sscanf(f.depth.c_str(), "%lf%c%lf%c", &lo, &comma, &hi, &extra) != 3 || comma != ',' || !(lo > 0 && hi > lo) ||
        !std::isfinite(hi))
      return Status::InvalidArgument("--depth-range: expected MIN,MAX mm with 0 < MIN < MAX, got '" + f.depth + "'");
    s->scan.decode.references.depth_min_mm = lo;
    s->scan.decode.references.depth_max_mm = hi;
  }
  if (f.stripe_centres) s->scan.decode.gray.refine_edges = false;
  if (!f.colour_calib.empty()) {
    auto c = pipeline::ReadColourCalibration(f.colour_calib);
    if (!c.ok()) return c.status();
    s->scan.decode.colour = *c;
  }
  std::string why;
  if (!s->scan.Check(&why)) return Status::InvalidArgument("options: " + why);
  return Status::Ok();
}

Status ApplyUnwrapOptions(const UnwrapFlags& f, decode::DecodeOptions* o) {
  pipeline::ScanSettings s;
  s.scan.decode = *o;
  FRINGE_RETURN_IF_ERROR(ApplyOptionFlags(f, &s));
  *o = s.scan.decode;
  return Status::Ok();
}

json UnwrapJson(const decode::DirectionMaps& d) {
  if (!d.present) return nullptr;
  json refs = json::array();
  for (const auto& h : d.report.references) {
    json r = {{"what", h.what}, {"found", h.found}, {"pixels", h.pixels}};
    if (h.found) r["x"] = h.pixel.x, r["y"] = h.pixel.y;
    if (h.score > 0) r["score"] = h.score;
    if (!h.why.empty()) r["why"] = h.why;
    refs.push_back(r);
  }
  json j = {{"unwrap", decode::UnwrapMethodName(d.unwrap)},
            {"absolute", decode::AbsoluteMethodName(d.absolute_method)},
            {"relative", d.relative},
            {"regions", d.region_count},
            {"failed_pixels", d.failed_pixels},
            {"references", refs},
            {"notes", d.report.notes}};
  if (!d.report.regions.empty()) {
    j["resolved_regions"] = d.report.resolved_regions;
    j["unresolved_pixels"] = d.report.unresolved_pixels;
  }
  return j;
}

json GrayJson(const decode::DirectionMaps& d) {
  if (!d.present || !d.gray.used) return nullptr;
  const decode::GrayDecodeSummary& g = d.gray;
  return {{"mrf", decode::GrayLabelingName(g.labeling)},
          {"bits", g.bits},
          {"rho", g.rho},
          {"rho_estimated", g.rho_estimated},
          {"required_bits", g.required_bits},
          {"pixels", g.pixels},
          {"lit_pixels", g.lit},
          {"sites", g.sites},
          {"labelled_pixels", g.labelled},
          {"unmatched_pixels", g.unmatched},
          {"confident_fraction", g.confident_fraction},
          {"icm_iterations", g.label.icm_iterations},
          {"energy", g.label.energy},
          {"initial_energy", g.label.initial_energy},
          {"changed_pixels", g.label.changed},
          {"refined_pixels", g.refined},
          {"ms_per_iteration", g.label.ms_per_iteration}};
}

void PrintDecodeNotes(const decode::DecodeResult& r) {
  for (const auto* d : {&r.vertical, &r.horizontal})
    if (d->present)
      for (const auto& n : d->report.notes) std::cerr << "fringe: note: " << n << "\n";
}

namespace {

struct CommonFlags {
  bool json = false;
  bool quiet = false;
};

// --- simulate ----------------------------------------------------------------------------------
std::function<int()> SetupSimulate(CLI::App* app) {
  struct Args {
    std::string preset = "plane500", out, board;
    bool list = false, json = false, no_fringes = false;
    int views = 8;
    double noise = -1, contrast_reduction = -1;
    int seed = 1;
    int supersampling = 0;
    int camera_width = 0, camera_height = 0;
    // The command line's changes to one camera's scenario (camera `index` of the preset: its own
    // noise seed), then the render options' check.
    Status Apply(sim::Scenario* c, int index) const {
      if (noise >= 0) c->render.noise_sigma = noise;
      if (contrast_reduction >= 0) c->render.contrast_reduction = contrast_reduction;
      if (supersampling > 0) c->render.supersampling = supersampling;
      if (camera_width > 0) c->rig.camera = c->rig.camera.ScaledTo(camera_width, camera_height);
      c->render.seed = static_cast<uint64_t>(seed) + 1000u * static_cast<unsigned>(index);
      std::string why;
      if (!c->render.Check(&why)) return Status::InvalidArgument("simulate: " + why);
      return Status::Ok();
    }
  };
  auto a = std::make_shared<Args>();
  app->add_option("--preset", a->preset, "scenario name (see --list)");
  AddSizeOption(app, "--camera-size", 16, &a->camera_width, &a->camera_height,
                "every camera's sensor WxH, the same lens scaled to it (e.g. 320x256 for quick tests; default the "
                "preset's)");
  app->add_option("--out", a->out, "output folder (created)");
  app->add_flag("--list", a->list, "list the presets and exit");
  app->add_option("--noise", a->noise, "override camera noise sigma (8-bit DN)")->check(FiniteIn(0, 50));
  app->add_option("--seed", a->seed, "noise seed");
  app->add_option("--contrast-reduction", a->contrast_reduction,
                  "reduce the pattern contrast by K percent: I' = mu + (1 - K/100)(I - mu), mu the pixel's mean of "
                  "white and black")
      ->check(FiniteIn(0, 100));
  app->add_option("--supersampling", a->supersampling, "samples per pixel side (1..8)")->check(CLI::Range(1, 8));
  app->add_option("--board", a->board,
                  "instead of a preset: a calibration set of this chessboard (e.g. chessboard:9x6:25mm) in "
                  "--views poses: board_NN.png, view_NN/ fringe captures, the exact calibration.yaml");
  CLI::Option* app_views = app->add_option("--views", a->views, "calibration set: number of board poses; views-relief: number of "
                                           "camera poses (6)")->check(CLI::Range(1, 200));
  app->add_flag("--no-fringes", a->no_fringes, "calibration set: board images only (camera calibration)");
  app->add_flag("--json", a->json, "print a JSON summary");
  return [a, app_views]() {
    if (a->list) {
      json j = json::array();
      for (const auto& p : sim::ListPresets()) {
        if (!a->json) std::cout << p.name << "\t" << p.description << "\n";
        j.push_back({{"name", p.name}, {"description", p.description}});
      }
      if (a->json) PrintJson(j);
      return 0;
    }
    if (a->out.empty()) return Fail(Status::InvalidArgument("simulate: --out DIR is required"));
    if (!a->board.empty()) {
      auto board = calib::BoardSpec::Parse(a->board);
      if (!board.ok()) return Fail(board.status());
      pipeline::VirtualCalibrationSet set;
      set.board = *board;
      set.views = a->views;
      set.seed = static_cast<uint64_t>(a->seed);
      set.fringes = !a->no_fringes;
      if (a->camera_width > 0) set.rig.camera = set.rig.camera.ScaledTo(a->camera_width, a->camera_height);
      if (a->noise >= 0) set.render.noise_sigma = a->noise;
      if (a->supersampling > 0) set.render.supersampling = a->supersampling;
      Status s = pipeline::WriteVirtualCalibrationSet(a->out, set);
      if (!s.ok()) return Fail(s);
      if (a->json) PrintJson({{"board", board->ToString()}, {"views", a->views}, {"out", a->out}, {"fringes", set.fringes}});
      else std::cout << "wrote " << a->views << " views of " << board->ToString() << " to " << a->out << "\n";
      return 0;
    }
    if (sim::IsMultiViewPreset(a->preset)) {
      const int views = app_views->count() > 0 ? a->views : 6;
      auto mv = sim::MakeMultiViewPreset(a->preset, views);
      if (!mv.ok()) return Fail(mv.status());
      for (size_t i = 0; i < mv->views.size(); ++i)
        if (Status s = a->Apply(&mv->views[i], static_cast<int>(i)); !s.ok()) return Fail(s);
      Status s = sim::WriteMultiViewScenario(*mv, a->out);
      if (!s.ok()) return Fail(s);
      if (a->json) {
        PrintJson({{"preset", mv->name}, {"out", a->out}, {"views", mv->view_names},
                   {"frames", mv->views[0].sequence.FrameCount()}, {"poses", (fs::path(a->out) / "poses.json").string()}});
      } else {
        std::cout << "wrote " << mv->views.size() << " views of '" << mv->name << "' (" << mv->views[0].sequence.FrameCount()
                  << " frames each) to " << a->out << ", the true poses in poses.json\n";
      }
      return 0;
    }
    if (sim::IsStereoPreset(a->preset)) {
      auto st = sim::MakeStereoPreset(a->preset);
      if (!st.ok()) return Fail(st.status());
      for (sim::Scenario* c : {&st->left, &st->right})
        if (Status s = a->Apply(c, c == &st->right ? 1 : 0); !s.ok()) return Fail(s);
      st->stereo.left = st->left.rig.camera;
      st->stereo.right = st->right.rig.camera;
      Status s = sim::WriteStereoScenario(*st, a->out);
      if (!s.ok()) return Fail(s);
      if (a->json) {
        PrintJson({{"preset", st->name}, {"out", a->out}, {"frames", st->left.sequence.FrameCount()},
                   {"left", (fs::path(a->out) / "left").string()}, {"right", (fs::path(a->out) / "right").string()},
                   {"stereo", (fs::path(a->out) / "stereo.yaml").string()}});
      } else {
        std::cout << "wrote " << st->left.sequence.FrameCount() << " frames per camera of '" << st->name << "' to "
                  << a->out << "/left and /right, the two cameras in stereo.yaml\n";
      }
      return 0;
    }
    auto sc = sim::MakePreset(a->preset);
    if (!sc.ok()) return Fail(sc.status());
    if (Status s = a->Apply(&*sc, 0); !s.ok()) return Fail(s);
    Status s = sim::WriteScenario(*sc, a->out);
    if (!s.ok()) return Fail(s);
    if (a->json) {
      PrintJson({{"preset", sc->name}, {"out", a->out}, {"frames", sc->sequence.FrameCount()},
                 {"width", sc->rig.camera.width}, {"height", sc->rig.camera.height}});
    } else {
      std::cout << "wrote " << sc->sequence.FrameCount() << " frames of '" << sc->name << "' to "
                << a->out << "\n";
    }
    return 0;
  };
}

// Loads captures + sequence from a folder.
Status LoadFolder(const std::string& dir, devices::CaptureFolder* folder, std::vector<cv::Mat>* frames) {
  auto f = devices::OpenCaptureFolder(dir);
  if (!f.ok()) return f.status();
  *folder = *f;
  return devices::LoadCaptures(*folder, frames);
}

std::string DefaultCalibration(const std::string& captures, const std::string& given) {
  if (!given.empty()) return given;
  return (fs::path(captures) / "calibration.yaml").string();
}

// --- decode ------------------------------------------------------------------------------------
std::function<int()> SetupDecode(CLI::App* app) {
  struct Args {
    std::string captures, out, calib, method = "auto";
    bool json = false;
    decode::DecodeOptions opt;
    UnwrapFlags unwrap;
  };
  auto a = std::make_shared<Args>();
  app->add_option("--captures", a->captures, "capture folder with sequence.json")->required();
  app->add_option("--out", a->out, "output folder for the maps (created)")->required();
  app->add_option("--method", a->method,
                  "auto (phase shifting when the sequence has it, else its Gray code) or graycode (the Gray codes "
                  "alone, see --mrf)");
  app->add_option("--calib", a->calib,
                  "rig calibration for the marker search (default: CAPTURES/calibration.yaml when present)");
  AddUnwrapOptions(app, &a->unwrap);
  app->add_flag("--json", a->json, "print a JSON summary");
  return [a]() {
    Status s = ApplyUnwrapOptions(a->unwrap, &a->opt);
    if (!s.ok()) return Fail(s);
    if (a->method == "graycode") a->opt.gray_code_only = true;
    else if (a->method != "auto") return Fail(Status::InvalidArgument("--method: unknown '" + a->method + "' (auto, graycode)"));
    devices::CaptureFolder folder;
    std::vector<cv::Mat> frames;
    s = LoadFolder(a->captures, &folder, &frames);
    if (!s.ok()) return Fail(s);
    std::error_code ec;
    const std::string calib = DefaultCalibration(a->captures, a->calib);
    if (!a->calib.empty() || fs::exists(calib, ec)) {
      auto rig = geometry::ReadRigCalibration(calib);
      if (!rig.ok()) return Fail(rig.status());
      a->opt.rig = *rig;
    }
    decode::DecodeResult r;
    s = decode::DecodeSequence(folder.sequence, frames, a->opt, &r);
    if (!s.ok()) return Fail(s.WithContext(a->captures));
    s = pipeline::WriteDecodeMaps(r, a->out);
    if (!s.ok()) return Fail(s);
    PrintDecodeNotes(r);
    const bool relative = (r.vertical.present && r.vertical.relative) || (r.horizontal.present && r.horizontal.relative);
    if (a->json) {
      json j = {{"valid_fraction", r.valid_fraction}, {"width", r.mask.cols}, {"height", r.mask.rows},
                {"out", a->out}, {"relative", relative}, {"vertical", UnwrapJson(r.vertical)},
                {"horizontal", UnwrapJson(r.horizontal)}};
      // A Gray code alone: the totals over its directions (each direction's own under "gray").
      double confident = 0, lit = 0, energy = 0;
      int iterations = 0;
      bool gray = false;
      for (const auto* d : {&r.vertical, &r.horizontal}) {
        if (!d->present || !d->gray.used) continue;
        gray = true;
        confident += d->gray.confident_fraction * d->gray.lit;
        lit += d->gray.lit;
        energy += d->gray.label.energy;
        iterations = std::max(iterations, d->gray.label.icm_iterations);
        j[d == &r.vertical ? "vertical" : "horizontal"]["gray"] = GrayJson(*d);
      }
      if (gray) {
        j["method"] = "graycode";
        j["mrf"] = decode::GrayLabelingName(a->opt.gray.labeling);
        j["confident_fraction"] = lit > 0 ? confident / lit : 0.0;
        j["icm_iterations"] = iterations;
        j["energy"] = energy;
        long unmatched = 0;
        for (const auto* d : {&r.vertical, &r.horizontal})
          if (d->present && d->gray.used) unmatched = std::max(unmatched, d->gray.unmatched);
        j["unmatched_pixels"] = unmatched;
      } else {
        j["method"] = "phase";
      }
      PrintJson(j);
    } else {
      std::printf("decoded %dx%d: %.2f%% usable; maps in %s\n", r.mask.cols, r.mask.rows,
                  100 * r.valid_fraction, a->out.c_str());
      for (const auto* d : {&r.vertical, &r.horizontal}) {
        if (!d->present) continue;
        if (d->wrapped.empty()) {  // a Gray code alone
          const decode::GrayDecodeSummary& g = d->gray;
          const double refined = g.labelled > 0 ? 100.0 * g.refined / g.labelled : 0.0;
          std::printf("  %s: Gray code alone (%g-pixel stripes), %.1f%% of the pixels placed between stripe edges, "
                      "the rest at stripe centres; %s, %.1f%% of the bits confident, rho %.2f%s, %ld pixels unmatched",
                      d == &r.vertical ? "projector columns" : "projector rows", d->pitch_px, refined,
                      decode::GrayLabelingName(g.labeling), 100 * g.confident_fraction, g.rho,
                      g.rho_estimated ? " (estimated)" : "", g.unmatched);
          if (g.label.icm_iterations > 0)
            std::printf(", ICM %d iterations, energy %.4g", g.label.icm_iterations, g.label.energy);
          std::printf("\n");
          continue;
        }
        std::printf("  %s fringes: unwrap %s, absolute %s", d == &r.vertical ? "vertical" : "horizontal",
                    decode::UnwrapMethodName(d->unwrap), decode::AbsoluteMethodName(d->absolute_method));
        if (d->region_count > 0) std::printf(", %d regions", d->region_count);
        std::printf("\n");
        if (d->relative)
          std::printf("  the phase is RELATIVE (spatially unwrapped, no reference): each region is off by an unknown "
                      "2*pi*k; written as relative_phase_%s.tiff\n", d == &r.vertical ? "u" : "v");
      }
    }
    return 0;
  };
}

// --- reconstruct ---------------------------------------------------------------------------------
namespace {

int PrintReconstruction(const pipeline::ScanResult& r, const std::string& out, bool ascii, bool json_out,
                        const std::string& scan_name) {
  mesh::WriteOptions wo;
  wo.binary = !ascii;
  Status s = mesh::WritePointCloud(out, r.cloud, wo);
  if (!s.ok()) return Fail(s);
  const bool two = r.setup.sensor.kind == geometry::SensorKind::kCameraRig;
  const std::string method =
      two ? pipeline::StereoMethodName(r.setup.sequence) : reconstruct::MethodName(r.setup.options.triangulation.method);
  const reconstruct::StereoPhaseReport& rep = r.stereo_report;
  if (json_out) {
    json j = {{"points", r.points},        {"valid_fraction", r.decoded().valid_fraction},
              {"method", method},          {"out", out},
              {"ms", r.timings.total_ms},  {"sensor", r.setup.sensor.KindName()},
              {"outliers_removed", r.outliers_removed}};
    if (!scan_name.empty()) j["scan"] = scan_name;
    if (two) {
      j.update({{"matched", rep.matched}, {"candidates", rep.candidates}, {"no_match", rep.no_match},
                {"off_epipolar", rep.off_epipolar}, {"inconsistent", rep.inconsistent}, {"ray_gap", rep.ray_gap},
                {"epipolar_rms_px", rep.epipolar_rms_px}});
    } else {
      j["vertical"] = UnwrapJson(r.decoded().vertical);
      j["horizontal"] = UnwrapJson(r.decoded().horizontal);
    }
    PrintJson(j);
  } else if (two) {
    std::printf("wrote %zu points to %s (stereo: %ld of %ld left pixels matched; %ld off the epipolar band, %ld "
                "inconsistent; epipolar RMS %.3f px)\n",
                r.points, out.c_str(), rep.matched, rep.candidates, rep.off_epipolar, rep.inconsistent,
                rep.epipolar_rms_px);
  } else {
    std::cout << "wrote " << r.points << " points to " << out << " (" << r.BriefReport() << ")\n";
  }
  return 0;
}

// A stored project scan processed again with its own setup.
int ReconstructProjectScan(const std::string& dir, const std::string& name, const std::string& out, bool ascii,
                           bool json_out) {
  if (name.empty()) return Fail(Status::InvalidArgument("reconstruct --project: name the scan with --scan NAME"));
  auto project = pipeline::LoadProject(dir);
  if (!project.ok()) return Fail(project.status());
  std::string names;
  for (const auto& scan : project->scans) {
    if (scan.name != name) {
      names += (names.empty() ? "" : ", ") + scan.name;
      continue;
    }
    auto r = pipeline::ReprocessProjectScan(dir, scan);
    if (!r.ok()) return Fail(r.status().WithContext(dir));
    PrintDecodeNotes(r->decoded());
    return PrintReconstruction(*r, out, ascii, json_out, name);
  }
  return Fail(Status::BadInput(dir + ": no scan named '" + name + "' (the project has: " +
                               (names.empty() ? std::string("none") : names) + ")"));
}

}  // namespace

std::function<int()> SetupReconstruct(CLI::App* app) {
  struct Args {
    std::string captures, calib, out, decode = "auto", left, right, project, scan;
    bool json = false, ascii = false, no_filter = false, stereo = false;
    UnwrapFlags options;
    double epipolar_band_px = 0;  // 0: each matcher's default
  };
  auto a = std::make_shared<Args>();
  app->add_option("--project", a->project,
                  "a project folder: process its scan --scan NAME again with the setup stored with it (sensor, "
                  "sequence, every option, colour calibration) instead of --captures/--calib and the option flags");
  app->add_option("--scan", a->scan, "--project: the scan's name (project.json's scans[].name)");
  app->add_flag("--stereo", a->stereo,
                "two cameras, the projector uncalibrated: match left and right pixels by their two phases in the "
                "epipolar band, triangulate with the cameras (needs --captures-left, --captures-right, --calib of a "
                "camera rig; also chosen by a camera-rig --calib)");
  app->add_option("--captures-left", a->left, "two cameras: the left camera's capture folder");
  app->add_option("--captures-right", a->right, "two cameras: the right camera's capture folder");
  app->add_option("--epipolar-band", a->epipolar_band_px,
                  "two cameras: width of the epipolar band for either matcher (rows; sets --phase-band and "
                  "--visibility-band)")
      ->check(FiniteIn(0.1, 50));
  app->add_option("--decode", a->decode,
                  "auto (phase shifting when the sequence has it, else its Gray code) or graycode (the Gray codes "
                  "alone, see --mrf; the same as --gray-code-only true)");
  app->add_option("--captures", a->captures, "capture folder with sequence.json");
  app->add_option("--calib", a->calib,
                  "sensor calibration YAML: a camera + projector (default: CAPTURES/calibration.yaml) or a two-camera "
                  "rig (with --captures-left/--captures-right)");
  AddOptionFlags(app, &a->options, {"decode", "unwrap", "references", "graycode", "triangulation", "filter", "stereo"});
  app->add_option("--out", a->out, "output point cloud (.ply or .obj)")->required();
  app->add_flag("--ascii", a->ascii, "ASCII PLY instead of binary");
  app->add_flag("--no-filter", a->no_filter, "keep statistical outliers (--filter-outliers false)");
  app->add_flag("--json", a->json, "print a JSON summary");
  return [a]() {
    if (!a->project.empty()) {
      if (!a->captures.empty() || !a->calib.empty() || a->stereo || !a->options.given.empty())
        return Fail(Status::InvalidArgument(
            "reconstruct --project: the scan is processed with its stored setup; --captures, --calib, --stereo and "
            "option flags do not apply"));
      return ReconstructProjectScan(a->project, a->scan, a->out, a->ascii, a->json);
    }
    pipeline::ScanSettings settings;
    settings.scan.make_mesh = false;
    if (a->no_filter) settings.scan.filter_outliers = false;
    if (a->decode == "graycode") settings.scan.decode.gray_code_only = true;
    else if (a->decode != "auto") return Fail(Status::InvalidArgument("--decode: unknown '" + a->decode + "' (auto, graycode)"));
    if (a->epipolar_band_px > 0)
      settings.scan.stereo_phase.epipolar_band_px = settings.scan.stereo_visibility.epipolar_band_px = a->epipolar_band_px;
    if (Status u = ApplyOptionFlags(a->options, &settings); !u.ok()) return Fail(u);
    const pipeline::ScanOptions& opt = settings.scan;
    // A flag that does not apply is refused, not ignored.
    if (!a->captures.empty() && (a->stereo || !a->left.empty() || !a->right.empty()))
      return Fail(Status::InvalidArgument("reconstruct: --captures is one camera's folder; --stereo, --captures-left and "
                                          "--captures-right do not apply with it (give the two cameras' folders instead)"));
    const bool two = a->stereo || (a->captures.empty() && (!a->left.empty() || !a->right.empty()));
    if (!two && a->epipolar_band_px > 0)
      return Fail(Status::InvalidArgument("--epipolar-band: applies to two cameras (--captures-left, --captures-right)"));
    if (!two && a->captures.empty())
      return Fail(Status::InvalidArgument("reconstruct: --captures DIR is required (or --stereo, or --project)"));
    const std::string calib = two ? a->calib : DefaultCalibration(a->captures, a->calib);
    if (two && (a->left.empty() || a->right.empty() || calib.empty()))
      return Fail(Status::InvalidArgument(
          "reconstruct --stereo: give --captures-left, --captures-right and --calib (a camera-rig calibration)"));
    // The sensor file decides what it can serve: a camera rig of two for two folders, a camera +
    // projector for one; an old file without `sensor:` is read as the one this needs.
    auto sensor = geometry::ReadSensorCalibration(
        calib, two ? geometry::SensorKind::kCameraRig : geometry::SensorKind::kCameraProjector);
    if (!sensor.ok()) return Fail(sensor.status());
    auto kind = pipeline::SensorScanFor(sensor->kind);
    if (!kind.ok()) return Fail(kind.status());
    std::vector<devices::CaptureFolder> folders((*kind)->cameras);
    std::vector<std::vector<cv::Mat>> frames((*kind)->cameras);
    const std::vector<std::string> dirs = two ? std::vector<std::string>{a->left, a->right} : std::vector<std::string>{a->captures};
    for (size_t k = 0; k < folders.size(); ++k) {
      Status s = LoadFolder(dirs[k], &folders[k], &frames[k]);
      if (!s.ok()) return Fail(s);
    }
    const auto& seq = folders[0].sequence;
    for (size_t k = 1; k < folders.size(); ++k)
      if (seq.projector_width != folders[k].sequence.projector_width ||
          seq.projector_height != folders[k].sequence.projector_height ||
          seq.FrameCount() != folders[k].sequence.FrameCount())
        return Fail(Status::BadInput("reconstruct: " + dirs[0] + "/sequence.json and " + dirs[k] +
                                     "/sequence.json describe different sequences"));
    // The same checks a scan makes of its calibration (pipeline::SensorScans()).
    devices::DeviceSet set;
    set.camera = std::make_shared<devices::FolderCamera>(folders[0]);
    if (folders.size() > 1) set.more_cameras = {std::make_shared<devices::FolderCamera>(folders[1])};
    if (Status s = (*kind)->check(*sensor, set, seq, calib); !s.ok()) return Fail(s);
    pipeline::ScanResult r;
    Status s = (*kind)->process(frames, seq, *sensor, opt, nullptr, &r);
    if (!s.ok()) return Fail(s.WithContext(two ? calib : a->captures));
    if (!two) PrintDecodeNotes(r.decoded());
    return PrintReconstruction(r, a->out, a->ascii, a->json, "");
  };
}

// --- mesh --------------------------------------------------------------------------------------
std::function<int()> SetupMesh(CLI::App* app) {
  struct Args {
    std::string in, out, calib;
    bool json = false, ascii = false, filter = false;
    double max_edge = 8.0;
  };
  auto a = std::make_shared<Args>();
  app->add_option("--in", a->in, "input point cloud or mesh (.ply/.obj)")->required();
  app->add_option("--out", a->out, "output mesh (.ply/.obj)")->required();
  app->add_option("--calib", a->calib,
                  "rig/camera calibration: re-grid the points on the camera's pixels and mesh them");
  app->add_option("--max-edge-factor", a->max_edge, "longest edge in pixel footprints")->check(FiniteIn(0.01, 1000));
  app->add_flag("--filter", a->filter, "remove statistical outliers first");
  app->add_flag("--ascii", a->ascii, "ASCII PLY");
  app->add_flag("--json", a->json, "print a JSON summary");
  return [a]() {
    auto in = mesh::ReadMesh(a->in);
    if (!in.ok()) return Fail(in.status());
    if (in->vertices.size() == 0) return Fail(Status::BadInput(a->in + ": has no points"));
    geometry::TriangleMesh m = *in;
    size_t removed = 0;
    if (!a->calib.empty()) {
      geometry::PinholeCamera cam;
      auto rig = geometry::ReadRigCalibration(a->calib);
      if (rig.ok()) {
        cam = rig->camera;
      } else {
        auto c = geometry::ReadCameraCalibration(a->calib);
        if (!c.ok()) return Fail(rig.status());
        cam = *c;
      }
      mesh::OrganizedMeshOptions mo;
      mo.max_edge_factor = a->max_edge;
      const geometry::PointCloud points = m.vertices;
      Status s = mesh::RemeshOnCamera(points, cam, a->filter, mo, &m, &removed);
      if (!s.ok()) return Fail(s.WithContext(a->calib + ", " + a->in));
    } else if (a->filter) {
      if (!m.faces.empty())
        return Fail(Status::InvalidArgument("--filter works on point clouds; the input has faces"));
      Status s = mesh::RemoveStatisticalOutliers({}, &m.vertices, &removed);
      if (!s.ok()) return Fail(s);
    }
    mesh::WriteOptions wo;
    wo.binary = !a->ascii;
    Status s = mesh::WriteMesh(a->out, m, wo);
    if (!s.ok()) return Fail(s);
    if (a->json) {
      PrintJson({{"vertices", m.vertices.size()}, {"faces", m.faces.size()}, {"removed", removed},
                 {"out", a->out}});
    } else {
      std::cout << "wrote " << m.vertices.size() << " vertices, " << m.faces.size() << " faces to "
                << a->out << "\n";
    }
    return 0;
  };
}

// --- evaluate ----------------------------------------------------------------------------------
std::function<int()> SetupEvaluate(CLI::App* app) {
  struct Args {
    std::vector<std::string> clouds;
    std::string truth, calib, error_maps;
    bool plane = false, json = false;
    int margin = 0, profile_row = -1;
    double range = 0;
  };
  auto a = std::make_shared<Args>();
  app->add_option("--cloud", a->clouds, "point cloud or mesh (.ply/.obj); --plane takes several (board orientations)")
      ->required();
  app->add_option("--truth", a->truth, "simulation folder (or its truth/ subfolder)");
  app->add_option("--calib", a->calib, "camera calibration of the truth (default: TRUTH/calibration.yaml)");
  app->add_flag("--plane", a->plane, "flat-board report: fit a plane, RMS, peak-to-peak, error map, row profile");
  app->add_option("--error-maps", a->error_maps,
                  "write <cloud>_error.png (false colour) and <cloud>_error.tiff (signed mm per camera pixel) into "
                  "this folder; --plane adds <cloud>_profile.csv");
  app->add_option("--range", a->range, "colour range of the error maps, ± mm (default: 3 x the RMS)")
      ->check(FiniteIn(1e-6, 1e6));
  app->add_option("--profile-row", a->profile_row, "--plane: error map row of the profile (default: the middle)")
      ->check(CLI::Range(0, 65535));
  app->add_option("--edge-margin", a->margin, "ignore truth pixels this close to edges/jumps (px)")->check(CLI::Range(0, 1000));
  app->add_flag("--json", a->json, "print a JSON summary");
  return [a]() {
    if (a->plane == !a->truth.empty())
      return Fail(Status::InvalidArgument("evaluate: give exactly one of --truth DIR or --plane"));
    if (!a->error_maps.empty()) {
      std::error_code ec;
      fs::create_directories(a->error_maps, ec);
      if (ec) return Fail(Status::IoError(a->error_maps + ": cannot create folder: " + ec.message()));
    }
    if (a->plane) {
      json boards = json::array();
      std::vector<pipeline::FlatBoardReport> reports;
      for (const auto& path : a->clouds) {
        auto in = mesh::ReadMesh(path);
        if (!in.ok()) return Fail(in.status());
        auto ev = pipeline::EvaluateFlatBoard(in->vertices, 800, a->profile_row);
        if (!ev.ok()) return Fail(ev.status().WithContext(path));
        const auto& f = ev->fit;
        json b = {{"cloud", path}, {"rms_mm", f.rms_mm}, {"peak_to_peak_mm", f.peak_to_peak_mm},
                  {"mean_abs_mm", f.mean_abs_mm}, {"points", f.points},
                  {"normal", {f.plane.normal.x(), f.plane.normal.y(), f.plane.normal.z()}}, {"d", f.plane.d}};
        if (!a->error_maps.empty()) {
          const std::string stem = (fs::path(a->error_maps) / fs::path(path).stem()).string();
          if (Status s = pipeline::WriteFlatBoardMaps(*ev, stem, a->range); !s.ok()) return Fail(s);
          b["error_map"] = stem + "_error.png";
          b["profile"] = stem + "_profile.csv";
        }
        b["cell_mm"] = ev->cell_mm;
        boards.push_back(b);
        if (!a->json)
          std::printf("%s: plane fit over %zu points: RMS %.4f mm, peak-to-peak %.4f mm\n", path.c_str(), f.points,
                      f.rms_mm, f.peak_to_peak_mm);
        reports.push_back(std::move(*ev));
      }
      const pipeline::FlatBoardsSummary all = pipeline::CombineFlatBoards(reports);
      const double rms = all.rms_mm, p2p = all.peak_to_peak_mm;
      if (a->json) {
        json j = boards.size() == 1 ? boards[0] : json::object();
        j["rms_mm"] = rms;
        j["peak_to_peak_mm"] = p2p;
        j["boards"] = boards;
        PrintJson(j);
      } else if (boards.size() > 1) {
        std::printf("all %zu boards: RMS %.4f mm, largest peak-to-peak %.4f mm\n", boards.size(), rms, p2p);
      }
      return 0;
    }
    if (a->clouds.size() != 1) return Fail(Status::InvalidArgument("evaluate --truth takes one --cloud"));
    auto in = mesh::ReadMesh(a->clouds[0]);
    if (!in.ok()) return Fail(in.status());
    const geometry::PointCloud& cloud = in->vertices;
    std::string tdir = a->truth;
    if (fs::exists(fs::path(tdir) / "truth" / "depth.tiff")) tdir = (fs::path(tdir) / "truth").string();
    auto truth = sim::ReadGroundTruth(tdir);
    if (!truth.ok()) return Fail(truth.status());
    const std::string calib = a->calib.empty() ? (fs::path(tdir) / "calibration.yaml").string() : a->calib;
    auto rig = geometry::ReadRigCalibration(calib);
    if (!rig.ok()) return Fail(rig.status());
    pipeline::TruthEvaluationOptions eo;
    eo.edge_margin_px = a->margin;
    auto ev = pipeline::EvaluateAgainstTruth(cloud, *truth, rig->camera, eo);
    if (!ev.ok()) return Fail(ev.status().WithContext(a->clouds[0]));
    std::string error_png;
    if (!a->error_maps.empty()) {
      const std::string stem = (fs::path(a->error_maps) / fs::path(a->clouds[0]).stem()).string();
      error_png = stem + "_error.png";
      Status s = pipeline::WriteImageAtomically(error_png,
                                                pipeline::ErrorMapImage(ev->error_map, a->range > 0 ? a->range : 3 * ev->rms_mm));
      if (s.ok()) s = pipeline::WriteImageAtomically(stem + "_error.tiff", ev->error_map);
      if (!s.ok()) return Fail(s);
    }
    if (a->json) {
      json j = {{"rms_mm", ev->rms_mm}, {"mean_mm", ev->mean_mm}, {"max_mm", ev->max_mm},
                {"rms_along_ray_mm", ev->rms_along_ray_mm},
                {"valid_fraction", ev->valid_fraction}, {"points", ev->points},
                {"truth_pixels", ev->truth_pixels}, {"outliers", ev->outliers},
                {"outlier_fraction", ev->outlier_fraction}};
      if (!error_png.empty()) j["error_map"] = error_png;
      PrintJson(j);
    } else {
      std::printf("%zu points vs truth: RMS %.4f mm, mean %.4f mm, max %.4f mm, %.2f%% of %zu truth px, "
                  "%.3f%% outliers (> 1 mm)\n",
                  ev->points, ev->rms_mm, ev->mean_mm, ev->max_mm, 100 * ev->valid_fraction,
                  ev->truth_pixels, 100 * ev->outlier_fraction);
    }
    return 0;
  };
}

}  // namespace

// --- options ------------------------------------------------------------------------------------
// The option schema (pipeline::ScanOptionSchema()): what the scan/reconstruct/decode flags, the
// studio's option panel and project.json's "options" are made from.
std::function<int()> SetupOptions(CLI::App* app) {
  auto as_json = std::make_shared<bool>(false);
  app->add_flag("--json", *as_json, "print the schema as JSON: name, flag, type, default, range, unit, help, group");
  return [as_json]() {
    json list = json::array();
    for (const auto& o : pipeline::ScanOptionSchema()) {
      // The default in the option's own JSON type (a number, true/false, a name or a text).
      json value = o.Default();
      if (o.type == pipeline::OptionType::kBool) value = o.Default() == "true";
      if (o.type == pipeline::OptionType::kInt) value = std::stoll(o.Default());
      if (o.type == pipeline::OptionType::kDouble) value = std::stod(o.Default());
      json j = {{"name", o.name}, {"flag", o.flag},   {"label", o.label}, {"type", pipeline::OptionTypeName(o.type)},
                {"default", value}, {"unit", o.unit}, {"help", o.help}, {"group", o.group}};
      if (o.type == pipeline::OptionType::kInt || o.type == pipeline::OptionType::kDouble)
        j["range"] = {o.min, o.max};
      else
        j["range"] = nullptr;
      if (o.type == pipeline::OptionType::kChoice) j["choices"] = o.choices;
      list.push_back(j);
    }
    if (*as_json) {
      PrintJson({{"options", list}});
      return 0;
    }
    std::string group;
    for (const auto& o : pipeline::ScanOptionSchema()) {
      if (o.group != group) std::printf("%s%s:\n", group.empty() ? "" : "\n", (group = o.group).c_str());
      std::printf("  %-38s %-24s %s\n", o.name.c_str(), o.flag.c_str(), o.LongHelp().c_str());
    }
    return 0;
  };
}

const std::vector<Command>& Commands() {
  static const std::vector<Command> commands = {
      {"simulate", "render a virtual capture set + ground truth to a folder", SetupSimulate},
      {"scan", "capture with a device, reconstruct and mesh in one go", SetupScan},
      {"decode", "captures -> phase, modulation and quality maps (float TIFF + PNG previews)", SetupDecode},
      {"reconstruct", "captures + calibration -> point cloud", SetupReconstruct},
      {"mesh", "filter and mesh a point cloud, or convert PLY <-> OBJ", SetupMesh},
      {"register", "several scans of one object -> their poses (poses.json) and one merged model", SetupRegister},
      {"omni", "an omnidirectional camera model: perspective views, the panorama, two-view SfM, a check on board images", SetupOmni},
      {"evaluate", "compare a cloud with ground truth, or fit a plane (flat-board report)", SetupEvaluate},
      {"calibrate", "calibrate a camera, a camera + projector rig or two cameras from board views", SetupCalibrate},
      {"devices", "list the cameras this machine can use (virtual, Aravis GenICam, V4L2 webcams)", SetupDevices},
      {"latency", "measure the projector->camera delay with a flashing pattern", SetupLatency},
      {"bench", "time the kernels and the full scan against OpenCV (medians)", SetupBench},
      {"experiment", "reproduce a source's study on the virtual scanner (graycode-degradation)", SetupExperiment},
      {"stream", "live 3D: acquire, unwrap and triangulate on three threads (virtual moving scene or a folder)",
       SetupStream},
      {"options", "the scan options' schema (name, type, default, range, unit, help): the flags, the studio and "
                  "project.json take them", SetupOptions},
  };
  return commands;
}

int RunCli(int argc, char** argv) {
  CLI::App app{"Fringe Studio command line: structured-light scanning with phase shifting"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "fringe 0.1.0");
  std::string log_level = "warning";
  app.add_option("--log-level", log_level, "debug | info | warning | error | off");
  std::function<int()> run;
  std::vector<std::pair<CLI::App*, std::function<int()>>> subs;
  for (const auto& c : Commands()) {
    CLI::App* sub = app.add_subcommand(c.name, c.help);
    subs.emplace_back(sub, c.setup(sub));
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  const std::pair<const char*, base::LogLevel> levels[] = {
      {"debug", base::LogLevel::kDebug}, {"info", base::LogLevel::kInfo},
      {"warning", base::LogLevel::kWarning}, {"error", base::LogLevel::kError},
      {"off", base::LogLevel::kOff}};
  bool known = false;
  for (const auto& [name, level] : levels) {
    if (log_level == name) {
      base::SetLogLevel(level);
      known = true;
    }
  }
  if (!known) return Fail(Status::InvalidArgument("--log-level: unknown '" + log_level + "'"));
  // OpenCV's own messages ("[ WARN:0@…] imread_(…)") would come before ours and say less: only
  // with --log-level debug/info.
  cv::utils::logging::setLogLevel(log_level == "debug"  ? cv::utils::logging::LOG_LEVEL_DEBUG
                                  : log_level == "info" ? cv::utils::logging::LOG_LEVEL_INFO
                                                        : cv::utils::logging::LOG_LEVEL_SILENT);
  base::SetLogSink([](base::LogLevel l, const std::string& m) {
    std::cerr << "[" << base::LogLevelName(l) << "] " << m << "\n";
  });
  for (auto& [sub, fn] : subs)
    if (sub->parsed()) return fn();
  return 2;
}

}  // namespace fringe::cli
