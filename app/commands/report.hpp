// bcid report: one self-contained HTML file of a registration (and its evaluation).
#pragma once

#include <filesystem>
#include <optional>

namespace bcid::app {

/// Writes `output` (atomically) from the registration folder `registration` (registered.vtu,
/// summary.json, boundary_conditions.json; the target as summary.json names it, aligned as the
/// registration aligned it) and, when given, the evaluation folder's metrics.json. The page's
/// libraries (Plotly, from the npm registry at build time) and its script are inlined: the file
/// opens offline. Throws bcid::Error naming the file that is missing or malformed.
void write_report(const std::filesystem::path& registration, const std::filesystem::path& output,
                  const std::optional<std::filesystem::path>& evaluation = std::nullopt);

/// The directory of the report's assets (plotly.min.js, template.html, report.js): $BCID_REPORT_ASSETS,
/// else share/bcid/report beside the tool (build tree) or above it (installed); throws if none has them.
std::filesystem::path report_assets();

}  // namespace bcid::app
