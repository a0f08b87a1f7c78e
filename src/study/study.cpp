// The paper's DEM studies: plan (levels x bed seeds), cached runs, the statistics and the verdict on the paper's
// conclusion. docs/studies.md.
#include "terrafit/study/study.h"

#include <gsl/gsl_cdf.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <numeric>
#include <string>
#include <vector>

#include "terrafit/dem/bed.h"
#include "terrafit/error.h"
#include "terrafit/io/csv.h"
#include "terrafit/io/number_format.h"
#include "sample.h"

namespace terrafit::study {
namespace fs = std::filesystem;

namespace {
using detail::mean_of;
using detail::sd_of;

std::string sig3(double v) { return io::number::significant(v, 3); }

// Default levels (docs/studies.md): speeds the DEM can afford at its time step (the paper's 40-200 mm/min take
// 5-25 s of simulated time per 10 mm), and one compaction pressure of the range the DEM suite uses.
const std::vector<double> kDefaultSpeeds = {0.025, 0.05, 0.1};  // [m/s]
const std::vector<double> kDefaultPressures = {5000.0};          // [Pa]

// Mass-weighted mean of the (scaled) sieve-class mid sizes of a sand [m].
double mean_diameter(const dem::Sand& s) {
  double m = 0, w = 0;
  for (const auto& c : s.size_distribution) {
    if (0.5 * (c.d_min_m + c.d_max_m) < s.min_diameter_m) continue;
    m += c.mass_fraction * 0.5 * (c.d_min_m + c.d_max_m);
    w += c.mass_fraction;
  }
  return w > 0 ? s.size_scale * m / w : 0.0;
}

// A scenario JSON without its "run" facts and where its bed came from or went: what a cached run must match.
nlohmann::json normalised(nlohmann::json j) {
  for (const char* k : {"run", "bed_file", "output"}) j.erase(k);
  return j;
}
nlohmann::json plan_json(const dem::Scenario& s) { return normalised(nlohmann::json::parse(dem::scenario_to_json_text(s))); }

// What a prepared bed depends on: the scenario without the foot, the intrusion and the outputs. Levels whose runs
// agree on it (a speed study) share one bed per seed, prepared once and saved in the study folder.
std::string bed_key(const dem::Scenario& s) {
  nlohmann::json j = plan_json(s);
  for (const char* k : {"foot", "intrusion"}) j.erase(k);
  return std::to_string(std::hash<std::string>{}(j.dump()));
}

// Trapezoid mean of y over x [unit of y].
double trapezoid_mean(const std::vector<double>& x, const std::vector<double>& y, std::size_t a, std::size_t b) {
  double s = 0;
  for (std::size_t i = a + 1; i < b; ++i) s += 0.5 * (y[i] + y[i - 1]) * (x[i] - x[i - 1]);
  return b > a + 1 ? s / (x[b - 1] - x[a]) : y[a];
}


// Holm's step-down over two one-sided tests at level alpha: how many are significant (Holm 1979).
int holm_two(double p1, double p2, double alpha) {
  const double lo = std::min(p1, p2), hi = std::max(p1, p2);
  if (lo > alpha / 2) return 0;
  return hi <= alpha ? 2 : 1;
}

std::string p_text(double p) { return "p = " + io::number::significant(p, 2); }

}  // namespace

std::string_view to_string(StudyKind k) {
  switch (k) {
    case StudyKind::kSpeed: return "speed";
    case StudyKind::kSize: return "size";
    case StudyKind::kCompaction: return "compaction";
    case StudyKind::kShape: return "shape";
  }
  return "speed";
}

StudyKind study_kind_from_string(std::string_view s) {
  for (StudyKind k : {StudyKind::kSpeed, StudyKind::kSize, StudyKind::kCompaction, StudyKind::kShape})
    if (s == to_string(k)) return k;
  throw InputError("study: expected speed, size, compaction or shape, found '" + std::string(s) + "'");
}

std::string StudyPlan::runs_key(std::size_t level, int replicate) const {
  return levels.at(level).label + "_r" + std::to_string(replicate + 1);
}

dem::Scenario StudyPlan::scenario(std::size_t level, int replicate) const {
  dem::Scenario s = levels.at(level).scenario;
  s.bed.seed = options.seed + static_cast<std::uint64_t>(replicate);
  return s;
}

StudyPlan plan_study(const dem::Scenario& base, const StudyOptions& o) {
  if (o.replicates < 2 || o.replicates > 20)
    throw InputError("study: replicates: expected 2..20 (a level needs a replicate SD), found " + std::to_string(o.replicates));
  if (!(o.alpha > 0 && o.alpha < 1)) throw InputError("study: alpha: expected a level in (0, 1), found " + sig3(o.alpha));
  StudyPlan p;
  p.options = o;
  auto add = [&](std::string label, double value, std::string unit, dem::Scenario s) {
    s.bed_file.clear();
    s.output = {};
    std::string why;
    if (!s.IsValid(&why)) throw InputError("study: level " + label + ": " + why);
    p.levels.push_back({std::move(label), value, std::move(unit), std::move(s)});
  };
  switch (o.kind) {
    case StudyKind::kSpeed: {
      std::vector<double> v = o.levels.empty() ? kDefaultSpeeds : o.levels;
      std::sort(v.begin(), v.end());
      if (v.size() < 2) throw InputError("study speed: expected at least 2 speeds, found " + std::to_string(v.size()));
      for (double x : v) {
        if (!(x > 0) || !std::isfinite(x)) throw InputError("study speed: expected positive speeds [m/s], found " + sig3(x));
        dem::Scenario s = base;
        s.intrusion.speed_m_per_s = x;
        add("v" + sig3(x), x, "m/s", s);
      }
      break;
    }
    case StudyKind::kSize: {
      if (!o.levels.empty()) throw InputError("study size: takes no levels (it runs the three sands of Table 1)");
      for (const std::string& name : dem::paper_sand_names()) {
        dem::Scenario s = base;
        dem::Sand sand = dem::sand_preset(name);
        sand.size_scale = base.sand.size_scale;  // one coarse graining for all: the sands' size ratios are kept
        s.sand = sand;
        add(name, mean_diameter(sand), "m", s);
      }
      break;
    }
    case StudyKind::kCompaction: {
      std::vector<double> v = o.levels.empty() ? kDefaultPressures : o.levels;
      std::sort(v.begin(), v.end());  // the verdict reads the last, densest level
      dem::Scenario loose = base;
      loose.bed.compacted = false;
      add("loose", 0.0, "Pa", loose);
      for (double x : v) {
        if (!(x > 0) || !std::isfinite(x))
          throw InputError("study compaction: expected positive pressures [Pa], found " + sig3(x));
        dem::Scenario s = base;
        s.bed.compacted = true;
        s.bed.compaction_pressure_Pa = x;
        add(sig3(x / 1e3) + "kPa", x, "Pa", s);  // a label of the run files: 5kPa_r1
      }
      break;
    }
    case StudyKind::kShape: {
      if (!o.levels.empty()) throw InputError("study shape: takes no levels (it runs spheres against clumps)");
      dem::Scenario sph = base, irr = base;
      sph.shape = dem::ShapeMix::kSpheres;
      if (irr.shape == dem::ShapeMix::kSpheres) irr.shape = dem::ShapeMix::kIrregular;
      add("spheres", 0.0, "", sph);
      add(std::string(dem::to_string(irr.shape)), 1.0, "", irr);
      break;
    }
  }
  return p;
}

StudyResult analyse_study(const StudyPlan& plan, const std::vector<std::vector<Curve>>& runs) {
  if (runs.size() != plan.levels.size())
    throw InputError("study: expected runs for " + std::to_string(plan.levels.size()) + " levels, found " +
                     std::to_string(runs.size()));
  // The common stroke: from the largest first depth to the smallest last depth of all curves.
  double z0 = -INFINITY, z1 = INFINITY;
  std::size_t finest = 0;
  for (std::size_t l = 0; l < runs.size(); ++l) {
    if (runs[l].size() < 2)
      throw InputError("study: level " + plan.levels[l].label + ": expected at least 2 replicate curves, found " +
                       std::to_string(runs[l].size()));
    for (const Curve& c : runs[l]) {
      if (c.size() < 2 || !c.has_force()) throw InputError("study: level " + plan.levels[l].label + ": a run has no force curve");
      z0 = std::max(z0, c.depth_m.front());
      z1 = std::min(z1, c.depth_m.back());
      finest = std::max(finest, c.size());
    }
  }
  if (!(z1 > z0)) throw InputError("study: the runs share no depth range");
  const std::size_t n = std::clamp<std::size_t>(finest, 10, 500);
  std::vector<double> z(n);
  for (std::size_t i = 0; i < n; ++i) z[i] = z0 + (z1 - z0) * static_cast<double>(i) / static_cast<double>(n - 1);
  const std::size_t third = n / 3;

  StudyResult r;
  r.kind = plan.options.kind;
  // Per run: the depth-averaged force over the stroke, and over its shallow and deep thirds [N].
  std::vector<std::vector<double>> resp(runs.size()), shallow(runs.size()), deep(runs.size());
  for (std::size_t l = 0; l < runs.size(); ++l) {
    LevelSummary s;
    s.label = plan.levels[l].label;
    s.value = plan.levels[l].value;
    s.unit = plan.levels[l].unit;
    s.depth_m = z;
    std::vector<std::vector<double>> f;
    for (const Curve& c : runs[l]) {
      std::vector<double> fi(n);
      for (std::size_t i = 0; i < n; ++i) fi[i] = interpolate_linear(c.depth_m, c.force_N, z[i]);
      resp[l].push_back(trapezoid_mean(z, fi, 0, n));
      shallow[l].push_back(trapezoid_mean(z, fi, 0, third + 1));
      deep[l].push_back(trapezoid_mean(z, fi, n - third - 1, n));
      f.push_back(std::move(fi));
    }
    s.response_N = resp[l];
    const MeanInterval mi = mean_t_interval(resp[l]);
    s.mean_N = mi.mean;
    s.sd_N = mi.sd;
    s.ci95_low_N = mi.lo;
    s.ci95_high_N = mi.hi;
    for (std::size_t i = 0; i < n; ++i) {
      std::vector<double> col;
      for (const auto& fi : f) col.push_back(fi[i]);
      s.mean_force_N.push_back(mean_of(col));
      s.sd_force_N.push_back(sd_of(col));
    }
    r.levels.push_back(std::move(s));
  }
  const double alpha = plan.options.alpha;
  auto anova_test = [&](const std::string& name) {
    const Anova a = one_way_anova(resp);
    StudyTest t;
    t.name = name;
    t.statistic = a.F;
    t.dof1 = a.df_between;
    t.dof2 = a.df_within;
    t.p_value = a.p;
    t.effect = a.omega2;
    t.effect_name = "omega^2";
    return t;
  };
  const std::string stroke = " over " + sig3(z0 * 1e3) + "-" + sig3(z1 * 1e3) + " mm";
  switch (r.kind) {
    case StudyKind::kSpeed: {
      r.conclusion_id = "speed-independent";
      r.conclusion = "The intrusion velocity does not affect the intrusion resistive force (Fig. 5: no significant "
                     "difference between 40 and 200 mm/min).";
      r.tests.push_back(anova_test("one-way ANOVA of the depth-averaged force over the speeds"));
      const StudyTest& t = r.tests.back();
      double lo = INFINITY, hi = -INFINITY;
      for (const auto& s : r.levels) lo = std::min(lo, s.mean_N), hi = std::max(hi, s.mean_N);
      const double grand = mean_of([&] { std::vector<double> m; for (const auto& s : r.levels) m.push_back(s.mean_N); return m; }());
      r.verdict = t.p_value >= alpha ? "yes" : "no";
      r.evidence = std::string(t.p_value >= alpha ? "no significant difference" : "the speeds differ") + " (F(" +
                   sig3(t.dof1) + ", " + sig3(t.dof2) + ") = " + sig3(t.statistic) + ", " + p_text(t.p_value) +
                   ", omega^2 = " + sig3(t.effect) + "); the speed means span " + sig3(100 * (hi - lo) / grand) +
                   " % of their mean" + stroke;
      break;
    }
    case StudyKind::kSize: {
      r.conclusion_id = "force-peaks-at-middle-size";
      r.conclusion = "The intrusion resistive force first increases, then decreases with particle size (Fig. 9: "
                     "quartz sand 2 the largest).";
      r.tests.push_back(anova_test("one-way ANOVA of the depth-averaged force over the sands"));
      const auto& L = r.levels;
      r.tests.push_back(welch_greater(resp[1], resp[0], "Welch t: " + L[1].label + " > " + L[0].label));
      r.tests.push_back(welch_greater(resp[1], resp[2], "Welch t: " + L[1].label + " > " + L[2].label));
      const int k = holm_two(r.tests[1].p_value, r.tests[2].p_value, alpha);
      r.verdict = k == 2 ? "yes" : (k == 1 ? "partly" : "no");
      r.evidence = "the middle sand (" + L[1].label + ", " + sig3(L[1].mean_N) + " N) against the finer (" +
                   sig3(L[0].mean_N) + " N, " + p_text(r.tests[1].p_value) + ") and the coarser (" +
                   sig3(L[2].mean_N) + " N, " + p_text(r.tests[2].p_value) + "), Holm-corrected at " + sig3(alpha) +
                   ": " + std::to_string(k) + " of 2 significant" + stroke;
      break;
    }
    case StudyKind::kCompaction: {
      r.conclusion_id = "compacted-more-at-depth";
      r.conclusion = "Compacted sand resists more than loose sand, by more at depth (Figs. 10-11).";
      // Against the loose bed, per compacted level: the gap over the deep third, and its growth (deep - shallow
      // per run, compacted against loose). The verdict reads the densest level.
      int k = 0;
      for (std::size_t l = 1; l < runs.size(); ++l) {
        std::vector<double> gc, gl;
        for (std::size_t i = 0; i < deep[l].size(); ++i) gc.push_back(deep[l][i] - shallow[l][i]);
        for (std::size_t i = 0; i < deep[0].size(); ++i) gl.push_back(deep[0][i] - shallow[0][i]);
        r.tests.push_back(welch_greater(deep[l], deep[0], "Welch t: " + r.levels[l].label + " > loose, deep third"));
        r.tests.push_back(welch_greater(gc, gl, "Welch t: " + r.levels[l].label + " gap grows with depth"));
        k = holm_two(r.tests[r.tests.size() - 2].p_value, r.tests.back().p_value, alpha);
      }
      const StudyTest& gap = r.tests[r.tests.size() - 2];
      const StudyTest& growth = r.tests.back();
      r.verdict = k == 2 ? "yes" : (k == 1 ? "partly" : "no");
      r.evidence = "deep-third gap " + sig3(gap.effect) + " N [" + sig3(gap.effect_low) + ", " + sig3(gap.effect_high) +
                   "] (" + p_text(gap.p_value) + "), its growth from the shallow third " + sig3(growth.effect) + " N [" +
                   sig3(growth.effect_low) + ", " + sig3(growth.effect_high) + "] (" + p_text(growth.p_value) +
                   "), Holm-corrected at " + sig3(alpha) + stroke;
      break;
    }
    case StudyKind::kShape: {
      r.conclusion_id = "spheres-resist-less";
      r.conclusion = "The resistive force on spherical particles is smaller than on irregular ones (Fig. 13).";
      r.tests.push_back(welch_greater(resp[1], resp[0], "Welch t: " + r.levels[1].label + " > spheres"));
      const StudyTest& t = r.tests.back();
      r.verdict = t.p_value <= alpha ? "yes" : "no";
      r.evidence = r.levels[1].label + " " + sig3(r.levels[1].mean_N) + " N against spheres " + sig3(r.levels[0].mean_N) +
                   " N: difference " + sig3(t.effect) + " N [" + sig3(t.effect_low) + ", " + sig3(t.effect_high) + "] (" +
                   p_text(t.p_value) + ")" + stroke;
      break;
    }
  }
  return r;
}

StudyResult run_study(const StudyPlan& plan, const std::string& dir, const StudyProgressFn& progress) {
  const fs::path runs_dir = fs::path(dir) / "runs", beds_dir = fs::path(dir) / "beds";
  fs::create_directories(runs_dir);
  fs::create_directories(beds_dir);
  const int R = plan.options.replicates;
  const int total = static_cast<int>(plan.levels.size()) * R;
  int done = 0, made = 0, cached = 0;
  double cpu = 0;
  std::vector<std::vector<Curve>> curves(plan.levels.size());
  for (std::size_t l = 0; l < plan.levels.size(); ++l) {
    for (int k = 0; k < R; ++k) {
      const dem::Scenario s = plan.scenario(l, k);
      const std::string key = plan.runs_key(l, k);
      const fs::path csv = runs_dir / (key + ".csv"), json = runs_dir / (key + ".scenario.json");
      bool reuse = false;
      if (fs::exists(csv) && fs::exists(json)) {
        try {
          reuse = normalised(nlohmann::json::parse(io::read_file(json.string()))) == plan_json(s);
        } catch (const std::exception&) {
          reuse = false;  // unreadable: run again
        }
      }
      if (reuse) {
        curves[l].push_back(io::read_curve_csv(csv.string()).combined);
        ++cached;
      } else {
        dem::Scenario run = s;
        const fs::path bed = beds_dir / (bed_key(s) + "_" + std::to_string(s.bed.seed) + ".bin");
        // Every run starts from the saved bed (prepared here the first time: whole, or not there), so that a run
        // gives the same curve whether its bed was prepared now or by an earlier, interrupted study.
        if (!fs::exists(bed)) {
          const dem::PreparedBed b = dem::prepare_bed(run);
          dem::save_bed(bed.string() + ".tmp", b, dem::BedFileFormat::kBinary);
          fs::rename(bed.string() + ".tmp", bed);
        }
        run.bed_file = bed.string();
        const dem::IntrusionResult res = dem::run_intrusion_detailed(run);
        const std::string tmp = csv.string() + ".tmp";
        dem::write_intrusion_csv(tmp, res);
        fs::rename(tmp, csv);
        io::write_file_atomic(json.string(), res.scenario_json);  // last: a run with its scenario is finished
        // The curve as written, so that a study's numbers do not depend on which runs came from the cache.
        curves[l].push_back(io::read_curve_csv(csv.string()).combined);
        cpu += res.cpu_seconds;
        ++made;
      }
      ++done;
      if (progress) progress(done, total, key, reuse);
    }
  }
  StudyResult r = analyse_study(plan, curves);
  r.runs_done = made;
  r.runs_cached = cached;
  r.cpu_seconds = cpu;
  return r;
}

nlohmann::json StudyResult::to_json() const {
  auto num = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); };
  nlohmann::json lv = nlohmann::json::array();
  for (const auto& s : levels)
    lv.push_back({{"label", s.label},
                  {"value", s.value},
                  {"unit", s.unit},
                  {"response_N", s.response_N},
                  {"mean_N", s.mean_N},
                  {"sd_N", s.sd_N},
                  {"ci95_N", {s.ci95_low_N, s.ci95_high_N}}});
  nlohmann::json ts = nlohmann::json::array();
  for (const auto& t : tests)
    ts.push_back({{"name", t.name},
                  {"statistic", num(t.statistic)},
                  {"dof", {t.dof1, t.dof2}},
                  {"p_value", t.p_value},
                  {"effect", t.effect},
                  {"effect_name", t.effect_name},
                  {"effect_ci95", {num(t.effect_low), num(t.effect_high)}}});
  return {{"study", std::string(to_string(kind))},
          {"response", "depth-averaged force over the common stroke [N]"},
          {"levels", lv},
          {"tests", ts},
          {"conclusion", {{"id", conclusion_id}, {"statement", conclusion}, {"verdict", verdict}, {"evidence", evidence}}},
          {"runs", {{"made", runs_done}, {"cached", runs_cached}, {"cpu_seconds", cpu_seconds}}}};
}

}  // namespace terrafit::study
