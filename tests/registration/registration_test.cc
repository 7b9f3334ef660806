// Multi-view registration on the views-relief scenario (phase_shifting.md §11): poses against the
// truth, the merged model against the true surface, and the bad-input cases.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "core/pipeline/scan.h"
#include "core/registration/poses_io.h"
#include "core/registration/registration.h"
#include "core/sim/presets.h"
#include "core/sim/renderer.h"

namespace fringe::registration {
namespace {
namespace fs = std::filesystem;

struct Views {
  sim::MultiViewScenario scenario;
  std::vector<ScanView> scans;
};

// Four views at half resolution (640×512 cameras), each reconstructed in its own frame.
const Views& ReliefViews() {
  static const Views* views = [] {
    auto* v = new Views;
    auto mv = sim::MakeMultiViewPreset("views-relief", 4, 0.5);
    EXPECT_TRUE(mv.ok()) << mv.status().ToString();
    v->scenario = *mv;
    for (size_t i = 0; i < mv->views.size(); ++i) {
      const sim::Scenario& s = mv->views[i];
      sim::VirtualRig rig(s.rig, s.scene, s.render);
      std::vector<cv::Mat> frames;
      for (int f = 0; f < s.sequence.FrameCount(); ++f) frames.push_back(rig.RenderFrame(s.sequence, f));
      pipeline::ScanOptions opt;
      opt.make_mesh = false;
      pipeline::ScanResult r;
      EXPECT_TRUE(pipeline::ProcessCaptures(frames, s.sequence, s.rig, opt, nullptr, &r).ok());
      v->scans.push_back({mv->view_names[i], r.cloud});
    }
    return v;
  }();
  return *views;
}

// Normal distance of points (view 0's frame) to the true surface, by casting view 0's camera rays.
double SurfaceRms(const sim::Scene& scene, const std::vector<Eigen::Vector3f>& points) {
  double ss = 0;
  size_t n = 0;
  for (const auto& p : points) {
    if (!geometry::PointCloud::IsValid(p)) continue;
    const Eigen::Vector3d d = p.cast<double>().normalized();
    sim::Hit hit;
    if (!scene.Intersect(Eigen::Vector3d::Zero(), d, 1, 1e4, &hit)) continue;
    const double e = (p.cast<double>().norm() - hit.t) * std::abs(d.dot(hit.normal));
    if (std::abs(e) > 2) continue;  // beyond an occlusion edge: not this surface
    ss += e * e;
    ++n;
  }
  return n ? std::sqrt(ss / n) : INFINITY;
}

void ExpectPosesNearTruth(const RegistrationResult& r, const sim::MultiViewScenario& truth, double mm, double deg) {
  ASSERT_LE(r.views.size(), truth.world_from_view.size());
  for (size_t i = 0; i < r.views.size(); ++i) {
    SCOPED_TRACE(r.views[i].name);
    ASSERT_TRUE(r.views[i].registered) << r.views[i].reason;
    const geometry::Rigid3 err = truth.world_from_view[i].Inverse() * r.views[i].world_from_view;
    EXPECT_LT((r.views[i].world_from_view.translation - truth.world_from_view[i].translation).norm(), mm);
    EXPECT_LT(RotationAngleDeg(err.rotation), deg);
  }
}

TEST(Registration, PhasePairsRecoverThePosesAndTheMergeKeepsTheAccuracy) {
  const Views& v = ReliefViews();
  RegistrationOptions opt;
  opt.method = Method::kPhase;
  auto r = RegisterViews(v.scans, opt);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  // Measured 0.004–0.02 mm and ≤ 0.003° at this resolution; the bound is 0.1 mm / 0.05°.
  ExpectPosesNearTruth(*r, v.scenario, 0.1, 0.05);
  EXPECT_EQ(r->edges.size(), 6u);  // every pair of the four views overlaps
  for (const auto& view : r->views) EXPECT_LT(view.rms_mm, 0.5) << view.name;

  auto merged = MergeViews(v.scans, r->views);
  ASSERT_TRUE(merged.ok()) << merged.status().ToString();
  const sim::Scene& scene = v.scenario.views[0].scene;
  const double single = SurfaceRms(scene, v.scans[0].cloud.points);
  const double together = SurfaceRms(scene, merged->points.points);
  EXPECT_LT(together, 1.2 * single) << "single view " << single << " mm";
  EXPECT_LT(merged->points.size(), merged->input_points / 2);  // de-duplicated

  // The Poisson option: a closed-over surface trimmed to the data, close to the true surface.
  MergeOptions poisson;
  poisson.poisson = true;
  poisson.poisson_depth = 7;  // 1.4 mm cells over the relief's 180 mm
  auto surface = MergeViews(v.scans, r->views, poisson);
  ASSERT_TRUE(surface.ok()) << surface.status().ToString();
  EXPECT_GT(surface->surface.faces.size(), 5000u);
  const double surface_rms = SurfaceRms(scene, surface->surface.vertices.points);
  std::printf("merged %zu of %zu points: %.4f mm (view 0 alone %.4f mm); Poisson depth 7: %zu faces, vertices %.4f mm\n",
              merged->points.size(), merged->input_points, together, single, surface->surface.faces.size(), surface_rms);
  EXPECT_LT(surface_rms, 0.5) << "Poisson vertices vs the true surface";
}

TEST(Registration, FeaturesThenIcpRecoverThePosesWithoutPhase) {
  const Views& v = ReliefViews();
  std::vector<ScanView> scans(v.scans.begin(), v.scans.begin() + 3);  // three views: three pairs
  for (auto& s : scans) s.cloud.projector.clear();  // arbitrary scans: no projector coordinates
  RegistrationOptions opt;
  opt.method = Method::kFeatures;
  auto r = RegisterViews(scans, opt);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  ExpectPosesNearTruth(*r, v.scenario, 0.5, 0.2);
}

TEST(Registration, AViewThatDoesNotOverlapStaysUnregistered) {
  const Views& v = ReliefViews();
  std::vector<ScanView> scans(v.scans.begin(), v.scans.begin() + 2);
  // A third scan of something else: a hemisphere (r = 60 mm) lit by other projector pixels.
  ScanView other;
  other.name = "elsewhere";
  for (int i = 0; i < 200; ++i) {
    for (int k = 0; k < 400; ++k) {
      const double polar = 0.5 * M_PI * i / 200, azimuth = 2 * M_PI * k / 400;
      const Eigen::Vector3d n(std::sin(polar) * std::cos(azimuth), std::sin(polar) * std::sin(azimuth), -std::cos(polar));
      other.cloud.points.push_back((Eigen::Vector3d(0, 0, 520) + 60 * n).cast<float>());
      other.cloud.normals.push_back(n.cast<float>());
      other.cloud.projector.push_back(Eigen::Vector2f(3000 + k, 3000 + i));
    }
  }
  other.cloud.width = static_cast<int>(other.cloud.points.size());
  other.cloud.height = 1;
  scans.push_back(other);
  for (Method m : {Method::kPhase, Method::kFeatures}) {
    SCOPED_TRACE(MethodName(m));
    RegistrationOptions opt;
    opt.method = m;
    auto r = RegisterViews(scans, opt);
    ASSERT_TRUE(r.ok()) << r.status().ToString();
    EXPECT_TRUE(r->views[1].registered);
    EXPECT_FALSE(r->views[2].registered);
    EXPECT_NE(r->views[2].reason.find("too little overlap"), std::string::npos) << r->views[2].reason;
    auto merged = MergeViews(scans, r->views);
    ASSERT_TRUE(merged.ok());
    EXPECT_LT(merged->input_points, scans[0].cloud.CountValid() + scans[1].cloud.CountValid() + 1);  // left out of the model
  }
}

TEST(Registration, BadInputIsReportedNamingTheScan) {
  const Views& v = ReliefViews();
  // One scan.
  EXPECT_EQ(RegisterViews({v.scans[0]}).status().code(), base::StatusCode::kBadInput);
  // Different units: the second scan in metres.
  std::vector<ScanView> metres = {v.scans[0], v.scans[1]};
  for (auto& p : metres[1].cloud.points) p *= 0.001f;
  auto units = RegisterViews(metres);
  ASSERT_FALSE(units.ok());
  EXPECT_NE(units.status().message().find("units"), std::string::npos) << units.status().ToString();
  EXPECT_NE(units.status().message().find(v.scans[1].name), std::string::npos);
  // Phase without projector coordinates.
  std::vector<ScanView> plain = {v.scans[0], v.scans[1]};
  plain[1].cloud.projector.clear();
  auto phase = RegisterViews(plain);
  ASSERT_FALSE(phase.ok());
  EXPECT_NE(phase.status().message().find("proj_u"), std::string::npos) << phase.status().ToString();
  // Projector coordinates no projector has (a corrupt file): refused before any grid is built.
  std::vector<ScanView> wide = {v.scans[0], v.scans[1]};
  for (auto& q : wide[1].cloud.projector)
    if (q.allFinite()) { q.x() = 60000; break; }
  auto spread = RegisterViews(wide);
  ASSERT_FALSE(spread.ok());
  EXPECT_NE(spread.status().message().find("not one projector"), std::string::npos) << spread.status().ToString();
  // A scan without points.
  std::vector<ScanView> empty = {v.scans[0], {"empty", {}}};
  EXPECT_EQ(RegisterViews(empty).status().code(), base::StatusCode::kBadInput);
}

TEST(PosesIo, RoundTripAndMalformedFiles) {
  const fs::path dir = fs::temp_directory_path() / ("fringe_poses_test_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  geometry::Rigid3 t = geometry::Rigid3::LookAt(Eigen::Vector3d(10, 20, -500), Eigen::Vector3d::Zero());
  ASSERT_TRUE(WritePoses((dir / "p.json").string(), {{"a", true, t, {}}, {"b", false, {}, {}}}).ok());
  auto back = ReadPoses((dir / "p.json").string());
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  ASSERT_EQ(back->size(), 2u);
  EXPECT_TRUE(((*back)[0].world_from_view.rotation - t.rotation).norm() < 1e-12);
  EXPECT_TRUE(((*back)[0].world_from_view.translation - t.translation).norm() < 1e-12);
  EXPECT_FALSE((*back)[1].registered);
  auto bad = [&](const std::string& text, const std::string& expect) {
    std::ofstream((dir / "bad.json").string()) << text;
    auto r = ReadPoses((dir / "bad.json").string());
    ASSERT_FALSE(r.ok()) << text;
    EXPECT_NE(r.status().message().find(expect), std::string::npos) << r.status().ToString();
  };
  bad("{\"views\": [{\"name\": \"a\", \"rotation\": [[1,0],[0,1]], \"translation\": [0,0,0]}]}", "3 rows");
  bad("{\"views\": [{\"name\": \"a\", \"rotation\": [[2,0,0],[0,1,0],[0,0,1]], \"translation\": [0,0,0]}]}", "not a rotation");
  bad("{\"views\": [{\"name\": \"a\", \"rotation\": [[1,0,0],[0,1,0],[0,0,1]], \"translation\": [0,0]}]}", "translation");
  bad("{\"views\": [{\"rotation\": []}]}", "name");
  bad("not json", "not JSON");
  fs::remove_all(dir);
}

}  // namespace
}  // namespace fringe::registration
