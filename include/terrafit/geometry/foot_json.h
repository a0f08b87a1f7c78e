// The foot's JSON form, written here once and read here once (fit results' context.foot, terrain libraries,
// joint fits' context.feet): {"shape": "circular", "thickness_m", "radius_m", "length_m", "width_m"}, lengths
// in m (docs/geometry.md). A bare string names one of the paper's feet at full scale.
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "terrafit/geometry/foot.h"

namespace terrafit::geometry {

nlohmann::json foot_to_json(const Foot& foot);
// Reads that form; `where` names it in errors ("fit result: context.foot must be an object with a 'shape'
// string, found 3"). Throws InputError for a malformed form or dimensions the foot refuses (Foot::validate).
Foot foot_from_json(const nlohmann::json& j, const std::string& where);

}  // namespace terrafit::geometry
