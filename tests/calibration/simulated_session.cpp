#include "simulated_session.h"

#include <cmath>

#include <Eigen/Geometry>

#include "pipescan/calibration/board_detector.h"
#include "pipescan/calibration/board_pose_generator.h"

namespace pipescan::testing {

using calibration::BoardPoseOptions;
using calibration::BoardViewRenderer;
using calibration::CameraRole;
using calibration::PosedCamera;

geometry::Rig productLikeRig() {
  geometry::Rig rig;
  geometry::CameraModel& left = rig.left;
  left.widthPx = 1280;
  left.heightPx = 720;
  left.fx = 561.2;
  left.fy = 560.6;
  left.cx = 643.5;
  left.cy = 356.8;
  left.distortion = {-0.12, 0.02, 0.0006, -0.0004, -0.002};
  geometry::CameraModel& right = rig.right;
  right = left;
  right.fx = 559.1;
  right.fy = 558.8;
  right.cx = 636.2;
  right.cy = 362.4;
  right.distortion = {-0.118, 0.019, -0.0003, 0.0005, -0.0018};
  geometry::CameraModel& rgb = rig.rgb;
  rgb.widthPx = 960;
  rgb.heightPx = 540;
  rgb.fx = 620.0;
  rgb.fy = 619.5;
  rgb.cx = 482.0;
  rgb.cy = 268.0;
  rgb.distortion = {-0.05, 0.01, 0.0002, -0.0001, 0.0};
  rig.rightFromLeft.rotation = geometry::rotationFromYawPitchRoll(-0.6, 0.25, 0.15);
  rig.rightFromLeft.translation = {-60.05, 0.3, 0.2};
  rig.rgbFromLeft.rotation = geometry::rotationFromYawPitchRoll(0.4, -0.3, 0.2);
  // The colour camera's centre sits 30 mm right of the left camera and 25 mm below it.
  rig.rgbFromLeft.translation = -(rig.rgbFromLeft.rotation * Eigen::Vector3d(30.0, 25.0, 0.0));
  rig.encoderCountsPerRev = 4096;
  rig.wheelCircumferenceMm = 251.3;
  return rig;
}

calibration::Chessboard workshopBoard() {
  return {9, 6, 30.0};
}

namespace {

SimulatedSession buildSession() {
  SimulatedSession session;
  session.truth = productLikeRig();
  session.board = workshopBoard();
  const std::vector<PosedCamera> cameras = calibration::rigCameras(session.truth);
  const calibration::BoardAppearance& appearance = session.appearance;

  const auto poses = [&](std::vector<PosedCamera> required, std::size_t target, int count,
                         std::uint32_t seed) {
    BoardPoseOptions options;
    options.count = count;
    options.targetCamera = target;
    options.seed = seed;
    return calibration::generateBoardPoses(required, session.board, appearance, options);
  };
  const auto add = [&](CaptureKind kind, const std::vector<geometry::RigidTransform>& list) {
    for (const geometry::RigidTransform& pose : list) session.simulated.push_back({kind, pose, {}});
  };
  add(CaptureKind::LeftOnly, poses({cameras[0]}, 0, 8, 101));
  add(CaptureKind::RightOnly, poses({cameras[1]}, 0, 8, 102));
  add(CaptureKind::Pair, poses({cameras[0], cameras[1]}, 0, 5, 103));
  add(CaptureKind::Pair, poses({cameras[0], cameras[1]}, 1, 5, 104));
  add(CaptureKind::AllCameras, poses(cameras, 2, 8, 105));
  add(CaptureKind::ColourOnly, poses({cameras[2]}, 0, 6, 108));
  add(CaptureKind::Blurred, poses({cameras[0], cameras[1]}, 0, 1, 106));
  // The board held still: the first pair's pose again, 0.5 mm aside.
  geometry::RigidTransform nudged =
      session.simulated[capturesOfKind(session, CaptureKind::Pair)[0]].rigFromBoard;
  nudged.translation += Eigen::Vector3d(0.5, 0.0, 0.0);
  add(CaptureKind::Duplicate, {nudged});
  // The first (central) pose moved right until the board's centre is near the image's right
  // edge: half the board is outside.
  geometry::RigidTransform outside = session.simulated[0].rigFromBoard;
  const Eigen::Vector3d centreMm =
      outside * Eigen::Vector3d(4.0 * session.board.squareMm, 2.5 * session.board.squareMm, 0.0);
  outside.translation.x() += centreMm.z();
  add(CaptureKind::BoardOutOfView, {outside});
  add(CaptureKind::Unsynchronised, poses({cameras[0], cameras[1]}, 0, 1, 107));

  const BoardViewRenderer renderers[3] = {BoardViewRenderer(cameras[0].camera),
                                          BoardViewRenderer(cameras[1].camera),
                                          BoardViewRenderer(cameras[2].camera)};
  const calibration::BoardDetector detector(session.board);
  const CameraRole roles[3] = {CameraRole::Left, CameraRole::Right, CameraRole::Rgb};
  for (std::size_t i = 0; i < session.simulated.size(); ++i) {
    SimulatedCapture& simulated = session.simulated[i];
    const CaptureKind kind = simulated.kind;
    const bool ir = kind != CaptureKind::ColourOnly;
    const bool has[3] = {ir && kind != CaptureKind::RightOnly,
                         ir && kind != CaptureKind::LeftOnly && kind != CaptureKind::BoardOutOfView,
                         kind == CaptureKind::AllCameras || kind == CaptureKind::ColourOnly};
    calibration::CaptureDetections capture;
    capture.name = "shot" + std::to_string(i);
    for (int c = 0; c < 3; ++c) {
      if (!has[c]) continue;
      geometry::RigidTransform rigFromBoard = simulated.rigFromBoard;
      if (kind == CaptureKind::Unsynchronised && c == 1) {
        // The board moved 4 mm and turned half a degree before the right camera fired.
        rigFromBoard.translation += Eigen::Vector3d(3.0, -2.0, 1.8);
        rigFromBoard.rotation =
            Eigen::AngleAxisd(0.5 * 3.14159265358979 / 180.0, Eigen::Vector3d::UnitY()) *
            rigFromBoard.rotation;
      }
      calibration::BoardAppearance look = appearance;
      if (kind == CaptureKind::Blurred) look.blurSigmaPx = 3.0;
      const geometry::RigidTransform cameraFromBoard = cameras[c].cameraFromRig * rigFromBoard;
      const cv::Mat image = renderers[c].render(session.board, cameraFromBoard, look,
                                                static_cast<std::uint32_t>(3 * i + c + 1), c == 2);
      capture.of(roles[c]) = detector.detect(image);
      simulated.truthPx[c] =
          calibration::projectBoardCorners(cameras[c].camera, session.board, cameraFromBoard);
    }
    session.captures.push_back(capture);
  }
  session.calibration = calibration::calibrateRig(session.captures, session.board);
  return session;
}

}  // namespace

const SimulatedSession& workshopSession() {
  static const SimulatedSession session = buildSession();
  return session;
}

std::vector<std::size_t> capturesOfKind(const SimulatedSession& session, CaptureKind kind) {
  std::vector<std::size_t> indices;
  for (std::size_t i = 0; i < session.simulated.size(); ++i) {
    if (session.simulated[i].kind == kind) indices.push_back(i);
  }
  return indices;
}

double detectorRmsPx(const SimulatedSession& session,
                     const calibration::CameraCalibration& camera) {
  const int c = camera.role == CameraRole::Left ? 0 : camera.role == CameraRole::Right ? 1 : 2;
  double squares = 0.0;
  int count = 0;
  for (std::size_t i = 0; i < session.captures.size(); ++i) {
    if (camera.views[i].status != calibration::ViewStatus::Used) continue;
    const auto& detected = session.captures[i].of(camera.role)->cornersPx;
    const auto& truth = session.simulated[i].truthPx[c];
    for (std::size_t k = 0; k < truth.size(); ++k) {
      squares += (detected[k] - truth[k]).squaredNorm();
      ++count;
    }
  }
  return std::sqrt(squares / std::max(count, 1));
}

double detectorRmsPx(const SimulatedSession& session, const calibration::StereoCalibration& pair) {
  const auto index = [](CameraRole role) {
    return role == CameraRole::Left ? 0 : role == CameraRole::Right ? 1 : 2;
  };
  double squares = 0.0;
  int count = 0;
  for (std::size_t i = 0; i < session.captures.size(); ++i) {
    if (pair.views[i].status != calibration::ViewStatus::Used) continue;
    for (CameraRole role : {pair.first, pair.second}) {
      const auto& detected = session.captures[i].of(role)->cornersPx;
      const auto& truth = session.simulated[i].truthPx[index(role)];
      for (std::size_t k = 0; k < truth.size(); ++k) {
        squares += (detected[k] - truth[k]).squaredNorm();
        ++count;
      }
    }
  }
  return std::sqrt(squares / std::max(count, 1));
}

std::vector<Eigen::Vector3d> ringPointsMm(const Eigen::Vector3d& centreMm,
                                          const Eigen::Vector3d& normal, double radiusMm,
                                          int count) {
  const Eigen::Vector3d n = normal.normalized();
  const Eigen::Vector3d u = n.unitOrthogonal();
  const Eigen::Vector3d v = n.cross(u);
  std::vector<Eigen::Vector3d> points;
  points.reserve(static_cast<std::size_t>(count));
  for (int i = 0; i < count; ++i) {
    const double angle = 2.0 * 3.14159265358979323846 * i / count;
    points.push_back(centreMm + radiusMm * (std::cos(angle) * u + std::sin(angle) * v));
  }
  return points;
}

}  // namespace pipescan::testing
