// The foot's JSON form, written here once and read here once (fit results' context.foot, terrain libraries,
// joint fits' context.feet): {"shape": "circular", "thickness_m", "radius_m", "length_m", "width_m"}, lengths
// in m (docs/geometry.md). A bare string names one of the paper's feet at full scale.
#pragma once

#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "terrafit/geometry/foot.h"

namespace terrafit::geometry {

nlohmann::json foot_to_json(const Foot& foot);
// Reads that form; `where` names it in errors ("fit result: context.foot must be an object with a 'shape'
// string, found 3"). Throws InputError for a malformed form or dimensions the foot refuses (Foot::validate).
Foot foot_from_json(const nlohmann::json& j, const std::string& where);

// The foot a curve (a file or one replicate) names in its metadata: `# foot_json:` (this JSON form on one line,
// as `terrafit simulate` writes it for a foot given by its dimensions); else a `plate_diameter_m` value (a
// per-replicate column, docs/data-format.md): a circular plate of that diameter; else `# foot:` (a shape name:
// the paper's foot at the file's `# foot_scale:`, else at `default_scale`). nullopt when the metadata names no
// foot. Throws InputError naming `source` for a malformed form, a `# foot_json:` whose shape contradicts
// `# foot:`, or a bad scale or diameter.
std::optional<Foot> foot_from_metadata(const CurveMetadata& meta, const std::string& source, double default_scale = 1.0);
// The metadata lines that name `foot` so that foot_from_metadata reads it back: `# foot:` always, and
// `# foot_json:` (extra["foot_json"]) with the JSON form (lengths in m).
void foot_to_metadata(const Foot& foot, CurveMetadata* meta);

}  // namespace terrafit::geometry
