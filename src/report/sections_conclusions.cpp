// The paper's conclusions checked on the data, and the report's summary section (see sections.h).
#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>
#include <set>

#include "internal.h"
#include "sections.h"
#include "terrafit/io/number_format.h"

namespace terrafit::report::sections {

using nlohmann::json;
namespace number = io::number;

namespace {

// Mean force over [lo, hi] (trapezoid on 200 intervals of the combined curve, interpolated) [N].
double mean_force(const Curve& c, double lo, double hi) {
  const int n = 200;
  double s = 0.0;
  for (int i = 0; i <= n; ++i) {
    const double z = lo + (hi - lo) * i / n;
    const double w = (i == 0 || i == n) ? 0.5 : 1.0;
    s += w * interpolate_linear(c.depth_m, c.force_N, z);
  }
  return s / n;
}

// The depth range all curves of the group cover; false if it is empty.
bool common_range(const std::vector<const Item*>& group, double* lo, double* hi) {
  *lo = 0.0;
  *hi = std::numeric_limits<double>::infinity();
  for (const Item* it : group) {
    *lo = std::max(*lo, it->c.depth_m.front());
    *hi = std::min(*hi, it->c.depth_m.back());
  }
  return *hi > *lo;
}

// The item of the group with the lowest value(item) (the first on a tie) and that value; every item's value
// goes to *values under the item's label.
template <class Value>
std::pair<const Item*, double> lowest(const std::vector<const Item*>& group, Value value, json* values) {
  const Item* best = nullptr;
  double best_v = 0;
  for (const Item* it : group) {
    const double v = value(*it);
    (*values)[it->label()] = v;
    if (!best || v < best_v) {
      best = it;
      best_v = v;
    }
  }
  return {best, best_v};
}

bool is_hemispherical(const Item& it) { return it.foot->shape == geometry::FootShape::kHemispherical; }

// The cases one conclusion was tested on: how many, how many it held for, the evidence line of each.
struct Tally {
  int tested = 0, held = 0;
  std::string evidence;
  json per = json::array();

  void add(bool holds, const std::string& line, json entry) {
    ++tested;
    held += holds;
    evidence += (evidence.empty() ? "" : "; ") + line;
    per.push_back(std::move(entry));
  }
  // {"<what>_tested", "<what>_holding", per_key: the entries}
  json counts(const std::string& what, const std::string& per_key) const {
    return {{what + "_tested", tested}, {what + "_holding", held}, {per_key, per}};
  }
};

// The verdict of a tally: "yes" if it held in every case tested, "no" in none, "partly" in between, "not
// testable" without a case (the evidence is then `untestable`, the condition it needs).
Verdict verdict_of(std::string id, std::string statement, const Tally& t, const std::string& untestable,
                   json numbers) {
  Verdict v{std::move(id), std::move(statement), "", "", true, std::move(numbers)};
  v.verdict = t.tested == 0 ? "not testable" : (t.held == t.tested ? "yes" : (t.held == 0 ? "no" : "partly"));
  v.evidence = t.tested == 0 ? untestable : t.evidence + ".";
  return v;
}

// Conclusions 1 and 2: the hemispherical foot meets the least force, and the least pressure at the stable
// stage.
std::vector<Verdict> hemispherical_lowest(const SectionContext& ctx) {
  Tally force, pressure;
  for (const std::string& m : ctx.media) {
    std::vector<const Item*> g;
    bool has_hemi = false;
    for (const Item& it : ctx.items)
      if (it.medium == m && it.foot) {
        g.push_back(&it);
        has_hemi |= is_hemispherical(it);
      }
    double lo, hi;
    if (!has_hemi || g.size() < 2 || !common_range(g, &lo, &hi)) continue;
    json feet = json::object();
    const auto [best, best_f] = lowest(
        g, [&](const Item& it) { return mean_force(it.c, lo, hi); }, &feet);
    const bool ok = is_hemispherical(*best);
    force.add(ok,
              medium_title(m) + ": lowest mean force over " + number::readable(lo * 1e3, 3) + "-" +
                  number::readable(hi * 1e3, 3) + " mm is the " + best->label() + " foot (" +
                  number::readable(best_f, 4) + " N)",
              {{"medium", m},
               {"range_m", {lo, hi}},
               {"mean_force_N", feet},
               {"lowest", best->label()},
               {"holds", ok}});
    // Pressure at the stable stage: Z in [35 mm, hi].
    const double plo = geometry::kPaperThickness_m;
    if (hi > plo + 1e-3) {
      json pf = json::object();
      const auto [pbest, pbest_v] = lowest(
          g, [&](const Item& it) { return mean_force(it.c, plo, hi) / it.foot->full_area_m2(); }, &pf);
      const bool pok = is_hemispherical(*pbest);
      pressure.add(pok,
                   medium_title(m) + ": lowest mean pressure over " + number::readable(plo * 1e3, 3) + "-" +
                       number::readable(hi * 1e3, 3) + " mm is the " + pbest->label() + " foot (" +
                       number::readable(pbest_v / 1e3, 4) + " kPa)",
                   {{"medium", m},
                    {"range_m", {plo, hi}},
                    {"mean_pressure_Pa", pf},
                    {"lowest", pbest->label()},
                    {"holds", pok}});
    }
  }
  return {
      verdict_of("hemispherical-lowest-force", "The hemispherical foot meets the least force on every sand.",
                 force, "needs the hemispherical and at least one other foot on the same medium",
                 force.counts("media", "per_medium")),
      verdict_of(
          "hemispherical-lowest-pressure",
          "The hemispherical foot meets the least pressure on every sand at the stable stage (Z > 35 mm).",
          pressure, "needs the hemispherical and another foot on one medium, with data beyond 36 mm",
          pressure.counts("media", "per_medium"))};
}

// Conclusion 3: quartz sand 2 gives the highest force (semicylindrical, rectangular and circular feet).
Verdict sand2_highest(const SectionContext& ctx) {
  Tally t;
  for (auto shape : {geometry::FootShape::kSemicylindrical, geometry::FootShape::kRectangular,
                     geometry::FootShape::kCircular}) {
    std::vector<const Item*> g;
    std::set<int> sands;
    for (const Item& it : ctx.items)
      if (it.foot && it.foot->shape == shape && it.sand > 0 && !sands.count(it.sand)) {
        g.push_back(&it);
        sands.insert(it.sand);
      }
    double lo, hi;
    if (sands.size() < 3 || !common_range(g, &lo, &hi)) continue;
    std::map<int, double> f;
    for (const Item* it : g) f[it->sand] = mean_force(it->c, lo, hi);
    const int top =
        std::max_element(f.begin(), f.end(), [](auto& a, auto& b) { return a.second < b.second; })->first;
    const bool ok = top == 2;
    t.add(ok,
          std::string(geometry::to_string(shape)) + ": mean force sand 1/2/3 = " + number::readable(f[1], 4) +
              " / " + number::readable(f[2], 4) + " / " + number::readable(f[3], 4) +
              " N (sand 3 / sand 1 = " + number::readable(f[3] / f[1], 3) + ")",
          {{"foot", geometry::to_string(shape)},
           {"range_m", {lo, hi}},
           {"mean_force_N", {{"1", f[1]}, {"2", f[2]}, {"3", f[3]}}},
           {"highest_sand", top},
           {"holds", ok}});
  }
  return verdict_of(
      "sand2-highest",
      "Force first rises, then falls with particle size: quartz sand 2 gives the highest force for the "
      "semicylindrical, rectangular and circular feet.",
      t, "needs a flat or semicylindrical foot on all three quartz sands", t.counts("feet", "per_foot"));
}

// Conclusion 5: the revised model follows the curved feet's test curves closely up to Z_t.
Verdict revised_follows_curved_feet(const SectionContext& ctx) {
  Tally t;
  for (const Item& it : ctx.items) {
    if (!it.curved() || !it.rv) continue;
    const double zt = it.foot->transition_depth_m();
    const auto bands =
        metrics_by_depth_band(it.c.depth_m, it.c.force_N, predict(*it.rv, it.c.depth_m), {0.0, zt});
    const ErrorMetrics& m = bands[0].metrics;
    if (m.n < 3) continue;
    const bool ok = m.nrmse <= ctx.opt.close_follow_nrmse;
    t.add(ok,
          it.long_label() + ": NRMSE " + number::readable(100 * m.nrmse, 3) + " %, RMSE " +
              number::readable(m.rmse, 3) + " N",
          {{"foot", it.label()}, {"medium", it.medium}, {"metrics", detail::metrics_json(m)}, {"holds", ok}});
  }
  json numbers = t.counts("curves", "per_curve");
  numbers["threshold_nrmse"] = ctx.opt.close_follow_nrmse;
  return verdict_of("revised-follows-curved-feet",
                    "The revised model follows the curved feet's test curves closely up to 35 mm (NRMSE <= " +
                        number::readable(100 * ctx.opt.close_follow_nrmse, 3) + " % of the peak test force).",
                    t, "needs a hemispherical or semicylindrical foot with a successful revised-model fit",
                    numbers);
}

// Conclusion 4: P = K Z^n fits the hemispherical foot worst (lowest R^2 of Table 4 on every sand).
Verdict hemispherical_worst_power_law(const SectionContext& ctx) {
  Tally t;
  for (const std::string& m : ctx.media) {
    const Item* worst = nullptr;
    bool has_hemi = false;
    int n = 0;
    for (const Item& it : ctx.items)
      if (it.medium == m && it.ps) {
        ++n;
        has_hemi |= is_hemispherical(it);
        if (!worst || it.ps->statistics.r2 < worst->ps->statistics.r2) worst = &it;
      }
    if (!has_hemi || n < 2) continue;
    const bool ok = is_hemispherical(*worst);
    t.add(ok,
          medium_title(m) + ": lowest R^2 " + number::readable(worst->ps->statistics.r2, 4) + " (" +
              worst->label() + ")",
          {{"medium", m},
           {"worst", worst->label()},
           {"r2", detail::num_json(worst->ps->statistics.r2)},
           {"holds", ok}});
  }
  return verdict_of(
      "hemispherical-worst-power-law",
      "The pressure-sinkage law P = K Z^n fits the hemispherical foot worst (lowest R^2 of Table 4 "
      "on every sand).",
      t, "needs pressure-sinkage fits of the hemispherical and another foot on one medium",
      t.counts("media", "per_medium"));
}

// The verdict of several verdicts of one claim: "yes" if all are yes, "no" if all are no, else "partly".
std::string combined(const std::vector<std::string>& verdicts) {
  const auto all = [&](const char* v) {
    return std::all_of(verdicts.begin(), verdicts.end(), [&](const std::string& x) { return x == v; });
  };
  return all("yes") ? "yes" : (all("no") ? "no" : "partly");
}

// One bulk-test quantity: its name, unit, and whether the claim has it rise (+1) or fall (-1) with grain
// size.
struct BulkQuantity {
  const char *key, *name, *unit;
  double sign;
};
const BulkQuantity kBulkQuantities[] = {{"bulk_density_kg_m3", "bulk density", "kg/m^3", -1.0},
                                        {"angle_deg", "angle of stability", "deg", +1.0}};

// One sand's mean and 95 % interval of a quantity, and its file.
struct BulkPoint {
  double mean = 0, lo = 0, hi = 0;
  std::string file;
};
// The bulk tests measuring a quantity, grouped by like test ("<method>, <shape mix>, size scale X"), by sand
// (the first file of a sand counts).
using BulkGroups = std::map<std::string, std::map<int, BulkPoint>>;

BulkGroups bulk_groups(const SectionContext& ctx, const BulkQuantity& q) {
  BulkGroups groups;
  const auto num = [](const json& v) { return v.is_number() ? v.get<double>() : std::nan(""); };
  for (const StudyDocument& s : ctx.input.studies) {
    if (!s.bulk_test() || s.doc[q.key]["n"].get<long>() == 0) continue;
    const int sand = sand_number(s.doc["sand"].get<std::string>());
    if (sand == 0) continue;
    const json& st = s.doc[q.key];
    const std::string g = s.doc["method"].get<std::string>() + ", " + s.doc["shape_mix"].get<std::string>() +
                          ", size scale " + number::readable_trimmed(s.doc["size_scale"].get<double>(), 3);
    groups[g].emplace(sand,
                      BulkPoint{st["mean"].get<double>(), num(st["t95_lo"]), num(st["t95_hi"]), s.name});
  }
  return groups;
}

// One group of two or more sands as a case: the means in the claimed order along the sands (finest first)?
void add_order_case(Tally& t, const BulkQuantity& q, const std::string& group,
                    const std::map<int, BulkPoint>& by_sand) {
  bool ordered = true;
  std::string sands, values, overlaps;
  json points = json::array();
  const std::pair<const int, BulkPoint>* prev = nullptr;
  for (const auto& e : by_sand) {
    const auto& [sand, p] = e;
    sands += (sands.empty() ? "sand " : " / ") + std::to_string(sand);
    values += (values.empty() ? "" : " / ") + number::readable_interval(p.mean, p.lo, p.hi, 4);
    if (prev) {
      ordered &= q.sign * (p.mean - prev->second.mean) > 0;
      if (!(p.lo > prev->second.hi || p.hi < prev->second.lo))
        overlaps += (overlaps.empty() ? "" : ", ") + std::to_string(prev->first) + "-" + std::to_string(sand);
    }
    points.push_back({{"sand", sand},
                      {"mean", p.mean},
                      {"ci95", {detail::num_json(p.lo), detail::num_json(p.hi)}},
                      {"file", p.file}});
    prev = &e;
  }
  t.add(ordered,
        std::string(q.name) + " (" + group + "): " + sands + " = " + values + " " + q.unit +
            (ordered ? ", in the claimed order" : ", not in the claimed order") +
            (overlaps.empty() ? "" : " (95 % intervals of sands " + overlaps + " overlap)"),
        {{"quantity", q.key}, {"group", group}, {"points", points}, {"holds", ordered}});
}

const char* const kFinerSandId = "finer-sand-denser";
const char* const kFinerSandStatement =
    "Finer sand: higher bulk density, lower angle of stability (Tables 1-2).";

// Conclusion 1 from bulk tests: in every group of like tests of two or more sands, the density falls and the
// angle rises with grain size (sand 1 is the finest). An order check of the means; the evidence says where
// adjacent 95 % intervals overlap.
Verdict finer_sand_denser(const SectionContext& ctx) {
  Tally t;
  bool any = false;
  for (const BulkQuantity& q : kBulkQuantities)
    for (const auto& [group, by_sand] : bulk_groups(ctx, q)) {
      any = true;
      if (by_sand.size() >= 2) add_order_case(t, q, group, by_sand);
    }
  if (!any)
    return {kFinerSandId,
            kFinerSandStatement,
            "not testable",
            "force-depth curves carry no bulk density or angle of stability; the paper's Table 2 values "
            "(1464 / 1395 / 1295 kg/m^3; 31.4 / 32.4 / 33.8 deg) are not data of this report.",
            true,
            json::object()};
  return verdict_of(
      kFinerSandId, kFinerSandStatement, t,
      "needs bulk tests (`terrafit bulk-test`) of at least two sands by the same method, shape mix "
      "and size scale; the bulk tests given do not pair up",
      t.counts("groups", "per_group"));
}

// Conclusion 4 from studies: the shape half (spheres resist less) from shape studies, the compaction half
// (compacted resists more, by more at depth) from compaction studies; each half's verdict combines its
// studies' verdicts, the row's combines the halves tested. An untested half keeps its reason.
Verdict shape_and_compaction(const SectionContext& ctx) {
  struct Half {
    const char *kind, *untested;
  };
  const Half halves[] = {
      {"shape", "needs sphere-only DEM runs against irregular particles (`terrafit study shape`)"},
      {"compaction", "needs compacted-bed runs against loose ones (`terrafit study compaction`)"}};
  std::vector<std::string> tested;
  std::string evidence;
  json numbers = json::object();
  for (const Half& h : halves) {
    std::vector<std::string> verdicts;
    std::string lines;
    for (const StudyDocument& s : ctx.input.studies)
      if (s.kind == h.kind) {
        verdicts.push_back(s.doc["conclusion"]["verdict"].get<std::string>());
        lines += (lines.empty() ? "" : "; ") + s.name + ": " + verdicts.back() + ", " +
                 s.doc["conclusion"]["evidence"].get<std::string>();
      }
    const std::string v = verdicts.empty() ? "not testable" : combined(verdicts);
    if (!verdicts.empty()) tested.push_back(v);
    evidence += (evidence.empty() ? "" : "; ") + std::string(h.kind) +
                (verdicts.empty() ? " not tested: " + std::string(h.untested) : " " + v + " (" + lines + ")");
    numbers[h.kind] = {{"verdict", v}, {"studies", verdicts.size()}};
  }
  const char* statement =
      "Spheres resist less than irregular particles; compacted sand more than loose, by more at depth.";
  if (tested.empty())
    return {"shape-and-compaction",
            statement,
            "not testable",
            "needs sphere-only DEM runs and compacted-bed tests, which the inputs do not contain "
            "(compare such pairs with `terrafit compare`).",
            true,
            json::object()};
  return {"shape-and-compaction", statement, combined(tested), evidence + ".", true, numbers};
}

// The conclusions force-depth curves cannot test: from the study results given, else "not testable".
std::vector<Verdict> study_conclusions(const SectionContext& ctx) {
  return {finer_sand_denser(ctx), shape_and_compaction(ctx)};
}

// True if a curve's metadata call it reconstructed or synthetic.
bool any_reconstructed(const std::vector<Item>& items) {
  for (const Item& it : items) {
    std::string s = it.c.meta.source;
    std::transform(s.begin(), s.end(), s.begin(), [](unsigned char ch) { return std::tolower(ch); });
    if (s.find("reconstructed") != std::string::npos || s.find("synthetic") != std::string::npos) return true;
  }
  return false;
}

html::Mark verdict_mark(const std::string& v) {
  if (v == "yes") return html::Mark::kGood;
  if (v == "no") return html::Mark::kBad;
  return html::Mark::kNeutral;
}

}  // namespace

std::vector<Verdict> check_conclusions(const SectionContext& ctx) {
  std::vector<Verdict> verdicts = hemispherical_lowest(ctx);
  verdicts.push_back(sand2_highest(ctx));
  verdicts.push_back(revised_follows_curved_feet(ctx));
  verdicts.push_back(hemispherical_worst_power_law(ctx));
  for (Verdict& v : study_conclusions(ctx)) verdicts.push_back(std::move(v));
  return verdicts;
}

json summary_section(html::Page& page, const SectionContext& ctx, const std::vector<Verdict>& verdicts) {
  html::Section& s =
      page.add_section("summary", "Summary: which of the paper's conclusions the data reproduce");
  if (any_reconstructed(ctx.items))
    s.raw(
        "<p class=\"note\"><strong>Note on the data:</strong> at least one curve is marked as reconstructed "
        "or synthetic in its metadata (the bundled han2020 curves are generated from the paper's Table 4). "
        "Agreement with Table 4 is then expected by construction: it checks the fitting pipeline, not the "
        "paper's experiments.</p>");
  for (const Verdict& v : verdicts) s.verdict(v.verdict, verdict_mark(v.verdict), v.statement, v.evidence);
  s.paragraph(
      "Each verdict is computed from the curves and fits below (the evidence line gives the numbers); "
      "mean force = average of the mean curve over the depth range all compared curves cover.");
  json jv = json::array();
  for (const Verdict& v : verdicts)
    jv.push_back({{"id", v.id},
                  {"statement", v.statement},
                  {"paper_claims", v.paper},
                  {"verdict", v.verdict},
                  {"evidence", v.evidence},
                  {"numbers", v.numbers}});
  return jv;
}

}  // namespace terrafit::report::sections
