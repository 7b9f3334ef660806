// `fringe calibrate camera|projector|stereo` (and `omni`, commands_omni.cc): board calibrations over the core (core/calib via
// core/pipeline/calibrate.h). Outputs are OpenCV FileStorage YAML with the foundation's node names
// plus standard deviations and RMS errors.
#include <glob.h>

#include <iostream>

#include "app/fringe/cli.h"
#include "core/devices/folder_camera.h"
#include "core/devices/virtual_devices.h"
#include "core/pipeline/calibrate.h"
#include "core/pipeline/colour_calibration.h"
#include "core/pipeline/live3d.h"
#include "core/sim/presets.h"

namespace fringe::cli {

base::Status ExpandImages(const std::vector<std::string>& patterns, std::vector<std::string>* out) {
  using base::Status;
  for (const auto& p : patterns) {
    if (p.find_first_of("*?[") == std::string::npos) {
      out->push_back(p);
      continue;
    }
    glob_t g{};
    const int rc = ::glob(p.c_str(), 0, nullptr, &g);
    if (rc == GLOB_NOMATCH) {
      globfree(&g);
      return Status::BadInput(p + ": no file matches");
    }
    for (size_t i = 0; i < g.gl_pathc; ++i) out->push_back(g.gl_pathv[i]);
    globfree(&g);
  }
  return Status::Ok();
}

base::ProgressCallback ProgressToStderr(bool on) {
  if (!on) return {};
  return [](const base::Progress& p) {
    std::fprintf(stderr, "\r%5.1f%% %s %s\033[K", 100 * p.fraction, p.stage.c_str(), p.message.c_str());
    return true;
  };
}

namespace {

using base::Status;
using nlohmann::json;

struct ModelArgs {
  std::string dist = "k1k2p1p2";
  bool fix_aspect = false, fix_pp = false;
};

void AddModelOptions(CLI::App* app, ModelArgs* m, const std::string& prefix, const std::string& who) {
  app->add_option("--" + prefix + "dist", m->dist, who + " distortion model: none | k1 | k1k2 | k1k2p1p2 | full");
  app->add_flag("--" + prefix + "fix-aspect", m->fix_aspect, who + ": keep fy/fx = 1");
  app->add_flag("--" + prefix + "fix-pp", m->fix_pp, who + ": keep the principal point at the image centre");
}

Status ToOptions(const ModelArgs& m, const std::string& flag, calib::CameraCalibrationOptions* o) {
  if (!calib::ParseDistortionModel(m.dist, &o->model))
    return Status::InvalidArgument(flag + ": unknown model '" + m.dist + "' (none, k1, k1k2, k1k2p1p2, full)");
  o->fix_aspect_ratio = m.fix_aspect;
  o->fix_principal_point = m.fix_pp;
  return Status::Ok();
}

json DeviceJson(const calib::CameraCalibration& c) {
  const auto& k = c.camera;
  return {{"image_width", k.width},
          {"image_height", k.height},
          {"fx", k.fx},
          {"fy", k.fy},
          {"cx", k.cx},
          {"cy", k.cy},
          {"distortion", {k.distortion[0], k.distortion[1], k.distortion[2], k.distortion[3], k.distortion[4]}},
          {"std",
           {{"fx", c.std.fx},
            {"fy", c.std.fy},
            {"cx", c.std.cx},
            {"cy", c.std.cy},
            {"distortion",
             {c.std.distortion[0], c.std.distortion[1], c.std.distortion[2], c.std.distortion[3],
              c.std.distortion[4]}}}},
          {"model", calib::DistortionModelName(c.model)},
          {"rms_px", c.rms_px},
          {"view_rms_px", c.view_rms_px}};
}

json ViewsJson(const std::vector<pipeline::ViewReport>& views) {
  json j = json::array();
  for (const auto& v : views)
    j.push_back({{"source", v.source}, {"used", v.used}, {"corners", v.corners},
                 {"projector_points", v.projector_points}, {"problem", v.problem}});
  return j;
}

void PrintDevice(const char* who, const calib::CameraCalibration& c) {
  std::fputs(pipeline::FullReport(c, who).c_str(), stdout);
}

void PrintSkipped(const std::vector<pipeline::ViewReport>& views) {
  for (const auto& v : views)
    if (!v.problem.empty()) std::fprintf(stderr, "fringe: %s %s: %s\n", v.used ? "note" : "skipped", v.source.c_str(),
                                         v.problem.c_str());
}

struct CalibrateArgs {
  std::string board, out;
  std::vector<std::string> images, captures, left, right;
  ModelArgs camera, projector;
  bool projector_set = false;
  bool json = false, progress = false, compare = false;
  int window = 10;
  std::string estimator = "lmeds", board_image = "texture";
  double min_modulation = -1, max_unwrap_residual = -1;
};
struct GammaArgs {
  std::string device = "virtual", preset = "plane500", captures, out;
  double gamma = 2.2;
  int levels = 17;
  int camera_width = 0, camera_height = 0;  ///< virtual: the sensor (0: the preset's)
  bool json = false;
};

/// What every board subcommand needs: the camera model options, the board, a job with progress.
struct Session {
  explicit Session(const CalibrateArgs& a) : job(ProgressToStderr(a.progress)), progress(a.progress) {}
  Status Prepare(const CalibrateArgs& a) {
    FRINGE_RETURN_IF_ERROR(ToOptions(a.camera, "--dist", &camera_options));
    auto b = calib::BoardSpec::Parse(a.board);
    if (!b.ok()) return b.status();
    board = *b;
    return Status::Ok();
  }
  void EndProgress() const {
    if (progress) std::fprintf(stderr, "\n");
  }
  calib::CameraCalibrationOptions camera_options;
  calib::BoardSpec board;
  base::JobContext job;
  bool progress;
};

// --- calibrate colour --------------------------------------------------------------------------
struct ColourArgs {
  std::string device = "virtual", preset = "plane500-rgb", captures, out;
  int camera_width = 0, camera_height = 0;  ///< virtual: the sensor (0: the preset's)
  bool json = false;
};

int RunColour(const ColourArgs* c) {
  patterns::PatternSequence seq;
  std::vector<cv::Mat> frames;
  if (c->device == "virtual") {
    auto sc = sim::MakePreset(c->preset);
    if (!sc.ok()) return Fail(sc.status());
    if (c->camera_width > 0) *sc = pipeline::ResizeCamera(*sc, c->camera_width, c->camera_height);
    auto set = pipeline::RenderVirtualColourCalibration(*sc);
    if (!set.ok()) return Fail(set.status());
    seq = std::move(set->sequence);
    frames = std::move(set->frames);
  } else if (c->device == "folder") {
    if (c->captures.empty()) return Fail(Status::InvalidArgument("calibrate colour --device folder needs --captures DIR"));
    if (c->camera_width > 0)
      return Fail(Status::InvalidArgument("--camera-size: applies to --device virtual (a folder's captures have their size)"));
    auto folder = devices::OpenCaptureFolder(c->captures);
    if (!folder.ok()) return Fail(folder.status());
    Status s = devices::LoadCaptures(*folder, &frames);
    if (!s.ok()) return Fail(s);
    seq = folder->sequence;
  } else {
    return Fail(Status::InvalidArgument("--device: unknown '" + c->device + "' (virtual, folder)"));
  }
  auto r = pipeline::CalibrateColour(seq, frames);
  if (!r.ok()) return Fail(r.status().WithContext(c->device == "folder" ? c->captures : "calibrate colour"));
  if (!c->out.empty()) {
    Status s = pipeline::WriteColourCalibration(c->out, *r);
    if (!s.ok()) return Fail(s);
  }
  json mixing = json::array();
  for (int i = 0; i < 3; ++i)
    mixing.push_back({r->compensation.mixing(i, 0), r->compensation.mixing(i, 1), r->compensation.mixing(i, 2)});
  const json j = {{"mixing", mixing},
                  {"black", {r->compensation.black[0], r->compensation.black[1], r->compensation.black[2]}},
                  {"pixels", r->pixels},
                  {"periodic_phase_error_before_rad", r->periodic_phase_error_before_rad},
                  {"periodic_phase_error_after_rad", r->periodic_phase_error_after_rad}};
  if (c->json) {
    PrintJson(j);
  } else {
    std::printf("colour crosstalk (camera R, G, B rows from projector R, G, B columns):\n");
    for (int i = 0; i < 3; ++i)
      std::printf("  %.3f %.3f %.3f\n", r->compensation.mixing(i, 0), r->compensation.mixing(i, 1),
                  r->compensation.mixing(i, 2));
    std::printf("periodic phase error %.4f rad -> %.4f rad compensated (%.1fx)\n", r->periodic_phase_error_before_rad,
                r->periodic_phase_error_after_rad,
                r->periodic_phase_error_before_rad / std::max(1e-12, r->periodic_phase_error_after_rad));
  }
  return 0;
}

// --- calibrate gamma ---------------------------------------------------------------------------
int RunGamma(const GammaArgs* g) {
  pipeline::GammaSessionOptions o;
  o.levels = g->levels;
  base::StatusOr<pipeline::GammaSessionResult> r = Status::InvalidArgument("");
  if (g->device == "virtual") {
    auto sc = sim::MakePreset(g->preset);
    if (!sc.ok()) return Fail(sc.status());
    if (g->camera_width > 0) *sc = pipeline::ResizeCamera(*sc, g->camera_width, g->camera_height);
    sc->render.gamma = g->gamma;
    std::string why;
    if (!sc->render.Check(&why)) return Fail(Status::InvalidArgument("--gamma: " + why));
    r = pipeline::CalibrateGamma(devices::MakeVirtualDevices(*sc), sc->sequence, o);
  } else if (g->device == "folder") {
    if (g->captures.empty()) return Fail(Status::InvalidArgument("calibrate gamma --device folder needs --captures DIR"));
    if (g->camera_width > 0)
      return Fail(Status::InvalidArgument("--camera-size: applies to --device virtual (a folder's captures have their size)"));
    r = pipeline::CalibrateGammaFromFolder(g->captures, o);
  } else {
    return Fail(Status::InvalidArgument("--device: unknown '" + g->device + "' (virtual, folder)"));
  }
  if (!r.ok()) return Fail(r.status());
  if (!g->out.empty()) {
    Status s = pipeline::WriteGammaCalibration(g->out, *r);
    if (!s.ok()) return Fail(s);
  }
  json j = {{"gamma", r->gamma.gamma}, {"fit_rms", r->gamma.fit_rms}, {"levels", r->curve.levels},
            {"response", r->curve.response}, {"pixels", r->curve.pixels}};
  if (r->checked) {
    j["phase_error_before_rad"] = r->before.rms_rad;
    j["phase_error_after_rad"] = r->after.rms_rad;
    j["wrong_orders_before"] = r->before.unwrap_error_fraction;
    j["wrong_orders_after"] = r->after.unwrap_error_fraction;
  }
  if (g->json) {
    PrintJson(j);
  } else {
    std::printf("projector gamma %.3f (power-law fit RMS %.4f over %d pixels, %zu levels)\n", r->gamma.gamma,
                r->gamma.fit_rms, r->curve.pixels, r->curve.levels.size());
    if (r->checked)
      std::printf("residual phase error %.4f rad -> %.4f rad with the LUT (%.1fx); wrong fringe orders %.2f%% -> %.2f%%\n",
                  r->before.rms_rad, r->after.rms_rad, r->before.rms_rad / std::max(1e-12, r->after.rms_rad),
                  100 * r->before.unwrap_error_fraction, 100 * r->after.unwrap_error_fraction);
  }
  return 0;
}

// --- calibrate camera --------------------------------------------------------------------------
int RunCamera(const CalibrateArgs* a) {
  Session c(*a);
  Status s = c.Prepare(*a);
  if (!s.ok()) return Fail(s);
  std::vector<std::string> images;
  s = ExpandImages(a->images, &images);
  if (!s.ok()) return Fail(s);
  auto r = pipeline::CalibrateCameraFromImages(images, c.board, c.camera_options, {}, &c.job);
  c.EndProgress();
  if (!r.ok()) return Fail(r.status());
  PrintSkipped(r->views);
  if (!a->out.empty()) {
    s = pipeline::WriteCameraCalibrationReport(a->out, r->calibration, c.board);
    if (!s.ok()) return Fail(s);
  }
  json j = {{"rms_px", r->calibration.rms_px}, {"camera", DeviceJson(r->calibration)}, {"views", ViewsJson(r->views)}};
  if (a->compare) {
    calib::DistortionModel rec;
    auto cmp = calib::CompareDistortionModels(r->observations, r->calibration.camera.width,
                                              r->calibration.camera.height, c.camera_options, &rec);
    if (!cmp.ok()) return Fail(cmp.status());
    json models = json::array();
    if (!a->json) std::printf("model      RMS px   worst std/|coef|\n");
    for (const auto& m : *cmp) {
      models.push_back({{"model", calib::DistortionModelName(m.model)}, {"rms_px", m.rms_px},
                        {"worst_relative_std", m.worst_relative_std}});
      if (!a->json) std::printf("%-9s %8.4f   %8.3f\n", calib::DistortionModelName(m.model), m.rms_px, m.worst_relative_std);
    }
    j["models"] = models;
    j["recommended_model"] = calib::DistortionModelName(rec);
    if (!a->json) std::printf("recommended: %s (simplest model within 5%% of the best RMS with every term determined)\n",
                              calib::DistortionModelName(rec));
  }
  if (a->json) PrintJson(j);
  else PrintDevice("camera", r->calibration);
  return 0;
}

// --- calibrate stereo --left/--right -----------------------------------------------------------
int RunStereoImages(const CalibrateArgs* a) {
  Session c(*a);
  Status s = c.Prepare(*a);
  if (!s.ok()) return Fail(s);
  if (a->left.empty() || a->right.empty())
    return Fail(Status::InvalidArgument("calibrate stereo: give --left and --right images, or --captures folders"));
  std::vector<std::string> left, right;
  s = ExpandImages(a->left, &left);
  if (s.ok()) s = ExpandImages(a->right, &right);
  if (!s.ok()) return Fail(s);
  auto r = pipeline::CalibrateStereoFromImages(left, right, c.board, c.camera_options, {}, &c.job);
  c.EndProgress();
  if (!r.ok()) return Fail(r.status());
  PrintSkipped(r->a.views);
  if (!a->out.empty()) {
    // Two cameras, no projector: a camera-rig sensor (left = camera 0, right = camera 1).
    const auto rig = geometry::SensorCalibration::FromStereo({r->stereo.a, r->stereo.b, r->stereo.b_from_a});
    s = geometry::WriteSensorCalibration(a->out, rig, [&](cv::FileStorage& fs) {
      fs << "board" << c.board.ToString();
      fs << "stereo_rms_px" << r->stereo.rms_px;
      fs << "left_rms_px" << r->a.calibration.rms_px << "right_rms_px" << r->b.calibration.rms_px;
    });
    if (!s.ok()) return Fail(s);
  }
  json j = {{"left_rms_px", r->a.calibration.rms_px}, {"right_rms_px", r->b.calibration.rms_px},
            {"stereo_rms_px", r->stereo.rms_px}, {"right_from_left", PoseJson(r->stereo.b_from_a)},
            {"left", DeviceJson(r->a.calibration)}, {"right", DeviceJson(r->b.calibration)}};
  if (a->json) PrintJson(j);
  else {
    PrintDevice("left", r->a.calibration);
    PrintDevice("right", r->b.calibration);
    const auto& t = r->stereo.b_from_a.translation;
    std::printf("stereo: RMS %.4f px, right_from_left translation (%.3f, %.3f, %.3f) mm\n", r->stereo.rms_px, t(0),
                t(1), t(2));
  }
  return 0;
}

// --- calibrate projector / stereo --captures: camera + projector from capture folders ----------
int RunRig(const CalibrateArgs* a, CLI::App* sub) {
  Session c(*a);
  Status s = c.Prepare(*a);
  if (!s.ok()) return Fail(s);
  pipeline::RigSessionOptions o;
  o.camera = c.camera_options;
  const bool own_projector_model = sub->count("--projector-dist") > 0 ||
                                   sub->count("--projector-fix-aspect") > 0 ||
                                   sub->count("--projector-fix-pp") > 0;
  if (own_projector_model) {
    s = ToOptions(a->projector, "--projector-dist", &o.projector);
    if (!s.ok()) return Fail(s);
  } else {
    o.projector = c.camera_options;
  }
  o.mapping.window_px = a->window;
  if (!calib::ParseHomographyEstimator(a->estimator, &o.mapping.estimator))
    return Fail(Status::InvalidArgument("--estimator: unknown '" + a->estimator + "' (lmeds, ransac, lsq)"));
  o.board_image = a->board_image;
  if (a->min_modulation >= 0) o.decode.min_modulation = a->min_modulation;
  if (a->max_unwrap_residual >= 0) o.decode.max_unwrap_residual = a->max_unwrap_residual;
  std::string why;
  if (!o.Check(&why)) return Fail(Status::InvalidArgument(why));
  auto r = pipeline::CalibrateRigFromFolders(a->captures, c.board, o, &c.job);
  c.EndProgress();
  if (!r.ok()) return Fail(r.status());
  PrintSkipped(r->views);
  if (!a->out.empty()) {
    s = pipeline::WriteRigCalibrationReport(a->out, *r, c.board);
    if (!s.ok()) return Fail(s);
  }
  if (a->json) {
    PrintJson({{"camera_rms_px", r->camera.rms_px},
               {"projector_rms_px", r->projector.rms_px},
               {"stereo_rms_px", r->stereo.rms_px},
               {"projector_from_camera", PoseJson(r->rig.projector_from_camera)},
               {"projector_from_camera_std",
                {{"translation_mm", {r->stereo.translation_std(0), r->stereo.translation_std(1), r->stereo.translation_std(2)}},
                 {"rotation_deg",
                  {r->stereo.rotation_std_deg(0), r->stereo.rotation_std_deg(1), r->stereo.rotation_std_deg(2)}}}},
               {"camera", DeviceJson(r->camera)},
               {"projector", DeviceJson(r->projector)},
               {"views", ViewsJson(r->views)}});
  } else {
    std::fputs(pipeline::FullReport(*r).c_str(), stdout);
  }
  return 0;
}

}  // namespace

std::function<int()> SetupCalibrate(CLI::App* app) {
  auto a = std::make_shared<CalibrateArgs>();
  app->require_subcommand(1);
  CLI::App* cam = app->add_subcommand("camera", "a camera from board images");
  CLI::App* proj = app->add_subcommand("projector",
                                       "camera + projector from capture folders (one board pose each, fringes in "
                                       "both directions): camera, projector and stereo in one go");
  CLI::App* stereo = app->add_subcommand("stereo",
                                         "two cameras from paired board images (--left/--right), or a camera + "
                                         "projector rig from capture folders (--captures, as `projector`)");
  CLI::App* gamma = app->add_subcommand(
      "gamma", "projector transfer curve from a grey ramp, the pre-compensation LUT, and the phase error "
               "it removes (virtual device or a recorded ramp folder)");
  auto g = std::make_shared<GammaArgs>();
  CLI::App* colour = app->add_subcommand(
      "colour", "colour camera crosstalk and channel gains (the 3x3 matrix) from black, red, green and blue "
                "flats, and the periodic phase error its compensation removes from a colour single shot");
  auto co = std::make_shared<ColourArgs>();
  CLI::App* omni = app->add_subcommand(
      "omni", "an omnidirectional (catadioptric or fisheye) camera, Scaramuzza's Taylor model, from board images");
  auto run_omni = SetupCalibrateOmni(omni);
  colour->add_option("--device", co->device, "virtual (renders the set) | folder (recorded: --captures)");
  colour->add_option("--preset", co->preset, "virtual: a colour-camera scene (plane500-rgb)");
  AddSizeOption(colour, "--camera-size", 16, &co->camera_width, &co->camera_height,
                "virtual: the camera's sensor WxH, the same lens scaled to it (default the preset's)");
  colour->add_option("--captures,--source", co->captures,
                     "folder: captures of black, red, green, blue flats and an rgb_packed shot (sequence.json)");
  colour->add_option("--out", co->out, "output colour YAML; fringe scan/reconstruct --colour-calib reads it");
  colour->add_flag("--json", co->json, "print a JSON summary");
  gamma->add_option("--device", g->device, "virtual (projects the ramp) | folder (recorded: --captures)");
  gamma->add_option("--preset", g->preset, "virtual: the scene (a flat one for the phase check)");
  AddSizeOption(gamma, "--camera-size", 16, &g->camera_width, &g->camera_height,
                "virtual: the camera's sensor WxH, the same lens scaled to it (default the preset's)");
  gamma->add_option("--gamma", g->gamma, "virtual: the simulated projector's exponent")->check(FiniteIn(0.05, 5));
  gamma->add_option("--captures", g->captures, "folder: a ramp capture folder (sequence.json with flat groups)");
  gamma->add_option("--levels", g->levels, "virtual: ramp levels")->check(CLI::Range(3, 1024));
  gamma->add_option("--out", g->out, "output gamma YAML (gamma, curve, lut); fringe scan --gamma-lut reads it");
  gamma->add_flag("--json", g->json, "print a JSON summary");
  for (CLI::App* s : {cam, proj, stereo}) {
    s->add_option("--board", a->board, "board spec, e.g. chessboard:9x6:25mm")->required();
    s->add_option("--out", a->out, "output calibration YAML (OpenCV FileStorage)");
    s->add_flag("--json", a->json, "print a JSON summary");
    s->add_flag("--progress", a->progress, "print progress to stderr");
    AddModelOptions(s, &a->camera, "", s == cam ? "camera" : "camera (and, unless --projector-dist, projector)");
  }
  cam->add_option("--images", a->images, "board images or quoted globs ('cal/*.png')")->required();
  cam->add_flag("--compare-models", a->compare, "also calibrate with every distortion model and compare");
  stereo->add_option("--left", a->left, "left camera images or globs");
  stereo->add_option("--right", a->right, "right camera images or globs (paired with --left in order)");
  for (CLI::App* s : {proj, stereo}) {
    auto* c = s->add_option("--captures", a->captures, "capture folders, one board pose each (sequence.json)");
    if (s == proj) c->required();
    AddModelOptions(s, &a->projector, "projector-", "projector");
    s->add_option("--window", a->window, "half size of the local homography window around a corner, px");
    s->add_option("--estimator", a->estimator, "local homography estimator: lmeds | ransac | lsq");
    s->add_option("--board-image", a->board_image, "detect the board in: texture | max-cue");
    s->add_option("--min-modulation", a->min_modulation, "decode: minimum modulation (8-bit DN)");
    s->add_option("--max-unwrap-residual", a->max_unwrap_residual,
                  "decode: largest accepted coarse-to-fine disagreement (rad, < pi)");
  }
  return [a, g, co, cam, proj, stereo, gamma, colour, omni, run_omni]() {
    if (omni->parsed()) return run_omni();
    if (colour->parsed()) return RunColour(co.get());
    if (gamma->parsed()) return RunGamma(g.get());
    if (cam->parsed()) return RunCamera(a.get());
    if (stereo->parsed() && a->captures.empty()) return RunStereoImages(a.get());
    return RunRig(a.get(), proj->parsed() ? proj : stereo);
  };
}

}  // namespace fringe::cli
