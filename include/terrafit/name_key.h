// Names typed by people and other programs ("Semi-cylindrical", "Variable_Area", " rolling resistance ") are
// compared by their letters and digits only, lower-cased: one rule for the feet and the effects.
#pragma once

#include <cctype>
#include <string>
#include <string_view>

namespace terrafit {

inline std::string name_key(std::string_view name) {
  std::string key;
  for (char ch : name)
    if (std::isalnum(static_cast<unsigned char>(ch))) key += static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  return key;
}

}  // namespace terrafit
