// The concealed benchmark's scorer (`terrafit diagnose-bench`). docs/diagnosis.md.
#include "suites/bench.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <set>
#include <sstream>

#include "terrafit/diagnosis/joint.h"
#include "terrafit/error.h"
#include "terrafit/io/csv.h"

namespace terrafit::suites {

namespace fs = std::filesystem;
using namespace terrafit::diagnosis;

namespace {

// BenchCase::truth_vs_none / truth_vs_other of a single-pair diagnosis whose truth is `eff`.
void truth_evidence(const diagnosis::Diagnosis& d, const std::string& eff, BenchCase& bc) {
  const diagnosis::CandidateFit* t = nullptr;
  double other = std::numeric_limits<double>::infinity(), none_c = std::numeric_limits<double>::quiet_NaN();
  for (const auto& c : d.candidates) {
    if (c.effects.empty()) none_c = c.aicc;
    else if (c.converged && c.effects.size() == 1 && std::string(to_string(c.effects[0])) == eff) t = &c;
  }
  for (const auto& c : d.candidates)
    if (c.converged && !c.effects.empty() && &c != t) other = std::min(other, c.aicc);
  if (t) {
    bc.truth_vs_none = t->aicc - none_c;
    if (std::isfinite(other)) bc.truth_vs_other = t->aicc - other;
  }
}

// A case's score: 1 if its verdict names the truth, 0.5 if the truth is among the look-alikes, else 0.
double score_of(const BenchCase& bc) {
  if (bc.verdict == bc.truth) return 1.0;
  return std::find(bc.ambiguous_with.begin(), bc.ambiguous_with.end(), bc.truth) != bc.ambiguous_with.end() ? 0.5 : 0.0;
}

// Everything a case records from one single-pair diagnosis (its score is set by the caller, once the case ends).
void record_single(const diagnosis::Diagnosis& d, BenchCase& bc) {
  bc.verdict = std::string(to_string(d.verdict.effect));
  for (Effect e : d.verdict.ambiguous_with) bc.ambiguous_with.push_back(std::string(to_string(e)));
  bc.rmse_before_N = d.rmse_before_N;
  bc.rmse_after_N = d.rmse_after_N;
  bc.seconds = d.seconds;
  truth_evidence(d, bc.truth, bc);
}

fs::path answer_key_of(const fs::path& root) {
  fs::path key_path = root / "answer_key.json";
  for (const char* alt : {"key.json", "answers.json"})
    if (!fs::exists(key_path) && fs::exists(root / alt)) key_path = root / alt;
  return key_path;
}

// Diagnoses the cases of one folder's answer key and appends them to `out`; `suite` is "." for DIR itself, else
// the sub-suite folder's name, which prefixes its case ids ("dem/dem_06").
void run_bench_folder(const fs::path& root, const std::string& suite, const DiagnoseOptions& options,
                      const std::vector<std::string>& only, std::vector<BenchCase>& out,
                      std::vector<BenchCase>& one_by_one) {
  const std::string prefix = suite == "." ? "" : suite + "/";
  // Answer key: answer_key.json (or key.json / answers.json) as {"cases": [{"case", "effect", ...}]}, a bare
  // array of such objects, or an object {id: effect} / {id: {"effect": ...}}. "id" is accepted for "case".
  const fs::path key_path = answer_key_of(root);
  if (!fs::exists(key_path)) throw InputError(key_path.string() + ": expected the answer key, found no file");
  nlohmann::json key;
  try {
    key = nlohmann::json::parse(io::read_file(key_path.string()));
  } catch (const nlohmann::json::exception& e) {
    throw InputError(key_path.string() + ": expected JSON, found a parse error: " + e.what());
  }
  struct KeyEntry {
    std::string effect, foot;
    double scale = 0.0;
  };
  std::map<std::string, KeyEntry> entries;
  auto add_entry = [&](const std::string& id, const nlohmann::json& c) {
    KeyEntry k;
    if (c.is_string()) {
      k.effect = c.get<std::string>();
    } else if (c.is_object() && c.contains("effect") && c["effect"].is_string()) {
      k.effect = c["effect"].get<std::string>();
      if (c.contains("foot") && c["foot"].is_string()) k.foot = c["foot"].get<std::string>();
      if (c.contains("foot_scale") && c["foot_scale"].is_number()) k.scale = c["foot_scale"].get<double>();
    } else {
      throw InputError(key_path.string() + ": case '" + id + "': expected an \"effect\" string");
    }
    // The key is someone else's file: an id spelled otherwise ("Variable_Area") or named by its physics
    // ("rolling-resistance") is read as the catalogue's; a label outside the catalogue stays as given and can
    // only be missed (docs/decisions.md).
    if (const auto e = effect_from_label(k.effect)) k.effect = std::string(to_string(*e));
    entries[id] = k;
  };
  const nlohmann::json* list = nullptr;
  if (key.is_object() && key.contains("cases") && key["cases"].is_array()) list = &key["cases"];
  else if (key.is_array()) list = &key;
  if (list) {
    for (const auto& c : *list) {
      const char* idk = c.contains("case") ? "case" : "id";
      if (!c.is_object() || !c.contains(idk) || !c[idk].is_string())
        throw InputError(key_path.string() + ": expected every case to carry a \"case\" (or \"id\") string");
      add_entry(c[idk].get<std::string>(), c);
    }
  } else if (key.is_object()) {
    for (const auto& [id, c] : key.items()) add_entry(id, c);
  } else {
    throw InputError(key_path.string() + ": expected a \"cases\" array or an object of cases");
  }
  // Pair files, in any of these layouts: pairs/<id>_sim.csv, <id>_sim.csv, <id>/sim.csv, pairs/<id>/sim.csv.
  auto find_pair = [&](const std::string& id, fs::path* sp, fs::path* rp) {
    const std::vector<std::pair<fs::path, fs::path>> layouts = {
        {root / "pairs" / (id + "_sim.csv"), root / "pairs" / (id + "_real.csv")},
        {root / (id + "_sim.csv"), root / (id + "_real.csv")},
        {root / id / "sim.csv", root / id / "real.csv"},
        {root / "pairs" / id / "sim.csv", root / "pairs" / id / "real.csv"}};
    for (const auto& [a, b] : layouts)
      if (fs::exists(a) && fs::exists(b)) {
        *sp = a;
        *rp = b;
        return;
      }
    throw InputError(root.string() + ": case '" + id + "': expected pairs/" + id + "_sim.csv and _real.csv (or " + id +
                     "/sim.csv and real.csv), found none");
  };
  for (const auto& [id, entry] : entries) {
    const std::string& eff = entry.effect;
    if (!only.empty() && std::find(only.begin(), only.end(), prefix + id) == only.end()) continue;
    BenchCase bc;
    bc.id = prefix + id;
    bc.suite = suite;
    bc.truth = eff;
    bc.foot = entry.foot;
    // A pair that cannot be read or diagnosed is one row of the table with its reason (scored as a miss),
    // not the end of the suite.
    try {
      // A joint case: several test conditions in <id>/pairs.json (or pairs/<id>/pairs.json), diagnosed jointly;
      // each entry's single-pair verdict is scored too (one_by_one), with the same truth.
      fs::path pj = root / id / "pairs.json";
      if (!fs::exists(pj)) pj = root / "pairs" / id / "pairs.json";
      if (fs::exists(pj)) {
        const JointDiagnosis jd = diagnose_joint(read_joint_pairs(pj.string()), options);
        bc.foot = "joint";
        bc.verdict = std::string(to_string(jd.verdict.effect));
        for (Effect e : jd.verdict.ambiguous_with) bc.ambiguous_with.push_back(std::string(to_string(e)));
        bc.seconds = jd.seconds;
        {
          const JointCandidate* t = nullptr;
          double other = std::numeric_limits<double>::infinity(), none_c = std::numeric_limits<double>::quiet_NaN();
          for (const auto& x : jd.candidates) {
            if (x.effect == Effect::kNone) none_c = x.criterion;
            else if (x.converged && std::string(to_string(x.effect)) == eff) t = &x;
          }
          for (const auto& x : jd.candidates)
            if (x.converged && x.effect != Effect::kNone && &x != t) other = std::min(other, x.criterion);
          if (t) {
            bc.truth_vs_none = t->criterion - none_c;
            if (std::isfinite(other)) bc.truth_vs_other = t->criterion - other;
          }
        }
        if (const JointCandidate* c = jd.chosen(); c && !c->rmse_N.empty()) {
          const JointCandidate* none = nullptr;
          for (const auto& x : jd.candidates)
            if (x.effect == Effect::kNone) none = &x;
          for (std::size_t i = 0; i < c->rmse_N.size(); ++i) {
            bc.rmse_after_N += c->rmse_N[i] / static_cast<double>(c->rmse_N.size());
            if (none) bc.rmse_before_N += none->rmse_N[i] / static_cast<double>(c->rmse_N.size());
          }
        }
        for (std::size_t i = 0; i < jd.single.size(); ++i) {
          BenchCase one;
          one.id = bc.id + "/" + jd.labels[i];
          one.suite = suite;
          one.truth = eff;
          one.foot = jd.single[i].foot;
          record_single(jd.single[i], one);
          one.score = score_of(one);
          one_by_one.push_back(one);
        }
        bc.score = score_of(bc);
        out.push_back(bc);
        continue;
      }
      fs::path sp, rp;
      find_pair(id, &sp, &rp);
      const Recording sim = io::read_curve_csv(sp.string());
      const Recording real = io::read_curve_csv(rp.string());
      Curve rc = real.combined;
      if (rc.meta.foot.empty() && !real.replicates.empty()) rc.meta = real.replicates.front().meta;
      // Foot and scale are test metadata: from REAL's (else SIM's) `# foot` / `# foot_scale`, else the key's.
      std::string foot_name = rc.meta.foot.empty() ? sim.combined.meta.foot : rc.meta.foot;
      if (foot_name.empty()) foot_name = entry.foot;
      if (foot_name.empty()) throw InputError(rp.string() + ": expected '# foot:' metadata, found none");
      const double scale = geometry::foot_scale_from_metadata(
          rc.meta,
          geometry::foot_scale_from_metadata(sim.combined.meta, entry.scale > 0 ? entry.scale : 1.0, sp.string()),
          rp.string());
      const geometry::Foot foot = geometry::Foot::paper(foot_name, scale);
      bc.foot = std::string(geometry::to_string(foot.shape));
      const Diagnosis d = diagnose(sim.combined, rc, foot, options, ReplicateCurves{sim.replicates, real.replicates, diagnosis::rig_evidence(sim), diagnosis::rig_evidence(real)});
      record_single(d, bc);
    } catch (const std::exception& e) {
      bc.verdict = "error";
      bc.error = e.what();
      bc.ambiguous_with.clear();
    }
    bc.score = score_of(bc);
    out.push_back(bc);
  }
}

}  // namespace

BenchResult summarise_bench(std::vector<BenchCase> cases) {
  BenchResult br;
  br.cases = std::move(cases);
  br.labels.push_back("none");
  for (Effect e : catalogue()) br.labels.push_back(std::string(to_string(e)));
  br.labels.push_back(std::string(to_string(Effect::kUnexplained)));  // an open verdict: a miss, on a null a false alarm
  // Truths outside the catalogue are one row "other"; pairs not diagnosed one column "error".
  bool other = false, error = false;
  for (const BenchCase& bc : br.cases) {
    other = other || !effect_from_label(bc.truth);
    error = error || !bc.error.empty();
  }
  if (other) br.labels.push_back("other");
  if (error) br.labels.push_back("error");
  std::map<std::string, std::size_t> li;
  for (std::size_t i = 0; i < br.labels.size(); ++i) li[br.labels[i]] = i;
  br.confusion.assign(br.labels.size(), std::vector<int>(br.labels.size(), 0));
  double sum = 0, sum_eff = 0, red = 0;
  int n_eff = 0, n_tp = 0, fa = 0, first = 0, first_eff = 0, listed = 0, detectable = 0, separable = 0;
  for (const BenchCase& bc : br.cases) {
    const std::string& eff = bc.truth;
    br.max_seconds = std::max(br.max_seconds, bc.seconds);
    const std::size_t row = li.count(eff) ? li[eff] : li["other"];
    const std::size_t col = bc.error.empty() ? li[bc.verdict] : li["error"];
    br.confusion[row][col]++;
    sum += bc.score;
    const bool named = bc.error.empty() && bc.verdict == eff;
    first += named;
    listed += named || bc.score > 0.0;
    if (!bc.error.empty()) ++br.n_errors;
    if (eff == "none") {
      ++br.n_null;
      if (bc.error.empty() && bc.verdict != "none") ++fa;
    } else {
      ++n_eff;
      sum_eff += bc.score;
      first_eff += named;
      // The gate's and the ambiguity rule's own lines (DiagnoseOptions: min_delta_aicc 10, ambiguity 2).
      const diagnosis::DiagnoseOptions rules;
      const bool det = bc.truth_vs_none <= -rules.min_delta_aicc;
      detectable += det;
      separable += det && !(bc.truth_vs_other > -rules.ambiguity_delta_aicc);
      if (bc.verdict == eff && bc.rmse_before_N > 0) {
        ++n_tp;
        red += 1.0 - bc.rmse_after_N / bc.rmse_before_N;
      }
    }
    for (auto* group : {&br.by_foot[bc.foot], &br.by_suite[bc.suite]}) {
      group->first += bc.score;
      ++group->second;
    }
  }
  for (auto* groups : {&br.by_foot, &br.by_suite})
    for (auto& [name, v] : *groups) v.first /= v.second;
  br.top1 = br.cases.empty() ? 0.0 : sum / static_cast<double>(br.cases.size());
  br.top1_effects = n_eff ? sum_eff / n_eff : 0.0;
  br.false_alarm_rate = br.n_null ? static_cast<double>(fa) / br.n_null : 0.0;
  br.rmse_reduction = n_tp ? red / n_tp : 0.0;
  const int n = static_cast<int>(br.cases.size());
  br.first = wilson(first, n);
  br.first_effects = wilson(first_eff, n_eff);
  br.listed = wilson(listed, n);
  br.false_alarms = wilson(fa, br.n_null);
  br.truth_detectable = wilson(detectable, n_eff);
  br.truth_separable = wilson(separable, n_eff);
  return br;
}

Proportion wilson(int k, int n, double z) {
  Proportion p;
  p.k = k;
  p.n = n;
  if (n <= 0) return p;
  // (k + z^2/2 +- z sqrt(k (n - k) / n + z^2 / 4)) / (n + z^2).
  const double nn = n, kk = k, z2 = z * z;
  const double centre = kk + 0.5 * z2, half = z * std::sqrt(kk * (nn - kk) / nn + 0.25 * z2);
  p.lo = std::max(0.0, (centre - half) / (nn + z2));
  p.hi = std::min(1.0, (centre + half) / (nn + z2));
  return p;
}

std::string Proportion::text() const {
  std::ostringstream os;
  os << std::fixed << std::setprecision(1) << 100 * value() << " % [" << 100 * lo << "–" << 100 * hi << "] (" << k
     << "/" << n << ")";
  return os.str();
}

BenchResult run_bench(const std::string& dir, const DiagnoseOptions& options, const std::vector<std::string>& only,
                      bool subsuites) {
  const fs::path root(dir);
  std::vector<BenchCase> cases, one_by_one;
  // Sub-suites: the folders directly under DIR that hold their own answer key (test_data/concealed/dem).
  std::vector<fs::path> subs;
  if (subsuites && fs::is_directory(root))
    for (const auto& e : fs::directory_iterator(root))
      if (e.is_directory() && fs::exists(answer_key_of(e.path()))) subs.push_back(e.path());
  std::sort(subs.begin(), subs.end());
  if (fs::exists(answer_key_of(root)) || subs.empty()) run_bench_folder(root, ".", options, only, cases, one_by_one);
  for (const auto& sp : subs) run_bench_folder(sp, sp.filename().string(), options, only, cases, one_by_one);
  if (cases.empty()) throw InputError(dir + ": expected pairs listed in the answer key, found none to run");
  if (std::all_of(cases.begin(), cases.end(), [](const BenchCase& c) { return !c.error.empty(); }))
    throw InputError(cases.front().error + " (no pair of " + dir + " could be diagnosed)");
  BenchResult r = summarise_bench(std::move(cases));
  if (!one_by_one.empty()) r.one_by_one = std::make_shared<BenchResult>(summarise_bench(std::move(one_by_one)));
  return r;
}

std::string BenchResult::table() const {
  std::ostringstream os;
  os << std::fixed << std::setprecision(3);
  os << "case       truth          verdict        ambiguous_with        score  RMSE before -> after [N]   ms"
        "  truth: vs none, vs other\n";
  for (const auto& c : cases) {
    std::string amb;
    for (const auto& a : c.ambiguous_with) amb += (amb.empty() ? "" : ",") + a;
    os << std::left << std::setw(11) << c.id << std::setw(15) << c.truth << std::setw(15) << c.verdict << std::setw(22)
       << (amb.empty() ? "-" : amb) << std::right << std::setw(5) << std::setprecision(1) << c.score << "  "
       << std::setprecision(4) << std::setw(9) << c.rmse_before_N << " -> " << std::setw(9) << c.rmse_after_N << "  "
       << std::setprecision(0) << std::setw(6) << c.seconds * 1e3;
    if (std::isfinite(c.truth_vs_none))
      os << std::setprecision(1) << std::setw(9) << c.truth_vs_none << std::setw(7) << c.truth_vs_other;
    os << "\n";
  }
  os << "\nconfusion matrix (rows: truth, columns: verdict)\n" << std::setw(14) << "";
  for (const auto& l : labels) os << std::setw(6) << l.substr(0, 5);
  os << "\n";
  for (std::size_t i = 0; i < labels.size(); ++i) {
    os << std::left << std::setw(14) << labels[i] << std::right;
    for (std::size_t j = 0; j < labels.size(); ++j) os << std::setw(6) << confusion[i][j];
    os << "\n";
  }
  os << std::setprecision(1) << "\ntop-1 accuracy: " << 100 * top1 << " % over " << cases.size() << " pairs ("
     << 100 * top1_effects << " % over effect pairs; score 1 named first, 0.5 listed as ambiguous)\n"
     << "truth named first: " << first.text() << "; over effect pairs " << first_effects.text() << "\n"
     << "truth named first or listed: " << listed.text() << "\n";
  if (truth_detectable.n > 0)
    os << "what the evidence allows, over effect pairs (the truth's own candidate): beats none by the gate "
       << truth_detectable.text() << "; and ahead of every other candidate by >= 2: " << truth_separable.text()
       << "\n";
  // "top-1 by suite: top level 93.0 % (50), dem 85.7 % (28)", when there is more than one group.
  auto groups = [&os](const char* what, const std::map<std::string, std::pair<double, int>>& by) {
    if (by.size() < 2) return;
    const char* sep = ": ";
    os << "top-1 by " << what;
    for (const auto& [name, v] : by) {
      os << sep << (name == "." ? "top level" : name) << " " << 100 * v.first << " % (" << v.second << ")";
      sep = ", ";
    }
    os << "\n";
  };
  groups("suite", by_suite);
  groups("foot", by_foot);
  os
     << "false-alarm rate on " << n_null << " null pairs: " << 100 * false_alarm_rate << " % (" << false_alarms.text()
     << ")\n";
  if (n_errors > 0) {
    os << "not diagnosed (scored as misses): " << n_errors << " of " << cases.size() << " pairs\n";
    for (const auto& c : cases)
      if (!c.error.empty()) os << "  " << c.id << ": " << c.error << "\n";
  }
  os << "mean RMSE reduction on true positives: " << 100 * rmse_reduction << " %\n"
     << std::setprecision(0) << "slowest diagnosis: " << max_seconds * 1e3 << " ms\n";
  if (one_by_one)
    os << "\nthe same conditions diagnosed one by one (each pair on its own, same truth)\n" << one_by_one->table();
  return os.str();
}

nlohmann::json BenchResult::to_json() const {
  nlohmann::json cs = nlohmann::json::array();
  for (const auto& c : cases)
    cs.push_back({{"case", c.id},           {"suite", c.suite},     {"truth", c.truth},
                  {"foot", c.foot},         {"verdict", c.verdict}, {"ambiguous_with", c.ambiguous_with},
                  {"score", c.score}, {"rmse_before_N", c.rmse_before_N}, {"rmse_after_N", c.rmse_after_N},
                  {"seconds", c.seconds}, {"error", c.error},
                  // null (JSON has no NaN) when the truth has no converged candidate of its own
                  {"truth_vs_none", std::isfinite(c.truth_vs_none) ? nlohmann::json(c.truth_vs_none) : nlohmann::json()},
                  {"truth_vs_other", std::isfinite(c.truth_vs_other) ? nlohmann::json(c.truth_vs_other) : nlohmann::json()}});
  auto groups = [](const std::map<std::string, std::pair<double, int>>& by) {
    nlohmann::json j = nlohmann::json::object();
    for (const auto& [name, v] : by) j[name] = {{"top1", v.first}, {"pairs", v.second}};
    return j;
  };
  auto prop = [](const Proportion& p) { return nlohmann::json{{"k", p.k}, {"n", p.n}, {"value", p.value()}, {"ci95", {p.lo, p.hi}}}; };
  return {{"top1", top1},           {"top1_effects", top1_effects}, {"false_alarm_rate", false_alarm_rate},
          {"named_first", prop(first)}, {"named_first_effects", prop(first_effects)}, {"named_or_listed", prop(listed)},
          {"false_alarms", prop(false_alarms)},
          {"truth_detectable", prop(truth_detectable)}, {"truth_separable", prop(truth_separable)},
          {"by_foot", groups(by_foot)}, {"by_suite", groups(by_suite)}, {"n_null", n_null}, {"n_errors", n_errors},
          {"rmse_reduction", rmse_reduction}, {"max_seconds", max_seconds},
          {"labels", labels},       {"confusion", confusion},       {"cases", cs},
          {"one_by_one", one_by_one ? one_by_one->to_json() : nlohmann::json()}};
}

}  // namespace terrafit::suites
