#include "pipescan/map/ring_deviation_filter.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <string>

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include "pipescan/common/input_error.h"

namespace pipescan::map {

namespace {

constexpr int kMaxHarmonics = 4;
constexpr int kMaxParameters = 1 + 2 * kMaxHarmonics;
constexpr int kMaxHalfWidth = 8;
constexpr int kFitIterations = 4;
constexpr int kSectors = 12;
constexpr int kMinSectorsForHarmonics = 10;
// The exclusion cut never drops below this: a noiseless ring would otherwise exclude points
// over float rounding.
constexpr float kMinCutMm = 0.15f;
constexpr float kMadToSigma = 1.4826f;
constexpr float kCutSigmas = 3.0f;

using Vector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxParameters, 1>;
using Matrix =
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxParameters, kMaxParameters>;

// Basis 1, cos t, sin t, cos 2t, sin 2t, ... up to `harmonics`, from cos t and sin t.
void basis(float cosine, float sine, int harmonics, Vector& out) {
  out(0) = 1.0;
  const double c1 = static_cast<double>(cosine);
  const double s1 = static_cast<double>(sine);
  double c = c1;
  double s = s1;
  for (int h = 1; h <= harmonics; ++h) {
    out(2 * h - 1) = c;
    out(2 * h) = s;
    const double nextC = c * c1 - s * s1;
    const double nextS = s * c1 + c * s1;
    c = nextC;
    s = nextS;
  }
}

float median(std::vector<float>& values, std::size_t count) {
  const auto middle = values.begin() + static_cast<std::ptrdiff_t>(count / 2);
  std::nth_element(values.begin(), middle, values.begin() + static_cast<std::ptrdiff_t>(count));
  float result = *middle;
  if (count % 2 == 0) {
    result = 0.5f * (result + *std::max_element(values.begin(), middle));
  }
  return result;
}

}  // namespace

RingDeviationFilter::RingDeviationFilter(const RingFilterOptions& options) : options_(options) {
  if (!(options.outlierMm > 0.0)) {
    throw InputError("deviation filter option outlier_mm = " + std::to_string(options.outlierMm) +
                     ": must be > 0");
  }
  if (options.despikeHalfWidth < 1 || options.despikeHalfWidth > kMaxHalfWidth) {
    throw InputError(
        "deviation filter option despike_half_width = " + std::to_string(options.despikeHalfWidth) +
        ": must be 1.." + std::to_string(kMaxHalfWidth));
  }
  if (options.shapeHarmonics < 0 || options.shapeHarmonics > kMaxHarmonics) {
    throw InputError(
        "deviation filter option shape_harmonics = " + std::to_string(options.shapeHarmonics) +
        ": must be 0.." + std::to_string(kMaxHarmonics));
  }
}

std::size_t RingDeviationFilter::apply(std::span<SectionSample> samples) {
  const std::size_t n = samples.size();
  if (scratch_.size() < n) {
    scratch_.resize(n);
    cosines_.resize(n);
    sines_.resize(n);
  }
  const auto signedN = static_cast<std::ptrdiff_t>(n);
  // A ring shorter than the window would count its points twice.
  const std::ptrdiff_t halfWidth =
      std::min<std::ptrdiff_t>(options_.despikeHalfWidth, (signedN - 1) / 2);
  const float outlierMm = static_cast<float>(options_.outlierMm);

  std::size_t accepted = 0;
  for (std::size_t i = 0; i < n; ++i) {
    SectionSample& sample = samples[i];
    sample.accepted = false;
    if (!sample.valid || !std::isfinite(sample.localMm)) {
      sample.valid = false;
      continue;
    }
    std::array<float, 2 * kMaxHalfWidth + 1> window{};
    std::size_t count = 0;
    for (std::ptrdiff_t offset = -halfWidth; offset <= halfWidth; ++offset) {
      std::ptrdiff_t k = static_cast<std::ptrdiff_t>(i) + offset;  // |offset| < n
      if (k < 0) k += signedN;
      if (k >= signedN) k -= signedN;
      const auto j = static_cast<std::size_t>(k);
      if (samples[j].valid && std::isfinite(samples[j].localMm))
        window[count++] = samples[j].localMm;
    }
    // With fewer than three values the median cannot outvote a spike: keep the point.
    if (count >= 3) {
      const auto middle = window.begin() + static_cast<std::ptrdiff_t>(count / 2);
      std::nth_element(window.begin(), middle, window.begin() + static_cast<std::ptrdiff_t>(count));
      if (std::abs(sample.localMm - *middle) > outlierMm) continue;
    }
    sample.accepted = true;
    ++accepted;
  }
  fitShape(samples);
  return accepted;
}

void RingDeviationFilter::fitShape(std::span<SectionSample> samples) {
  lastHarmonics_ = 0;
  if (options_.shapeHarmonics == 0) return;

  std::size_t count = 0;
  std::array<int, kSectors> sectorCounts{};
  for (const SectionSample& sample : samples) {
    if (!sample.accepted) continue;
    scratch_[count++] = sample.localMm;
    const int sector =
        std::clamp(static_cast<int>(sample.clockDeg / (360.0f / kSectors)), 0, kSectors - 1);
    ++sectorCounts[static_cast<std::size_t>(sector)];
  }
  if (count == 0) return;
  const int coveredSectors = static_cast<int>(
      std::count_if(sectorCounts.begin(), sectorCounts.end(), [](int c) { return c > 0; }));
  const int harmonics = coveredSectors >= kMinSectorsForHarmonics ? options_.shapeHarmonics : 0;
  const int parameters = 1 + 2 * harmonics;

  Vector coefficients = Vector::Zero(parameters);
  coefficients(0) = static_cast<double>(median(scratch_, count));
  Vector row(parameters);
  if (harmonics > 0) {
    constexpr float kRadPerDeg = 3.14159265358979323846f / 180.0f;
    for (std::size_t i = 0; i < samples.size(); ++i) {
      if (!samples[i].valid) continue;
      cosines_[i] = std::cos(samples[i].clockDeg * kRadPerDeg);
      sines_[i] = std::sin(samples[i].clockDeg * kRadPerDeg);
    }
  }
  auto model = [&](std::size_t i) {
    basis(cosines_[i], sines_[i], harmonics, row);
    return static_cast<float>(row.dot(coefficients));
  };

  if (harmonics > 0) {
    for (int iteration = 0; iteration < kFitIterations; ++iteration) {
      std::size_t residuals = 0;
      for (std::size_t i = 0; i < samples.size(); ++i) {
        if (samples[i].accepted) scratch_[residuals++] = std::abs(samples[i].localMm - model(i));
      }
      const float sigma = kMadToSigma * median(scratch_, residuals);
      const float cut = std::max(kCutSigmas * sigma, kMinCutMm);
      Matrix normal = Matrix::Zero(parameters, parameters);
      Vector rhs = Vector::Zero(parameters);
      int inliers = 0;
      for (std::size_t i = 0; i < samples.size(); ++i) {
        if (!samples[i].accepted) continue;
        basis(cosines_[i], sines_[i], harmonics, row);
        const double value = static_cast<double>(samples[i].localMm);
        if (std::abs(value - row.dot(coefficients)) > static_cast<double>(cut)) continue;
        normal.noalias() += row * row.transpose();
        rhs += value * row;
        ++inliers;
      }
      if (inliers < 4 * parameters) break;
      const Eigen::LDLT<Matrix> solver(normal);
      if (solver.info() != Eigen::Success) break;
      const Vector solution = solver.solve(rhs);
      if (!solution.allFinite()) break;
      coefficients = solution;
    }
  }
  lastHarmonics_ = harmonics;
  if (harmonics == 0) {
    for (SectionSample& sample : samples) {
      if (sample.valid) sample.localMm -= static_cast<float>(coefficients(0));
    }
    return;
  }
  for (std::size_t i = 0; i < samples.size(); ++i) {
    if (samples[i].valid) samples[i].localMm -= model(i);
  }
}

}  // namespace pipescan::map
