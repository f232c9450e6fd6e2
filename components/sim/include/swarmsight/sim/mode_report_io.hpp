#pragma once
// A ModeReport as JSON, losslessly (summary, RPE series, tracks, task counts,
// detections_used, extra): the world_sim DDS component writes one per flown
// mode and `swarmsight launch` reads them back to assemble the report with
// sim::write_report. Doubles round-trip exactly (nlohmann's shortest
// round-trip form); +/-inf and NaN are written as null and read back as +inf
// (min_separation of a one-drone swarm) or NaN.
#include <string>

#include <nlohmann/json.hpp>

#include "swarmsight/sim/report.hpp"

namespace swarmsight::sim {

nlohmann::json mode_report_to_json(const ModeReport& r);
/// Throws std::runtime_error naming `source` and the missing/mistyped field.
ModeReport mode_report_from_json(const nlohmann::json& j, const std::string& source = "<json>");

/// Writes `j` to `path` atomically (a temporary file renamed over it), so a
/// reader polling for the file never sees half of it. Throws std::runtime_error.
void write_json_atomically(const std::string& path, const nlohmann::json& j);

}  // namespace swarmsight::sim
