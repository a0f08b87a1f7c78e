// The foot's JSON form (include/terrafit/geometry/foot_json.h).
#include "terrafit/geometry/foot_json.h"

#include <cmath>
#include <cstdlib>

#include "terrafit/error.h"

namespace terrafit::geometry {

nlohmann::json foot_to_json(const Foot& foot) {
  return {{"shape", foot.name()},
          {"thickness_m", foot.thickness_m},
          {"radius_m", foot.radius_m},
          {"length_m", foot.length_m},
          {"width_m", foot.width_m}};
}

Foot foot_from_json(const nlohmann::json& j, const std::string& where) {
  if (j.is_string()) return Foot::paper(j.get<std::string>());
  if (!j.is_object() || !j.contains("shape") || !j.at("shape").is_string())
    throw InputError(where + " must be an object with a 'shape' string, found " + j.dump());
  Foot foot;
  foot.shape = foot_shape_from_string(j.at("shape").get<std::string>());
  auto length = [&](const char* key, double* out) {
    if (!j.contains(key) || j.at(key).is_null()) return;
    if (!j.at(key).is_number()) throw InputError(where + "." + key + " must be a number in m, found " + j.at(key).dump());
    *out = j.at(key).get<double>();
  };
  length("thickness_m", &foot.thickness_m);
  length("radius_m", &foot.radius_m);
  length("length_m", &foot.length_m);
  length("width_m", &foot.width_m);
  try {
    foot.validate();
  } catch (const InputError& e) {
    throw InputError(where + ": " + e.what());
  }
  return foot;
}

std::optional<Foot> foot_from_metadata(const CurveMetadata& meta, const std::string& source, double default_scale) {
  const auto it = meta.extra.find("foot_json");
  if (it != meta.extra.end()) {
    const nlohmann::json j = nlohmann::json::parse(it->second, nullptr, /*allow_exceptions=*/false);
    if (j.is_discarded())
      throw InputError(source, 0, "foot_json", "expected the foot's JSON form on one line, found '" + it->second + "'");
    Foot foot;
    try {
      foot = foot_from_json(j, "'# foot_json:'");
    } catch (const InputError& e) {
      throw InputError(source, 0, "foot_json", e.what());
    }
    if (!meta.foot.empty() && foot_shape_from_string(meta.foot) != foot.shape)
      throw InputError(source, 0, "foot_json",
                       "'# foot_json:' is a " + foot.name() + " foot but '# foot:' says '" + meta.foot + "'");
    return foot;
  }
  const auto plate = meta.extra.find("plate_diameter_m");
  if (plate != meta.extra.end() && (meta.foot.empty() || foot_shape_from_string(meta.foot) == FootShape::kCircular)) {
    // A plate-sinkage recording's per-replicate plate_diameter_m column (docs/data-format.md): a circular plate.
    const char* text = plate->second.c_str();
    char* end = nullptr;
    const double d = std::strtod(text, &end);
    if (end == text || *end != '\0' || !(d > 0) || !std::isfinite(d))
      throw InputError(source, 0, "plate_diameter_m", "expected a positive diameter in m, found '" + plate->second + "'");
    Foot f;
    f.shape = FootShape::kCircular;
    f.radius_m = d / 2;
    return f;
  }
  if (meta.foot.empty()) return std::nullopt;
  FootShape shape;
  try {
    shape = foot_shape_from_string(meta.foot);
  } catch (const InputError& e) {
    throw InputError(source, 0, "foot", e.what());
  }
  return Foot::paper(shape, foot_scale_from_metadata(meta, default_scale, source));
}

void foot_to_metadata(const Foot& foot, CurveMetadata* meta) {
  meta->foot = foot.name();
  meta->extra["foot_json"] = foot_to_json(foot).dump();
}

}  // namespace terrafit::geometry
