#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "pipescan/common/finite_number.h"
#include "pipescan/map/defect.h"
#include "pipescan/profile/ring_scan.h"

namespace pipescan::report {

/// profiles.csv's header line (FORMAT.md's fixed part, then the additions of docs/outputs.md),
/// without the newline.
inline constexpr std::string_view kProfilesCsvHeader =
    "frame,t_ns,distance_mm,center_x_mm,center_y_mm,diameter_mm,min_diameter_mm,"
    "max_diameter_mm,ovality_pct,coverage_pct,valid,encoder_distance_mm,slip,"
    // The ring's slots by missing-wall reason (profile::WallReason order, docs/outputs.md).
    "wall_measured_pct,wall_laser_off_pct,wall_too_faint_pct,wall_occluded_pct,"
    "wall_reflection_pct,wall_water_pct,wall_disagreement_pct,wall_out_of_view_pct,"
    "wall_outlier_pct,wall_no_depth_pct";
/// defects.csv's header line (FORMAT.md), without the newline.
inline constexpr std::string_view kDefectsCsvHeader =
    "id,kind,start_mm,end_mm,clock_from_deg,clock_to_deg,peak_mm,area_mm2";

/// Appends one profiles.csv row for `ring`, with its newline, to `out`. A valid ring fills every
/// column; an invalid ring writes frame, t_ns, distance_mm and coverage_pct and leaves the
/// fitted columns (centre, diameters, ovality) empty, valid = 0. Numbers are written by
/// appendFiniteNumber ('.' whatever the locale; fixed-point, scientific from 1e15 on); a NaN or
/// infinite one is written as an empty field and named once in `warnings` ("profiles.csv
/// ovality_pct"). Reuses `out`'s capacity. Thread-compatible (`warnings`).
void appendProfileCsvRow(std::string& out, const profile::RingScan& ring, NumberWarnings& warnings);
/// As above, warning on stderr.
void appendProfileCsvRow(std::string& out, const profile::RingScan& ring);

/// defects.csv's whole content (header and one row per defect, in the given order); numbers as
/// in appendProfileCsvRow ("defects.csv peak_mm").
std::string defectsCsv(const std::vector<map::Defect>& defects, NumberWarnings& warnings);
/// As above, warning on stderr.
std::string defectsCsv(const std::vector<map::Defect>& defects);

}  // namespace pipescan::report
