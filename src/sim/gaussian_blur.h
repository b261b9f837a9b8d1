#pragma once

// The cameras' optical blur: a separable Gaussian PSF with replicated borders.

#include <vector>

namespace pipescan::sim::detail {

/// Normalised taps of a Gaussian of `sigma` px over +-ceil(2.5 sigma) (at least +-1); a single
/// tap of 1 when sigma <= 0. Replaces `kernel`'s contents.
void gaussianKernel(double sigma, std::vector<float>& kernel);

/// Blurs the width x height float plane `image` (row stride `stride`) in place by `kernel` along
/// rows then columns, using `scratch` (same layout). No allocation; a one-tap kernel is a no-op.
void blurPlane(float* image, float* scratch, int width, int height, int stride,
               const std::vector<float>& kernel);

}  // namespace pipescan::sim::detail
