// The foot's JSON form (include/terrafit/geometry/foot_json.h).
#include "terrafit/geometry/foot_json.h"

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

}  // namespace terrafit::geometry
