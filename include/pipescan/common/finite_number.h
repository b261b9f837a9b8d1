#pragma once

#include <cstddef>
#include <functional>
#include <optional>
#include <set>
#include <string>
#include <string_view>

namespace pipescan {

/// Magnitude from which appendFiniteNumber switches from fixed-point to scientific notation.
/// Below it a fixed-point number has at most 15 digits before the point (a double carries
/// 15-17 significant digits, so they are all real); above it fixed-point would print up to 309
/// digits, most of them noise, and no reader of our files needs them.
inline constexpr double kScientificFromMagnitude = 1e15;
/// The most digits after the point appendFiniteNumber writes (more are clamped to this).
inline constexpr int kMaxFixedDecimals = 9;

/// The one number formatter of every text file pipescan writes (profiles.csv, defects.csv,
/// summary.json, report.html, the pictures' labels, the calibration report): appends `value` to
/// `out` as text that JSON (RFC 8259), CSV and HTML readers parse back, '.' as the decimal
/// point whatever the locale, and returns true. Appends nothing and returns false for NaN and
/// the infinities: the caller writes its "unknown" instead (JSON null, an empty CSV field,
/// "–" in HTML) and says so once (NumberWarnings).
///
/// Policy:
///  - |value| < kScientificFromMagnitude (1e15): fixed-point with `decimals` digits after the
///    point (clamped to 0..kMaxFixedDecimals), correctly rounded: "300.123". A value that
///    rounds to zero is written without a sign ("0.000" for -0.0, -1e-9 and denormals).
///  - |value| >= 1e15: the shortest scientific text that reads back as the same double:
///    "1e+300", "-1.2345e+20". `decimals` does not apply (it would round away real digits).
/// At most 32 characters are appended. Allocates only as `out` grows. Thread-safe.
[[nodiscard]] bool appendFiniteNumber(std::string& out, double value, int decimals);

/// The text appendFiniteNumber writes for `value`, or std::nullopt for NaN and infinities.
/// Thread-safe.
std::optional<std::string> finiteNumberText(double value, int decimals);

/// `value` for an error message or a log line: the shortest text that reads back as the same
/// double ("0.1", "1e+300", "-0", "nan", "inf", "-inf"), never longer than 24 characters.
/// Thread-safe.
std::string numberForMessage(double value);

/// Says once per field that a number could not be written: the first report() of a field
/// writes one line naming the field, the value and what was written instead to the sink
/// (stderr by default); later reports of the same field are only counted. A writer that runs
/// for a whole scan (report::ScanOutput) keeps one, so that a NaN in every ring warns once, not
/// once per row or per snapshot. Thread-compatible.
class NumberWarnings {
 public:
  /// Receives each warning line, without a newline.
  using Sink = std::function<void(const std::string& line)>;

  /// Warnings go to stderr, prefixed "pipescan: warning: ".
  NumberWarnings();
  explicit NumberWarnings(Sink sink);

  /// `field` (e.g. "summary.json mean_diameter_mm") held `value`, which was written as
  /// `writtenAs` (e.g. "null").
  void report(std::string_view field, double value, std::string_view writtenAs);

  /// All report() calls so far, including the ones that did not warn again.
  std::size_t reports() const { return reports_; }
  /// The fields warned about so far.
  const std::set<std::string, std::less<>>& fields() const { return fields_; }

 private:
  Sink sink_;
  std::set<std::string, std::less<>> fields_;
  std::size_t reports_ = 0;
};

}  // namespace pipescan
