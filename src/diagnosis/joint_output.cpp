// The joint diagnosis's outputs: JSON, the printed summary and the HTML page (one page per joint diagnosis:
// every condition's curves, the shared parameters with intervals, the candidates' joint scores, the proposed
// next test). docs/diagnosis.md, 8.
#include <cmath>
#include <string>

#include "terrafit/diagnosis/joint.h"
#include "terrafit/geometry/foot_json.h"
#include "terrafit/report/html.h"
#include "terrafit/report/svg.h"

namespace terrafit::diagnosis {

nlohmann::json to_json(const JointDiagnosis& d) {
  nlohmann::json j;
  j["entries"] = nlohmann::json::array();
  for (std::size_t i = 0; i < d.labels.size(); ++i) {
    const Verdict& s = d.single[i].verdict;
    nlohmann::json amb = nlohmann::json::array();
    for (Effect e : s.ambiguous_with) amb.push_back(std::string(to_string(e)));
    j["entries"].push_back({{"label", d.labels[i]},
                            {"single_verdict", std::string(to_string(s.effect))},
                            {"single_ambiguous_with", amb},
                            {"noise_rms_N", d.single[i].noise.rms_sigma_N()}});
  }
  j["candidates"] = nlohmann::json::array();
  for (const auto& c : d.candidates) {
    nlohmann::json ps = nlohmann::json::array();
    for (const auto& p : c.parameters)
      ps.push_back({{"name", p.name},
                    {"unit", p.unit},
                    {"shared_over", p.shared_over},
                    {"group", p.group},
                    {"entries", p.entries},
                    {"value", p.value},
                    {"stderr", p.stderr_},
                    {"ci95", {p.ci95_low, p.ci95_high}},
                    {"fixed", p.fixed}});
    j["candidates"].push_back({{"id", c.id},
                               {"k", c.k},
                               {"criterion", c.criterion},
                               {"delta_none", c.delta_none},
                               {"delta_best", c.delta_best},
                               {"converged", c.converged},
                               {"plausible", c.plausible},
                               {"notes", c.notes},
                               {"rmse_N", c.rmse_N},
                               {"explained_rms_N", c.explained_rms_N},
                               {"parameters", ps}});
  }
  nlohmann::json amb = nlohmann::json::array();
  for (Effect e : d.verdict.ambiguous_with) amb.push_back(std::string(to_string(e)));
  j["verdict"] = {{"effect", std::string(to_string(d.verdict.effect))},
                  {"ambiguous_with", amb},
                  {"delta_criterion_none", d.verdict.delta_none},
                  {"delta_criterion_next", d.verdict.delta_next},
                  {"best_candidate", d.verdict.best_candidate},
                  {"documented_p", d.verdict.documented_p},
                  {"proposal", d.verdict.proposal.condition.empty()
                                   ? nlohmann::json()
                                   : nlohmann::json{{"condition", d.verdict.proposal.condition},
                                                    {"kind", d.verdict.proposal.kind},
                                                    {"value", d.verdict.proposal.value},
                                                    {"foot", geometry::foot_to_json(d.verdict.proposal.foot)},
                                                    {"reference", d.verdict.proposal.reference},
                                                    {"depth_m", d.verdict.proposal.depth_m},
                                                    {"candidates", d.verdict.proposal.candidates},
                                                    {"predicted_N", d.verdict.proposal.predicted_N},
                                                    {"expected_delta", d.verdict.proposal.expected_delta},
                                                    {"separates", d.verdict.proposal.separates},
                                                    {"inseparable", d.verdict.proposal.inseparable}}},
                  {"text", d.verdict.text}};
  j["seconds"] = d.seconds;
  return j;
}

std::string summary_text(const JointDiagnosis& d) {
  std::string s = "joint verdict: " + std::string(to_string(d.verdict.effect));
  for (Effect e : d.verdict.ambiguous_with) s += " (ambiguous with " + std::string(to_string(e)) + ")";
  s += "\n" + d.verdict.text + "\n";
  return s;
}


namespace {
std::string num(double v, int digits = 4) { return report::html::format_number(v, digits); }
report::html::Cell number_cell(std::string t) { return report::html::Cell{std::move(t), report::html::Mark::kNone, true, {}}; }
}  // namespace

std::string render_html(const JointDiagnosis& d, const std::string& title) {
  namespace svg = report::svg;
  namespace html = report::html;
  html::Page page;
  page.title = title;
  page.subtitle = "terrafit diagnose, joint: " + std::to_string(d.labels.size()) + " test conditions diagnosed together";
  const JointCandidate* ch = d.chosen();
  const JointVerdict& v = d.verdict;
  const bool none = v.effect == Effect::kNone, open = v.effect == Effect::kUnexplained;
  html::Section& sv = page.add_section("verdict", "Joint verdict");
  sv.verdict(std::string(to_string(v.effect)),
             none ? html::Mark::kNeutral : (v.ambiguous_with.empty() && !open ? html::Mark::kGood : html::Mark::kBad),
             v.text, "criterion " + num(v.delta_none, 4) + " against none" +
                         (std::isnan(v.documented_p) ? std::string() : "; documented difference, p = " + num(v.documented_p, 2)));
  {
    html::Table t;
    t.caption = "Each condition diagnosed on its own (the same noise models)";
    t.header = {"condition", "verdict one by one", "ambiguous with", "noise RMS [N]"};
    for (std::size_t i = 0; i < d.labels.size(); ++i) {
      std::string amb;
      for (Effect e : d.single[i].verdict.ambiguous_with) amb += (amb.empty() ? "" : ", ") + std::string(to_string(e));
      t.rows.push_back({html::text_cell(d.labels[i]), html::text_cell(std::string(to_string(d.single[i].verdict.effect))),
                        html::text_cell(amb.empty() ? "-" : amb), number_cell(num(d.single[i].noise.rms_sigma_N(), 3))});
    }
    sv.table(t);
  }
  html::Section& sc = page.add_section("curves", "Every condition's curves");
  svg::Figure fig;
  for (std::size_t i = 0; i < d.labels.size(); ++i) {
    const Grid& g = d.single[i].grid;
    std::vector<double> zmm(g.size());
    for (std::size_t k = 0; k < zmm.size(); ++k) zmm[k] = g.z_m[k] * 1e3;
    svg::Plot p;
    p.title = d.labels[i];
    p.x = {"Depth", "mm"};
    p.y = {"Force", "N"};
    p.y.include_zero = true;
    p.series.push_back(svg::Series::line("SIM", zmm, g.sim_N, "#0072b2", true));
    p.series.push_back(svg::Series::line("REAL", zmm, g.real_N, "#000000"));
    if (ch && ch->effect != Effect::kNone && i < ch->fitted_N.size())
      p.series.push_back(svg::Series::line("SIM corrected (" + ch->id + ", shared)", zmm, ch->fitted_N[i], "#d55e00"));
    fig.panels.push_back(p);
  }
  fig.columns = static_cast<int>(std::min<std::size_t>(3, d.labels.size()));
  fig.share_y = false;
  sc.figure(svg::render(fig), "SIM, REAL and the simulation corrected by the joint verdict's effect with its shared "
                              "parameters, one panel per condition.");
  if (ch && ch->effect != Effect::kNone) {
    html::Section& sp = page.add_section("parameters", "Shared parameters");
    html::Table t;
    t.caption = "The verdict's parameters, each one value for the conditions that share it (95 % interval from the "
                "joint covariance)";
    t.header = {"parameter", "value [95 % CI]", "unit", "shared over", "conditions"};
    for (const auto& p : ch->parameters) {
      std::string who;
      for (const auto& e : p.entries) who += (who.empty() ? "" : ", ") + e;
      t.rows.push_back({html::text_cell(p.name),
                        number_cell(p.fixed ? num(p.value, 3) + " (held)" : html::format_interval(p.value, p.ci95_low, p.ci95_high, 3)),
                        html::text_cell(p.unit), html::text_cell(p.shared_over + ": " + p.group), html::text_cell(who)});
    }
    sp.table(t);
  }
  html::Section& sk = page.add_section("candidates", "Candidates' joint scores");
  html::Table t;
  t.caption = "Every effect fitted to all conditions at once (criterion: sum of the conditions' −2 ln L + 2k + small-sample term)";
  t.header = {"candidate", "k", "Δ vs best", "Δ vs none", "checks"};
  for (const auto& c : d.candidates) {
    std::string notes;
    for (const auto& n : c.notes) notes += (notes.empty() ? "" : "; ") + n;
    const bool chosen = ch && ch->id == c.id;
    t.rows.push_back({html::text_cell(c.id, chosen ? html::Mark::kGood : (c.plausible ? html::Mark::kNone : html::Mark::kBad)),
                      number_cell(std::to_string(c.k)), number_cell(num(c.delta_best, 4)), number_cell(num(c.delta_none, 4)),
                      html::text_cell(notes.empty() ? "ok" : notes)});
  }
  sk.table(t);
  const ExperimentProposal& pr = v.proposal;
  if (!pr.condition.empty()) {
    html::Section& sn = page.add_section("next-test", "The next test");
    std::string sep, alike;
    for (const auto& id : pr.separates) sep += (sep.empty() ? "" : ", ") + id;
    for (const auto& id : pr.inseparable) alike += (alike.empty() ? "" : ", ") + id;
    sn.paragraph("Press " + pr.condition + " as well: it is expected to separate " + sep + " from " +
                 pr.candidates.front() + " (criterion difference beyond 2 with 80 % power, each candidate in turn "
                 "taken as true, the test simulated with the reference's own scatter and diagnosed with the "
                 "entries)" + (alike.empty() ? std::string(".") : "; " + alike + " stay alike under every condition proposed."));
    html::Table tp;
    tp.header = {"candidate", "force at " + num(pr.depth_m * 1e3, 3) + " mm [N]",
                 "expected criterion difference from the named one (the smaller way round)"};
    for (std::size_t u = 0; u < pr.candidates.size(); ++u)
      tp.rows.push_back({html::text_cell(pr.candidates[u]), number_cell(num(pr.predicted_N[u], 4)),
                         number_cell(u ? num(pr.expected_delta[u - 1], 3) : std::string("-"))});
    sn.table(tp);
  }
  return page.render();
}

}  // namespace terrafit::diagnosis
