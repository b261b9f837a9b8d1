#include "pipescan/sim/simulator.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>

#include "counter_rng.h"
#include "pipescan/common/input_error.h"
#include "wall_texture.h"

namespace pipescan::sim {

namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kTwoPi = 2.0 * std::numbers::pi;
constexpr double kRadPerDeg = kPi / 180.0;
constexpr int kPeakTableSize = 3600;
constexpr int kNormalTableBits = 16;
constexpr double kWaterAmbientAlbedo = 0.3;
constexpr double kWaterLaserAlbedo = 0.6;

// Camera streams of the counter-based noise.
enum Stream : std::uint64_t { kLeftNoise = 1, kRightNoise = 2, kRgbNoise = 3 };

std::string fmt(double value) {
  return std::to_string(value);
}

// Per-pixel rays of one camera, precomputed once: unit directions in the rig frame, the
// illuminator beam weight and (IR cameras) the dot product with the laser-plane normal.
struct CameraRays {
  int width = 0;
  int height = 0;
  Eigen::Vector3d centreInRig = Eigen::Vector3d::Zero();
  std::vector<float> dx, dy, dz;
  std::vector<float> beam;      // cos^4 of the angle off the optical axis
  std::vector<float> planeDot;  // laser normal . direction

  Eigen::Vector3d direction(std::size_t i) const {
    return {static_cast<double>(dx[i]), static_cast<double>(dy[i]), static_cast<double>(dz[i])};
  }
};

CameraRays buildRays(const geometry::CameraModel& camera,
                     const geometry::RigidTransform& camFromRig, const Eigen::Vector3d& laserNormal,
                     const std::string& name) {
  if (camera.widthPx <= 0 || camera.heightPx <= 0 || !(camera.fx > 0.0) || !(camera.fy > 0.0)) {
    throw InputError("rig: " + name + " camera needs a positive size and focal length");
  }
  CameraRays rays;
  rays.width = camera.widthPx;
  rays.height = camera.heightPx;
  const std::size_t count =
      static_cast<std::size_t>(rays.width) * static_cast<std::size_t>(rays.height);
  rays.dx.resize(count);
  rays.dy.resize(count);
  rays.dz.resize(count);
  rays.beam.resize(count);
  rays.planeDot.resize(count);
  const Eigen::Matrix3d rigFromCam = camFromRig.rotation.transpose();
  rays.centreInRig = -(rigFromCam * camFromRig.translation);
  for (int v = 0; v < rays.height; ++v) {
    Eigen::Vector2d guess = camera.pixelToNormalized({0.0, v});
    for (int u = 0; u < rays.width; ++u) {
      const Eigen::Vector2d distorted = camera.pixelToNormalized({u, v});
      auto normalized = camera.undistort(distorted, u == 0 ? distorted : guess);
      if (!normalized) normalized = camera.undistort(distorted);
      if (!normalized) {
        throw InputError("rig: the " + name + " camera's lens model cannot be inverted at pixel (" +
                         std::to_string(u) + ", " + std::to_string(v) +
                         "): its distortion folds back inside the image");
      }
      guess = *normalized;
      const Eigen::Vector3d inCam =
          Eigen::Vector3d(normalized->x(), normalized->y(), 1.0).normalized();
      const Eigen::Vector3d inRig = rigFromCam * inCam;
      const std::size_t i = static_cast<std::size_t>(v) * static_cast<std::size_t>(rays.width) +
                            static_cast<std::size_t>(u);
      rays.dx[i] = static_cast<float>(inRig.x());
      rays.dy[i] = static_cast<float>(inRig.y());
      rays.dz[i] = static_cast<float>(inRig.z());
      const double c = inCam.z();
      rays.beam[i] = static_cast<float>(c * c * c * c);
      rays.planeDot[i] = static_cast<float>(laserNormal.dot(inRig));
    }
  }
  return rays;
}

// Separable Gaussian blur with replicated borders, into preallocated buffers.
void gaussianKernel(double sigma, std::vector<float>& kernel) {
  kernel.clear();
  if (!(sigma > 0.0)) {
    kernel.push_back(1.0f);
    return;
  }
  // +-2.5 sigma keeps all but 1e-2 of the weight of a 0.7 px PSF and costs 5 taps.
  const int radius = std::max(1, static_cast<int>(std::ceil(2.5 * sigma)));
  double sum = 0.0;
  std::vector<double> values;
  for (int k = -radius; k <= radius; ++k) {
    values.push_back(std::exp(-0.5 * k * k / (sigma * sigma)));
    sum += values.back();
  }
  for (const double value : values) kernel.push_back(static_cast<float>(value / sum));
}

void blurPlane(float* image, float* scratch, int width, int height, int stride,
               const std::vector<float>& kernel) {
  const int radius = static_cast<int>(kernel.size() / 2);
  if (radius == 0) return;
  // Rows: image -> scratch.
  for (int y = 0; y < height; ++y) {
    const float* row = image + static_cast<std::ptrdiff_t>(y) * stride;
    float* out = scratch + static_cast<std::ptrdiff_t>(y) * stride;
    for (int x = 0; x < width; ++x) {
      float sum = 0.0f;
      if (x >= radius && x < width - radius) {
        for (int k = -radius; k <= radius; ++k)
          sum += kernel[static_cast<std::size_t>(k + radius)] * row[x + k];
      } else {
        for (int k = -radius; k <= radius; ++k) {
          const int xx = std::clamp(x + k, 0, width - 1);
          sum += kernel[static_cast<std::size_t>(k + radius)] * row[xx];
        }
      }
      out[x] = sum;
    }
  }
  // Columns: scratch -> image.
  for (int y = 0; y < height; ++y) {
    float* out = image + static_cast<std::ptrdiff_t>(y) * stride;
    for (int x = 0; x < width; ++x) out[x] = 0.0f;
    for (int k = -radius; k <= radius; ++k) {
      const int yy = std::clamp(y + k, 0, height - 1);
      const float weight = kernel[static_cast<std::size_t>(k + radius)];
      const float* in = scratch + static_cast<std::ptrdiff_t>(yy) * stride;
      for (int x = 0; x < width; ++x) out[x] += weight * in[x];
    }
  }
}

// What a ray meets first.
enum class Surface { None, Wall, Water };

struct Hit {
  Surface surface = Surface::None;
  double t = 0.0;  // distance along the unit ray, mm
  Eigen::Vector3d pointPipe = Eigen::Vector3d::Zero();
  Eigen::Vector3d normalPipe = Eigen::Vector3d::Zero();  // unit, pointing into the pipe
  double clockRad = 0.0;
  int dominantDefect = -1;
  double defectWeight = 0.0;  // |deviation / peak| of the dominant defect
};

// atan2 to ~1e-5 rad (a minimax polynomial), for texture coordinates in the bulk pass only.
inline float fastAtan2(float y, float x) {
  // Branch-free so that the bulk loops vectorise.
  const float ax = std::abs(x);
  const float ay = std::abs(y);
  const float big = std::max(std::max(ax, ay), 1e-30f);
  const float ratio = std::min(ax, ay) / big;
  const float s = ratio * ratio;
  float r = ((-0.0464964749f * s + 0.15931422f) * s - 0.327622764f) * s * ratio + ratio;
  r = ay > ax ? 1.57079637f - r : r;
  r = x < 0.0f ? 3.14159274f - r : r;
  return y < 0.0f ? -r : r;
}

// Per-frame constants of one camera for the bulk pass: rows mapping rig-frame ray directions to
// ellipse-scaled pipe coordinates (u / a, w / b), pipe z and pipe y.
struct BulkGeometry {
  float rowU[3], rowW[3], rowZ[3], rowY[3];
  float ou, ow, oz, oy, qc;
  float a, b, sinPhi, cosPhi;
};

// Bulk intersections of one image row with the reference (defect-free) wall and the water.
struct BulkRow {
  std::vector<float> t, z, turns, cosIncidence;
  std::vector<std::uint32_t> surface;  // kWall or kWater (32-bit: same lanes as the floats)
  void resize(std::size_t n) {
    t.resize(n);
    z.resize(n);
    turns.resize(n);
    cosIncidence.resize(n);
    surface.resize(n);
  }
};

constexpr std::uint8_t kWall = 1;
constexpr std::uint8_t kWater = 2;

}  // namespace

struct Simulator::Impl {
  ScenarioParams params;
  geometry::Rig rig;
  geometry::Plane plane;
  PipeModel pipe;
  RobotTrajectory trajectory;
  detail::WallTexture texture;
  std::array<CameraRays, 3> rays;     // left, right, rgb
  std::vector<float> peakTable;       // laser peak radiance by rig clock about the emitter
  std::vector<float> normalTable;     // standard normal quantiles
  std::vector<std::uint8_t> rgbTone;  // colour camera response: linear DN (0.5 DN steps) -> 8 bit
  std::vector<float> irKernel;
  std::vector<float> rgbKernel;
  std::vector<float> irBuffer;   // radiance of one IR image, DN
  std::vector<float> rgbBuffer;  // B, G, R planes
  std::vector<float> scratch;
  std::vector<float> tBuffer;     // per pixel: distance along the ray, mm
  std::vector<float> distBuffer;  // per pixel: signed distance of the hit to the laser plane
  std::vector<std::uint8_t> surfaceBuffer;
  std::vector<std::uint32_t> exactPixels;  // reserved once for the whole image
  BulkRow bulk;
  double sinPhi = 0.0;
  double cosPhi = 1.0;
  Eigen::Vector3d emitterAxisX = Eigen::Vector3d::UnitX();  // in-plane clock basis
  Eigen::Vector3d emitterAxisUp = -Eigen::Vector3d::UnitY();
  double irShadingScale = 1.0;
  double rgbShadingScale = 1.0;
  double stripeReachMm = 0.0;
  std::optional<double> waterY;

  explicit Impl(const ScenarioParams& p);

  static PipeModel makePipe(const ScenarioParams& p);

  // Exact first intersection of the ray origin + t dir (pipe frame, |dir| = 1).
  Hit cast(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir) const;
  // cast() with the bracket of touchesDefects() already known.
  Hit castBracketed(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, bool nearDefect,
                    double tLo, double tHi, double minEdge) const;
  // True when the ray's bracket [tLo, tHi] around the wall may meet a defect.
  bool touchesDefects(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double& tLo,
                      double& tHi, double* minEdgeMm = nullptr) const;
  BulkGeometry bulkGeometry(const CameraRays& r, const geometry::RigidTransform& pipeFromRig) const;
  // Conservative pass-1 test: may the ray whose reference-wall hit is at (z, turns) with
  // incidence cosine `cosIncidence` meet a defect within its bracket of `bracketMm`? Along the
  // bracket the ray travels at most bracket / cos(incidence), its z changes by no more than
  // that, and its clock by at most |origin_xy| / rho^2 per mm (the ray's component across the
  // radial direction of its point is |d_xy x o_xy| / rho); `clockPerMm` is that bound.
  bool mayMeetDefect(float z, float turns, float cosIncidence, float bracketMm, float from,
                     float to, double clockPerMm) const {
    const float reach = bracketMm / std::max(cosIncidence, 0.02f);
    if (z + reach < from || z - reach > to) return false;
    const double clock = kTwoPi * static_cast<double>(turns);
    const double clockReach = static_cast<double>(reach) * clockPerMm + 2e-3;
    return pipe.mayHaveDefects(static_cast<double>(z - reach), static_cast<double>(z + reach),
                               clock - clockReach, clock + clockReach);
  }
  void bulkRow(const BulkGeometry& g, const CameraRays& r, std::size_t first, int count,
               BulkRow& row) const;
  double ellipseHit(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double grow) const;
  double wallResidual(const Eigen::Vector3d& point, double& clockRad) const;
  void finishWallHit(Hit& hit) const;

  // Laser radiance (DN, before blur) reflected at a hit, for the true sheet and the ghost; the
  // pixel's footprint across the sheet (rms, mm) integrates the Gaussian over the pixel.
  double laserRadiance(const Hit& hit, const geometry::RigidTransform& rigFromPipe,
                       double footprintMm) const;

  double pathMm(std::int64_t frame) const {
    return params.motion.speedMmPerS * static_cast<double>(frame) / params.fps;
  }
  bool laserOn(std::int64_t frame) const {
    return std::find(params.harsh.laserOffFrames.begin(), params.harsh.laserOffFrames.end(),
                     frame) == params.harsh.laserOffFrames.end();
  }
  void renderIr(int camera, std::int64_t frame, const geometry::RigidTransform& pipeFromRig,
                bool laser, cv::Mat& image);
  void renderRgb(std::int64_t frame, const geometry::RigidTransform& pipeFromRig, cv::Mat& image);
  float noise(std::uint64_t key, std::size_t pixel) const {
    const std::uint64_t h = detail::mix64(key + pixel);
    return normalTable[static_cast<std::size_t>(h >> (64 - kNormalTableBits))];
  }
};

PipeModel Simulator::Impl::makePipe(const ScenarioParams& p) {
  std::vector<Defect> defects = p.pipe.defects;
  const CorrosionParams& c = p.pipe.corrosion;
  if (c.pitCount > 0) {
    if (!(c.axialToMm > c.axialFromMm) || !(c.depthMaxMm >= c.depthMinMm) ||
        !(c.radiusMaxMm >= c.radiusMinMm) || !(c.radiusMinMm > 0.0)) {
      throw InputError(
          "pipe.corrosion: need axial_to_mm > axial_from_mm, depth_max_mm >= "
          "depth_min_mm, radius_max_mm >= radius_min_mm > 0");
    }
    // Non-overlapping pits by rejection, so that every pit's peak is its own depth.
    const double radius = 0.5 * p.pipe.nominalDiameterMm;
    std::vector<Defect> pits;
    std::uint64_t draw = 0;
    auto uniform = [&](double lo, double hi) {
      return lo + (hi - lo) * detail::unitFromHash(detail::streamKey(p.seed, 0xC0440Dull, draw++));
    };
    for (int attempt = 0; attempt < 200 * c.pitCount && static_cast<int>(pits.size()) < c.pitCount;
         ++attempt) {
      Defect pit;
      pit.shape = DefectShape::Round;
      pit.axialMm = uniform(c.axialFromMm, c.axialToMm);
      pit.clockDeg = uniform(0.0, 360.0);
      pit.edgeMm = uniform(c.radiusMinMm, c.radiusMaxMm);
      pit.lengthMm = 0.0;
      pit.peakMm = uniform(c.depthMinMm, c.depthMaxMm);
      bool overlaps = false;
      for (const Defect& other : pits) {
        double dClock = std::fmod(std::abs(other.clockDeg - pit.clockDeg), 360.0);
        dClock = std::min(dClock, 360.0 - dClock);
        const double arc = radius * dClock * kRadPerDeg;
        if (std::hypot(arc, other.axialMm - pit.axialMm) < other.edgeMm + pit.edgeMm) {
          overlaps = true;
          break;
        }
      }
      if (!overlaps) pits.push_back(pit);
    }
    defects.insert(defects.end(), pits.begin(), pits.end());
  }
  return PipeModel(p.pipe.nominalDiameterMm, p.pipe.ovalityPct, p.pipe.ovalityAxisDeg,
                   std::move(defects), p.harsh.waterDepthMm);
}

namespace {

void validate(const ScenarioParams& p) {
  auto require = [](bool ok, const std::string& message) {
    if (!ok) throw InputError(message);
  };
  require(p.fps > 0.0 && std::isfinite(p.fps), "fps must be > 0, got " + fmt(p.fps));
  require(p.frameCount >= 1, "frames must be >= 1, got " + std::to_string(p.frameCount));
  require(p.motion.speedMmPerS > 0.0, "motion.speed_mm_s must be > 0");
  require(p.rig.encoderCountsPerRev > 0 && p.rig.wheelCircumferenceMm > 0.0,
          "rig: encoder_counts_per_rev and wheel_circumference_mm must be > 0");
  const ImagingParams& im = p.imaging;
  require(im.laserSigmaMm > 0.0, "imaging.laser_sigma_mm must be > 0");
  require(im.laserPeakMaxDn >= im.laserPeakMinDn && im.laserPeakMinDn >= 0.0,
          "imaging: need 0 <= laser_peak_min_dn <= laser_peak_max_dn, got " +
              fmt(im.laserPeakMinDn) + " and " + fmt(im.laserPeakMaxDn));
  require(im.supersample >= 1 && im.supersample <= 4,
          "imaging.supersample must be in [1, 4], got " + std::to_string(im.supersample));
  require(im.blurSigmaPx >= 0.0 && im.blurSigmaPx <= 5.0,
          "imaging.blur_sigma_px must be in [0, 5]");
  require(im.rgbBlurSigmaPx >= 0.0 && im.rgbBlurSigmaPx <= 5.0,
          "imaging.rgb_blur_sigma_px must be in [0, 5]");
  require(im.readNoiseDn >= 0.0 && im.gainDnPerElectron >= 0.0 && im.rgbReadNoiseDn >= 0.0 &&
              im.rgbGainDnPerElectron >= 0.0,
          "imaging: noise parameters must be >= 0");
  const double normal = p.laser.planeInRig.normal.norm();
  require(std::abs(normal - 1.0) < 1e-6, "laser.plane must have a unit normal");
  require(std::abs(p.laser.planeInRig.signedDistance(p.laser.emitterInRigMm)) < 1e-3,
          "laser.emitter_mm must lie on laser.plane (distance " +
              fmt(p.laser.planeInRig.signedDistance(p.laser.emitterInRigMm)) + " mm)");
  require(p.harsh.ghostRelativeIntensity >= 0.0, "harsh.ghost_relative_intensity must be >= 0");
}

}  // namespace

Simulator::Impl::Impl(const ScenarioParams& p)
    : params((validate(p), p)),
      rig(p.rig),
      plane(p.laser.planeInRig),
      pipe(makePipe(p)),
      trajectory(p.motion, p.rig.mmPerCount(), p.seed,
                 p.motion.speedMmPerS * static_cast<double>(p.frameCount) / p.fps + 100.0),
      texture(0.5 * p.pipe.nominalDiameterMm, p.imaging, p.pipe.look, p.seed) {
  rig.laserPlane.reset();
  if (params.laser.writePlaneToRig) rig.laserPlane = plane;
  rig.nominalDiameterMm = params.pipe.nominalDiameterMm;
  rays[0] = buildRays(rig.left, geometry::RigidTransform{}, plane.normal, "left");
  rays[1] = buildRays(rig.right, rig.rightFromLeft, plane.normal, "right");
  if (params.imaging.renderRgb) rays[2] = buildRays(rig.rgb, rig.rgbFromLeft, plane.normal, "rgb");
  waterY = pipe.waterSurfaceYMm();
  sinPhi = std::sin(pipe.ovalityAxisDeg() * kRadPerDeg);
  cosPhi = std::cos(pipe.ovalityAxisDeg() * kRadPerDeg);

  // The rig must sit inside the pipe, above any water, for the whole run.
  const double r0 =
      pipe.nominalRadiusMm() * (1.0 - pipe.ovalityPct() / 100.0) - pipe.maxProtrusionMm();
  for (std::int64_t frame : {std::int64_t{0}, params.frameCount - 1}) {
    const geometry::RigidTransform pose = trajectory.pipeFromRig(pathMm(frame));
    for (const Eigen::Vector3d& local :
         {rays[0].centreInRig, rays[1].centreInRig, params.laser.emitterInRigMm}) {
      const Eigen::Vector3d at = pose * local;
      if (std::hypot(at.x(), at.y()) > 0.8 * r0) {
        throw InputError("motion: at frame " + std::to_string(frame) + " the rig reaches " +
                         fmt(std::hypot(at.x(), at.y())) +
                         " mm from the axis, outside 80 % of the pipe's inner radius " + fmt(r0));
      }
      if (waterY && at.y() > *waterY - 5.0) {
        throw InputError("harsh.water_depth_mm: the water surface reaches the rig at frame " +
                         std::to_string(frame));
      }
    }
  }

  // Laser peak radiance around the ring: smooth, a few hot spots, between min and max.
  peakTable.resize(kPeakTableSize);
  {
    std::array<double, 4> phase{};
    for (std::size_t k = 0; k < phase.size(); ++k) {
      phase[k] = kTwoPi * detail::unitFromHash(detail::streamKey(p.seed, 0x1A5E4ull, k));
    }
    std::vector<double> shape(kPeakTableSize);
    double lo = 1e300;
    double hi = -1e300;
    for (int i = 0; i < kPeakTableSize; ++i) {
      const double a = kTwoPi * i / kPeakTableSize;
      shape[static_cast<std::size_t>(i)] =
          0.5 * std::cos(a + phase[0]) + 0.35 * std::cos(2 * a + phase[1]) +
          0.3 * std::cos(3 * a + phase[2]) + 0.15 * std::cos(5 * a + phase[3]);
      lo = std::min(lo, shape[static_cast<std::size_t>(i)]);
      hi = std::max(hi, shape[static_cast<std::size_t>(i)]);
    }
    for (int i = 0; i < kPeakTableSize; ++i) {
      const double s = (shape[static_cast<std::size_t>(i)] - lo) / (hi - lo);
      peakTable[static_cast<std::size_t>(i)] = static_cast<float>(
          p.imaging.laserPeakMinDn + s * (p.imaging.laserPeakMaxDn - p.imaging.laserPeakMinDn));
    }
  }
  normalTable.resize(std::size_t{1} << kNormalTableBits);
  for (std::size_t i = 0; i < normalTable.size(); ++i) {
    normalTable[i] = static_cast<float>(detail::normalQuantile(
        (static_cast<double>(i) + 0.5) / static_cast<double>(normalTable.size())));
  }
  // The colour camera's response compresses highlights (the wall beside the lamp is 3-5 times
  // brighter than at the ring): 255 (1 - exp(-x / 180)), slope 1.4 at black.
  rgbTone.resize(2048);
  for (std::size_t i = 0; i < rgbTone.size(); ++i) {
    const double linear = 0.5 * static_cast<double>(i);
    rgbTone[i] = static_cast<std::uint8_t>(std::lround(255.0 * (1.0 - std::exp(-linear / 180.0))));
  }
  gaussianKernel(p.imaging.blurSigmaPx, irKernel);
  gaussianKernel(p.imaging.rgbBlurSigmaPx, rgbKernel);
  const std::size_t irPixels = rays[0].dx.size();
  irBuffer.resize(irPixels);
  tBuffer.resize(irPixels);
  distBuffer.resize(irPixels);
  surfaceBuffer.resize(irPixels);
  exactPixels.reserve(std::max(irPixels, rays[2].dx.size()));
  bulk.resize(
      static_cast<std::size_t>(std::max(rays[0].width, std::max(rays[1].width, rays[2].width))));
  scratch.resize(std::max(irPixels, rays[2].dx.size()));
  rgbBuffer.resize(3 * rays[2].dx.size());

  const Eigen::Vector3d n = plane.normal;
  emitterAxisX = (Eigen::Vector3d::UnitX() - n.x() * n).normalized();
  emitterAxisUp = (-Eigen::Vector3d::UnitY() + n.y() * n).normalized();

  // Shading normalisation: 1 at the nominal ring point beside the camera (clock 90).
  {
    const double radius = pipe.nominalRadiusMm();
    const double ahead = std::abs(params.laser.emitterInRigMm.z());
    const double t = std::hypot(radius, ahead);
    const double cosIncidence = radius / t;
    const double beam = std::pow(ahead / t, 4.0);
    irShadingScale = t * t / (cosIncidence * beam);
    rgbShadingScale = irShadingScale;
  }
  stripeReachMm = 4.5 * p.imaging.laserSigmaMm + 4.0;
}

double Simulator::Impl::ellipseHit(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir,
                                   double grow) const {
  // Ellipse-aligned coordinates: u along the major axis (clock phi), w 90 degrees clockwise.
  const double s = sinPhi;
  const double c = cosPhi;
  const double a = pipe.semiMajorMm() + grow;
  const double b = pipe.semiMinorMm() + grow;
  const double ou = (origin.x() * s - origin.y() * c) / a;
  const double ow = (origin.x() * c + origin.y() * s) / b;
  const double du = (dir.x() * s - dir.y() * c) / a;
  const double dw = (dir.x() * c + dir.y() * s) / b;
  const double qa = du * du + dw * dw;
  const double qb = 2.0 * (ou * du + ow * dw);
  const double qc = ou * ou + ow * ow - 1.0;
  if (!(qa > 1e-300)) return std::numeric_limits<double>::infinity();
  const double disc = qb * qb - 4.0 * qa * qc;
  if (disc < 0.0) return std::numeric_limits<double>::infinity();
  // Numerically stable larger root (the origin is inside: qc < 0).
  const double root = std::sqrt(disc);
  return qb >= 0.0 ? (-2.0 * qc) / (qb + root) : (-qb + root) / (2.0 * qa);
}

double Simulator::Impl::wallResidual(const Eigen::Vector3d& point, double& clockRad) const {
  // Polar radius of the point minus the exact wall radius at its clock and axial position.
  const double rho = std::sqrt(point.x() * point.x() + point.y() * point.y());
  clockRad = std::atan2(point.x(), -point.y());
  const double u = point.x() * sinPhi - point.y() * cosPhi;
  const double w = point.x() * cosPhi + point.y() * sinPhi;
  const double a = pipe.semiMajorMm();
  const double b = pipe.semiMinorMm();
  const double reference = rho > 0.0 ? a * b * rho / std::sqrt(b * b * u * u + a * a * w * w) : a;
  double slopeArc = 0.0;
  double slopeAxial = 0.0;
  int dominant = -1;
  const double deviation =
      pipe.deviationWithSlopes(clockRad, point.z(), slopeArc, slopeAxial, dominant);
  return rho - reference - deviation;
}

void Simulator::Impl::finishWallHit(Hit& hit) const {
  const Eigen::Vector3d& p = hit.pointPipe;
  hit.clockRad = std::atan2(p.x(), -p.y());
  const double s = sinPhi;
  const double c = cosPhi;
  const double a = pipe.semiMajorMm();
  const double b = pipe.semiMinorMm();
  const double u = p.x() * s - p.y() * c;
  const double w = p.x() * c + p.y() * s;
  // Outward normal of the reference ellipse, back in pipe x, y.
  const double nu = u / (a * a);
  const double nw = w / (b * b);
  Eigen::Vector3d outward(nu * s + nw * c, -nu * c + nw * s, 0.0);
  outward.normalize();
  double slopeArc = 0.0;
  double slopeAxial = 0.0;
  int dominant = -1;
  const double deviation =
      pipe.deviationWithSlopes(hit.clockRad, p.z(), slopeArc, slopeAxial, dominant);
  if (dominant >= 0) {
    // Height field r = r_ref + h tilts the outward normal against its gradient.
    const Eigen::Vector3d clockwise(std::cos(hit.clockRad), std::sin(hit.clockRad), 0.0);
    outward = (outward - slopeArc * clockwise - slopeAxial * Eigen::Vector3d::UnitZ()).normalized();
    const double peak = pipe.defects()[static_cast<std::size_t>(dominant)].peakMm;
    hit.dominantDefect = dominant;
    hit.defectWeight = std::min(1.0, std::abs(deviation / peak));
  }
  hit.normalPipe = -outward;
}

bool Simulator::Impl::touchesDefects(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir,
                                     double& tLo, double& tHi, double* minEdgeMm) const {
  if (!(pipe.maxProtrusionMm() > 0.0 || pipe.maxCavityMm() > 0.0)) return false;
  // Grown/shrunk ellipses bound the wall r_ref + h; their polar radius differs from
  // r_ref + grow by at most grow * (a / b - 1), hence the margin.
  const double span = pipe.maxProtrusionMm() + pipe.maxCavityMm();
  const double margin =
      0.25 + 2.0 * span * (pipe.semiMajorMm() / pipe.semiMinorMm() - 1.0) + 0.01 * span;
  tLo = std::max(0.0, ellipseHit(origin, dir, -(pipe.maxProtrusionMm() + margin)));
  tHi = ellipseHit(origin, dir, pipe.maxCavityMm() + margin);
  if (!std::isfinite(tHi)) return false;
  const Eigen::Vector3d pLo = origin + tLo * dir;
  const Eigen::Vector3d pHi = origin + tHi * dir;
  const double clock0 = std::atan2(pLo.x(), -pLo.y());
  double clock1 = std::atan2(pHi.x(), -pHi.y());
  if (clock1 - clock0 > kPi) clock1 -= kTwoPi;
  if (clock0 - clock1 > kPi) clock1 += kTwoPi;
  return pipe.mayHaveDefects(std::min(pLo.z(), pHi.z()), std::max(pLo.z(), pHi.z()),
                             std::min(clock0, clock1), std::max(clock0, clock1), minEdgeMm);
}

Hit Simulator::Impl::cast(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir) const {
  double tLo = 0.0;
  double tHi = 0.0;
  double minEdge = pipe.minEdgeMm();
  const bool bracketed = touchesDefects(origin, dir, tLo, tHi, &minEdge);
  return castBracketed(origin, dir, bracketed, tLo, tHi, minEdge);
}

Hit Simulator::Impl::castBracketed(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir,
                                   bool nearDefect, double tLo, double tHi, double minEdge) const {
  Hit hit;
  double t = ellipseHit(origin, dir, 0.0);
  if (!std::isfinite(t)) return hit;
  if (nearDefect) {
    // March for the first sign change of the wall residual (steps finer than the narrowest
    // edge of the defects this ray can meet, so no feature is stepped over), then refine by
    // Illinois.
    const double stepMm = std::clamp(0.4 * minEdge, 0.2, 4.0);
    const int steps = std::clamp(static_cast<int>(std::ceil((tHi - tLo) / stepMm)), 1, 2000);
    const double h = (tHi - tLo) / steps;
    double clock = 0.0;
    double ta = tLo;
    double fa = wallResidual(origin + ta * dir, clock);
    double tb = tHi;
    double fb = 0.0;
    bool bracketed = false;
    for (int k = 1; k <= steps; ++k) {
      const double tk = tLo + k * h;
      const double fk = wallResidual(origin + tk * dir, clock);
      if (fk >= 0.0) {
        tb = tk;
        fb = fk;
        bracketed = true;
        break;
      }
      ta = tk;
      fa = fk;
    }
    if (bracketed && fa < 0.0) {
      int side = 0;
      for (int iteration = 0; iteration < 80 && tb - ta > 1e-7; ++iteration) {
        const double tm = (ta * fb - tb * fa) / (fb - fa);
        const double fm = wallResidual(origin + tm * dir, clock);
        if (fm >= 0.0) {
          tb = tm;
          fb = fm;
          if (side == 1) fa *= 0.5;
          side = 1;
        } else {
          ta = tm;
          fa = fm;
          if (side == -1) fb *= 0.5;
          side = -1;
        }
        if (fm == 0.0) break;
      }
      t = 0.5 * (ta + tb);
    } else if (bracketed) {
      t = tb;
    }
  }
  hit.surface = Surface::Wall;
  hit.t = t;
  if (waterY && dir.y() > 0.0) {
    const double tWater = (*waterY - origin.y()) / dir.y();
    if (tWater > 0.0 && tWater < t) {
      hit.surface = Surface::Water;
      hit.t = tWater;
      hit.pointPipe = origin + tWater * dir;
      hit.normalPipe = -Eigen::Vector3d::UnitY();
      hit.clockRad = std::atan2(hit.pointPipe.x(), -hit.pointPipe.y());
      return hit;
    }
  }
  hit.pointPipe = origin + t * dir;
  finishWallHit(hit);
  return hit;
}

BulkGeometry Simulator::Impl::bulkGeometry(const CameraRays& r,
                                           const geometry::RigidTransform& pipeFromRig) const {
  BulkGeometry g;
  const Eigen::Matrix3d& R = pipeFromRig.rotation;
  const double a = pipe.semiMajorMm();
  const double b = pipe.semiMinorMm();
  const Eigen::Vector3d origin = pipeFromRig * r.centreInRig;
  for (int k = 0; k < 3; ++k) {
    g.rowU[k] = static_cast<float>((sinPhi * R(0, k) - cosPhi * R(1, k)) / a);
    g.rowW[k] = static_cast<float>((cosPhi * R(0, k) + sinPhi * R(1, k)) / b);
    g.rowZ[k] = static_cast<float>(R(2, k));
    g.rowY[k] = static_cast<float>(R(1, k));
  }
  const double ou = (sinPhi * origin.x() - cosPhi * origin.y()) / a;
  const double ow = (cosPhi * origin.x() + sinPhi * origin.y()) / b;
  g.ou = static_cast<float>(ou);
  g.ow = static_cast<float>(ow);
  g.oz = static_cast<float>(origin.z());
  g.oy = static_cast<float>(origin.y());
  g.qc = static_cast<float>(ou * ou + ow * ow - 1.0);
  g.a = static_cast<float>(a);
  g.b = static_cast<float>(b);
  g.sinPhi = static_cast<float>(sinPhi);
  g.cosPhi = static_cast<float>(cosPhi);
  return g;
}

namespace {

// One straight, branch-free loop over a row (vectorised by the compiler): closed-form
// ray / elliptic-cylinder intersection in ellipse-scaled coordinates, then the water plane.
// Restrict-qualified parameters tell the compiler that the rows do not overlap.
void intersectRow(const BulkGeometry g, const float* __restrict dxs, const float* __restrict dys,
                  const float* __restrict dzs, int count, bool water, float waterSurface,
                  float* __restrict outT, float* __restrict outZ, float* __restrict outTurns,
                  float* __restrict outCos, std::uint32_t* __restrict outSurface) {
  for (int k = 0; k < count; ++k) {
    const float dx = dxs[k];
    const float dy = dys[k];
    const float dz = dzs[k];
    const float du = g.rowU[0] * dx + g.rowU[1] * dy + g.rowU[2] * dz;
    const float dw = g.rowW[0] * dx + g.rowW[1] * dy + g.rowW[2] * dz;
    const float dzPipe = g.rowZ[0] * dx + g.rowZ[1] * dy + g.rowZ[2] * dz;
    const float qa = std::max(du * du + dw * dw, 1e-30f);
    const float qb = 2.0f * (g.ou * du + g.ow * dw);
    const float root = std::sqrt(std::max(qb * qb - 4.0f * qa * g.qc, 0.0f));  // qc < 0
    // The larger root as -2c / (b + root): root > |b| since c < 0, and c is far from 0 (the
    // camera is well inside the pipe), so this one division is accurate for either sign of b.
    const float t = (-2.0f * g.qc) / (qb + root);
    const float us = g.ou + t * du;
    const float ws = g.ow + t * dw;
    const float ua = us * g.a;
    const float wb = ws * g.b;
    const float x = ua * g.sinPhi + wb * g.cosPhi;
    const float negY = ua * g.cosPhi - wb * g.sinPhi;
    float turns = fastAtan2(x, negY) * 0.159154943f;
    turns += turns < 0.0f ? 1.0f : 0.0f;
    const float nu = us / g.a;
    const float nw = ws / g.b;
    const float cosWall = std::max((du * us + dw * ws) / std::sqrt(nu * nu + nw * nw), 0.0f);
    const float dyPipe = g.rowY[0] * dx + g.rowY[1] * dy + g.rowY[2] * dz;
    const float tWater = (waterSurface - g.oy) / std::max(dyPipe, 1e-12f);
    const bool onWater = water & (dyPipe > 1e-12f) & (tWater < t);
    const float tHit = onWater ? tWater : t;
    outT[k] = tHit;
    outZ[k] = g.oz + tHit * dzPipe;
    outTurns[k] = turns;
    outCos[k] = onWater ? dyPipe : cosWall;
    outSurface[k] = onWater ? kWater : kWall;
  }
}

}  // namespace

void Simulator::Impl::bulkRow(const BulkGeometry& g, const CameraRays& r, std::size_t first,
                              int count, BulkRow& row) const {
  intersectRow(g, r.dx.data() + first, r.dy.data() + first, r.dz.data() + first, count,
               waterY.has_value(), waterY ? static_cast<float>(*waterY) : 0.0f, row.t.data(),
               row.z.data(), row.turns.data(), row.cosIncidence.data(), row.surface.data());
}

double Simulator::Impl::laserRadiance(const Hit& hit, const geometry::RigidTransform& rigFromPipe,
                                      double footprintMm) const {
  const Eigen::Vector3d point = rigFromPipe * hit.pointPipe;
  const double distance = plane.signedDistance(point);
  // The pixel's box integral of the Gaussian sheet, for a plane distance varying linearly over
  // the pixel: the Gaussian widened by the footprint's variance, same integral (exact centroid).
  const double sigma = params.imaging.laserSigmaMm;
  const double variance = sigma * sigma + footprintMm * footprintMm;
  const double amplitude = sigma / std::sqrt(variance);
  const HarshParams& harsh = params.harsh;
  const bool ghost = harsh.ghostRelativeIntensity > 0.0;
  const double ghostDistance = distance - harsh.ghostOffsetMm;
  const double reach2 = 4.5 * 4.5 * variance;
  if (distance * distance > reach2 && (!ghost || ghostDistance * ghostDistance > reach2)) {
    return 0.0;
  }
  const Eigen::Vector3d fromEmitter = point - params.laser.emitterInRigMm;
  const Eigen::Vector3d inPlane = fromEmitter - plane.normal.dot(fromEmitter) * plane.normal;
  const double emitterMm = inPlane.norm();
  if (!(emitterMm > 1e-6)) return 0.0;
  const Eigen::Vector3d normalRig = rigFromPipe.rotation * hit.normalPipe;
  // The sheet travels outward from the emitter; the surface faces back towards it.
  const double cosLaser = std::max(0.0, -(inPlane / emitterMm).dot(normalRig));
  double clockTurns = std::atan2(inPlane.dot(emitterAxisX), inPlane.dot(emitterAxisUp)) / kTwoPi;
  clockTurns -= std::floor(clockTurns);
  const double position = clockTurns * kPeakTableSize;
  const int i0 = std::min(kPeakTableSize - 1, static_cast<int>(position));
  const int i1 = i0 + 1 == kPeakTableSize ? 0 : i0 + 1;
  const double f = position - i0;
  const double peak = static_cast<double>(peakTable[static_cast<std::size_t>(i0)]) * (1.0 - f) +
                      static_cast<double>(peakTable[static_cast<std::size_t>(i1)]) * f;
  double reflectance = kWaterLaserAlbedo;
  if (hit.surface == Surface::Wall) {
    double turns = hit.clockRad / kTwoPi;
    turns -= std::floor(turns);
    reflectance = static_cast<double>(
        texture.laserAlbedo(static_cast<float>(turns), static_cast<float>(hit.pointPipe.z())));
  }
  const double common =
      amplitude * peak * (pipe.nominalRadiusMm() / emitterMm) * cosLaser * reflectance;
  double radiance = common * std::exp(-0.5 * distance * distance / variance);
  if (ghost && ghostDistance * ghostDistance <= reach2) {
    // Partial arc with 10-degree raised-cosine tapers at both ends.
    const double clockDeg = clockTurns * 360.0;
    double from = std::fmod(harsh.ghostClockFromDeg, 360.0);
    if (from < 0.0) from += 360.0;
    double span = std::fmod(harsh.ghostClockToDeg - harsh.ghostClockFromDeg, 360.0);
    if (span < 0.0) span += 360.0;
    double into = clockDeg - from;
    if (into < 0.0) into += 360.0;
    if (into <= span) {
      constexpr double kTaperDeg = 10.0;
      const double edge = std::min(into, span - into);
      const double taper = edge >= kTaperDeg ? 1.0 : 0.5 * (1.0 - std::cos(kPi * edge / kTaperDeg));
      radiance += harsh.ghostRelativeIntensity * taper * common *
                  std::exp(-0.5 * ghostDistance * ghostDistance / variance);
    }
  }
  return radiance;
}

void Simulator::Impl::renderIr(int camera, std::int64_t frame,
                               const geometry::RigidTransform& pipeFromRig, bool laser,
                               cv::Mat& image) {
  const CameraRays& r = rays[static_cast<std::size_t>(camera)];
  const geometry::RigidTransform rigFromPipe = pipeFromRig.inverse();
  const Eigen::Vector3d origin = pipeFromRig * r.centreInRig;
  const Eigen::Matrix3d& rotation = pipeFromRig.rotation;
  const ImagingParams& im = params.imaging;
  const int width = r.width;
  const int height = r.height;
  const BulkGeometry g = bulkGeometry(r, pipeFromRig);
  const float planeAtCentre = static_cast<float>(plane.signedDistance(r.centreInRig));
  const float black = static_cast<float>(im.blackLevelDn);
  const float ambientScale = static_cast<float>(im.ambientDn * irShadingScale);
  const float waterAlbedo = static_cast<float>(kWaterAmbientAlbedo);
  const bool defects = pipe.maxProtrusionMm() > 0.0 || pipe.maxCavityMm() > 0.0;
  const float defectsFrom = static_cast<float>(pipe.defectsFromMm());
  const float defectsTo = static_cast<float>(pipe.defectsToMm());
  const float bracket = static_cast<float>(pipe.maxProtrusionMm() + pipe.maxCavityMm() + 1.0 +
                                           2.0 * (pipe.semiMajorMm() - pipe.semiMinorMm()));
  const double innermostMm = pipe.semiMinorMm() - pipe.maxProtrusionMm() - 1.0;
  const double clockPerMm = std::hypot(origin.x(), origin.y()) / (innermostMm * innermostMm);

  // Pass 1: every pixel against the reference wall and the water, in float.
  exactPixels.clear();
  for (int v = 0; v < height; ++v) {
    const std::size_t first = static_cast<std::size_t>(v) * static_cast<std::size_t>(width);
    bulkRow(g, r, first, width, bulk);
    for (int u = 0; u < width; ++u) {
      const std::size_t i = first + static_cast<std::size_t>(u);
      const std::size_t k = static_cast<std::size_t>(u);
      const float t = bulk.t[k];
      const float z = bulk.z[k];
      float albedo = waterAlbedo;
      if (bulk.surface[k] == kWall) {
        albedo = texture.irAlbedo(bulk.turns[k], z);
        if (defects && mayMeetDefect(z, bulk.turns[k], bulk.cosIncidence[k], bracket, defectsFrom,
                                     defectsTo, clockPerMm)) {
          exactPixels.push_back(static_cast<std::uint32_t>(i));
        }
      }
      surfaceBuffer[i] = static_cast<std::uint8_t>(bulk.surface[k]);
      irBuffer[i] = black + ambientScale * albedo * r.beam[i] * bulk.cosIncidence[k] / (t * t);
      tBuffer[i] = t;
      distBuffer[i] = planeAtCentre + t * r.planeDot[i];
    }
  }
  // Pass 2: pixels whose ray may meet a defect, exactly (double, height field iterated).
  for (const std::uint32_t i : exactPixels) {
    const Eigen::Vector3d dir = rotation * r.direction(i);
    double tLo = 0.0;
    double tHi = 0.0;
    double minEdge = pipe.minEdgeMm();
    if (!touchesDefects(origin, dir, tLo, tHi, &minEdge)) continue;
    const Hit hit = castBracketed(origin, dir, true, tLo, tHi, minEdge);
    if (hit.surface != Surface::Wall) continue;  // water: pass 1 had it right
    double turns = hit.clockRad / kTwoPi;
    turns -= std::floor(turns);
    const double albedo = static_cast<double>(
        texture.irAlbedo(static_cast<float>(turns), static_cast<float>(hit.pointPipe.z())));
    const double cosIncidence = std::max(0.0, -hit.normalPipe.dot(dir));
    irBuffer[i] = static_cast<float>(im.blackLevelDn + im.ambientDn * irShadingScale * albedo *
                                                           static_cast<double>(r.beam[i]) *
                                                           cosIncidence / (hit.t * hit.t));
    tBuffer[i] = static_cast<float>(hit.t);
    distBuffer[i] = static_cast<float>(plane.signedDistance(r.centreInRig) +
                                       hit.t * static_cast<double>(r.planeDot[i]));
  }
  // Pass 3: the laser sheet (and ghost) where the hit lies near it.
  if (laser) {
    const float reach = static_cast<float>(stripeReachMm);
    const bool ghost = params.harsh.ghostRelativeIntensity > 0.0;
    const float ghostOffset = static_cast<float>(params.harsh.ghostOffsetMm);
    const int samples = im.supersample;
    for (int v = 0; v < height; ++v) {
      for (int u = 0; u < width; ++u) {
        const std::size_t i = static_cast<std::size_t>(v) * static_cast<std::size_t>(width) +
                              static_cast<std::size_t>(u);
        const float distance = distBuffer[i];
        if (!(std::abs(distance) < reach) && !(ghost && std::abs(distance - ghostOffset) < reach)) {
          continue;
        }
        if (samples == 1) {
          // Footprint: the plane distance's change across the pixel, from the neighbours on the
          // same surface (central differences, one-sided at borders and surface changes).
          auto slope = [&](std::size_t minus, bool hasMinus, std::size_t plus, bool hasPlus) {
            hasMinus = hasMinus && surfaceBuffer[minus] == surfaceBuffer[i];
            hasPlus = hasPlus && surfaceBuffer[plus] == surfaceBuffer[i];
            if (hasMinus && hasPlus)
              return 0.5 * (static_cast<double>(distBuffer[plus]) -
                            static_cast<double>(distBuffer[minus]));
            if (hasPlus) return static_cast<double>(distBuffer[plus] - distance);
            if (hasMinus) return static_cast<double>(distance - distBuffer[minus]);
            return 0.0;
          };
          const double du =
              slope(i - (u > 0 ? 1 : 0), u > 0, i + (u + 1 < width ? 1 : 0), u + 1 < width);
          const double dv =
              slope(i - (v > 0 ? static_cast<std::size_t>(width) : 0), v > 0,
                    i + (v + 1 < height ? static_cast<std::size_t>(width) : 0), v + 1 < height);
          const Eigen::Vector3d dir = rotation * r.direction(i);
          Hit hit;
          hit.t = static_cast<double>(tBuffer[i]);
          hit.pointPipe = origin + hit.t * dir;
          if (surfaceBuffer[i] == kWater) {
            hit.surface = Surface::Water;
            hit.normalPipe = -Eigen::Vector3d::UnitY();
          } else {
            hit.surface = Surface::Wall;
            finishWallHit(hit);
          }
          irBuffer[i] += static_cast<float>(
              laserRadiance(hit, rigFromPipe, std::sqrt((du * du + dv * dv) / 12.0)));
          continue;
        }
        // Reference quality: S x S sub-rays interpolated from the neighbouring rays.
        double sum = 0.0;
        for (int sy = 0; sy < samples; ++sy) {
          const double ov = (sy + 0.5) / samples - 0.5;
          for (int sx = 0; sx < samples; ++sx) {
            const double ou = (sx + 0.5) / samples - 0.5;
            const int nu = std::clamp(u + (ou >= 0.0 ? 1 : -1), 0, width - 1);
            const int nv = std::clamp(v + (ov >= 0.0 ? 1 : -1), 0, height - 1);
            const double wu = nu == u ? 0.0 : std::abs(ou);
            const double wv = nv == v ? 0.0 : std::abs(ov);
            const std::size_t w = static_cast<std::size_t>(width);
            const std::size_t iu = static_cast<std::size_t>(v) * w + static_cast<std::size_t>(nu);
            const std::size_t iv = static_cast<std::size_t>(nv) * w + static_cast<std::size_t>(u);
            const std::size_t iuv = static_cast<std::size_t>(nv) * w + static_cast<std::size_t>(nu);
            const Eigen::Vector3d sub =
                ((1.0 - wu) * (1.0 - wv) * r.direction(i) + wu * (1.0 - wv) * r.direction(iu) +
                 (1.0 - wu) * wv * r.direction(iv) + wu * wv * r.direction(iuv))
                    .normalized();
            const Hit subHit = cast(origin, rotation * sub);
            if (subHit.surface != Surface::None) sum += laserRadiance(subHit, rigFromPipe, 0.0);
          }
        }
        irBuffer[i] += static_cast<float>(sum / (samples * samples));
      }
    }
  }
  blurPlane(irBuffer.data(), scratch.data(), width, height, width, irKernel);
  const std::uint64_t key = detail::streamKey(params.seed, camera == 0 ? kLeftNoise : kRightNoise,
                                              static_cast<std::uint64_t>(frame) << 24);
  const float read2 = static_cast<float>(im.readNoiseDn * im.readNoiseDn);
  const float gain = static_cast<float>(im.gainDnPerElectron);
  const bool noisy = read2 > 0.0f || gain > 0.0f;
  for (int v = 0; v < height; ++v) {
    std::uint8_t* row = image.ptr<std::uint8_t>(v);
    const std::size_t base = static_cast<std::size_t>(v) * static_cast<std::size_t>(width);
    for (int u = 0; u < width; ++u) {
      const std::size_t i = base + static_cast<std::size_t>(u);
      float value = irBuffer[i];
      if (noisy) {
        const float variance = read2 + gain * std::max(0.0f, value - black);
        value += std::sqrt(variance) * noise(key, i);
      }
      row[u] = static_cast<std::uint8_t>(std::clamp(value, 0.0f, 255.0f) + 0.5f);
    }
  }
}

void Simulator::Impl::renderRgb(std::int64_t frame, const geometry::RigidTransform& pipeFromRig,
                                cv::Mat& image) {
  const CameraRays& r = rays[2];
  const Eigen::Vector3d origin = pipeFromRig * r.centreInRig;
  const Eigen::Matrix3d& rotation = pipeFromRig.rotation;
  const ImagingParams& im = params.imaging;
  const std::size_t pixels = r.dx.size();
  float* planes[3] = {rgbBuffer.data(), rgbBuffer.data() + pixels, rgbBuffer.data() + 2 * pixels};
  constexpr float kWaterBgr[3] = {0.16f, 0.20f, 0.19f};
  constexpr float kJoint[3] = {0.22f, 0.22f, 0.22f};
  constexpr float kRustPit[3] = {0.08f, 0.18f, 0.36f};
  constexpr float kDeposit[3] = {0.55f, 0.45f, 0.38f};
  const BulkGeometry g = bulkGeometry(r, pipeFromRig);
  const float lamp = static_cast<float>(im.lampDn);
  const float shadingScale = static_cast<float>(rgbShadingScale);
  constexpr float kFill = 0.02f;  // dim fill light so that the far pipe is not pure black
  const bool defects = pipe.maxProtrusionMm() > 0.0 || pipe.maxCavityMm() > 0.0;
  const float defectsFrom = static_cast<float>(pipe.defectsFromMm());
  const float defectsTo = static_cast<float>(pipe.defectsToMm());
  const float bracket = static_cast<float>(pipe.maxProtrusionMm() + pipe.maxCavityMm() + 1.0 +
                                           2.0 * (pipe.semiMajorMm() - pipe.semiMinorMm()));
  const double innermostMm = pipe.semiMinorMm() - pipe.maxProtrusionMm() - 1.0;
  const double clockPerMm = std::hypot(origin.x(), origin.y()) / (innermostMm * innermostMm);
  exactPixels.clear();
  for (int v = 0; v < r.height; ++v) {
    const std::size_t first = static_cast<std::size_t>(v) * static_cast<std::size_t>(r.width);
    bulkRow(g, r, first, r.width, bulk);
    for (int u = 0; u < r.width; ++u) {
      const std::size_t i = first + static_cast<std::size_t>(u);
      const std::size_t k = static_cast<std::size_t>(u);
      float colour[3];
      if (bulk.surface[k] == kWater) {
        for (int c = 0; c < 3; ++c) colour[c] = kWaterBgr[c];
      } else {
        texture.bgr(bulk.turns[k], bulk.z[k], colour);
        if (defects && mayMeetDefect(bulk.z[k], bulk.turns[k], bulk.cosIncidence[k], bracket,
                                     defectsFrom, defectsTo, clockPerMm)) {
          exactPixels.push_back(static_cast<std::uint32_t>(i));
        }
      }
      const float t = bulk.t[k];
      const float shading = r.beam[i] * bulk.cosIncidence[k] * shadingScale / (t * t);
      for (int c = 0; c < 3; ++c) planes[c][i] = lamp * colour[c] * (shading + kFill);
    }
  }
  for (const std::uint32_t i : exactPixels) {
    const Eigen::Vector3d dir = rotation * r.direction(i);
    double tLo = 0.0;
    double tHi = 0.0;
    double minEdge = pipe.minEdgeMm();
    if (!touchesDefects(origin, dir, tLo, tHi, &minEdge)) continue;
    const Hit hit = castBracketed(origin, dir, true, tLo, tHi, minEdge);
    if (hit.surface != Surface::Wall) continue;
    double turns = hit.clockRad / kTwoPi;
    turns -= std::floor(turns);
    float colour[3];
    texture.bgr(static_cast<float>(turns), static_cast<float>(hit.pointPipe.z()), colour);
    if (hit.dominantDefect >= 0) {
      const Defect& d = pipe.defects()[static_cast<std::size_t>(hit.dominantDefect)];
      const float* tint = d.shape == DefectShape::Band ? kJoint
                          : d.peakMm > 0.0             ? kRustPit
                                                       : kDeposit;
      const float weight = static_cast<float>(0.8 * hit.defectWeight);
      for (int c = 0; c < 3; ++c) colour[c] = colour[c] * (1.0f - weight) + tint[c] * weight;
    }
    const double cosIncidence = std::max(0.0, -hit.normalPipe.dot(dir));
    const float shading = static_cast<float>(static_cast<double>(r.beam[i]) * cosIncidence *
                                             rgbShadingScale / (hit.t * hit.t));
    for (int c = 0; c < 3; ++c) planes[c][i] = lamp * colour[c] * (shading + kFill);
  }
  for (float* plane3 : planes) {
    blurPlane(plane3, scratch.data(), r.width, r.height, r.width, rgbKernel);
  }
  const std::uint64_t key =
      detail::streamKey(params.seed, kRgbNoise, static_cast<std::uint64_t>(frame) << 24);
  const float read2 = static_cast<float>(im.rgbReadNoiseDn * im.rgbReadNoiseDn);
  const float gain = static_cast<float>(im.rgbGainDnPerElectron);
  const bool noisy = read2 > 0.0f || gain > 0.0f;
  for (int v = 0; v < r.height; ++v) {
    std::uint8_t* row = image.ptr<std::uint8_t>(v);
    for (int u = 0; u < r.width; ++u) {
      const std::size_t i = static_cast<std::size_t>(v) * static_cast<std::size_t>(r.width) +
                            static_cast<std::size_t>(u);
      for (int c = 0; c < 3; ++c) {
        float value = planes[c][i];
        if (noisy) {
          const float variance = read2 + gain * std::max(0.0f, value);
          value += std::sqrt(variance) * noise(key + static_cast<std::uint64_t>(c) * pixels, i);
        }
        const int index = static_cast<int>(std::clamp(2.0f * value + 0.5f, 0.0f, 2047.0f));
        row[3 * u + c] = rgbTone[static_cast<std::size_t>(index)];
      }
    }
  }
}

Simulator::Simulator(const ScenarioParams& params) : impl_(std::make_unique<Impl>(params)) {}
Simulator::~Simulator() = default;

const ScenarioParams& Simulator::params() const {
  return impl_->params;
}
const geometry::Rig& Simulator::rig() const {
  return impl_->rig;
}
const geometry::Plane& Simulator::truePlaneInRig() const {
  return impl_->plane;
}
const PipeModel& Simulator::pipe() const {
  return impl_->pipe;
}
const RobotTrajectory& Simulator::trajectory() const {
  return impl_->trajectory;
}
std::int64_t Simulator::frameCount() const {
  return impl_->params.frameCount;
}

void Simulator::render(std::int64_t frameIndex, FrameSet& frame) {
  Impl& s = *impl_;
  const FrameTruth t = truth(frameIndex);
  frame.index = frameIndex;
  frame.timestampNs = t.timestampNs;
  frame.encoderCounts = t.encoderCounts;
  frame.left.create(s.rig.left.heightPx, s.rig.left.widthPx, CV_8UC1);
  frame.right.create(s.rig.right.heightPx, s.rig.right.widthPx, CV_8UC1);
  s.renderIr(0, frameIndex, t.pipeFromRig, t.laserOn, frame.left);
  s.renderIr(1, frameIndex, t.pipeFromRig, t.laserOn, frame.right);
  if (s.params.imaging.renderRgb) {
    frame.rgb.create(s.rig.rgb.heightPx, s.rig.rgb.widthPx, CV_8UC3);
    s.renderRgb(frameIndex, t.pipeFromRig, frame.rgb);
  } else {
    frame.rgb.release();
  }
}

FrameTruth Simulator::truth(std::int64_t frameIndex) const {
  const Impl& s = *impl_;
  FrameTruth t;
  t.index = frameIndex;
  t.timestampNs =
      static_cast<std::int64_t>(std::llround(static_cast<double>(frameIndex) * 1e9 / s.params.fps));
  t.pathMm = s.pathMm(frameIndex);
  t.encoderCounts = s.trajectory.encoderCounts(t.pathMm);
  t.pipeFromRig = s.trajectory.pipeFromRig(t.pathMm);
  const Attitude a = s.trajectory.attitude(t.pathMm);
  t.yawDeg = a.yawDeg;
  t.pitchDeg = a.pitchDeg;
  t.rollDeg = a.rollDeg;
  t.laserOn = s.laserOn(frameIndex);
  auto ringAxial = [&s](const geometry::RigidTransform& pose) {
    const Eigen::Vector3d n = pose.rotation * s.plane.normal;
    const double d = s.plane.offset - n.dot(pose.translation);
    return -d / n.z();
  };
  t.ringAxialMm = ringAxial(t.pipeFromRig);
  t.distanceMm = t.ringAxialMm - ringAxial(s.trajectory.pipeFromRig(0.0));
  t.meanDiameterMm = s.pipe.meanDiameterMm(t.ringAxialMm, false);
  t.meanDiameterWithDefectsMm = s.pipe.meanDiameterMm(t.ringAxialMm, true);
  return t;
}

std::vector<TrueRingPoint> Simulator::trueRingPoints(std::int64_t frameIndex, int count) const {
  const Impl& s = *impl_;
  std::vector<TrueRingPoint> points;
  if (count <= 0) return points;
  points.reserve(static_cast<std::size_t>(count));
  const geometry::RigidTransform pipeFromRig = s.trajectory.pipeFromRig(s.pathMm(frameIndex));
  const geometry::RigidTransform rigFromPipe = pipeFromRig.inverse();
  const Eigen::Vector3d n = pipeFromRig.rotation * s.plane.normal;
  const double d = s.plane.offset - n.dot(pipeFromRig.translation);
  const geometry::RigidTransform* poses[2] = {nullptr, &s.rig.rightFromLeft};
  const geometry::CameraModel* cameras[2] = {&s.rig.left, &s.rig.right};
  for (int k = 0; k < count; ++k) {
    TrueRingPoint point;
    point.clockDeg = 360.0 * k / count;
    const double clock = point.clockDeg * kRadPerDeg;
    const double sx = std::sin(clock);
    const double sy = -std::cos(clock);
    // z on the plane for wall radius r: n.(r sx, r sy, z) + d = 0; r depends on z through the
    // height field. Fixed-point iteration contracts by (plane tilt x wall slope) << 1.
    double z = -d / n.z();
    double radius = 0.0;
    for (int iteration = 0; iteration < 200; ++iteration) {
      radius = s.pipe.wallRadiusMm(point.clockDeg, z);
      const double next = -(d + n.x() * radius * sx + n.y() * radius * sy) / n.z();
      const bool done = std::abs(next - z) < 1e-10;
      z = next;
      if (done) break;
    }
    radius = s.pipe.wallRadiusMm(point.clockDeg, z);
    point.inPipeMm = Eigen::Vector3d(radius * sx, radius * sy, z);
    point.inRigMm = rigFromPipe * point.inPipeMm;
    point.deviationMm = s.pipe.deviationMm(point.clockDeg, z);
    point.underWater = s.waterY && point.inPipeMm.y() > *s.waterY;
    for (int c = 0; c < 2; ++c) {
      const Eigen::Vector3d inCamera = poses[c] ? *poses[c] * point.inRigMm : point.inRigMm;
      bool visible = inCamera.z() > 1.0 && !point.underWater;
      Eigen::Vector2d pixel = Eigen::Vector2d::Zero();
      if (visible) {
        pixel = cameras[c]->project(inCamera);
        visible = cameras[c]->contains(pixel);
      }
      if (visible) {
        const Eigen::Vector3d centre =
            pipeFromRig * s.rays[static_cast<std::size_t>(c)].centreInRig;
        const Eigen::Vector3d toPoint = point.inPipeMm - centre;
        const double length = toPoint.norm();
        const Hit hit = s.cast(centre, toPoint / length);
        visible = hit.surface == Surface::Wall && std::abs(hit.t - length) < 1e-3;
      }
      if (c == 0) {
        point.visibleLeft = visible;
        point.leftPixel = pixel;
      } else {
        point.visibleRight = visible;
        point.rightPixel = pixel;
      }
    }
    points.push_back(point);
  }
  return points;
}

}  // namespace pipescan::sim
