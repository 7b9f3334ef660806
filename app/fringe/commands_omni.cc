// `fringe calibrate omni` (the Taylor omnidirectional model from board images) and `fringe omni
// undistort|panorama|sfm|check` (images through a model — calibrate omni's YAML, OCamCalib's
// calib_results.txt or py-OCamCalib's JSON —, two-view structure from motion, and a model's
// reprojection error on board images).
#include <cstdio>
#include <fstream>
#include <sstream>
#include <opencv2/imgcodecs.hpp>

#include "app/fringe/cli.h"
#include "core/base/image_probe.h"
#include "core/base/atomic_file.h"
#include "core/geometry/omni_io.h"
#include "core/geometry/omni_sfm.h"
#include "core/mesh/mesh_io.h"
#include "core/geometry/omni_warp.h"
#include "core/pipeline/calibrate.h"
#include "core/pipeline/maps_io.h"

namespace fringe::cli {
namespace {

using base::Status;
using nlohmann::json;

struct OmniCalibArgs {
  std::vector<std::string> images;
  std::string board, out, ocam_out, degree = "4";
  double huber = 0;
  bool fixed_affine = false, no_center_search = false, json = false, progress = false;
};

json ModelJson(const geometry::TaylorOmniCamera& c) {
  return {{"image_width", c.width},
          {"image_height", c.height},
          {"center", {c.xc, c.yc}},
          {"taylor", c.poly},
          {"affine", {c.c, c.d, c.e}},
          {"degree", c.Degree()},
          {"inverse", c.inverse},
          {"inverse_max_error_px", c.inverse_max_error_px}};
}

// Every input image: how the detector and the model took it, and its errors where used.
json ViewsJson(const pipeline::OmniSessionResult& r) {
  json views = json::array();
  for (const auto& v : r.views) {
    json jv = {{"source", v.source}, {"used", v.used}, {"corners", v.corners}, {"problem", v.problem}};
    for (const auto& cv : r.calibration.views)
      if (cv.name == v.source && cv.used) jv["rms_px"] = cv.rms_px, jv["mean_px"] = cv.mean_px, jv["std_px"] = cv.std_px;
    views.push_back(jv);
  }
  return views;
}

int RunCalibrateOmni(const OmniCalibArgs& a) {
  auto board = calib::BoardSpec::Parse(a.board);
  if (!board.ok()) return Fail(board.status().WithContext("--board"));
  calib::OmniCalibrationOptions o;
  if (a.degree == "auto") {
    o.degree = 0;
  } else {
    char* end = nullptr;
    const long n = std::strtol(a.degree.c_str(), &end, 10);
    if (end == a.degree.c_str() || *end != '\0' || n < 2 || n > 12)
      return Fail(Status::InvalidArgument("--degree: 'auto' or a whole number from 2 to 12, not '" + a.degree + "'"));
    o.degree = static_cast<int>(n);
  }
  o.huber_px = a.huber;
  o.refine_affine = !a.fixed_affine;
  o.search_center = !a.no_center_search;
  std::vector<std::string> images;
  if (Status s = ExpandImages(a.images, &images); !s.ok()) return Fail(s);
  base::JobContext job(ProgressToStderr(a.progress));
  auto r = pipeline::CalibrateOmniFromImages(images, *board, o, {}, &job);
  if (a.progress) std::fputs("\n", stderr);
  if (!r.ok()) return Fail(r.status());
  const calib::OmniCalibration& cal = r->calibration;
  for (const auto& v : r->views)
    if (!v.problem.empty()) std::fprintf(stderr, "fringe: %s %s: %s\n", v.used ? "note" : "skipped", v.source.c_str(), v.problem.c_str());
  std::vector<double> view_rms;
  for (const auto& v : cal.views)
    if (v.used) view_rms.push_back(v.rms_px);
  if (!a.out.empty()) {
    const Status s = pipeline::WriteOmniCalibrationReport(a.out, cal, *board);
    if (!s.ok()) return Fail(s.WithContext("--out"));
  }
  if (!a.ocam_out.empty()) {
    const Status s = geometry::WriteOcamCalibResults(a.ocam_out, cal.camera);
    if (!s.ok()) return Fail(s.WithContext("--ocam-out"));
  }
  if (a.json) {
    json j = ModelJson(cal.camera);
    j["rms_px"] = cal.rms_px;
    j["linear_rms_px"] = cal.linear_rms_px;
    j["views_used"] = cal.ViewsUsed();
    j["view_rms_px"] = view_rms;
    j["views"] = ViewsJson(*r);
    json degrees = json::array();
    for (const auto& d : cal.degrees)
      degrees.push_back({{"degree", d.degree}, {"train_rms_px", d.train_rms_px}, {"heldout_rms_px", d.heldout_rms_px}});
    j["degrees"] = degrees;
    if (!cal.std_dev.empty()) {
      std::vector<double> taylor_std = {cal.std_dev[5], 0.0};
      for (size_t i = 6; i < cal.std_dev.size(); ++i) taylor_std.push_back(cal.std_dev[i]);
      j["std"] = {{"center", {cal.std_dev[0], cal.std_dev[1]}},
                  {"affine", {cal.std_dev[2], cal.std_dev[3], cal.std_dev[4]}},
                  {"taylor", taylor_std}};
    }
    PrintJson(j);
  } else {
    std::fputs(pipeline::FullReport(cal).c_str(), stdout);
  }
  return 0;
}

struct OmniImageArgs {
  std::string calib, in, out, size;
  double scale = 4, fov = 0, yaw = 0, pitch = 0;
  geometry::PanoramaOptions pano;
  bool json = false;
};

Status ReadInputs(const OmniImageArgs& a, geometry::TaylorOmniCamera* cam, cv::Mat* image) {
  auto c = geometry::ReadOmniCalibration(a.calib);
  if (!c.ok()) return c.status().WithContext("--calib");
  *cam = *c;
  auto read = base::ReadImageFile(a.in, cv::IMREAD_UNCHANGED);  // a regular, whole file (never a FIFO)
  if (!read.ok()) return read.status();
  *image = std::move(read).value();
  return Status::Ok();
}

int RunOmniImage(const OmniImageArgs& a, bool panorama) {
  geometry::TaylorOmniCamera cam;
  cv::Mat image;
  if (Status s = ReadInputs(a, &cam, &image); !s.ok()) return Fail(s);
  base::StatusOr<cv::Mat> out = cv::Mat();
  if (panorama) {
    out = geometry::RenderPanorama(image, cam, a.pano);
  } else {
    geometry::PerspectiveViewOptions o;
    if (!a.size.empty()) {
      int w = 0, h = 0;
      char tail = 0;
      if (std::sscanf(a.size.c_str(), "%dx%d%c", &w, &h, &tail) != 2 || w < 1 || h < 1)
        return Fail(Status::InvalidArgument("--size: expected WxH, e.g. 1024x768, not '" + a.size + "'"));
      o.size = cv::Size(w, h);
    }
    o.scale = a.scale;
    o.fov_deg = a.fov;
    o.yaw_deg = a.yaw;
    o.pitch_deg = a.pitch;
    out = geometry::RenderPerspectiveView(image, cam, o);
  }
  if (!out.ok()) return Fail(out.status().WithContext(a.in));
  if (Status s = pipeline::WriteImageAtomically(a.out, *out); !s.ok()) return Fail(s.WithContext("--out"));
  if (a.json) PrintJson({{"out", a.out}, {"width", out->cols}, {"height", out->rows}, {"model", ModelJson(cam)}});
  return 0;
}

struct OmniCheckArgs {
  std::string calib, board;
  std::vector<std::string> images;
  bool json = false;
};

// A given model on board images: each view's pose fitted with the model fixed.
int RunOmniCheck(const OmniCheckArgs& a) {
  auto cam = geometry::ReadOmniCalibration(a.calib);
  if (!cam.ok()) return Fail(cam.status().WithContext("--calib"));
  auto board = calib::BoardSpec::Parse(a.board);
  if (!board.ok()) return Fail(board.status().WithContext("--board"));
  std::vector<std::string> images;
  if (Status s = ExpandImages(a.images, &images); !s.ok()) return Fail(s);
  auto r = pipeline::CheckOmniModelOnImages(*cam, images, *board);
  if (!r.ok()) return Fail(r.status());
  const calib::OmniCalibration& cal = r->calibration;
  const json views = ViewsJson(*r);
  if (a.json) {
    PrintJson({{"rms_px", cal.rms_px}, {"views_used", cal.ViewsUsed()}, {"views", views}, {"model", ModelJson(*cam)}});
    return 0;
  }
  std::printf("%s on %d of %zu images: RMS %.4f px (each board's pose fitted, the model fixed)\n", a.calib.c_str(),
              cal.ViewsUsed(), images.size(), cal.rms_px);
  for (const auto& v : views) {
    if (v.contains("rms_px"))
      std::printf("  %s: %.4f px (mean %.4f ± %.4f)\n", v["source"].get<std::string>().c_str(), v["rms_px"].get<double>(),
                  v["mean_px"].get<double>(), v["std_px"].get<double>());
    else
      std::printf("  %s: skipped: %s\n", v["source"].get<std::string>().c_str(), v["problem"].get<std::string>().c_str());
  }
  return 0;
}

struct OmniSfmArgs {
  std::string calib, calib2, matches, out, known;
  double max_epipolar = 0.5;
  bool json = false;
};

int RunOmniSfm(const OmniSfmArgs& a) {
  auto c1 = geometry::ReadOmniCalibration(a.calib);
  if (!c1.ok()) return Fail(c1.status().WithContext("--calib"));
  geometry::TaylorOmniCamera cam2 = *c1;
  if (!a.calib2.empty()) {
    auto c2 = geometry::ReadOmniCalibration(a.calib2);
    if (!c2.ok()) return Fail(c2.status().WithContext("--calib2"));
    cam2 = *c2;
  }
  auto matches = geometry::ReadMatchFile(a.matches);
  if (!matches.ok()) return Fail(matches.status().WithContext("--matches"));
  geometry::TwoViewOptions o;
  o.max_epipolar_deg = a.max_epipolar;
  std::optional<geometry::KnownLength> known;
  if (!a.known.empty()) {
    geometry::KnownLength k;
    char tail = 0;
    if (std::sscanf(a.known.c_str(), "%d,%d,%lf%c", &k.i, &k.j, &k.length_mm, &tail) != 3)
      return Fail(Status::InvalidArgument("--known-length: expected I,J,LENGTH (match indices from 0, mm), not '" + a.known + "'"));
    known = k;
  }
  auto session = geometry::RunTwoViewSession(*c1, cam2, *matches, o, known);
  if (!session.ok()) return Fail(session.status().WithContext(a.matches));
  const geometry::TwoViewResult* r = &session->views;
  const bool scaled = session->metric;
  const auto& planes = session->planes;
  const auto& p1 = matches->first;
  if (!a.out.empty()) {
    geometry::PointCloud cloud;
    for (size_t i = 0; i < r->points.size(); ++i)
      if (r->inlier[i]) {
        cloud.points.push_back(r->points[i].cast<float>());
        cloud.colors.push_back({200, 200, 200});
      }
    cloud.width = static_cast<int>(cloud.points.size());
    cloud.height = 1;
    if (Status s = mesh::WritePointCloud(a.out, cloud); !s.ok()) return Fail(s.WithContext("--out"));
  }
  json jp = json::array(), ja = json::array();
  for (const auto& p : planes)
    jp.push_back({{"label", p.label}, {"points", p.points}, {"normal", {p.plane.normal.x(), p.plane.normal.y(), p.plane.normal.z()}},
                  {"rms", p.rms}});
  for (size_t i = 0; i < planes.size(); ++i)
    for (size_t j = i + 1; j < planes.size(); ++j)
      ja.push_back({{"a", planes[i].label}, {"b", planes[j].label}, {"deg", geometry::PlaneAngleDeg(planes[i].plane, planes[j].plane)}});
  const auto& pose = r->second_from_first;
  json rot = json::array();
  for (int i = 0; i < 3; ++i) rot.push_back({pose.rotation(i, 0), pose.rotation(i, 1), pose.rotation(i, 2)});
  if (a.json) {
    PrintJson({{"matches", p1.size()}, {"inliers", r->inliers}, {"epipolar_rms_deg", r->epipolar_rms_deg},
               {"rotation", rot}, {"translation", {pose.translation.x(), pose.translation.y(), pose.translation.z()}},
               {"metric", scaled}, {"planes", jp}, {"plane_angles_deg", ja}});
  } else {
    std::printf("two views: %d of %zu matches triangulated, epipolar RMS %.4f deg; baseline %.4f %s\n", r->inliers, p1.size(),
                r->epipolar_rms_deg, pose.translation.norm(), scaled ? "mm" : "(unit: no --known-length)");
    for (const auto& p : planes) std::printf("  plane %s: %d points, RMS %.4f\n", p.label.c_str(), p.points, p.rms);
    for (const auto& x : ja)
      std::printf("  angle %s/%s: %.3f deg\n", x["a"].get<std::string>().c_str(), x["b"].get<std::string>().c_str(),
                  x["deg"].get<double>());
  }
  return 0;
}

}  // namespace

std::function<int()> SetupCalibrateOmni(CLI::App* omni) {
  auto a = std::make_shared<OmniCalibArgs>();
  omni->add_option("--images", a->images, "board images or quoted globs ('cal/*.jpg')")->required();
  omni->add_option("--board", a->board, "board spec, e.g. chessboard:6x7:30mm (inner corners)")->required();
  omni->add_option("--degree", a->degree, "degree N of f(rho): 2..12, or auto (held-out views choose)");
  omni->add_option("--huber", a->huber, "Huber loss scale in px (0: plain least squares)")->check(FiniteIn(0, 100));
  omni->add_flag("--fixed-affine", a->fixed_affine, "keep c = 1, d = e = 0");
  omni->add_flag("--no-center-search", a->no_center_search, "start the refinement at the image centre");
  omni->add_option("--out", a->out, "output omni YAML (model: taylor-omni)");
  omni->add_option("--ocam-out", a->ocam_out, "also write OCamCalib's calib_results.txt");
  omni->add_flag("--json", a->json, "print a JSON summary");
  omni->add_flag("--progress", a->progress, "print progress to stderr");
  return [a]() { return RunCalibrateOmni(*a); };
}

std::function<int()> SetupOmni(CLI::App* app) {
  app->require_subcommand(1);
  auto a = std::make_shared<OmniImageArgs>();
  CLI::App* und = app->add_subcommand("undistort", "a perspective view of a chosen direction (OCamCalib's sf = --scale)");
  CLI::App* pan = app->add_subcommand("panorama", "the panoramic unwarp of a catadioptric image (OCamCalib's 1200x400 by default)");
  for (CLI::App* s : {und, pan}) {
    s->add_option("--calib", a->calib, "omni model: YAML of calibrate omni, calib_results.txt or py-OCamCalib JSON")->required();
    s->add_option("--in", a->in, "input image (the calibration's size)")->required();
    s->add_option("--out", a->out, "output image (PNG, TIFF, JPEG by extension)")->required();
    s->add_flag("--json", a->json, "print a JSON summary");
  }
  und->add_option("--size", a->size, "output WxH (default: the input's)");
  und->add_option("--scale", a->scale, "focal length = output width / scale (default 4)")->check(FiniteIn(0.01, 1000));
  und->add_option("--fov", a->fov, "horizontal field of view in degrees (instead of --scale)")->check(FiniteIn(0, 178));
  und->add_option("--yaw", a->yaw, "view direction: degrees to the right of the axis")->check(FiniteIn(-360, 360));
  und->add_option("--pitch", a->pitch, "view direction: degrees down from the axis")->check(FiniteIn(-360, 360));
  pan->add_option("--width", a->pano.width, "panorama width (px)")->check(CLI::Range(1, 16384));
  pan->add_option("--height", a->pano.height, "panorama height (px)")->check(CLI::Range(1, 16384));
  pan->add_option("--r-min", a->pano.r_min, "inner radius (px) of the annulus")->check(FiniteIn(0, 1e5));
  pan->add_option("--r-max", a->pano.r_max, "outer radius (px): the panorama's top row")->check(FiniteIn(0, 1e5));
  auto sa = std::make_shared<OmniSfmArgs>();
  CLI::App* sfm = app->add_subcommand("sfm", "two views: relative pose and 3D points from matches, plane fits and their angles");
  sfm->add_option("--calib", sa->calib, "omni model of the first image (and the second, unless --calib2)")->required();
  sfm->add_option("--calib2", sa->calib2, "omni model of the second image");
  sfm->add_option("--matches", sa->matches, "text file: 'x1 y1 x2 y2 [label]' per line (label: a plane's name)")->required();
  sfm->add_option("--known-length", sa->known, "I,J,MM: matches I and J lie MM apart (metric scale)");
  sfm->add_option("--max-epipolar", sa->max_epipolar, "outlier test after the first estimate, degrees (0: none)")->check(FiniteIn(0, 45));
  sfm->add_option("--out", sa->out, "the triangulated points (.ply or .obj)");
  sfm->add_flag("--json", sa->json, "print a JSON summary");
  auto ca = std::make_shared<OmniCheckArgs>();
  CLI::App* check = app->add_subcommand("check", "how well a model (this project's or OCamCalib's) explains board images");
  check->add_option("--calib", ca->calib, "omni model: YAML of calibrate omni, calib_results.txt or py-OCamCalib JSON")->required();
  check->add_option("--images", ca->images, "board images or quoted globs ('cal/*.jpg'), of the model's size")->required();
  check->add_option("--board", ca->board, "board spec, e.g. chessboard:6x7:30mm (inner corners)")->required();
  check->add_flag("--json", ca->json, "print a JSON summary");
  return [a, pan, sfm, sa, check, ca]() {
    if (check->parsed()) return RunOmniCheck(*ca);
    return sfm->parsed() ? RunOmniSfm(*sa) : RunOmniImage(*a, pan->parsed());
  };
}

}  // namespace fringe::cli
