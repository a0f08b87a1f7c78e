// Report section from a diagnosis JSON document (see report.h: diagnosis_section).
#include <cmath>

#include "internal.h"
#include "terrafit/error.h"
#include "terrafit/io/number_format.h"
#include "terrafit/report/report.h"

namespace terrafit::report {
namespace {

using nlohmann::json;

double number(const json& j, const char* key) {
  if (j.is_object() && j.contains(key) && j[key].is_number()) return j[key].get<double>();
  return std::nan("");
}

std::string text(const json& j, const char* key) {
  if (j.is_object() && j.contains(key) && j[key].is_string()) return j[key].get<std::string>();
  return {};
}

std::string join(const json& arr) {
  std::string s;
  if (!arr.is_array()) return s;
  for (const auto& e : arr)
    if (e.is_string()) s += (s.empty() ? "" : ", ") + e.get<std::string>();
  return s;
}

std::string params_text(const json& params) {
  std::string s;
  if (!params.is_object()) return s;
  for (const auto& [name, p] : params.items()) {
    const double v = number(p, "value");
    double lo = std::nan(""), hi = std::nan("");
    if (p.contains("ci95") && p["ci95"].is_array() && p["ci95"].size() == 2 && p["ci95"][0].is_number() &&
        p["ci95"][1].is_number()) {
      lo = p["ci95"][0].get<double>();
      hi = p["ci95"][1].get<double>();
    }
    const std::string unit = text(p, "unit");
    s += (s.empty() ? "" : "; ") + name + " = " + io::number::readable_interval(v, lo, hi, 4) +
         (unit.empty() || unit == "-" ? "" : " " + unit);
  }
  return s;
}

}  // namespace

html::Section diagnosis_section(const json& input, const std::string& name) {
  const json& doc = (input.is_object() && input.contains("diagnosis") && input["diagnosis"].is_object())
                        ? input["diagnosis"]
                        : input;
  if (!doc.is_object() || !doc.contains("verdict") || !doc["verdict"].is_object() ||
      !doc["verdict"].contains("text") || !doc["verdict"]["text"].is_string())
    throw InputError(
        name +
        ": expected a diagnosis JSON (from `terrafit diagnose --json`) with a \"verdict\" object "
        "holding \"text\"");
  const json& v = doc["verdict"];
  html::Section s;
  s.id = "diagnosis-" + name;
  s.title = "Mismatch diagnosis: " + name;
  const std::string effect = text(v, "effect");
  const bool none = effect.empty() || effect == "none";
  const bool unexplained = effect == "unexplained";
  s.verdict(none ? "no effect" : effect,
            none ? html::Mark::kNeutral : (unexplained ? html::Mark::kBad : html::Mark::kGood), text(v, "text"),
            text(doc, "foot").empty() ? "" : "foot: " + text(doc, "foot"));
  std::vector<std::string> facts;
  if (const std::string e = join(v.value("effects", json::array())); !e.empty())
    facts.push_back("effects: " + e);
  if (const std::string p = params_text(v.value("parameters", json::object())); !p.empty())
    facts.push_back("parameters (95 % CI): " + p);
  // An open verdict: the best candidate, the magnitude it would need and why it does not explain the mismatch.
  if (v.contains("best_candidate") && v["best_candidate"].is_object()) {
    const json& b = v["best_candidate"];
    const std::string p = params_text(b.value("parameters", json::object()));
    facts.push_back("best candidate: " + text(b, "id") + (p.empty() ? "" : ", magnitude it would need: " + p) +
                    (text(b, "reason").empty() ? "" : "; " + text(b, "reason")));
  }
  if (v.contains("evidence") && v["evidence"].is_object()) {
    if (const std::string e = text(v["evidence"], "curves"); !e.empty()) facts.push_back("from the curves: " + e);
    if (const std::string e = text(v["evidence"], "conditions"); !e.empty())
      facts.push_back("from the stated test conditions: " + e);
  }
  if (const std::string a = join(v.value("ambiguous_with", json::array())); !a.empty())
    facts.push_back("ambiguous with: " + a +
                    (text(v, "separating_measurement").empty()
                         ? ""
                         : "; to tell them apart: " + text(v, "separating_measurement")));
  const double before = number(doc, "rmse_before"), after = number(doc, "rmse_after");
  if (std::isfinite(before))
    facts.push_back("RMSE of REAL - SIM: " + io::number::readable(before, 4) + " N before, " +
                    io::number::readable(after, 4) + " N after the correction");
  if (std::isfinite(number(v, "delta_aicc_none")))
    facts.push_back("AICc of the verdict minus AICc of no effect: " +
                    io::number::readable(number(v, "delta_aicc_none"), 4));
  if (!facts.empty()) s.bullets(facts);

  if (doc.contains("mismatch") && doc["mismatch"].is_object() && doc["mismatch"].contains("intervals") &&
      doc["mismatch"]["intervals"].is_array() && !doc["mismatch"]["intervals"].empty()) {
    html::Table t;
    t.caption = "Located mismatch (REAL - SIM)";
    t.header = {"from [mm]", "to [mm]", "mean [N]", "SD of mean [N]", "mean [%]", "max |diff| [N]"};
    for (const auto& iv : doc["mismatch"]["intervals"])
      t.rows.push_back(
          {detail::num_cell(number(iv, "from_m") * 1e3, 3), detail::num_cell(number(iv, "to_m") * 1e3, 3),
           detail::num_cell(number(iv, "mean_N"), 3), detail::num_cell(number(iv, "sd_mean_N"), 2),
           detail::num_cell(number(iv, "mean_pct"), 3), detail::num_cell(number(iv, "max_abs_N"), 3)});
    s.table(t);
  }
  if (doc.contains("candidates") && doc["candidates"].is_array() && !doc["candidates"].empty()) {
    html::Table t;
    t.caption = "Candidate explanations, best first";
    t.header = {"candidate", "k", "dAICc", "dAICc vs none", "RMSE [N]", "plausible", "parameters (95 % CI)"};
    for (const auto& c : doc["candidates"]) {
      const bool plausible =
          !c.contains("plausible") || !c["plausible"].is_boolean() || c["plausible"].get<bool>();
      t.rows.push_back(
          {html::text_cell(text(c, "id")), detail::num_cell(number(c, "k"), 2),
           detail::num_cell(number(c, "delta_aicc"), 4), detail::num_cell(number(c, "delta_aicc_none"), 4),
           detail::num_cell(number(c, "rmse_N"), 4),
           html::text_cell(plausible ? "yes" : "no", plausible ? html::Mark::kNone : html::Mark::kBad),
           html::text_cell(params_text(c.value("parameters", json::object())))});
    }
    t.note = "dAICc = AICc - AICc of the best candidate; 'none' is the simulation left as it is.";
    s.table(t);
  }
  return s;
}

}  // namespace terrafit::report
