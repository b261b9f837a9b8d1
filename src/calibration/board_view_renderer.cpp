#include "pipescan/calibration/board_view_renderer.h"

#include <cmath>
#include <limits>
#include <stdexcept>

#include <Eigen/LU>
#include <opencv2/imgproc.hpp>

namespace pipescan::calibration {

namespace {

constexpr std::int64_t kBackgroundKey = 0;

// What one ray sees: a region key (equal keys: same convex region, same level) and its level.
struct SceneSample {
  std::int64_t key = kBackgroundKey;
  float level = 0.0f;
};

// The board's pattern, paper and background as seen along camera rays (x, y, 1).
class BoardScene {
 public:
  BoardScene(const Chessboard& board, const geometry::RigidTransform& cameraFromBoard,
             const BoardAppearance& appearance)
      : board_(board),
        dark_(static_cast<float>(appearance.darkLevel)),
        light_(static_cast<float>(appearance.lightLevel)),
        background_(static_cast<float>(appearance.backgroundLevel)) {
    // Board points (bx, by, 0) map to camera points by [r1 r2 t] (bx, by, 1); its inverse takes
    // a ray to homogeneous board coordinates whose third component is 1 / depth.
    Eigen::Matrix3d cameraFromBoardPlane;
    cameraFromBoardPlane.col(0) = cameraFromBoard.rotation.col(0);
    cameraFromBoardPlane.col(1) = cameraFromBoard.rotation.col(1);
    cameraFromBoardPlane.col(2) = cameraFromBoard.translation;
    boardPlaneFromRay_ = cameraFromBoardPlane.inverse();
    const double margin = appearance.marginSquares * board.squareMm;
    paperMinMm_ = -board.squareMm - margin;
    paperMaxXMm_ = board.columns * board.squareMm + margin;
    paperMaxYMm_ = board.rows * board.squareMm + margin;
  }

  SceneSample sample(const Eigen::Vector2d& ray) const {
    const Eigen::Vector3d h = boardPlaneFromRay_ * Eigen::Vector3d(ray.x(), ray.y(), 1.0);
    if (!(h.z() > 0.0)) return {kBackgroundKey, background_};  // plane behind the camera
    const double bx = h.x() / h.z();
    const double by = h.y() / h.z();
    if (!(bx >= paperMinMm_ && bx <= paperMaxXMm_ && by >= paperMinMm_ && by <= paperMaxYMm_)) {
      return {kBackgroundKey, background_};
    }
    const auto cellX = static_cast<std::int64_t>(std::floor(bx / board_.squareMm));
    const auto cellY = static_cast<std::int64_t>(std::floor(by / board_.squareMm));
    const bool inPattern =
        cellX >= -1 && cellX <= board_.columns - 1 && cellY >= -1 && cellY <= board_.rows - 1;
    const std::int64_t key =
        1 + (((cellX + 4096) * 8192 + (cellY + 4096)) << 1) + (inPattern ? 1 : 0);
    if (!inPattern) return {key, light_};
    // The square whose top-left corner is inner corner (0, 0) is cell (0, 0): dark.
    return {key, ((cellX + cellY) % 2 == 0) ? dark_ : light_};
  }

  float background() const { return background_; }

 private:
  Chessboard board_;
  Eigen::Matrix3d boardPlaneFromRay_;
  float dark_;
  float light_;
  float background_;
  double paperMinMm_ = 0.0;
  double paperMaxXMm_ = 0.0;
  double paperMaxYMm_ = 0.0;
};

// The pixel-corner lattice rectangle that can see the board: the bounding box of its outline's
// projection, grown by two pixels. The whole lattice when part of the board lies behind the
// camera or outside the lens model's invertible range, where the outline does not bound it.
cv::Rect boardRegion(const geometry::CameraModel& camera, const Chessboard& board,
                     const geometry::RigidTransform& cameraFromBoard,
                     const BoardAppearance& appearance) {
  const cv::Rect whole(0, 0, camera.widthPx + 1, camera.heightPx + 1);
  const double margin = appearance.marginSquares * board.squareMm;
  const double minMm = -board.squareMm - margin;
  const double maxXMm = board.columns * board.squareMm + margin;
  const double maxYMm = board.rows * board.squareMm + margin;
  const Eigen::Vector3d outline[4] = {
      {minMm, minMm, 0.0}, {maxXMm, minMm, 0.0}, {maxXMm, maxYMm, 0.0}, {minMm, maxYMm, 0.0}};
  constexpr int kSamplesPerEdge = 64;
  double minU = std::numeric_limits<double>::infinity();
  double minV = minU;
  double maxU = -minU;
  double maxV = -minU;
  for (int edge = 0; edge < 4; ++edge) {
    for (int s = 0; s < kSamplesPerEdge; ++s) {
      const Eigen::Vector3d point =
          cameraFromBoard * (outline[edge] + (outline[(edge + 1) % 4] - outline[edge]) *
                                                 (static_cast<double>(s) / kSamplesPerEdge));
      if (!(point.z() > 1.0)) return whole;
      const Eigen::Vector2d normalized(point.x() / point.z(), point.y() / point.z());
      const Eigen::Vector2d pixel = camera.project(point);
      const auto back = camera.unproject(pixel);
      if (!back || (*back - normalized).norm() > 1e-6) return whole;
      minU = std::min(minU, pixel.x());
      maxU = std::max(maxU, pixel.x());
      minV = std::min(minV, pixel.y());
      maxV = std::max(maxV, pixel.y());
    }
  }
  // Lattice point (u, v) is the pixel corner at (u - 0.5, v - 0.5). Sampling the outline every
  // 1/64 of an edge leaves at most a fraction of a pixel of sagitta between samples.
  const double lowU = std::clamp(std::floor(minU) - 2.0, 0.0, static_cast<double>(camera.widthPx));
  const double lowV = std::clamp(std::floor(minV) - 2.0, 0.0, static_cast<double>(camera.heightPx));
  const double highU = std::clamp(std::ceil(maxU) + 3.0, 0.0, static_cast<double>(camera.widthPx));
  const double highV = std::clamp(std::ceil(maxV) + 3.0, 0.0, static_cast<double>(camera.heightPx));
  const int u0 = static_cast<int>(lowU);
  const int v0 = static_cast<int>(lowV);
  return cv::Rect(u0, v0, static_cast<int>(highU) - u0 + 1, static_cast<int>(highV) - v0 + 1) &
         whole;
}

}  // namespace

BoardViewRenderer::BoardViewRenderer(const geometry::CameraModel& camera) : camera_(camera) {
  if (camera.widthPx <= 0 || camera.heightPx <= 0) {
    throw std::invalid_argument("BoardViewRenderer: camera size must be positive");
  }
  latticeWidth_ = camera.widthPx + 1;
  const int latticeHeight = camera.heightPx + 1;
  rays_.assign(static_cast<std::size_t>(latticeWidth_) * latticeHeight, Eigen::Vector2d::Zero());
  rayValid_.assign(rays_.size(), 0);
  Eigen::Vector2d rowStart = camera.pixelToNormalized({-0.5, -0.5});
  for (int v = 0; v < latticeHeight; ++v) {
    Eigen::Vector2d guess = rowStart;
    for (int u = 0; u < latticeWidth_; ++u) {
      const std::size_t index = static_cast<std::size_t>(v) * latticeWidth_ + u;
      // Pixel corners sit half a pixel up and left of the pixel centres (OpenCV's convention
      // puts (0, 0) at the centre of the top-left pixel).
      const Eigen::Vector2d distorted = camera.pixelToNormalized({u - 0.5, v - 0.5});
      auto ray = camera.undistort(distorted, guess);
      if (!ray) ray = camera.undistort(distorted);
      if (ray) {
        rays_[index] = *ray;
        rayValid_[index] = 1;
        guess = *ray;
        if (u == 0) rowStart = *ray;
      }
    }
  }
}

cv::Mat BoardViewRenderer::render(const Chessboard& board,
                                  const geometry::RigidTransform& cameraFromBoard,
                                  const BoardAppearance& appearance, std::uint32_t noiseSeed,
                                  bool colour) const {
  const BoardScene scene(board, cameraFromBoard, appearance);
  const int width = camera_.widthPx;
  const int height = camera_.heightPx;
  // Only pixel corners near the board's image need the scene; the rest see the background.
  const cv::Rect region = boardRegion(camera_, board, cameraFromBoard, appearance);
  std::vector<SceneSample> lattice(rays_.size(), SceneSample{kBackgroundKey, scene.background()});
  for (int v = region.y; v < region.y + region.height; ++v) {
    for (int u = region.x; u < region.x + region.width; ++u) {
      const std::size_t i = static_cast<std::size_t>(v) * latticeWidth_ + u;
      lattice[i] = rayValid_[i] ? scene.sample(rays_[i]) : SceneSample{-1, scene.background()};
    }
  }
  for (std::size_t i = 0; i < rays_.size(); ++i) {
    if (!rayValid_[i]) lattice[i] = SceneSample{-1, scene.background()};
  }

  const int n = std::max(1, appearance.supersamplesPerAxis);
  const float sampleWeight = 1.0f / static_cast<float>(n * n);
  cv::Mat exposure(height, width, CV_32FC1);
  for (int v = 0; v < height; ++v) {
    float* row = exposure.ptr<float>(v);
    for (int u = 0; u < width; ++u) {
      const std::size_t i00 = static_cast<std::size_t>(v) * latticeWidth_ + u;
      const std::size_t i10 = i00 + 1;
      const std::size_t i01 = i00 + latticeWidth_;
      const std::size_t i11 = i01 + 1;
      const std::int64_t key = lattice[i00].key;
      if (key >= 0 && lattice[i10].key == key && lattice[i01].key == key &&
          lattice[i11].key == key) {
        row[u] = lattice[i00].level;  // one convex region covers the whole footprint
        continue;
      }
      if (!rayValid_[i00] || !rayValid_[i10] || !rayValid_[i01] || !rayValid_[i11]) {
        row[u] = 0.25f * (lattice[i00].level + lattice[i10].level + lattice[i01].level +
                          lattice[i11].level);
        continue;
      }
      // An edge crosses this pixel: integrate its footprint on an n x n grid. Over one pixel
      // the ray varies bilinearly to within 1e-3 px, far below the 1/n sample spacing.
      const Eigen::Vector2d& r00 = rays_[i00];
      const Eigen::Vector2d& r10 = rays_[i10];
      const Eigen::Vector2d& r01 = rays_[i01];
      const Eigen::Vector2d& r11 = rays_[i11];
      float sum = 0.0f;
      for (int sy = 0; sy < n; ++sy) {
        const double b = (sy + 0.5) / n;
        const Eigen::Vector2d left = r00 + b * (r01 - r00);
        const Eigen::Vector2d right = r10 + b * (r11 - r10);
        for (int sx = 0; sx < n; ++sx) {
          const double a = (sx + 0.5) / n;
          sum += scene.sample(left + a * (right - left)).level;
        }
      }
      row[u] = sum * sampleWeight;
    }
  }

  if (appearance.blurSigmaPx > 0.0) {
    const int radius = static_cast<int>(std::ceil(3.5 * appearance.blurSigmaPx));
    cv::GaussianBlur(exposure, exposure, cv::Size(2 * radius + 1, 2 * radius + 1),
                     appearance.blurSigmaPx, appearance.blurSigmaPx, cv::BORDER_REPLICATE);
  }
  if (appearance.noiseSigmaDn > 0.0) {
    cv::Mat noise(height, width, CV_32FC1);
    cv::RNG random(0x9e3779b97f4a7c15ULL ^ noiseSeed);
    random.fill(noise, cv::RNG::NORMAL, 0.0, appearance.noiseSigmaDn);
    exposure += noise;
  }
  cv::Mat image;
  exposure.convertTo(image, CV_8UC1);  // rounds and saturates to [0, 255]
  if (colour) cv::cvtColor(image, image, cv::COLOR_GRAY2BGR);
  return image;
}

std::vector<Eigen::Vector2d> projectBoardCorners(const geometry::CameraModel& camera,
                                                 const Chessboard& board,
                                                 const geometry::RigidTransform& cameraFromBoard) {
  std::vector<Eigen::Vector2d> corners;
  corners.reserve(static_cast<std::size_t>(board.cornerCount()));
  for (int index = 0; index < board.cornerCount(); ++index) {
    corners.push_back(camera.project(cameraFromBoard * board.cornerMm(index)));
  }
  return corners;
}

bool seesWholeBoard(const geometry::CameraModel& camera, const Chessboard& board,
                    const geometry::RigidTransform& cameraFromBoard,
                    const BoardAppearance& appearance, double borderPx) {
  const double margin = appearance.marginSquares * board.squareMm;
  const double minMm = -board.squareMm - margin;
  const double maxXMm = board.columns * board.squareMm + margin;
  const double maxYMm = board.rows * board.squareMm + margin;
  const Eigen::Vector3d outline[4] = {
      {minMm, minMm, 0.0}, {maxXMm, minMm, 0.0}, {maxXMm, maxYMm, 0.0}, {minMm, maxYMm, 0.0}};
  constexpr int kSamplesPerEdge = 24;
  for (int edge = 0; edge < 4; ++edge) {
    const Eigen::Vector3d& from = outline[edge];
    const Eigen::Vector3d& to = outline[(edge + 1) % 4];
    for (int s = 0; s < kSamplesPerEdge; ++s) {
      const Eigen::Vector3d point =
          cameraFromBoard * (from + (to - from) * (static_cast<double>(s) / kSamplesPerEdge));
      if (!(point.z() > 1.0)) return false;
      const Eigen::Vector2d normalized(point.x() / point.z(), point.y() / point.z());
      const Eigen::Vector2d pixel = camera.project(point);
      if (!camera.contains(pixel, borderPx)) return false;
      // Beyond the fold of the distortion polynomial a point outside the field of view would
      // project inside the image; the camera does not see it there.
      const auto back = camera.unproject(pixel);
      if (!back || (*back - normalized).norm() > 1e-6) return false;
    }
  }
  return true;
}

}  // namespace pipescan::calibration
