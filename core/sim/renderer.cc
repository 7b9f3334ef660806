#include "core/sim/renderer.h"

#include <cmath>
#include <opencv2/imgproc.hpp>

#include "core/base/check.h"
#include "core/base/parallel.h"

namespace fringe::sim {

using base::Status;

bool RenderOptions::Check(std::string* why) const {
  auto fail = [&](const char* m) {
    if (why) *why = m;
    return false;
  };
  if (supersampling < 1 || supersampling > 8) return fail("supersampling: must be in 1..8");
  if (!(ambient >= 0)) return fail("ambient: must be >= 0");
  if (!(gain > 0)) return fail("gain: must be > 0");
  if (!(gamma > 0)) return fail("gamma: must be > 0");
  if (!(blur_sigma_px >= 0)) return fail("blur_sigma_px: must be >= 0");
  if (!(noise_sigma >= 0)) return fail("noise_sigma: must be >= 0");
  if (!(contrast_reduction >= 0 && contrast_reduction <= 100)) return fail("contrast_reduction: must be in [0, 100] percent");
  if (step_gain.size() > 64) return fail("step_gain: at most 64 steps");
  for (double g : step_gain)
    if (!(g >= 0 && g <= 2)) return fail("step_gain: each gain must be in [0, 2]");
  if (bit_depth != 8 && bit_depth != 16) return fail("bit_depth: must be 8 or 16");
  for (int c = 0; c < 3; ++c)
    for (int p = 0; p < 3; ++p)
      if (!(colour_mixing(c, p) >= 0 && colour_mixing(c, p) <= 4)) return fail("colour_mixing: entries must be in [0, 4]");
  for (int c = 0; c < 3; ++c)
    if (!(colour_mixing(c, c) > 0)) return fail("colour_mixing: the diagonal must be > 0");
  return true;
}

namespace {

// The squared normalized radius up to which the lens's radial distortion r·(1 + k1 r² + k2 r⁴ +
// k3 r⁶) still grows with r (at most r = 10): past it, the polynomial would show far points inside
// the image. Wide cameras see such points lit by an ordinary projector.
double MonotonicRadius2(const geometry::PinholeCamera& c) {
  const double k1 = c.distortion[0], k2 = c.distortion[1], k3 = c.distortion[4];
  for (double r = 0.01; r <= 10; r += 0.01) {
    const double r2 = r * r;
    if (1 + 3 * k1 * r2 + 5 * k2 * r2 * r2 + 7 * k3 * r2 * r2 * r2 <= 0) return r2;
  }
  return 100;
}

}  // namespace

VirtualRig::VirtualRig(geometry::RigCalibration rig, Scene scene, RenderOptions options)
    : rig_(std::move(rig)), scene_(std::move(scene)), options_(options) {
  Init();
}

VirtualRig::VirtualRig(geometry::RigCalibration rig, Scene scene, RenderOptions options,
                       std::shared_ptr<const geometry::CameraModel> camera)
    : rig_(std::move(rig)), scene_(std::move(scene)), options_(options), camera_(std::move(camera)) {
  FRINGE_CHECK_MSG(camera_ != nullptr, "VirtualRig: a camera model is required");
  // The image is the lens's. rig().camera stands for it where a pinhole is asked for (its size;
  // its focal length, scaled with it, for pixel footprints): the scenario need not give one.
  const cv::Size size = camera_->ImageSize();
  if (size != cv::Size(rig_.camera.width, rig_.camera.height)) rig_.camera = rig_.camera.ScaledTo(size.width, size.height);
  Init();
}

void VirtualRig::Init() {
  std::string why;
  FRINGE_CHECK_MSG(options_.Check(&why), why);
  FRINGE_CHECK_MSG(rig_.Check(&why), why);
  projector_center_ = rig_.projector_from_camera.TargetOriginInSource();
  projector_max_radius2_ = MonotonicRadius2(rig_.projector);
  Prepare();
}

bool VirtualRig::TraceSample(double px, double py, Sample* s, Eigen::Vector3f* point,
                             Eigen::Vector2f* uv) const {
  s->u = s->v = NAN;
  s->ambient = s->direct = 0;
  s->colour[0] = s->colour[1] = s->colour[2] = 1.0f;
  *point = Eigen::Vector3f::Constant(NAN);
  *uv = Eigen::Vector2f(NAN, NAN);
  Eigen::Vector3d dir;
  if (camera_) {
    if (!camera_->PixelToRay(Eigen::Vector2d(px, py), &dir)) return false;
  } else {
    Eigen::Vector2d xn;
    if (!rig_.camera.PixelToNormalized(Eigen::Vector2d(px, py), &xn)) return false;
    dir = Eigen::Vector3d(xn.x(), xn.y(), 1.0);
  }
  Hit hit;
  if (!scene_.Intersect(Eigen::Vector3d::Zero(), dir, 1e-6, 1e12, &hit)) return false;
  const Eigen::Vector3d x = hit.t * dir;
  *point = x.cast<float>();
  s->ambient = static_cast<float>(hit.albedo * options_.ambient);
  for (int c = 0; c < 3; ++c) s->colour[c] = hit.colour[c];
  // Lit? In front of the projector, inside its image, facing it and not occluded.
  Eigen::Vector2d p;
  const Eigen::Vector3d x_in_proj = rig_.projector_from_camera * x;
  if (!(x_in_proj.z() > 0) ||
      x_in_proj.head<2>().squaredNorm() > projector_max_radius2_ * x_in_proj.z() * x_in_proj.z())
    return true;  // beyond the lens's reach (there its radial polynomial folds back into the image)
  if (!rig_.projector.Project(x_in_proj, &p)) return true;
  if (p.x() < -0.5 || p.y() < -0.5 || p.x() > rig_.projector.width - 0.5 ||
      p.y() > rig_.projector.height - 0.5)
    return true;
  const Eigen::Vector3d to_proj = projector_center_ - x;
  const double cos_in = hit.normal.dot(to_proj.normalized());
  if (cos_in <= 0) return true;
  Hit blocker;
  const Eigen::Vector3d from_proj = x - projector_center_;  // t = 1 at X
  if (scene_.Intersect(projector_center_, from_proj, 1e-9, 1.0 - 1e-6, &blocker)) return true;
  s->u = static_cast<float>(p.x());
  s->v = static_cast<float>(p.y());
  s->direct = static_cast<float>(hit.albedo * options_.gain * cos_in);
  *uv = p.cast<float>();
  return true;
}

void VirtualRig::Prepare() {
  const int s = options_.supersampling;
  const int w = rig_.camera.width, h = rig_.camera.height;
  samples_.assign(static_cast<size_t>(w) * s * h * s, Sample{NAN, NAN, 0, 0, {1, 1, 1}});
  base::ParallelForRows(h, [&](int r0, int r1) {
    for (int y = r0; y < r1; ++y) {
      for (int x = 0; x < w; ++x) {
        for (int j = 0; j < s; ++j) {
          for (int i = 0; i < s; ++i) {
            const double px = x + (i + 0.5) / s - 0.5, py = y + (j + 0.5) / s - 0.5;
            Eigen::Vector3f point;
            Eigen::Vector2f uv;
            Sample& sm = samples_[(static_cast<size_t>(y) * s + j) * w * s + static_cast<size_t>(x) * s + i];
            TraceSample(px, py, &sm, &point, &uv);
          }
        }
      }
    }
  }, 8);
}

cv::Mat VirtualRig::Finish(const PatternFn& pattern, int index, bool linear, int channel) const {
  const int s = options_.supersampling;
  const int w = rig_.camera.width, h = rig_.camera.height;
  const float full = options_.bit_depth == 8 ? 255.f : 65535.f;
  const float gamma = static_cast<float>(options_.gamma);
  const float keep = static_cast<float>(1.0 - options_.contrast_reduction / 100.0);
  cv::Mat radiance(h, w, CV_32F);
  base::ParallelForRows(h, [&](int r0, int r1) {
    for (int y = r0; y < r1; ++y) {
      float* out = radiance.ptr<float>(y);
      for (int x = 0; x < w; ++x) {
        float sum = 0;
        for (int j = 0; j < s; ++j) {
          const Sample* row = &samples_[(static_cast<size_t>(y) * s + j) * w * s + static_cast<size_t>(x) * s];
          for (int i = 0; i < s; ++i) {
            const Sample& sm = row[i];
            float v = channel >= 0 ? sm.ambient * sm.colour[channel] : sm.ambient;
            if (sm.direct > 0) {
              float value = pattern(sm.u, sm.v, sm.colour);
              if (!linear) {
                value = std::clamp(value, 0.0f, 1.0f);
                if (gamma != 1.0f) value = std::pow(value, gamma);
              }
              if (keep != 1.0f) value = 0.5f + keep * (value - 0.5f);
              v += sm.direct * value;
            }
            sum += v;
          }
        }
        out[x] = full * sum / static_cast<float>(s * s);
      }
    }
  }, 16);
  if (options_.blur_sigma_px > 0) {
    cv::GaussianBlur(radiance, radiance, cv::Size(0, 0), options_.blur_sigma_px);
  }
  if (options_.noise_sigma > 0) {
    cv::Mat noise(h, w, CV_32F);
    cv::RNG rng(options_.seed + static_cast<uint64_t>(index) * 7919u);
    const double sigma = options_.noise_sigma * (options_.bit_depth == 8 ? 1.0 : 257.0);
    rng.fill(noise, cv::RNG::NORMAL, 0.0, sigma);
    radiance += noise;
  }
  cv::Mat out;
  radiance.convertTo(out, options_.bit_depth == 8 ? CV_8U : CV_16U);  // rounds and saturates
  return out;
}

cv::Mat VirtualRig::FinishColour(const std::function<cv::Vec3d(float, float)>& rgb, int index) const {
  const cv::Matx33d& m = options_.colour_mixing;
  const double gamma = options_.gamma;
  auto linear = [&](const cv::Vec3d& v) {
    cv::Vec3d out;
    for (int p = 0; p < 3; ++p) out[p] = std::pow(std::clamp(v[p], 0.0, 1.0), gamma);
    return out;
  };
  std::vector<cv::Mat> bgr(3);
  for (int c = 0; c < 3; ++c) {  // camera R, G, B
    bgr[2 - c] = Finish([&](float u, float v, const float* colour) {
      const cv::Vec3d p = linear(rgb(u, v));
      return static_cast<float>(m(c, 0) * colour[0] * p[0] + m(c, 1) * colour[1] * p[1] + m(c, 2) * colour[2] * p[2]);
    }, 3 * index + c, true, c);
  }
  cv::Mat out;
  cv::merge(bgr, out);
  return out;
}

cv::Mat VirtualRig::RenderFrame(const patterns::PatternSequence& seq, int index) const {
  const patterns::FrameRef f = seq.Frame(index);
  const patterns::PatternGroup& g = seq.groups[f.group];
  const bool vertical = g.direction == patterns::Direction::kVertical;
  const double offset = seq.offset, amplitude = seq.amplitude;
  const int k = f.index;
  if (options_.colour_camera) {
    // A colour camera sees the projector's channels; a grey frame lights all three.
    patterns::PatternGroup one = g;
    one.rgb_packed = false;  // frame by frame (the channel-sequential projector)
    return FinishColour([&](float u, float v) {
      cv::Vec3d rgb = one.EvaluateRgb(k, vertical ? u : v, offset, amplitude, vertical ? v : u);
      for (int p = 0; p < 3; ++p) rgb[p] = seq.Precompensate(rgb[p]);
      return rgb;
    }, index);
  }
  // Distorted patterns: the finest phase-shift set of each direction (the fringes whose phase is
  // measured; coarser sets only give the fringe order).
  double gain = 1.0;
  if (g.type == patterns::GroupType::kPhaseShift && !options_.step_gain.empty()) {
    double finest = g.pitch_px;
    for (const auto& o : seq.groups)
      if (o.type == patterns::GroupType::kPhaseShift && o.direction == g.direction) finest = std::min(finest, o.pitch_px);
    if (g.pitch_px == finest) gain = options_.step_gain[static_cast<size_t>(k) % options_.step_gain.size()];
  }
  return Finish([&](float u, float v, const float*) {
    return static_cast<float>(gain * seq.Precompensate(g.Evaluate(k, vertical ? u : v, offset, amplitude, vertical ? v : u)));
  }, index);
}

cv::Mat VirtualRig::RenderRgbPacked(const patterns::PatternSequence& seq, int group) const {
  FRINGE_CHECK(group >= 0 && group < static_cast<int>(seq.groups.size()));
  const patterns::PatternGroup& g = seq.groups[group];
  FRINGE_CHECK(g.rgb_packed);
  int first = 0;
  for (int i = 0; i < group; ++i) first += seq.groups[i].FrameCount();
  const bool vertical = g.direction == patterns::Direction::kVertical;
  auto rgb = [&](float u, float v) {
    cv::Vec3d c = g.EvaluateRgb(0, vertical ? u : v, seq.offset, seq.amplitude, vertical ? v : u);
    for (int p = 0; p < 3; ++p) c[p] = seq.Precompensate(c[p]);
    return c;
  };
  if (options_.colour_camera) return FinishColour(rgb, first);
  // A mono camera under all three channels at once: their sum (through the diagonal gains).
  const cv::Matx33d& m = options_.colour_mixing;
  return Finish([&](float u, float v, const float* colour) {
    const cv::Vec3d c = rgb(u, v);
    double sum = 0;
    for (int p = 0; p < 3; ++p) sum += m(p, p) * colour[p] * std::pow(std::clamp(c[p], 0.0, 1.0), options_.gamma);
    return static_cast<float>(sum / 3);
  }, first, true);
}

cv::Mat VirtualRig::RenderUniform(double level, int index) const {
  const float v = static_cast<float>(level);
  return Finish([v](float, float, const float*) { return v; }, index);
}

cv::Mat VirtualRig::RenderImage(const cv::Mat& image, int index) const {
  FRINGE_CHECK(!image.empty() && image.channels() == 1);
  cv::Mat f;
  image.convertTo(f, CV_32F, image.depth() == CV_16U ? 1.0 / 65535 : image.depth() == CV_8U ? 1.0 / 255 : 1.0);
  return Finish([&](float u, float v, const float*) {
    const float x = std::clamp(u, 0.0f, static_cast<float>(f.cols - 1));
    const float y = std::clamp(v, 0.0f, static_cast<float>(f.rows - 1));
    const int x0 = std::min(static_cast<int>(x), f.cols - 2 < 0 ? 0 : f.cols - 2);
    const int y0 = std::min(static_cast<int>(y), f.rows - 2 < 0 ? 0 : f.rows - 2);
    const int x1 = std::min(x0 + 1, f.cols - 1), y1 = std::min(y0 + 1, f.rows - 1);
    const float ax = x - x0, ay = y - y0;
    const float* r0 = f.ptr<float>(y0);
    const float* r1 = f.ptr<float>(y1);
    return (1 - ay) * ((1 - ax) * r0[x0] + ax * r0[x1]) + ay * ((1 - ax) * r1[x0] + ax * r1[x1]);
  }, index);
}

Status VirtualRig::RenderSequence(const patterns::PatternSequence& seq, std::vector<cv::Mat>* frames,
                                  base::JobContext* job) const {
  frames->clear();
  const int n = seq.FrameCount();
  if (job && !job->BeginStage("render", n)) return Status::Cancelled();
  for (int i = 0; i < n; ++i) {
    frames->push_back(RenderFrame(seq, i));
    if (job && !job->Step()) return Status::Cancelled();
  }
  return Status::Ok();
}

void DegradeCaptures(const std::vector<cv::Mat>& frames, double full_scale, double contrast_reduction_percent,
                     double noise_sigma, uint64_t seed, std::vector<cv::Mat>* out) {
  out->assign(frames.size(), cv::Mat());
  if (frames.empty()) return;
  const cv::Size size = frames[0].size();
  const double to8 = 255.0 / full_scale;
  cv::Mat mean(size, CV_32F, cv::Scalar(0));
  for (const cv::Mat& f : frames) {
    cv::Mat g;
    f.convertTo(g, CV_32F, to8 / static_cast<double>(frames.size()));
    mean += g;
  }
  const double keep = 1.0 - contrast_reduction_percent / 100.0;
  base::ParallelForRows(static_cast<int>(frames.size()), [&](int k0, int k1) {
   for (int k = k0; k < k1; ++k) {
    cv::Mat g;
    frames[k].convertTo(g, CV_32F, to8);
    g = mean + keep * (g - mean);
    if (noise_sigma > 0) {
      cv::Mat noise(size, CV_32F);
      cv::RNG rng(seed + static_cast<uint64_t>(k) * 7919u);
      rng.fill(noise, cv::RNG::NORMAL, 0.0, noise_sigma);
      g += noise;
    }
    g.convertTo((*out)[k], CV_8U);  // rounds and saturates
   }
  }, 1);
}

GroundTruth VirtualRig::Truth() const {
  const int w = rig_.camera.width, h = rig_.camera.height;
  GroundTruth t;
  t.depth.create(h, w, CV_32F);
  t.points.create(h, w, CV_32FC3);
  t.projector.create(h, w, CV_32FC2);
  t.mask.create(h, w, CV_8U);
  t.albedo.create(h, w, CV_32F);
  t.colour.create(h, w, CV_32FC3);
  base::ParallelForRows(h, [&](int r0, int r1) {
    for (int y = r0; y < r1; ++y) {
      for (int x = 0; x < w; ++x) {
        Sample s;
        Eigen::Vector3f point;
        Eigen::Vector2f uv;
        TraceSample(x, y, &s, &point, &uv);
        t.depth.ptr<float>(y)[x] = point.z();
        t.points.ptr<cv::Vec3f>(y)[x] = cv::Vec3f(point.x(), point.y(), point.z());
        t.projector.ptr<cv::Vec2f>(y)[x] = cv::Vec2f(uv.x(), uv.y());
        // Fully lit: the centre and every supersample see the projector (a pixel straddling a
        // shadow or the projector's border mixes lit and unlit light and has no exact truth).
        bool lit = std::isfinite(uv.x());
        const int ss = options_.supersampling;
        for (int j = 0; j < ss && lit; ++j) {
          const Sample* row = &samples_[(static_cast<size_t>(y) * ss + j) * w * ss + static_cast<size_t>(x) * ss];
          for (int i = 0; i < ss; ++i) lit = lit && row[i].direct > 0;
        }
        t.mask.ptr<uint8_t>(y)[x] = lit ? 255 : 0;
        const float a = options_.ambient > 0 ? s.ambient / static_cast<float>(options_.ambient) : 0.f;
        t.albedo.ptr<float>(y)[x] = a;
        t.colour.ptr<cv::Vec3f>(y)[x] = cv::Vec3f(a * s.colour[0], a * s.colour[1], a * s.colour[2]);
      }
    }
  }, 16);
  return t;
}

}  // namespace fringe::sim
