// `fringe bench`: medians of the project's kernels and OpenCV's equivalents on the same input,
// in the same run. Inputs are rendered by the virtual rig (plane500 by default: the board fills the
// 1280x1024 view, so every stage works on ~99% of the pixels; σ = 1 DN).
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <fstream>
#include <iostream>
#include <thread>

#include <opencv2/calib3d.hpp>

#include "app/fringe/cli.h"
#include "core/calib/omni_synthetic.h"
#include "core/geometry/omni_camera.h"
#include "core/decode/graycode.h"
#include "core/decode/phase.h"
#include "core/decode/spatial_unwrap.h"
#include "core/decode/unwrap.h"
#include "core/devices/virtual_devices.h"
#include "core/pipeline/live3d.h"
#include "core/pipeline/preview.h"
#include "core/pipeline/scan.h"
#include "core/reconstruct/stereo_phase.h"
#include "core/reconstruct/stereo_visibility.h"
#include "core/registration/registration.h"
#include "core/sim/presets.h"

#ifdef FRINGE_HAVE_CV_PHASE_UNWRAPPING
#include <opencv2/phase_unwrapping/histogramphaseunwrapping.hpp>
#endif
#ifdef FRINGE_HAVE_CV_STRUCTURED_LIGHT
#include <opencv2/structured_light/graycodepattern.hpp>
#include <opencv2/structured_light/sinusoidalpattern.hpp>
#endif

namespace fringe::cli {
namespace {
using nlohmann::json;
using Clock = std::chrono::steady_clock;

template <typename Fn>
double MedianMs(int repeat, Fn&& fn) {
  fn();  // warm-up (allocations, caches, thread pool)
  std::vector<double> t;
  for (int i = 0; i < repeat; ++i) {
    const auto a = Clock::now();
    fn();
    t.push_back(std::chrono::duration<double, std::milli>(Clock::now() - a).count());
  }
  std::nth_element(t.begin(), t.begin() + t.size() / 2, t.end());
  return t[t.size() / 2];
}

std::string CpuModel() {
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("model name", 0) == 0) {
      const size_t c = line.find(':');
      return c == std::string::npos ? line : line.substr(c + 2);
    }
  }
  return "unknown";
}

double PeakRssMb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_maxrss / 1024.0;
}

}  // namespace

std::function<int()> SetupBench(CLI::App* app) {
  struct Args {
    bool json = false, no_multiview = false;
    int repeat = 21;
    std::string preset = "plane500";
    int camera_width = 0, camera_height = 0;
  };
  auto a = std::make_shared<Args>();
  app->add_option("--repeat", a->repeat, "timed runs per benchmark (median reported)")->check(CLI::Range(1, 1000));
  app->add_option("--preset", a->preset, "scene rendered as input");
  app->add_flag("--json", a->json, "print the results as JSON");
  AddSizeOption(app, "--camera-size", 16, &a->camera_width, &a->camera_height,
                "the single-camera benchmarks' sensor WxH, the same lens scaled to it (default the preset's, "
                "1280x1024; live 3D is timed at 640x480 and 1280x1024, the two-camera and omni inputs keep theirs)");
  app->add_flag("--no-multiview", a->no_multiview,
                "skip the two-camera matching and the six-view registration (their inputs take ~15 s to render)");
  return [a]() {
    auto sc = sim::MakePreset(a->preset);
    if (!sc.ok()) return Fail(sc.status());
    // The single-camera inputs at the asked size (the same lens scaled).
    auto sized = [&](const sim::Scenario& c) {
      return a->camera_width > 0 ? pipeline::ResizeCamera(c, a->camera_width, a->camera_height) : c;
    };
    *sc = sized(*sc);
    sim::VirtualRig rig(sc->rig, sc->scene, sc->render);
    std::vector<cv::Mat> frames;
    base::Status s = rig.RenderSequence(sc->sequence, &frames);
    if (!s.ok()) return Fail(s);
    const double rss_before = PeakRssMb();
    const std::string size = std::to_string(frames[0].cols) + "x" + std::to_string(frames[0].rows);
    json results = json::array();
    auto add = [&](const std::string& name, double ms, const char* peer, double peer_ms,
                   const std::string& at = std::string()) {
      const std::string& sz = at.empty() ? size : at;
      json r = {{"name", name}, {"size", sz}, {"median_ms", ms}};
      r["peer"] = peer ? json(peer) : json(nullptr);
      r["peer_median_ms"] = peer ? json(peer_ms) : json(nullptr);
      results.push_back(r);
      if (!a->json) {
        std::printf("%-28s %9s %9.3f ms", name.c_str(), sz.c_str(), ms);
        if (peer) std::printf("   %s %9.3f ms (%.1fx)", peer, peer_ms, peer_ms / ms);
        std::printf("\n");
      }
    };
    const std::vector<cv::Mat> fine(frames.begin(), frames.begin() + 3);
    const std::vector<cv::Mat> coarse(frames.begin() + 3, frames.begin() + 6);
    const auto shifts = decode::UniformShifts(3);

    decode::PhaseOptions phase_only;
    phase_only.all_maps = false;
    decode::PhaseMaps pm, pc;
    const double ours_phase = MedianMs(a->repeat, [&] { (void)decode::ComputeWrappedPhase(fine, shifts, phase_only, &pm); });
    double cv_phase = 0;
    const char* cv_name = nullptr;
#ifdef FRINGE_HAVE_CV_STRUCTURED_LIGHT
    {
      auto params = cv::makePtr<cv::structured_light::SinusoidalPattern::Params>();
      params->width = sc->sequence.projector_width;
      params->height = sc->sequence.projector_height;
      params->nbrOfPeriods = 16;
      params->methodId = cv::structured_light::PSP;
      params->horizontal = false;
      params->setMarkers = false;
      auto psp = cv::structured_light::SinusoidalPattern::create(params);
      // OpenCV 4.6 always computes its shadow mask and crashes when none is requested.
      cv::Mat wrapped, shadow;
      cv_phase = MedianMs(std::max(std::min(3, a->repeat), a->repeat / 4), [&] { psp->computePhaseMap(fine, wrapped, shadow); });
      cv_name = "cv::structured_light::SinusoidalPattern(PSP)::computePhaseMap";
    }
#endif
    add("wrapped_phase_3step", ours_phase, cv_name, cv_phase);
    decode::PhaseOptions all;
    add("phase_maps_3step", MedianMs(a->repeat, [&] { (void)decode::ComputeWrappedPhase(fine, shifts, all, &pm); }),
        nullptr, 0);
    (void)decode::ComputeWrappedPhase(coarse, shifts, all, &pc);
    cv::Mat abs;
    add("temporal_unwrap", MedianMs(a->repeat, [&] { decode::UnwrapTemporal(pc.phase, 16.0, pm.phase, 1.2, &abs); }),
        nullptr, 0);

    // Spatial unwrapping of the fine wrapped map alone (a 3-image scan), and how many pixels come
    // out a turn off on the 20 mm step (against its 6-image temporal decode), ours and the peer's.
    {
      double peer_ms = 0;
      const char* peer = nullptr;
      decode::SpatialUnwrapResult su;
      const double ours = MedianMs(std::max(std::min(3, a->repeat), a->repeat / 3), [&] { (void)decode::UnwrapSpatial(pm.phase, {}, {}, &su); });
      auto step = sim::MakePreset("step");
      if (!step.ok()) return Fail(step.status());
      *step = sized(*step);
      sim::VirtualRig step_rig(step->rig, step->scene, step->render);
      std::vector<cv::Mat> step_frames;
      s = step_rig.RenderSequence(step->sequence, &step_frames);
      if (!s.ok()) return Fail(s);
      decode::DecodeResult step_dec;
      s = decode::DecodeSequence(step->sequence, step_frames, {}, &step_dec);
      if (!s.ok()) return Fail(s);
      const cv::Mat& step_wrapped = step_dec.vertical.sets.back().phase;
      const cv::Mat& temporal = step_dec.vertical.absolute;
      s = decode::UnwrapSpatial(step_wrapped, {}, {}, &su);
      if (!s.ok()) return Fail(s);
      const decode::TurnAgreement mine = decode::CompareUpToTurns(su.unwrapped, temporal, su.regions, step_dec.mask);
      json wrong = {{"wrong_pixels_on_step", mine.compared - mine.agreeing}, {"compared_pixels_on_step", mine.compared}};
#ifdef FRINGE_HAVE_CV_PHASE_UNWRAPPING
      {
        cv::phase_unwrapping::HistogramPhaseUnwrapping::Params hp;
        hp.width = pm.phase.cols;
        hp.height = pm.phase.rows;
        auto hist = cv::phase_unwrapping::HistogramPhaseUnwrapping::create(hp);
        // Its input convention: wrapped phase in [−π, π).
        const cv::Mat centred = pm.phase - CV_PI;
        cv::Mat out;
        peer_ms = MedianMs(std::min(3, a->repeat), [&] { hist->unwrapPhaseMap(centred, out); });
        peer = "cv::phase_unwrapping::HistogramPhaseUnwrapping::unwrapPhaseMap";
        hp.width = step_wrapped.cols;
        hp.height = step_wrapped.rows;
        auto step_hist = cv::phase_unwrapping::HistogramPhaseUnwrapping::create(hp);
        step_hist->unwrapPhaseMap(cv::Mat(step_wrapped - CV_PI), out);
        const cv::Mat back = out + CV_PI;  // undo the shift, so whole turns separate it from ours
        const decode::TurnAgreement theirs = decode::CompareUpToTurns(back, temporal, {}, step_dec.mask);
        wrong["peer_wrong_pixels_on_step"] = theirs.compared - theirs.agreeing;
      }
#endif
      add("quality_unwrap", ours, peer, peer_ms);
      results.back().update(wrong);
      if (!a->json) {
        std::printf("%-28s pixels a turn off on the step: %d", "", mine.compared - mine.agreeing);
        if (wrong.contains("peer_wrong_pixels_on_step")) std::printf(", peer %d", wrong["peer_wrong_pixels_on_step"].get<int>());
        std::printf(" of %d\n", mine.compared);
      }
    }

    // One live 3D frame (the work of fringe stream's decode and display stages, one after the
    // other): 3 images of the moving sphere → wrapped phase → quality-guided unwrapping → absolute
    // by its jump lines → points. Peer: OpenCV's 3-step PSP phase map + its unwrapping of the
    // same images (no absolute phase, no points).
    for (auto [w, h] : {std::pair{640, 480}, std::pair{1280, 1024}}) {
      auto moving = sim::MakePreset("sphere-moving");
      if (!moving.ok()) return Fail(moving.status());
      const sim::Scenario live = pipeline::ResizeCamera(*moving, w, h);
      auto src = pipeline::MakeVirtualLiveSource(live, 1);
      if (!src.ok()) return Fail(src.status());
      std::vector<cv::Mat> cycle;
      s = (*src)->Capture(0, &cycle);
      if (!s.ok()) return Fail(s);
      pipeline::ScanOptions lo;
      lo.triangulation.compute_normals = false;
      lo.decode.rig = live.rig;
      auto ltri = reconstruct::Triangulator::Create(live.rig, lo.triangulation);
      if (!ltri.ok()) return Fail(ltri.status());
      decode::DecodeResult ld;
      geometry::PointCloud lc;
      s = decode::DecodeSequence(live.sequence, cycle, lo.decode, &ld);
      if (!s.ok()) return Fail(s);
      const double ours = MedianMs(a->repeat, [&] {
        (void)decode::DecodeSequence(live.sequence, cycle, lo.decode, &ld);
        (void)(*ltri)->Triangulate(ld, &lc);
      });
      double peer_ms = 0;
      const char* peer = nullptr;
#ifdef FRINGE_HAVE_CV_STRUCTURED_LIGHT
      {
        auto params = cv::makePtr<cv::structured_light::SinusoidalPattern::Params>();
        params->width = live.sequence.projector_width;
        params->height = live.sequence.projector_height;
        params->nbrOfPeriods = 16;
        params->methodId = cv::structured_light::PSP;
        params->horizontal = false;
        params->setMarkers = false;
        auto psp = cv::structured_light::SinusoidalPattern::create(params);
        cv::Mat wrapped, shadow, unwrapped;
        peer_ms = MedianMs(std::max(std::min(3, a->repeat), a->repeat / 4), [&] {
          psp->computePhaseMap(cycle, wrapped, shadow);
          psp->unwrapPhaseMap(wrapped, unwrapped, cv::Size(w, h), shadow);
        });
        peer = "cv::structured_light::SinusoidalPattern(PSP) computePhaseMap + unwrapPhaseMap";
      }
#endif
      add("live3d_frame", ours, peer, peer_ms, std::to_string(w) + "x" + std::to_string(h));
      results.back().update({{"points", lc.CountValid()}, {"fps_bound", 1000.0 / ours}});
    }

    pipeline::ScanOptions opt;
    auto tri = reconstruct::Triangulator::Create(sc->rig, opt.triangulation);
    if (!tri.ok()) return Fail(tri.status());
    decode::DecodeResult dec;
    s = decode::DecodeSequence(sc->sequence, frames, opt.decode, &dec);
    if (!s.ok()) return Fail(s);
    add("decode_6_images", MedianMs(a->repeat, [&] { (void)decode::DecodeSequence(sc->sequence, frames, opt.decode, &dec); }),
        nullptr, 0);
    geometry::PointCloud cloud;
    add("triangulate", MedianMs(a->repeat, [&] { (void)(*tri)->Triangulate(dec, &cloud); }), nullptr, 0);
    for (auto m : {reconstruct::Method::kIterative, reconstruct::Method::kCubic}) {
      reconstruct::TriangulationOptions to = opt.triangulation;
      to.method = m;
      auto t = reconstruct::Triangulator::Create(sc->rig, to);
      if (!t.ok()) return Fail(t.status());
      add(std::string("triangulate_") + reconstruct::MethodName(m),
          MedianMs(std::max(std::min(3, a->repeat), a->repeat / 3), [&] { (void)(*t)->Triangulate(dec, &cloud); }), nullptr, 0);
    }
    pipeline::ScanResult r;
    const double scan_ms = MedianMs(a->repeat, [&] {
      (void)pipeline::ProcessCaptures(frames, sc->sequence, sc->rig, opt, nullptr, &r, *tri);
    });
    add("full_scan_6_images_to_mesh", scan_ms, nullptr, 0);

    // One frame of the studio's live preview, as its worker does it: show the next pattern on the
    // virtual projector, capture it (one sample per pixel), decode the sliding window of the last
    // FrameCount() captures. 1000 / median = the preview's frame rate.
    {
      sim::Scenario live = *sc;
      live.render.supersampling = 1;
      devices::DeviceSet dev = devices::MakeVirtualDevices(live);
      pipeline::PreviewLoop loop(sc->sequence, opt.decode);  // the studio's own loop
      base::Status ls = loop.Prime(frames);
      const double live_ms = MedianMs(a->repeat, [&] {
        if (ls.ok()) ls = loop.Step(dev);
        if (ls.ok() && !(loop.fresh() && loop.decode_ok())) ls = base::Status::NoSignal("live preview: no decode");
      });
      if (!ls.ok()) return Fail(ls);
      add("live_preview_frame", live_ms, nullptr, 0);
    }
    // Gray code (graycode_mrf.md): a 1280x1024 capture (or --camera-size) of the planes-gray scene, x and y codes with
    // inverses (40 images), 40 % contrast reduction and σ = 5 DN so that the MRF has work.
    {
      auto gs = sim::PlanesGrayCamera(0, 0, a->camera_width > 0 ? cv::Size(a->camera_width, a->camera_height)
                                                                 : cv::Size(1280, 1024));
      if (!gs.ok()) return Fail(gs.status());
      gs->render.supersampling = 1;
      gs->render.noise_sigma = 5;
      gs->render.contrast_reduction = 40;
      sim::VirtualRig grig(gs->rig, gs->scene, gs->render);
      std::vector<cv::Mat> gframes;
      if (base::Status gsr = grig.RenderSequence(gs->sequence, &gframes); !gsr.ok()) return Fail(gsr);
      const std::string gsize = std::to_string(gframes[0].cols) + "x" + std::to_string(gframes[0].rows);
      const std::vector<cv::Mat> gx(gframes.begin(), gframes.begin() + 20), gy(gframes.begin() + 20, gframes.end());
      decode::GrayCodeOptions plain;
      plain.labeling = decode::GrayLabeling::kRaw;
      plain.refine_edges = false;
      plain.texture = false;  // the projector pixel only, as getProjPixel gives
      decode::GrayBits bx, by;
      cv::Mat px, py;
      decode::GrayLabelReport rep;
      base::Status gst;
      const double ours = MedianMs(a->repeat, [&] {
        gst = decode::DecodeGrayBits(gx, 10, true, {}, {}, 1024, plain, 255, &bx);
        if (gst.ok()) gst = decode::DecodeGrayBits(gy, 10, true, {}, {}, 768, plain, 255, &by);
        if (gst.ok()) gst = decode::LabelGrayCode(bx, plain, &px, &rep);
        if (gst.ok()) gst = decode::LabelGrayCode(by, plain, &py, &rep);
      });
      if (!gst.ok()) return Fail(gst);
      const char* gpeer = nullptr;
      double gpeer_ms = 0;
#ifdef FRINGE_HAVE_CV_STRUCTURED_LIGHT
      {
        cv::structured_light::GrayCodePattern::Params gp;
        gp.width = 1024;
        gp.height = 768;
        auto gray = cv::structured_light::GrayCodePattern::create(gp);
        // OpenCV's order is ours: column bits then row bits, most significant first, each followed
        // by its inverse.
        gpeer_ms = MedianMs(std::max(std::min(3, a->repeat), a->repeat / 7), [&] {
          cv::Point proj;
          long bad = 0;
          for (int y = 0; y < gframes[0].rows; ++y)
            for (int x = 0; x < gframes[0].cols; ++x) bad += gray->getProjPixel(gframes, x, y, proj);
          (void)bad;
        });
        gpeer = "cv::structured_light::GrayCodePattern::getProjPixel (every pixel)";
      }
#endif
      add("graycode_decode_xy_inverse", ours, gpeer, gpeer_ms, gsize);
      // One ICM iteration (M1) and M1 to convergence, per direction x (1024 columns).
      decode::GrayCodeOptions m1;
      m1.labeling = decode::GrayLabeling::kM1;
      m1.refine_edges = false;
      decode::GrayBits b1;
      if (base::Status b = decode::DecodeGrayBits(gx, 10, true, {}, {}, 1024, m1, 255, &b1); !b.ok()) return Fail(b);
      decode::GrayCodeOptions one = m1;
      one.max_iterations = 1;
      add("graycode_icm_iteration_m1", MedianMs(std::max(std::min(3, a->repeat), a->repeat / 3), [&] { (void)decode::LabelGrayCode(b1, one, &px, &rep); }),
          nullptr, 0, gsize);
      add("graycode_m1_to_convergence", MedianMs(std::max(std::min(3, a->repeat), a->repeat / 3), [&] { (void)decode::LabelGrayCode(b1, m1, &px, &rep); }),
          nullptr, 0, gsize);
      decode::GrayCodeOptions m2 = m1;
      m2.labeling = decode::GrayLabeling::kM2;
      decode::GrayBits b2;
      if (base::Status b = decode::DecodeGrayBits(gx, 10, true, {}, {}, 1024, m2, 255, &b2); !b.ok()) return Fail(b);
      add("graycode_m2_to_convergence", MedianMs(std::max(std::min(3, a->repeat), a->repeat / 3), [&] { (void)decode::LabelGrayCode(b2, m2, &px, &rep); }),
          nullptr, 0, gsize);
    }
    if (!a->no_multiview) {
      // Two cameras, 1280x1024 each: phase–phase matching (stereo-plane, 18 images per camera) and
      // the visibility-modulated pattern (stereo-plane-vm, 3 images); OpenCV's semi-global block
      // matcher on the same pair, rectified, as the peer (it matches texture, not phase).
      for (const char* preset : {"stereo-plane", "stereo-plane-vm"}) {
        auto st = sim::MakeStereoPreset(preset);
        if (!st.ok()) return Fail(st.status());
        decode::DecodeResult sd[2];
        std::vector<cv::Mat> views[2];
        for (int k = 0; k < 2; ++k) {
          sim::Scenario& c = k == 0 ? st->left : st->right;
          c.render.supersampling = 1;
          sim::VirtualRig rig(c.rig, c.scene, c.render);
          if (base::Status s = rig.RenderSequence(c.sequence, &views[k]); !s.ok()) return Fail(s);
          if (base::Status s = decode::DecodeSequence(c.sequence, views[k], {}, &sd[k]); !s.ok()) return Fail(s);
        }
        geometry::PointCloud cloud;
        reconstruct::StereoPhaseReport rep;
        const bool vm = std::string(preset) == "stereo-plane-vm";
        // The rays are made once per rig (as a live loop would), the matching timed per pair.
        const reconstruct::StereoRays rays = reconstruct::MakeStereoRays(st->stereo);
        const double ours = MedianMs(std::max(std::min(3, a->repeat), a->repeat / 3), [&] {
          if (vm) (void)reconstruct::TriangulateStereoVisibility(sd[0], sd[1], st->stereo, {}, &cloud, &rep, &rays);
          else (void)reconstruct::TriangulateStereoPhase(sd[0], sd[1], st->stereo, cv::Size(1024, 768), {}, &cloud, &rep, &rays);
        });
        const geometry::PinholeCamera& l = st->stereo.left;
        const geometry::PinholeCamera& r = st->stereo.right;
        auto k_of = [](const geometry::PinholeCamera& c) { return cv::Matx33d(c.fx, 0, c.cx, 0, c.fy, c.cy, 0, 0, 1); };
        auto d_of = [](const geometry::PinholeCamera& c) { return cv::Mat(std::vector<double>(c.distortion.begin(), c.distortion.end()), true); };
        cv::Mat rot(3, 3, CV_64F), tr(3, 1, CV_64F);
        for (int i = 0; i < 3; ++i) {
          for (int j = 0; j < 3; ++j) rot.at<double>(i, j) = st->stereo.right_from_left.rotation(i, j);
          tr.at<double>(i) = st->stereo.right_from_left.translation[i];
        }
        cv::Mat r1, r2, p1, p2, q, m1[2], m2[2];
        const cv::Size sz(l.width, l.height);
        cv::stereoRectify(k_of(l), d_of(l), k_of(r), d_of(r), sz, rot, tr, r1, r2, p1, p2, q);
        cv::initUndistortRectifyMap(k_of(l), d_of(l), r1, p1, sz, CV_32FC1, m1[0], m2[0]);
        cv::initUndistortRectifyMap(k_of(r), d_of(r), r2, p2, sz, CV_32FC1, m1[1], m2[1]);
        cv::Mat rect[2];
        for (int k = 0; k < 2; ++k) {
          cv::Mat grey;
          views[k][0].convertTo(grey, CV_8U);
          cv::remap(grey, rect[k], m1[k], m2[k], cv::INTER_LINEAR);
        }
        auto sgbm = cv::StereoSGBM::create(0, 256, 5);
        cv::Mat disparity;
        const double peer = MedianMs(std::max(std::min(3, a->repeat), a->repeat / 7), [&] { sgbm->compute(rect[0], rect[1], disparity); });
        add(vm ? "stereo_visibility_match" : "stereo_phase_match", ours, "cv::StereoSGBM (rectified, 256 disparities)", peer,
            std::to_string(l.width) + "x" + std::to_string(l.height));
      }
      // Six views of the relief (~326 k points each), registered by phase pairs and by features.
      auto mv = sim::MakeMultiViewPreset("views-relief", 6);
      if (!mv.ok()) return Fail(mv.status());
      std::vector<registration::ScanView> scans;
      size_t view_points = 0;
      for (size_t i = 0; i < mv->views.size(); ++i) {
        sim::Scenario& c = mv->views[i];
        c.render.supersampling = 1;
        sim::VirtualRig rig(c.rig, c.scene, c.render);
        std::vector<cv::Mat> fr;
        if (base::Status s = rig.RenderSequence(c.sequence, &fr); !s.ok()) return Fail(s);
        pipeline::ScanOptions so;
        so.make_mesh = false;
        pipeline::ScanResult sr;
        if (base::Status s = pipeline::ProcessCaptures(fr, c.sequence, c.rig, so, nullptr, &sr); !s.ok()) return Fail(s);
        scans.push_back({mv->view_names[i], sr.cloud.Compacted()});
        view_points += scans.back().cloud.size();
      }
      const std::string vsize = "6x" + std::to_string(view_points / 6000) + "k";
      for (registration::Method m : {registration::Method::kPhase, registration::Method::kFeatures}) {
        registration::RegistrationOptions ro;
        ro.method = m;
        const double ms = MedianMs(std::max(1, a->repeat / 7), [&] { (void)registration::RegisterViews(scans, ro); });
        add(std::string("register_6_views_") + registration::MethodName(m), ms, nullptr, 0, vsize);
      }
    }
    {
      // The Taylor omni model: world2cam of 1 M points (the inverse-polynomial fast path, both
      // cores) against cv::fisheye::projectPoints on the same points, and a full calibration of 12
      // synthetic views (centre search + Ceres) against cv::fisheye::calibrate on the same corners.
      geometry::TaylorOmniCamera cam;
      cam.width = 1280, cam.height = 1024, cam.xc = 640.7, cam.yc = 512.3;
      cam.poly = {-230, 0, 1.15e-3, -4e-7, 5e-10};
      if (base::Status s = cam.FitInverse(); !s.ok()) return Fail(s);
      std::vector<Eigen::Vector3d> pts;
      std::vector<cv::Point3d> cv_pts;
      cv::RNG rng(3);
      for (int i = 0; i < 1000000; ++i) {
        const double th = rng.uniform(0.0, 1.45), az = rng.uniform(0.0, 2 * M_PI), d = rng.uniform(200.0, 2000.0);
        pts.emplace_back(d * std::sin(th) * std::cos(az), d * std::sin(th) * std::sin(az), d * std::cos(th));
        cv_pts.emplace_back(pts.back().x(), pts.back().y(), pts.back().z());
      }
      std::vector<Eigen::Vector2d> px;
      const double ours = MedianMs(a->repeat, [&] { cam.ProjectPointsFast(pts, &px); });
      cv::Mat K = (cv::Mat_<double>(3, 3) << 301.6, 0, 640.7, 0, 301.6, 512.3, 0, 0, 1), D = cv::Mat::zeros(4, 1, CV_64F);
      std::vector<cv::Point2d> cv_px;
      const double peer = MedianMs(std::max(std::min(3, a->repeat), a->repeat / 3), [&] {
        cv::fisheye::projectPoints(cv_pts, cv_px, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), K, D);
      });
      add("omni_world2cam_1M", ours, "cv::fisheye::projectPoints", peer, "1M points");
      calib::SyntheticOmniOptions so;
      so.views = 12;
      so.noise_px = 0.3;
      auto views = calib::MakeSyntheticOmniViews(cam, so);
      if (!views.ok()) return Fail(views.status());
      const double cal_ms = MedianMs(std::max(1, a->repeat / 3), [&] { (void)calib::CalibrateOmni(views->views, {1280, 1024}, {}); });
      std::vector<std::vector<cv::Point3d>> obj;
      std::vector<std::vector<cv::Point2d>> img;
      for (const auto& v : views->views) {
        obj.emplace_back(), img.emplace_back();
        for (size_t j = 0; j < v.board_points.size(); ++j) {
          obj.back().emplace_back(v.board_points[j].x(), v.board_points[j].y(), 0);
          img.back().emplace_back(v.image_points[j].x(), v.image_points[j].y());
        }
      }
      const double cv_cal = MedianMs(std::max(1, a->repeat / 3), [&] {
        cv::Mat k, d;
        std::vector<cv::Mat> rv, tv;
        try {
          cv::fisheye::calibrate(obj, img, cv::Size(1280, 1024), k, d, rv, tv, cv::fisheye::CALIB_RECOMPUTE_EXTRINSIC);
        } catch (const cv::Exception&) {
        }
      });
      add("omni_calibrate_12_views", cal_ms, "cv::fisheye::calibrate (equidistant model)", cv_cal, "12x48 corners");
    }
    const double peak = PeakRssMb();
    json machine = {{"cpu", CpuModel()}, {"hardware_threads", std::thread::hardware_concurrency()},
                    {"opencv", CV_VERSION}};
    if (a->json) {
      PrintJson({{"machine", machine}, {"results", results}, {"peak_rss_mb", peak},
                 {"scan_memory_mb", r.MemoryBytes() / 1048576.0},
                 {"input_rss_mb", rss_before}, {"scan_points", r.points}, {"scan_faces", r.mesh.faces.size()}});
    } else {
      std::printf("peak RSS %.0f MB (%.0f MB after rendering the input; includes the renderer and\n"
                  "OpenCV's PSP); the scan's own buffers: %.0f MB; scan: %s\n", peak, rss_before,
                  r.MemoryBytes() / 1048576.0, r.BriefReport().c_str());
      std::printf("last scan: decode %.1f ms, triangulate %.1f ms, filter %.1f ms, mesh %.1f ms\n",
                  r.timings.decode_ms, r.timings.triangulate_ms, r.timings.filter_ms, r.timings.mesh_ms);
    }
    return 0;
  };
}

}  // namespace fringe::cli
