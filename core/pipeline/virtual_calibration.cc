#include "core/pipeline/virtual_calibration.h"

#include <Eigen/Geometry>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "core/base/atomic_file.h"
#include "core/pipeline/maps_io.h"
#include "core/sim/renderer.h"

namespace fringe::pipeline {
namespace fs = std::filesystem;
using base::Status;

std::vector<geometry::Rigid3> RandomBoardPoses(const calib::BoardSpec& board, const geometry::RigCalibration& rig,
                                               int n, const BoardPoseOptions& o, std::mt19937* rng) {
  std::uniform_real_distribution<double> unit(0, 1);
  const auto object = board.ObjectPoints();
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  for (const auto& p : object) centre += p / static_cast<double>(object.size());
  // The whole printed board (squares + a one-square white margin) must be in view, not only the
  // corners: detectors need the outer squares.
  const Eigen::Vector2d size = board.SizeMm();
  const Eigen::Vector3d first = board.type == calib::BoardType::kCharuco
                                    ? Eigen::Vector3d::Zero()
                                    : Eigen::Vector3d(-board.square_mm, -board.square_mm, 0);
  const Eigen::Vector2d lo = first.head<2>() - Eigen::Vector2d::Constant(board.square_mm);
  const Eigen::Vector2d hi = first.head<2>() + size + Eigen::Vector2d::Constant(board.square_mm);
  std::vector<Eigen::Vector3d> outline = object;
  for (int i = 0; i <= 4; ++i) {  // the margin's edges, sampled (distortion bends them)
    const double tx = lo.x() + i / 4.0 * (hi.x() - lo.x()), ty = lo.y() + i / 4.0 * (hi.y() - lo.y());
    for (const Eigen::Vector3d& q : {Eigen::Vector3d(tx, lo.y(), 0), Eigen::Vector3d(tx, hi.y(), 0),
                                     Eigen::Vector3d(lo.x(), ty, 0), Eigen::Vector3d(hi.x(), ty, 0)})
      outline.push_back(q);
  }
  const auto& cam = rig.camera;
  const auto& proj = rig.projector;
  auto inside = [&](const Eigen::Vector2d& p, const geometry::PinholeCamera& d) {
    return p.x() >= o.border_px && p.y() >= o.border_px && p.x() <= d.width - 1 - o.border_px &&
           p.y() <= d.height - 1 - o.border_px;
  };
  // Aim between the two devices' optical axes, where both see the board.
  const Eigen::Vector3d aim = 0.5 * rig.projector_from_camera.TargetOriginInSource();
  std::vector<geometry::Rigid3> poses;
  for (int attempt = 0; attempt < 20000 && static_cast<int>(poses.size()) < n; ++attempt) {
    const double tilt = (o.min_tilt_deg + (o.max_tilt_deg - o.min_tilt_deg) * unit(*rng)) * M_PI / 180;
    const double axis = 2 * M_PI * unit(*rng);
    const double spin = (2 * unit(*rng) - 1) * o.max_spin_deg * M_PI / 180;
    const Eigen::Matrix3d r = (Eigen::AngleAxisd(tilt, Eigen::Vector3d(std::cos(axis), std::sin(axis), 0)) *
                               Eigen::AngleAxisd(spin, Eigen::Vector3d::UnitZ()))
                                  .toRotationMatrix();
    const double z = o.min_distance_mm + (o.max_distance_mm - o.min_distance_mm) * unit(*rng);
    const Eigen::Vector3d where(aim.x() + (2 * unit(*rng) - 1) * 0.2 * z, (2 * unit(*rng) - 1) * 0.15 * z, z);
    const geometry::Rigid3 pose(r, where - r * centre);
    bool ok = true;
    for (const auto& p : outline) {
      Eigen::Vector2d a, b;
      const Eigen::Vector3d in_cam = pose * p;
      if (!cam.Project(in_cam, &a) || !proj.Project(rig.projector_from_camera * in_cam, &b) || !inside(a, cam) ||
          !inside(b, proj)) {
        ok = false;
        break;
      }
    }
    if (ok) poses.push_back(pose);
  }
  return poses;
}

base::StatusOr<sim::Scene> BoardScene(const calib::BoardSpec& board, const geometry::Rigid3& camera_from_board,
                                      double margin_mm) {
  if (board.type != calib::BoardType::kChessboard)
    return Status::Unsupported("the virtual scanner renders chessboards only (got " + board.ToString() + ")");
  sim::Scene scene;
  sim::PlaneObject wall;
  wall.center = Eigen::Vector3d(0, 0, 900);
  wall.albedo = 0.25;
  wall.background = true;
  scene.planes.push_back(wall);
  // (cols + 1) x (rows + 1) squares; inner corner (0, 0) is the board frame's origin.
  sim::PlaneObject p;
  const Eigen::Vector3d centre_in_board((board.cols - 1) * 0.5 * board.square_mm, (board.rows - 1) * 0.5 * board.square_mm, 0);
  p.center = camera_from_board * centre_in_board;
  p.axis_u = camera_from_board.rotation.col(0);
  p.axis_v = camera_from_board.rotation.col(1);
  p.half_u = 0.5 * (board.cols + 1) * board.square_mm + margin_mm;
  p.half_v = 0.5 * (board.rows + 1) * board.square_mm + margin_mm;
  p.albedo = 0.85;
  p.checker_mm = board.square_mm;
  p.checker_albedo = 0.08;
  p.checker_cols = board.cols + 1;
  p.checker_rows = board.rows + 1;
  scene.planes.push_back(p);
  return scene;
}

geometry::RigCalibration DistortedStandardRig() {
  geometry::RigCalibration rig = sim::StandardRig();
  rig.projector.distortion = {0.04, -0.02, 0, 0, 0};
  return rig;
}

geometry::EquidistantFisheye VirtualFisheye() { return sim::VirtualFisheyeLens(); }

sim::RenderOptions RoomLight(sim::RenderOptions options) {
  options.ambient = 0.85;
  options.gain = 0.1;
  return options;
}

patterns::PatternSequence CalibrationSequence(int w, int h) {
  patterns::PatternSequence s =
      patterns::PatternSequence::MultiFrequency(w, h, patterns::Direction::kVertical, {w / 16.0, double(w)}, 3);
  s.AddMultiFrequency(patterns::Direction::kHorizontal, {h / 16.0, double(h)}, 3);
  s.NameFiles();
  return s;
}

base::Status WriteVirtualCalibrationSet(const std::string& dir, const VirtualCalibrationSet& set,
                                        base::JobContext* job) {
  std::string why;
  if (!set.board.Check(&why)) return Status::InvalidArgument("board: " + why);
  if (!set.render.Check(&why)) return Status::InvalidArgument("render: " + why);
  if (set.views < 1 || set.views > 100) return Status::InvalidArgument("views must be in [1, 100]");
  std::mt19937 rng(static_cast<uint32_t>(set.seed));
  const auto poses = RandomBoardPoses(set.board, set.rig, set.views, set.poses, &rng);
  if (static_cast<int>(poses.size()) < set.views) {
    return Status::InvalidArgument("only " + std::to_string(poses.size()) + " of " + std::to_string(set.views) +
                                   " board poses fit in both devices' views: use a smaller board");
  }
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) return Status::IoError(dir + ": cannot create folder: " + ec.message());
  const patterns::PatternSequence seq = CalibrationSequence(set.rig.projector.width, set.rig.projector.height);
  const int per_view = 1 + (set.fringes ? seq.FrameCount() : 0);
  if (job) {
    job->SetPlan({{"render", 1}});
    if (!job->BeginStage("render", set.views * per_view, "rendering board views")) return Status::Cancelled();
  }
  nlohmann::json pose_json = nlohmann::json::array();
  for (int v = 0; v < set.views; ++v) {
    auto scene = BoardScene(set.board, poses[v], set.board.square_mm);
    if (!scene.ok()) return scene.status();
    sim::RenderOptions ro = set.render;
    ro.seed = set.render.seed + 1000 * static_cast<uint64_t>(v);
    sim::VirtualRig rig(set.rig, *scene, ro);
    char name[32];
    std::snprintf(name, sizeof(name), "board_%02d.png", v);
    FRINGE_RETURN_IF_ERROR(WriteImageAtomically((fs::path(dir) / name).string(), rig.RenderUniform(1.0, 0)));
    if (job && !job->Step(name)) return Status::Cancelled();
    if (set.fringes) {
      std::snprintf(name, sizeof(name), "view_%02d", v);
      const fs::path vd = fs::path(dir) / name;
      fs::create_directories(vd, ec);
      if (ec) return Status::IoError(vd.string() + ": cannot create folder: " + ec.message());
      int frame = 0;
      for (const auto& g : seq.groups)
        for (const auto& file : g.files) {
          FRINGE_RETURN_IF_ERROR(WriteImageAtomically((vd / file).string(), rig.RenderFrame(seq, frame++)));
          if (job && !job->Step(file)) return Status::Cancelled();
        }
      FRINGE_RETURN_IF_ERROR(seq.Save((vd / "sequence.json").string()));
    }
    nlohmann::json r = nlohmann::json::array();
    for (int i = 0; i < 3; ++i) r.push_back({poses[v].rotation(i, 0), poses[v].rotation(i, 1), poses[v].rotation(i, 2)});
    pose_json.push_back({{"camera_from_board",
                          {{"rotation", r},
                           {"translation", {poses[v].translation(0), poses[v].translation(1), poses[v].translation(2)}}}}});
  }
  FRINGE_RETURN_IF_ERROR(geometry::WriteRigCalibration((fs::path(dir) / "calibration.yaml").string(), set.rig));
  const std::string text = nlohmann::json({{"board", set.board.ToString()}, {"views", pose_json}}).dump(1);
  return base::WriteTextFileAtomically((fs::path(dir) / "poses.json").string(), text);
}

}  // namespace fringe::pipeline
