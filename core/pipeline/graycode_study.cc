#include "core/pipeline/graycode_study.h"

#include <chrono>
#include <cmath>
#include <filesystem>
#include <map>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "core/base/atomic_file.h"
#include "core/decode/inverse_map.h"
#include "core/pipeline/maps_io.h"
#include "core/sim/presets.h"

namespace fringe::pipeline {
namespace fs = std::filesystem;
using base::Status;
using decode::GrayLabeling;

bool GrayStudyOptions::Check(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (contrast_reductions.empty() || contrast_reductions.size() > 101) return fail("contrast_reductions: 1..101 values");
  for (double k : contrast_reductions)
    if (!(k >= 0 && k < 100)) return fail("contrast_reductions: each K must be in [0, 100)");
  if (!(noise_sigma >= 0 && noise_sigma <= 50)) return fail("noise_sigma: must be in [0, 50] DN");
  if (cameras < 2 || cameras > 8) return fail("cameras: must be in 2..8");
  if (!(baseline_mm > 0 && baseline_mm <= 100)) return fail("baseline_mm: must be in (0, 100]");
  if ((width != 0 || height != 0) && (width < 32 || height < 32 || width > 4096 || height > 4096))
    return fail("width, height: 32..4096 pixels, or both 0 for the full sensor");
  if (!(pixel_scale >= 0.1 && pixel_scale <= 4)) return fail("pixel_scale: must be in [0.1, 4]");
  if (xis.size() > 100) return fail("xis: at most 100 values");
  for (double x : xis)
    if (!(x >= 0 && x <= 1e6)) return fail("xis: each must be in [0, 1e6]");
  if (!(xi_contrast_reduction >= 0 && xi_contrast_reduction < 100)) return fail("xi_contrast_reduction: in [0, 100)");
  if (!(round_trip_px > 0 && round_trip_px < 100)) return fail("round_trip_px: must be in (0, 100)");
  std::string inner;
  if (!gray.Check(&inner)) return fail("gray: " + inner);
  return true;
}

namespace {

struct Method {
  const char* name;
  GrayLabeling labeling;
};
const Method kMethods[] = {{"P", GrayLabeling::kRaw}, {"Q", GrayLabeling::kFiltered}, {"M1", GrayLabeling::kM1},
                           {"M2", GrayLabeling::kM2}};

// One camera's two directions, decoded per pixel (with M2's probabilities, which M1, P and Q ignore).
struct CameraBits {
  decode::GrayBits x, y;
  bool ok = false;
};

Status DecodeCamera(const std::vector<cv::Mat>& frames, const patterns::PatternSequence& seq,
                    const decode::GrayCodeOptions& gray, CameraBits* out) {
  size_t next = 0;
  out->ok = false;
  for (const auto& g : seq.groups) {
    std::vector<cv::Mat> f(frames.begin() + static_cast<long>(next), frames.begin() + static_cast<long>(next + g.FrameCount()));
    next += g.FrameCount();
    decode::GrayCodeOptions o = gray;
    o.labeling = GrayLabeling::kM2;
    o.refine_edges = false;  // the study compares codes
    decode::GrayBits* b = g.direction == patterns::Direction::kVertical ? &out->x : &out->y;
    const long stripes = static_cast<long>(std::ceil(seq.Extent(g.direction) / g.stripe_px - 1e-9));
    Status s = decode::DecodeGrayBits(f, g.bits, g.inverse, cv::Mat(), cv::Mat(), stripes, o, 255.0, b);
    // No decodable pixel at a strong degradation is a result (nothing recovered), not a failure.
    if (!s.ok()) {
      if (s.code() == base::StatusCode::kBadInput || s.code() == base::StatusCode::kNoSignal) return Status::Ok();
      return s;
    }
  }
  out->ok = true;
  return Status::Ok();
}

struct Labels {
  cv::Mat u, v;  ///< CV_32F stripe centres (NaN unlabelled)
  double confident_fraction = 0;
  int icm_iterations = 0;
  double ms = 0;
};

Status Label(const CameraBits& bits, const decode::GrayCodeOptions& o, cv::Size size, Labels* out) {
  out->u = cv::Mat(size, CV_32F, cv::Scalar(NAN));
  out->v = cv::Mat(size, CV_32F, cv::Scalar(NAN));
  if (!bits.ok) return Status::Ok();
  const auto t0 = std::chrono::steady_clock::now();
  double lit = 0, conf = 0;
  for (int axis = 0; axis < 2; ++axis) {
    const decode::GrayBits& b = axis == 0 ? bits.x : bits.y;
    cv::Mat position;
    decode::GrayLabelReport report;
    FRINGE_RETURN_IF_ERROR(decode::LabelGrayCode(b, o, &position, &report));
    out->icm_iterations = std::max(out->icm_iterations, report.icm_iterations);
    cv::Mat& m = axis == 0 ? out->u : out->v;
    for (int y = 0; y < size.height; ++y)
      for (int x = 0; x < size.width; ++x) {
        const int p = position.ptr<int>(y)[x];
        if (p >= 0) m.ptr<float>(y)[x] = static_cast<float>(p);
      }
    lit += static_cast<double>(b.lit) * b.bits;
    conf += static_cast<double>(b.confident_total);
  }
  out->confident_fraction = lit > 0 ? conf / lit : 0;
  out->ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return Status::Ok();
}

double CodeError(const Labels& l, const cv::Mat& truth_uv, const cv::Mat& truth_mask, long* labelled) {
  double sum = 0;
  long n = 0;
  for (int y = 0; y < l.u.rows; ++y)
    for (int x = 0; x < l.u.cols; ++x) {
      const float u = l.u.ptr<float>(y)[x], v = l.v.ptr<float>(y)[x];
      if (!std::isfinite(u) || !std::isfinite(v) || !truth_mask.ptr<uint8_t>(y)[x]) continue;
      const cv::Vec2f t = truth_uv.ptr<cv::Vec2f>(y)[x];
      if (!std::isfinite(t[0]) || !std::isfinite(t[1])) continue;
      sum += std::hypot(u - t[0], v - t[1]);
      ++n;
    }
  *labelled = n;
  return n > 0 ? sum / n : NAN;
}

// A line chart: one polyline per series, axes with ticks, a legend.
cv::Mat Plot(const std::string& title, const std::string& xlabel, const std::string& ylabel,
             const std::vector<std::pair<std::string, std::vector<cv::Point2d>>>& series) {
  const int W = 720, H = 460, left = 80, right = 130, top = 40, bottom = 60;
  cv::Mat img(H, W, CV_8UC3, cv::Scalar(255, 255, 255));
  double x0 = INFINITY, x1 = -INFINITY, y0 = 0, y1 = -INFINITY;
  for (const auto& s : series)
    for (const auto& p : s.second)
      if (std::isfinite(p.y)) x0 = std::min(x0, p.x), x1 = std::max(x1, p.x), y1 = std::max(y1, p.y);
  if (!std::isfinite(x0)) x0 = 0, x1 = 1, y1 = 1;
  if (x1 <= x0) x1 = x0 + 1;
  if (y1 <= y0) y1 = y0 + 1;
  y1 *= 1.08;
  auto px = [&](cv::Point2d p) {
    return cv::Point(static_cast<int>(left + (p.x - x0) / (x1 - x0) * (W - left - right)),
                     static_cast<int>(H - bottom - (p.y - y0) / (y1 - y0) * (H - top - bottom)));
  };
  const cv::Scalar black(0, 0, 0), grid(225, 225, 225);
  // x ticks at the data's x values when there are few of them (K = 0, 10, …), else at fifths.
  std::vector<double> xticks;
  if (!series.empty())
    for (const auto& p : series[0].second) xticks.push_back(p.x);
  if (xticks.size() < 2 || xticks.size() > 12) {
    xticks.clear();
    for (int k = 0; k <= 5; ++k) xticks.push_back(x0 + (x1 - x0) * k / 5);
  }
  for (int k = 0; k <= 5; ++k) {
    const double yv = y0 + (y1 - y0) * k / 5;
    cv::line(img, px({x0, yv}), px({x1, yv}), grid, 1);
    cv::putText(img, cv::format("%.3g", yv), px({x0, yv}) + cv::Point(-70, 5), cv::FONT_HERSHEY_SIMPLEX, 0.45, black, 1,
                cv::LINE_AA);
  }
  for (double xv : xticks)
    cv::putText(img, cv::format("%.3g", xv), px({xv, y0}) + cv::Point(-12, 20), cv::FONT_HERSHEY_SIMPLEX, 0.45, black, 1,
                cv::LINE_AA);
  cv::rectangle(img, px({x0, y1}), px({x1, y0}), black, 1);
  cv::putText(img, title, cv::Point(left, 25), cv::FONT_HERSHEY_SIMPLEX, 0.6, black, 1, cv::LINE_AA);
  cv::putText(img, xlabel, cv::Point(W / 2 - 60, H - 18), cv::FONT_HERSHEY_SIMPLEX, 0.5, black, 1, cv::LINE_AA);
  cv::putText(img, ylabel, cv::Point(5, top - 8), cv::FONT_HERSHEY_SIMPLEX, 0.45, black, 1, cv::LINE_AA);
  const cv::Scalar colours[] = {{40, 40, 220}, {30, 160, 30}, {200, 90, 20}, {160, 30, 160}};
  for (size_t s = 0; s < series.size(); ++s) {
    const cv::Scalar c = colours[s % 4];
    const auto& pts = series[s].second;
    for (size_t k = 0; k < pts.size(); ++k) {
      if (!std::isfinite(pts[k].y)) continue;
      cv::circle(img, px(pts[k]), 4, c, cv::FILLED, cv::LINE_AA);
      // Earlier series are drawn wider, so that equal curves (M1 = M2) stay visible under each other.
      const int width = 2 + 2 * static_cast<int>(series.size() - 1 - s);
      if (k + 1 < pts.size() && std::isfinite(pts[k + 1].y)) cv::line(img, px(pts[k]), px(pts[k + 1]), c, width, cv::LINE_AA);
    }
    const int ly = top + 20 + 24 * static_cast<int>(s);
    cv::line(img, cv::Point(W - right + 15, ly - 5), cv::Point(W - right + 45, ly - 5), c, 2, cv::LINE_AA);
    cv::putText(img, series[s].first, cv::Point(W - right + 52, ly), cv::FONT_HERSHEY_SIMPLEX, 0.5, black, 1,
                cv::LINE_AA);
  }
  return img;
}

}  // namespace

Status RunGrayCodeStudy(const GrayStudyOptions& options, GrayStudy* study, base::JobContext* job) {
  std::string why;
  if (!options.Check(&why)) return Status::InvalidArgument("Gray-code study: " + why);
  *study = GrayStudy{};
  const int n = options.cameras;
  const cv::Size sensor(options.width, options.height);
  // Clean 16-bit captures of every camera, rendered once; each K degrades them.
  std::vector<std::vector<cv::Mat>> clean(n);
  patterns::PatternSequence seq;
  sim::GroundTruth truth;
  double focal = 0;
  const int steps = static_cast<int>(options.contrast_reductions.size()) + 1;
  if (job && !job->BeginStage("render", n + steps)) return Status::Cancelled();
  for (int c = 0; c < n; ++c) {
    auto sc = sim::PlanesGrayCamera(c, options.baseline_mm, sensor, options.pixel_scale);
    if (!sc.ok()) return sc.status();
    sc->render.noise_sigma = 0;
    sc->render.bit_depth = 16;
    sc->render.seed = options.seed;
    sim::VirtualRig rig(sc->rig, sc->scene, sc->render);
    FRINGE_RETURN_IF_ERROR(rig.RenderSequence(sc->sequence, &clean[c], nullptr));
    if (c == 0) {
      seq = sc->sequence;
      truth = rig.Truth();
      focal = sc->rig.camera.fx;
    }
    if (job && !job->Step()) return Status::Cancelled();
  }
  const cv::Size size = clean[0][0].size();
  // D_true to the farthest camera's baseline.
  const double target = options.baseline_mm * (n - 1);
  std::vector<double> baselines;
  for (int c = 1; c < n; ++c) baselines.push_back(options.baseline_mm * c);
  const cv::Size projector(seq.projector_width, seq.projector_height);

  auto degrade = [&](int c, double k, std::vector<cv::Mat>* frames) {
    sim::DegradeCaptures(clean[c], 65535.0, k, options.noise_sigma,
                         options.seed + static_cast<uint64_t>(std::lround(k * 1000)) * 131 + static_cast<uint64_t>(c) * 7,
                         frames);
  };

  for (double k : options.contrast_reductions) {
    std::vector<CameraBits> bits(n);
    for (int c = 0; c < n; ++c) {
      std::vector<cv::Mat> frames;
      degrade(c, k, &frames);
      FRINGE_RETURN_IF_ERROR(DecodeCamera(frames, seq, options.gray, &bits[c]));
    }
    if (k == options.contrast_reductions.front() && bits[0].ok) study->rho = bits[0].x.rho;
    for (const Method& m : kMethods) {
      decode::GrayCodeOptions o = options.gray;
      o.labeling = m.labeling;
      std::vector<Labels> labels(n);
      for (int c = 0; c < n; ++c) FRINGE_RETURN_IF_ERROR(Label(bits[c], o, size, &labels[c]));
      GrayStudyRow row;
      row.contrast_reduction = k;
      row.method = m.name;
      row.code_error_px = CodeError(labels[0], truth.projector, truth.mask, &row.labelled_pixels);
      row.confident_fraction = labels[0].confident_fraction;
      row.icm_iterations = labels[0].icm_iterations;
      row.ms = labels[0].ms;
      std::vector<cv::Mat> matches;
      for (int c = 1; c < n; ++c) {
        cv::Mat inverse, match;
        decode::InverseMapReport ir;
        decode::MatchReport mr;
        FRINGE_RETURN_IF_ERROR(decode::InverseProjectorMap(labels[c].u, labels[c].v, projector,
                                                           decode::InverseMapOptions{}, &inverse, &ir));
        FRINGE_RETURN_IF_ERROR(decode::MatchThroughProjector(labels[0].u, labels[0].v, inverse, labels[c].u,
                                                             labels[c].v, options.round_trip_px, &match, &mr));
        matches.push_back(match);
      }
      cv::Mat disparity;
      FRINGE_RETURN_IF_ERROR(decode::AverageDisparity(matches, baselines, target, &disparity));
      double sum = 0;
      long recovered = 0;
      for (int y = 0; y < size.height; ++y)
        for (int x = 0; x < size.width; ++x) {
          const float d = disparity.ptr<float>(y)[x];
          const float z = truth.depth.ptr<float>(y)[x];
          if (!std::isfinite(d) || !std::isfinite(z) || !truth.mask.ptr<uint8_t>(y)[x]) continue;
          sum += std::fabs(d - focal * target / z);
          ++recovered;
        }
      row.recovered_pixels = recovered;
      row.disparity_error_px = recovered > 0 ? sum / recovered : NAN;
      study->rows.push_back(row);
    }
    if (job && !job->Step()) return Status::Cancelled();
  }
  // Code error against ξ, camera 0 at one K.
  if (!options.xis.empty()) {
    std::vector<cv::Mat> frames;
    degrade(0, options.xi_contrast_reduction, &frames);
    CameraBits bits;
    FRINGE_RETURN_IF_ERROR(DecodeCamera(frames, seq, options.gray, &bits));
    for (double xi : options.xis) {
      for (const Method& m : kMethods) {
        if (m.labeling != GrayLabeling::kM1 && m.labeling != GrayLabeling::kM2) continue;
        decode::GrayCodeOptions o = options.gray;
        o.labeling = m.labeling;
        o.xi = xi;
        Labels l;
        FRINGE_RETURN_IF_ERROR(Label(bits, o, size, &l));
        long labelled = 0;
        study->xi_rows.push_back({xi, m.name, CodeError(l, truth.projector, truth.mask, &labelled)});
      }
    }
  }
  if (job) job->Step();
  return Status::Ok();
}

Status WriteGrayCodeStudy(const GrayStudy& study, const std::string& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) return Status::IoError(dir + ": cannot create folder: " + ec.message());
  auto num = [](double v) { return std::isfinite(v) ? cv::format("%.6g", v) : std::string("nan"); };
  std::ostringstream r;
  r << "K,method,code_error_px,disparity_error_px,recovered_pixels\n";
  for (const auto& row : study.rows)
    r << num(row.contrast_reduction) << "," << row.method << "," << num(row.code_error_px) << ","
      << num(row.disparity_error_px) << "," << row.recovered_pixels << "\n";
  FRINGE_RETURN_IF_ERROR(base::WriteTextFileAtomically((fs::path(dir) / "results.csv").string(), r.str()));
  std::ostringstream x;
  x << "xi,method,code_error_px\n";
  for (const auto& row : study.xi_rows) x << num(row.xi) << "," << row.method << "," << num(row.code_error_px) << "\n";
  FRINGE_RETURN_IF_ERROR(base::WriteTextFileAtomically((fs::path(dir) / "xi.csv").string(), x.str()));

  using Series = std::vector<std::pair<std::string, std::vector<cv::Point2d>>>;
  auto by_method = [&](auto value) {
    Series s;
    for (const Method& m : kMethods) {
      std::vector<cv::Point2d> pts;
      for (const auto& row : study.rows)
        if (row.method == m.name) pts.emplace_back(row.contrast_reduction, value(row));
      s.emplace_back(m.name, pts);
    }
    return s;
  };
  FRINGE_RETURN_IF_ERROR(WriteImageAtomically(
      (fs::path(dir) / "code_error.png").string(),
      Plot("Mean code error", "contrast reduction K (%)", "projector px",
           by_method([](const GrayStudyRow& r) { return r.code_error_px; }))));
  FRINGE_RETURN_IF_ERROR(WriteImageAtomically(
      (fs::path(dir) / "disparity_error.png").string(),
      Plot("Mean disparity error over recovered pixels", "contrast reduction K (%)", "camera px",
           by_method([](const GrayStudyRow& r) { return r.disparity_error_px; }))));
  FRINGE_RETURN_IF_ERROR(WriteImageAtomically(
      (fs::path(dir) / "recovered_pixels.png").string(),
      Plot("Pixels with a recovered disparity", "contrast reduction K (%)", "pixels",
           by_method([](const GrayStudyRow& r) { return static_cast<double>(r.recovered_pixels); }))));
  // ξ on a log axis; ξ = 0 is drawn one decade left of the smallest positive ξ.
  double smallest = INFINITY;
  for (const auto& row : study.xi_rows)
    if (row.xi > 0) smallest = std::min(smallest, row.xi);
  if (!std::isfinite(smallest)) smallest = 1;
  Series xs;
  for (const char* m : {"M1", "M2"}) {
    std::vector<cv::Point2d> pts;
    for (const auto& row : study.xi_rows)
      if (row.method == m) pts.emplace_back(row.xi > 0 ? std::log10(row.xi) : std::log10(smallest) - 1, row.code_error_px);
    xs.emplace_back(m, pts);
  }
  FRINGE_RETURN_IF_ERROR(WriteImageAtomically(
      (fs::path(dir) / "xi.png").string(),
      Plot("Mean code error against xi", "log10 xi (leftmost: xi = 0)", "projector px", xs)));
  return Status::Ok();
}

}  // namespace fringe::pipeline
