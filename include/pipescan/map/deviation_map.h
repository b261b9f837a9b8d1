#pragma once

#include <cstdint>
#include <vector>

#include "pipescan/map/defect.h"
#include "pipescan/map/defect_segmenter.h"
#include "pipescan/map/map_overview.h"
#include "pipescan/map/ring_deviation_filter.h"
#include "pipescan/profile/ring_scan.h"

namespace pipescan::map {

/// Resolution and memory of the deviation field. Plain value type; validated by DeviationMap.
struct DeviationMapOptions {
  double clockBinDeg = 0.5;  ///< Column width, deg; 360 / clockBinDeg must be a whole number.
  double rowMm = 1.0;        ///< Row length along the pipe, mm.
  /// Rows kept open for late data (the robot backing up, a tilted ring spanning rows); data
  /// further behind the furthest row reached is dropped and counted.
  int windowRows = 256;
  /// An empty cell between two measured cells of its column at most gapFillRows + 1 rows
  /// apart is interpolated (rings spaced a little wider than a row leave no stripes), unless
  /// their local deviations differ by the defect threshold or more: that is an edge, or the
  /// shadow behind a protrusion that the cameras cannot see, and stays empty. 0: off.
  int gapFillRows = 4;
  /// Likewise along the ring: a run of at most clockGapFillColumns empty columns between two
  /// filled cells of a row is interpolated (rings with fewer rays than columns leave no
  /// stripes), with the same edge rule. 0: off.
  int clockGapFillColumns = 2;
  int overviewMaxRows = 2048;  ///< Rows of the bounded overview behind the pictures (even).
  /// All-round changes (a joint, a band of deposit) are invisible to each ring's deviation,
  /// because the scan core fits the ring's circle to them. The rows' fitted radius minus its
  /// median over this length of pipe (centred, mm) is added back to both fields, so that a band
  /// shorter than about half of it shows; the median keeps a step in diameter (a change of pipe)
  /// flat. At most windowRows rows; 0: off.
  double bandWindowMm = 200.0;
  /// Points whose stripe quality (RingPoint::quality) is below this are left out of the field
  /// (they stay in the mesh): the scan core marks stripes it could only partly see, e.g. at the
  /// far edge of a protrusion, where the position is biased. 0 keeps every valid point.
  double minPointQuality = 0.0;
  RingFilterOptions filter;
  DefectOptions defects;
};

/// The deviation field over (clock angle x distance along the pipe), built ring by ring with
/// memory that does not grow with the run: a window of open rows (sums per cell), the streaming
/// defect segmenter, and the bounded overview for the pictures.
///
/// Each valid ring point is placed by its clock position about the ring centre
/// (CrossSectionFrame) and its axial position, ring distance + the point's offset along the
/// axis from the ring centre (so a tilted laser plane puts each point where it is on the wall).
/// Two fields are kept: the deviation from round (RingPoint::deviationMm: the heat map) and the
/// local deviation (RingPoint::localDeviationMm, wall minus the fitted oval: what defects are
/// segmented on, so that ovality is not a defect), despiked and cleaned of any remaining smooth
/// shape per ring (RingDeviationFilter). A cell holds the mean over all accepted points that fall
/// in it, from any number of rings. A row is final
/// when data arrives windowRows beyond it, or at finish(); final rows go to the segmenter
/// (local deviation) and the overview (raw deviation and colour). Copyable: a snapshot is a
/// finished copy. Bound to one thread.
class DeviationMap {
 public:
  /// Throws InputError naming the option when `options` is out of range.
  explicit DeviationMap(const DeviationMapOptions& options);

  /// Adds a ring; invalid rings are ignored. No allocation after the first ring of the largest
  /// size. Ignored after finish().
  void addRing(const profile::RingScan& ring);

  /// Finalises every open row, ends the segmentation, sorts the defects by distance (then
  /// clock) and numbers them from 1.
  void finish();
  /// A finished copy of this map (for periodic snapshots of a run in progress).
  DeviationMap finishedCopy() const;
  bool finished() const { return finished_; }  ///< finish() has run.

  /// The defects: after finish() sorted and numbered; before, those complete so far, unsorted.
  const std::vector<Defect>& defects() const;
  /// The bounded overview behind the pictures (complete after finish()).
  const MapOverview& overview() const { return overview_; }
  const DeviationMapOptions& options() const { return options_; }  ///< As constructed.
  int clockBins() const { return clockBins_; }                     ///< 360 / clockBinDeg columns.

  std::int64_t ringsAdded() const { return ringsAdded_; }          ///< Valid rings added.
  std::int64_t pointsBinned() const { return pointsBinned_; }      ///< Points in the field.
  std::int64_t spikesRejected() const { return spikesRejected_; }  ///< Points despiked.
  std::int64_t pointsLate() const { return pointsLate_; }          ///< Behind the window: dropped.
  /// Valid points left out for a quality below minPointQuality.
  std::int64_t pointsLowQuality() const { return pointsLowQuality_; }
  /// Defects beyond DefectOptions::maxDefects, counted and dropped.
  std::int64_t defectsDropped() const { return segmenter_.defectsDropped(); }
  /// Heap bytes held by the map's own structures (excluding the list of defects); bounded by
  /// the options, independent of the run's length.
  std::size_t memoryBytes() const;

 private:
  void finalizeThrough(std::int64_t lastRow);
  void finalizeRow(std::int64_t row);
  void fillAcrossClock();
  double bandResidualMm(std::int64_t row, double radiusMm);
  std::size_t slotOf(std::int64_t row) const;

  DeviationMapOptions options_;
  int clockBins_;
  RingDeviationFilter filter_;
  DefectSegmenter segmenter_;
  MapOverview overview_;
  std::vector<SectionSample> samples_;

  // Open rows, circular by absolute row index: per cell sums and counts.
  std::vector<float> rawSum_;
  std::vector<float> localSum_;
  std::vector<std::uint32_t> count_;
  std::vector<std::uint32_t> colourSum_;  // blue, green, red
  std::vector<std::uint32_t> colourCount_;
  std::vector<double> rowRadiusSum_;
  std::vector<std::uint32_t> rowRadiusCount_;
  bool started_ = false;
  std::int64_t baseRow_ = 0;  // oldest open row
  std::int64_t maxRowWithData_ = 0;

  // Fitted radius of the last rows finalised (circular by row, NaN: none), for bandWindowMm.
  std::vector<double> pastRadius_;
  std::vector<std::int64_t> pastRow_;
  std::vector<double> bandScratch_;
  std::int64_t bandHalfRows_ = 0;
  std::int64_t firstRowWithData_ = 0;

  // Last measured value of each column, for gap filling.
  std::vector<std::int64_t> lastRow_;
  std::vector<float> lastRaw_;
  std::vector<float> lastLocal_;
  std::vector<std::uint8_t> lastColour_;
  std::vector<std::uint8_t> lastHasColour_;
  double lastRadiusMm_ = 0.0;

  // One finalised row on its way out.
  std::vector<float> rowRaw_;
  std::vector<float> rowLocal_;
  std::vector<std::uint8_t> rowColour_;
  std::vector<std::uint8_t> rowHasColour_;
  std::vector<std::uint8_t> rowFilled_;

  std::vector<Defect> defects_;
  bool finished_ = false;
  std::int64_t ringsAdded_ = 0;
  std::int64_t pointsBinned_ = 0;
  std::int64_t spikesRejected_ = 0;
  std::int64_t pointsLate_ = 0;
  std::int64_t pointsLowQuality_ = 0;
};

}  // namespace pipescan::map
