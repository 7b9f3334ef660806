// Google Benchmark counterparts of `fringe bench`: the same rendered 1280x1024 input (plane500),
// our kernels next to OpenCV's PSP on the same frames.
#include <benchmark/benchmark.h>

#include <array>
#include <opencv2/calib3d.hpp>
#include <random>

#include "core/base/memory.h"
#include "core/calib/board.h"
#include "core/decode/phase.h"
#include "core/decode/spatial_unwrap.h"
#include "core/decode/unwrap.h"
#include "core/pipeline/scan.h"
#include "core/pipeline/virtual_calibration.h"
#include "core/sim/presets.h"

#ifdef FRINGE_HAVE_CV_STRUCTURED_LIGHT
#include <opencv2/structured_light/sinusoidalpattern.hpp>
#endif
#ifdef FRINGE_HAVE_CV_PHASE_UNWRAPPING
#include <opencv2/phase_unwrapping/histogramphaseunwrapping.hpp>
#endif

namespace {

using namespace fringe;

struct Input {
  sim::Scenario scenario;
  std::vector<cv::Mat> frames;
};

const Input& GetInput() {
  static const Input input = [] {
    Input in;
    in.scenario = *sim::MakePreset("plane500");
    sim::VirtualRig rig(in.scenario.rig, in.scenario.scene, in.scenario.render);
    (void)rig.RenderSequence(in.scenario.sequence, &in.frames);
    return in;
  }();
  return input;
}

void BM_WrappedPhase3Step(benchmark::State& state) {
  const auto& in = GetInput();
  const std::vector<cv::Mat> fine(in.frames.begin(), in.frames.begin() + 3);
  decode::PhaseOptions o;
  o.all_maps = state.range(0) != 0;
  decode::PhaseMaps m;
  for (auto _ : state) benchmark::DoNotOptimize(decode::ComputeWrappedPhase(fine, decode::UniformShifts(3), o, &m));
}
BENCHMARK(BM_WrappedPhase3Step)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

#ifdef FRINGE_HAVE_CV_STRUCTURED_LIGHT
void BM_OpenCvPspComputePhaseMap(benchmark::State& state) {
  const auto& in = GetInput();
  const std::vector<cv::Mat> fine(in.frames.begin(), in.frames.begin() + 3);
  auto params = cv::makePtr<cv::structured_light::SinusoidalPattern::Params>();
  params->width = 1024;
  params->height = 768;
  params->nbrOfPeriods = 16;
  params->methodId = cv::structured_light::PSP;
  auto psp = cv::structured_light::SinusoidalPattern::create(params);
  cv::Mat wrapped, shadow;
  for (auto _ : state) psp->computePhaseMap(fine, wrapped, shadow);
}
BENCHMARK(BM_OpenCvPspComputePhaseMap)->Unit(benchmark::kMillisecond)->UseRealTime();
#endif

void BM_TemporalUnwrap(benchmark::State& state) {
  const auto& in = GetInput();
  decode::PhaseMaps fine, coarse;
  (void)decode::ComputeWrappedPhase({in.frames[0], in.frames[1], in.frames[2]}, decode::UniformShifts(3), {}, &fine);
  (void)decode::ComputeWrappedPhase({in.frames[3], in.frames[4], in.frames[5]}, decode::UniformShifts(3), {}, &coarse);
  cv::Mat abs;
  for (auto _ : state) decode::UnwrapTemporal(coarse.phase, 16.0, fine.phase, 1.2, &abs);
}
BENCHMARK(BM_TemporalUnwrap)->Unit(benchmark::kMillisecond)->UseRealTime();

cv::Mat FineWrapped() {
  const auto& in = GetInput();
  decode::PhaseMaps fine;
  (void)decode::ComputeWrappedPhase({in.frames[0], in.frames[1], in.frames[2]}, decode::UniformShifts(3), {}, &fine);
  return fine.phase;
}

void BM_QualityUnwrap(benchmark::State& state) {
  const cv::Mat wrapped = FineWrapped();
  decode::SpatialUnwrapResult r;
  for (auto _ : state) benchmark::DoNotOptimize(decode::UnwrapSpatial(wrapped, {}, {}, &r));
}
BENCHMARK(BM_QualityUnwrap)->Unit(benchmark::kMillisecond)->UseRealTime();

#ifdef FRINGE_HAVE_CV_PHASE_UNWRAPPING
void BM_OpenCvHistogramPhaseUnwrapping(benchmark::State& state) {
  const cv::Mat centred = FineWrapped() - CV_PI;  // its convention: [−π, π)
  cv::phase_unwrapping::HistogramPhaseUnwrapping::Params p;
  p.width = centred.cols;
  p.height = centred.rows;
  auto hist = cv::phase_unwrapping::HistogramPhaseUnwrapping::create(p);
  cv::Mat out;
  for (auto _ : state) hist->unwrapPhaseMap(centred, out);
}
BENCHMARK(BM_OpenCvHistogramPhaseUnwrapping)->Unit(benchmark::kMillisecond)->UseRealTime();
#endif

void BM_Triangulate(benchmark::State& state) {
  const auto& in = GetInput();
  decode::DecodeResult dec;
  (void)decode::DecodeSequence(in.scenario.sequence, in.frames, {}, &dec);
  auto tri = reconstruct::Triangulator::Create(in.scenario.rig, {});
  geometry::PointCloud cloud;
  for (auto _ : state) benchmark::DoNotOptimize((*tri)->Triangulate(dec, &cloud));
}
BENCHMARK(BM_Triangulate)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_FullScanToMesh(benchmark::State& state) {
  const auto& in = GetInput();
  pipeline::ScanOptions opt;
  auto tri = reconstruct::Triangulator::Create(in.scenario.rig, opt.triangulation);
  pipeline::ScanResult r;
  for (auto _ : state)
    benchmark::DoNotOptimize(pipeline::ProcessCaptures(in.frames, in.scenario.sequence, in.scenario.rig, opt,
                                                       nullptr, &r, *tri));
  state.counters["points"] = static_cast<double>(r.points);
}
BENCHMARK(BM_FullScanToMesh)->Unit(benchmark::kMillisecond)->UseRealTime();

// The calibration wizard's live search against the full one, on a rendered 1280x1024 board image
// (the virtual rig, a 9x6 board at a random pose) — arg 0 — and on a frame without a board — arg 1.
// The peer: OpenCV's classic detector with its fast check, what OpenCV's interactive calibration
// shows live.
const cv::Mat& BoardFrame(int which) {
  static const std::array<cv::Mat, 2> frames = [] {
    const calib::BoardSpec board = *calib::BoardSpec::Parse("chessboard:9x6:25mm");
    const geometry::RigCalibration rig = pipeline::DistortedStandardRig();
    std::mt19937 rng(2);
    const auto pose = pipeline::RandomBoardPoses(board, rig, 1, {}, &rng);
    auto scene = pipeline::BoardScene(board, pose.at(0), board.square_mm);
    sim::VirtualRig vr(rig, *scene, sim::RenderOptions{});
    cv::Mat empty(rig.camera.height, rig.camera.width, CV_8U);
    cv::randn(empty, 90, 3);
    return std::array<cv::Mat, 2>{vr.RenderUniform(1.0, 0), empty};
  }();
  return frames[which];
}

void BM_DetectBoard(benchmark::State& state, bool quick) {
  const calib::BoardSpec board = *calib::BoardSpec::Parse("chessboard:9x6:25mm");
  const cv::Mat& frame = BoardFrame(static_cast<int>(state.range(0)));
  calib::DetectionOptions o;
  o.quick = quick;
  bool found = false;
  for (auto _ : state) benchmark::DoNotOptimize(found = calib::DetectBoard(frame, board, o).ok());
  state.counters["found"] = found;
}
BENCHMARK_CAPTURE(BM_DetectBoard, quick, true)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_DetectBoard, full, false)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_OpenCvFindChessboardCornersFastCheck(benchmark::State& state) {
  const cv::Mat& frame = BoardFrame(static_cast<int>(state.range(0)));
  std::vector<cv::Point2f> corners;
  bool found = false;
  for (auto _ : state)
    benchmark::DoNotOptimize(found = cv::findChessboardCorners(
        frame, cv::Size(9, 6), corners, cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE | cv::CALIB_CB_FAST_CHECK));
  state.counters["found"] = found;
}
BENCHMARK(BM_OpenCvFindChessboardCornersFastCheck)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

int main(int argc, char** argv) {
  fringe::base::TuneAllocatorForLargeImages();
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
