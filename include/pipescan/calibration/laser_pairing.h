#pragma once

#include <vector>

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>

#include "pipescan/calibration/rig_check.h"
#include "pipescan/geometry/rig.h"
#include "pipescan/geometry/stereo_rectification.h"
#include "pipescan/vision/image_ring_tracker.h"

namespace pipescan::calibration {

/// How the left and right laser rings of a frame are paired point to point, without the rig's
/// epipolar geometry (docs/calibration.md, "Pairing the rings" gives the measurements).
enum class RingPairing {
  /// Ray i of the left image with ray i of the right: the same clock angle about each raw
  /// image's own ring centre. Biased by the cameras' relative roll, the lens distortion and the
  /// perspective of the ring (1.5 px median row error on the simulator's rig): for comparison.
  RawClock,
  /// The same clock angle about each ring's centroid after undistortion and the rig's rotation
  /// into the rectified frames. Biased where the laser plane is tilted about the rig's y axis:
  /// the right ring is then narrower or wider than the left (0.22 px median on the simulator).
  RectifiedClock,
  /// As RectifiedClock, but each ring is first normalised by its own area moments (centroid,
  /// then a row-preserving whitening of its second moments): the true rig relates the two
  /// rectified rings by a row-preserving affine map (the laser plane's homography), which this
  /// normalisation undoes exactly, while a vertical shift or scale of the right ring (pitch,
  /// focal length) still shows as row error. The default.
  RectifiedShape,
};

/// Tuning of the pairing. Plain value type.
struct LaserPairingOptions {
  int rayCount = 720;                    ///< Rays per image and revolution, 90..12000.
  vision::RingTrackerOptions tracker;    ///< How the stripe is found on each ray.
  double minValidFraction = 0.9;         ///< Fewer valid rays in either image: frame skipped.
  double maxGapDeg = 10.0;               ///< A longer run of invalid rays: frame skipped.
  double maxTiltFromVerticalDeg = 45.0;  ///< Left points whose stripe runs further from
                                         ///< vertical (in the image used for pairing) are
                                         ///< not paired: there a pairing error along the
                                         ///< stripe moves the row.
  RingPairing method = RingPairing::RectifiedShape;
};

/// What became of one frame.
enum class FramePairingResult {
  Paired,          ///< Correspondences were appended.
  NoRing,          ///< Either image has no laser ring.
  RingIncomplete,  ///< A ring is partly missing (too few rays, or a long gap): skipped, as
                   ///< its area moments would differ between the images.
};

/// Pairs the laser ring points of stereo frames for checkRig(). Each frame's rings are found
/// afresh (ImageRingTracker with a full search: frames may be far apart in the run). The rig's
/// lens models and rotations are used to undistort and rectify (except for RawClock); its
/// epipolar constraint (equal rows) is not: every pair's row error is what the images show.
/// Preallocated at construction; pairFrame() only grows `out`. Bound to one thread.
class LaserPairer {
 public:
  /// Throws InputError when options.rayCount is outside 90..12000.
  LaserPairer(const geometry::Rig& rig, const LaserPairingOptions& options);

  /// Finds both rings of one frame (raw CV_8UC1 images of the rig's IR size) and appends their
  /// pairs to `out`.
  FramePairingResult pairFrame(const cv::Mat& left, const cv::Mat& right,
                               std::vector<LaserCorrespondence>& out);

  const LaserPairingOptions& options() const { return options_; }

 private:
  // One image's ring in the coordinates the pairing works in.
  struct Ring {
    std::vector<Eigen::Vector2d> rawPx;       // per ray
    std::vector<Eigen::Vector2d> pairingPx;   // per ray: raw (RawClock) or rectified px
    std::vector<unsigned char> valid;         // per ray
    std::vector<Eigen::Vector2d> normalised;  // per ray, about the centroid (whitened)
    std::vector<double> angle;                // per ray, of `normalised`
    std::vector<int> byAngle;                 // valid rays sorted by angle
  };

  // Finds one image's ring; Paired means complete enough to pair.
  FramePairingResult extract(vision::ImageRingTracker& tracker, const cv::Mat& image, bool isLeft,
                             Ring& ring);
  void normalise(Ring& ring) const;
  bool rightAtAngle(double angle, Eigen::Vector2d& rawPx) const;

  geometry::Rig rig_;
  LaserPairingOptions options_;
  geometry::StereoRectification rectification_;
  vision::ImageRingTracker leftTracker_;
  vision::ImageRingTracker rightTracker_;
  Ring left_;
  Ring right_;
};

}  // namespace pipescan::calibration
