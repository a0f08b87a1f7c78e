#include "terrafit/models/models.h"

#include <string>

#include "terrafit/error.h"

namespace terrafit::models {

std::string_view to_string(ModelKind kind) {
  switch (kind) {
    case ModelKind::kPressureSinkage: return "pressure-sinkage";
    case ModelKind::kArea: return "area";
    case ModelKind::kRevised: return "revised";
    case ModelKind::kBekker: return "bekker";
  }
  return "unknown";
}

ModelKind model_kind_from_string(std::string_view name) {
  for (ModelKind k : {ModelKind::kPressureSinkage, ModelKind::kArea, ModelKind::kRevised, ModelKind::kBekker})
    if (name == to_string(k)) return k;
  throw InputError("unknown model '" + std::string(name) +
                   "': expected one of pressure-sinkage, area, revised, bekker");
}

}  // namespace terrafit::models
