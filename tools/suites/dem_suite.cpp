// The DEM-made concealed suite: planner and generator. docs/concealed-dem.md.
#include "suites/dem_suite.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <map>
#include <random>
#include <set>
#include <sstream>

#include "terrafit/error.h"
#if __has_include("terrafit/dem/scenario.h") && defined(TERRAFIT_SUITES_HAS_DEM)
#include "terrafit/dem/bed.h"
#include "terrafit/dem/scenario.h"
#define TERRAFIT_SUITES_DEM 1
#endif
#include "terrafit/geometry/foot.h"
#include "terrafit/io/csv.h"
#include "terrafit/io/number_format.h"

namespace terrafit::suites {

namespace fs = std::filesystem;

bool DemSuiteOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error) *error = m;
    return false;
  };
  if (out_dir.empty()) return fail("out_dir must not be empty");
  if (threads < 0) return fail("threads must be >= 0");
  if (shards < 1 || shard < 0 || shard >= shards) return fail("shard must lie in 0..shards-1 (shards >= 1)");
  if (replicates < 2 || replicates > 8) return fail("replicates must lie in 2..8 (the diagnosis needs a replicate SD)");
  if (!magnitude.empty() && magnitude != "small" && magnitude != "large" && magnitude != "random" &&
      magnitude != "series")
    return fail("magnitude must be empty, \"small\", \"large\", \"random\" or \"series\"");
  if (feet.empty()) return fail("feet must name at least one foot");
  for (std::size_t i = 0; i < feet.size(); ++i) {
    try {
      (void)geometry::foot_shape_from_string(feet[i]);
    } catch (const std::exception& e) {
      return fail(std::string("feet: ") + e.what());
    }
    for (std::size_t j = 0; j < i; ++j)
      if (feet[j] == feet[i]) return fail("feet: '" + feet[i] + "' is named twice");
  }
  return true;
}

#ifdef TERRAFIT_SUITES_DEM
namespace {

// The suite's resolution and base physics (docs/concealed-dem.md says why each value).
constexpr const char* kDemSand = "quartz-sand-2";
constexpr double kDemSizeScale = 2.0;       // grains 1.26-3.2 mm, mean ~1.9 mm: ~15 across the 28 mm foot
constexpr double kDemBox = 0.050;           // base container [m] (the circular foot is 28 mm wide)
constexpr double kDemBedDepth = 0.030;      // base bed depth [m] (settles to ~27 mm; floor ~17 mm below 10 mm)
constexpr double kDemMaxDepth = 0.010;      // intrusion depth [m]
constexpr double kDemStep = 0.00025;        // sample step = averaging window [m] (40 samples)
constexpr double kDemSpeed = 0.1;           // base speed [m/s] (inertial number < 1e-2)
constexpr double kDemStartGap = 0.001;      // [m]

dem::Scenario dem_base(const std::string& foot, int threads) {
  dem::Scenario s = dem::Scenario::preset(foot, kDemSand);
  s.shape = dem::ShapeMix::kSpheres;
  s.sand.size_scale = kDemSizeScale;
  s.bed.box_x_m = s.bed.box_y_m = kDemBox;
  s.bed.bed_depth_m = kDemBedDepth;
  s.intrusion.max_depth_m = kDemMaxDepth;
  s.intrusion.depth_step_m = kDemStep;
  s.intrusion.average_window_m = kDemStep;
  s.intrusion.speed_m_per_s = kDemSpeed;
  s.intrusion.start_gap_m = kDemStartGap;
  s.numerics.threads = threads;
  return s;
}

struct PlanBed {
  std::string key;
  dem::Scenario s;  // preparation scenario (physics as SIM's: cohesion off)
};
struct PlanRun {
  std::string key, bed;
  dem::Scenario s;
};

std::string num_label(double v) { return terrafit::io::number::significant(v, 3); }

// SJKR cohesion between grains only (particle-particle and particle-wall), switched on for the intrusion of a
// bed prepared without it (same packing as SIM's beds): SJKR on particle-foot would pull the foot down.
dem::Scenario with_grain_cohesion(dem::Scenario s, double k_J_m3) {
  s.physics.cohesion = dem::CohesionModel::kSjkr;
  s.sand.particle_particle.cohesion_energy_density_J_m3 = k_J_m3;
  s.sand.particle_wall.cohesion_energy_density_J_m3 = k_J_m3;
  s.sand.particle_foot.cohesion_energy_density_J_m3 = 0.0;
  return s;
}
nlohmann::json grain_cohesion_truth(double k_J_m3) {
  return {{"sjkr_particle_particle_J_m3", k_J_m3}, {"sjkr_particle_wall_J_m3", k_J_m3}, {"sjkr_particle_foot_J_m3", 0.0}};
}

// Whether the foot of `run` fits the bed of `prep` with two grains of clearance (the DEM's own geometry check): the
// rectangular foot's 35 mm sole does not fit a 40 mm box. Such a pair is not drawn; the README and key say so.
bool foot_fits(const dem::Scenario& run, const dem::Scenario& prep, std::string* why) {
  dem::Scenario fits = run;
  fits.bed = prep.bed;
  return fits.IsValid(why);
}

struct Plan {
  std::vector<PlanBed> beds;
  std::vector<PlanRun> runs;
  std::vector<DemPairSpec> pairs;
  std::vector<std::string> skipped;  // pairs of the design the DEM cannot set up, with the reason
  nlohmann::json settings;
};

Plan make_plan(const DemSuiteOptions& o, const fs::path& work) {
  Plan p;
  const int R = o.replicates;
  std::map<std::string, std::size_t> bed_index, run_index;
  // A bed group: R beds prepared from `prep` with seeds seed0 + i.
  auto beds = [&](const std::string& group, dem::Scenario prep, std::uint64_t seed0) {
    std::vector<std::string> keys;
    for (int i = 0; i < R; ++i) {
      const std::string key = group + "_" + std::to_string(i + 1);
      if (!bed_index.count(key)) {
        dem::Scenario b = prep;
        b.bed.seed = seed0 + static_cast<std::uint64_t>(i);
        b.bed_file.clear();
        bed_index[key] = p.beds.size();
        p.beds.push_back({key, b});
      }
      keys.push_back(key);
    }
    return keys;
  };
  // Runs of scenario `s` (its bed section must match the group's) on each bed of a group.
  auto runs = [&](const std::string& label, const dem::Scenario& s, const std::vector<std::string>& bed_keys) {
    std::vector<std::string> keys;
    for (const auto& bk : bed_keys) {
      const std::string key = label + "_" + bk;
      if (!run_index.count(key)) {
        dem::Scenario r = s;
        const dem::Scenario& prep = p.beds[bed_index.at(bk)].s;
        r.bed = prep.bed;
        r.shape = prep.shape;
        r.bed_file = (work / "beds" / (bk + ".bin")).string();
        run_index[key] = p.runs.size();
        p.runs.push_back({key, bk, r});
      }
      keys.push_back(key);
    }
    return keys;
  };
  const std::uint64_t sd = o.seed;
  const dem::Scenario base = dem_base("circular", o.threads);
  const auto bedsA = beds("A", base, sd + 100);
  const auto bedsB = beds("B", base, sd + 200);
  const auto bedsC = beds("C", base, sd + 300);

  struct Mag {
    std::string label;
    double value;
  };
  // Magnitudes (small, large) of each effect; measured effect sizes in docs/concealed-dem.md.
  const std::vector<Mag> cohesion = {{"small", 2.0e4}, {"large", 6.0e4}};      // SJKR k [J/m^3]
  const std::vector<Mag> rolling = {{"small", 0.1}, {"large", 0.05}};           // SIM's rolling friction (REAL 0.2)
  const std::vector<Mag> compaction = {{"small", 2000.0}, {"large", 8000.0}};   // plate pressure [Pa]
  const std::vector<Mag> floor = {{"small", 0.020}, {"large", 0.0175}};         // bed depth [m]
  const std::vector<Mag> wall = {{"small", 0.044}, {"large", 0.040}};           // container width [m]
  const std::vector<Mag> inertia = {{"small", 0.25}, {"large", 0.5}};           // speed [m/s]

  // "series": the random draw with each effect's magnitude drawn once and pressed by every foot on the same beds,
  // a test series over foot conditions for the joint diagnosis (tools/suites/joint_cases.py groups it).
  const bool series = o.magnitude == "series";
  const bool random_draw = o.magnitude == "random" || series;
  // Whether a pair of magnitude `mag` ("-" for nulls) belongs to this draw (--dem-magnitude).
  auto drawn = [&](const std::string& mag) {
    return o.magnitude.empty() || mag == "-" || mag == o.magnitude || (random_draw && (mag == "milder" || mag == "random"));
  };
  auto add_pair = [&](const std::string& effect, const std::string& foot, const std::string& mag, nlohmann::json truth,
                      std::vector<std::string> sim, std::vector<std::string> real) {
    if (!drawn(mag)) return;  // runs/beds of skipped pairs never run
    DemPairSpec ps;
    ps.effect = effect;
    ps.foot = foot;
    ps.magnitude = mag;
    ps.truth = std::move(truth);
    ps.sim_runs = std::move(sim);
    ps.real_runs = std::move(real);
    p.pairs.push_back(std::move(ps));
  };
  const std::vector<std::string>& feet = o.feet;
  if (random_draw) {
    // A validation draw (docs/concealed-dem.md, "Random draws with changed conditions"): per foot, one pair per
    // effect with its magnitude drawn from a continuous range; stated conditions changed on pairs that do not
    // carry the matching effect (a deeper bed on a null and on the cohesion pair, a wider box under the shape
    // pair, a slower SIM under the compaction pair), and the wall and speed conditions changed the milder way
    // on pairs of their own, so that a verdict cannot follow "REAL's condition is the harsher one".
    std::mt19937_64 mrng(o.seed ^ 0xA5A5F00DULL);
    auto uniform = [&](double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(mrng); };
    auto log_uniform = [&](double lo, double hi) { return std::exp(uniform(std::log(lo), std::log(hi))); };
    auto sig3 = [](double v) { return std::stod(num_label(v)); };  // the value the run key names
    // Changed conditions on pairs without the matching effect of the catalogue's (REAL harsher) direction:
    // a 36 mm bed (the floor 6 mm farther than SIM's 30 mm; measured inert: the seed-42 null pairs on these
    // beds differ from SIM by no more than the plain nulls); a 60 mm box and 0.07 m/s, the milder side of the
    // wall and speed conditions. Those two were meant as decoys too (the drag rho A v^2 changes by < 0.01 N),
    // but the seed-42 draw measured them: REAL 18-30 % below SIM in the 60 mm box (circular foot) and 10-13 %
    // below at 0.07 m/s (the DEM's contact damping is rate-dependent at 0.1 m/s), so their pairs carry the
    // wall and inertia effects with REAL the milder side, and are labelled so (docs/concealed-dem.md).
    constexpr double kDecoySpeed = 0.07, kDecoyBed = 0.036, kDecoyBox = 0.060;
    dem::Scenario deep = base;
    deep.bed.bed_depth_m = kDecoyBed;
    dem::Scenario wide = base;
    wide.bed.box_x_m = wide.bed.box_y_m = kDecoyBox;
    const auto bedsD = beds("D36", deep, sd + 700);
    const auto bedsX = beds("X60", wide, sd + 800);
    const std::string rnd = "random";
    // One draw of every effect's magnitude, in this order (a random draw makes one per foot, a series one for all).
    struct Draw {
      double k, mu, pc, h, w, v;
    };
    auto draw = [&] {
      Draw m;
      m.k = sig3(log_uniform(1.5e4, 8.0e4));  // SJKR cohesion energy density [J/m^3]
      m.mu = sig3(uniform(0.03, 0.12));       // SIM's rolling friction [-] (REAL 0.2)
      m.pc = sig3(log_uniform(2.0e3, 1.0e4)); // plate-compaction pressure [Pa]
      m.h = sig3(uniform(0.0165, 0.021));     // REAL's bed depth [m]
      m.w = sig3(uniform(0.039, 0.045));      // REAL's container width [m]
      m.v = sig3(uniform(0.25, 0.6));         // REAL's speed [m/s]
      return m;
    };
    const Draw shared = series ? draw() : Draw{};
    for (std::size_t fi = 0; fi < feet.size(); ++fi) {
      const std::string& foot = feet[fi];
      const Draw m = series ? shared : draw();
      // Bed groups of an effect's own preparation: per foot in a random draw, one for every foot in a series.
      const std::string bed_tag = series ? "" : foot + "_";
      const std::uint64_t bed_off = series ? 0 : 10 * fi;
      const dem::Scenario b = dem_base(foot, o.threads);
      dem::Scenario slow = b;
      slow.intrusion.speed_m_per_s = kDecoySpeed;
      const auto sim = runs(foot + "_base", b, bedsA);
      add_pair("none", foot, "-", {{"real", "same physics, bed seeds B"}}, sim, runs(foot + "_base", b, bedsB));
      add_pair("inertia", foot, "milder",
               {{"speed_m_per_s", kDecoySpeed}, {"sim_speed_m_per_s", kDemSpeed}, {"direction", "REAL slower than SIM"}},
               sim, runs(foot + "_v" + num_label(kDecoySpeed), slow, bedsC));
      add_pair("none", foot, "-", {{"real", "same physics, bed seeds D"}, {"decoy_bed_depth_target_m", kDecoyBed}}, sim,
               runs(foot + "_base", b, bedsD));
      const auto realX = runs(foot + "_base", b, bedsX);
      add_pair("wall", foot, "milder",
               {{"box_m", kDecoyBox}, {"sim_box_m", kDemBox}, {"direction", "REAL's container wider than SIM's"}}, sim,
               realX);
      {
        const double k = m.k;
        nlohmann::json truth = grain_cohesion_truth(k);
        truth["decoy_bed_depth_target_m"] = kDecoyBed;
        add_pair("cohesion", foot, rnd, truth, sim, runs(foot + "_coh" + num_label(k), with_grain_cohesion(b, k), bedsD));
      }
      {
        const double mu = m.mu;
        dem::Scenario sm = b;
        sm.sand.particle_particle.rolling_friction = mu;
        add_pair("shape", foot, rnd,
                 {{"real_rolling_friction", b.sand.particle_particle.rolling_friction}, {"sim_rolling_friction", mu},
                  {"also", "REAL's container 60 mm against SIM's 50 mm (wall, milder side)"}},
                 runs(foot + "_mur" + num_label(mu), sm, bedsA), realX);
      }
      {
        const double pc = m.pc;
        dem::Scenario prep = base;
        prep.bed.compacted = true;
        prep.bed.compaction_pressure_Pa = pc;
        const auto bk = beds(bed_tag + "P" + num_label(pc), prep, sd + 400 + bed_off);
        add_pair("compaction", foot, rnd,
                 {{"compaction_pressure_Pa", pc}, {"also", "SIM at 0.07 m/s against REAL's 0.1 m/s (inertia)"}},
                 runs(foot + "_v" + num_label(kDecoySpeed), slow, bedsA), runs(foot + "_base", b, bk));
      }
      {
        const double h = m.h;
        dem::Scenario prep = base;
        prep.bed.bed_depth_m = h;
        const auto bk = beds(bed_tag + "H" + num_label(h * 1e3), prep, sd + 500 + bed_off);
        add_pair("floor", foot, rnd, {{"bed_depth_target_m", h}, {"sim_bed_depth_target_m", kDemBedDepth}}, sim,
                 runs(foot + "_base", b, bk));
      }
      {
        const double w = m.w;
        dem::Scenario prep = base;
        prep.bed.box_x_m = prep.bed.box_y_m = w;
        std::string why;
        if (!foot_fits(b, prep, &why)) {
          p.skipped.push_back("wall " + num_label(w * 1e3) + " mm on the " + foot + " foot: " + why);
        } else {
          const auto bk = beds(bed_tag + "W" + num_label(w * 1e3), prep, sd + 600 + bed_off);
          add_pair("wall", foot, rnd, {{"box_m", w}, {"sim_box_m", kDemBox}}, sim, runs(foot + "_base", b, bk));
        }
      }
      {
        const double v = m.v;
        dem::Scenario r = b;
        r.intrusion.speed_m_per_s = v;
        add_pair("inertia", foot, rnd, {{"speed_m_per_s", v}, {"sim_speed_m_per_s", kDemSpeed}}, sim,
                 runs(foot + "_v" + num_label(v), r, bedsB));
      }
    }
  }
  for (std::size_t fi = 0; fi < feet.size() && !random_draw; ++fi) {
    const std::string& foot = feet[fi];
    const dem::Scenario b = dem_base(foot, o.threads);
    const auto sim = runs(foot + "_base", b, bedsA);
    // Null pairs: the same physics on other beds (B and C).
    const auto realB = runs(foot + "_base", b, bedsB);
    add_pair("none", foot, "-", {{"real", "same physics, bed seeds B"}}, sim, realB);
    add_pair("none", foot, "-", {{"real", "same physics, bed seeds C"}}, sim, runs(foot + "_base", b, bedsC));
    for (const auto& m : cohesion) {
      add_pair("cohesion", foot, m.label, grain_cohesion_truth(m.value), sim,
               runs(foot + "_coh" + num_label(m.value), with_grain_cohesion(b, m.value), bedsB));
    }
    for (const auto& m : rolling) {
      // Shape / interlocking as rolling resistance (the usual DEM surrogate for angular grains): REAL = the base
      // physics (rolling friction 0.2, the sand's Table 3 value) on beds B, SIM = the same with less rolling
      // friction, switched for the intrusion on beds A. Raising it above 0.2 does not raise the force in this
      // DEM (sliding friction 0.2 limits it; docs/concealed-dem.md), so the effect is taken away from SIM.
      dem::Scenario sm = b;
      sm.sand.particle_particle.rolling_friction = m.value;
      add_pair("shape", foot, m.label,
               {{"real_rolling_friction", b.sand.particle_particle.rolling_friction}, {"sim_rolling_friction", m.value}},
               runs(foot + "_mur" + num_label(m.value), sm, bedsA), realB);
    }
    for (std::size_t mi = 0; mi < compaction.size(); ++mi) {
      dem::Scenario prep = base;
      prep.bed.compacted = true;
      prep.bed.compaction_pressure_Pa = compaction[mi].value;
      const auto bk = beds("P" + num_label(compaction[mi].value), prep, sd + 400 + 10 * mi);
      add_pair("compaction", foot, compaction[mi].label, {{"compaction_pressure_Pa", compaction[mi].value}}, sim,
               runs(foot + "_base", b, bk));
    }
    for (std::size_t mi = 0; mi < floor.size(); ++mi) {
      dem::Scenario prep = base;
      prep.bed.bed_depth_m = floor[mi].value;
      const auto bk = beds("H" + num_label(floor[mi].value * 1e3), prep, sd + 500 + 10 * mi);
      add_pair("floor", foot, floor[mi].label,
               {{"bed_depth_target_m", floor[mi].value}, {"sim_bed_depth_target_m", kDemBedDepth}}, sim, runs(foot + "_base", b, bk));
    }
    for (std::size_t mi = 0; mi < wall.size(); ++mi) {
      dem::Scenario prep = base;
      prep.bed.box_x_m = prep.bed.box_y_m = wall[mi].value;
      std::string why;
      if (!foot_fits(b, prep, &why)) {
        if (drawn(wall[mi].label)) p.skipped.push_back("wall " + wall[mi].label + " on the " + foot + " foot: " + why);
        continue;
      }
      const auto bk = beds("W" + num_label(wall[mi].value * 1e3), prep, sd + 600 + 10 * mi);
      add_pair("wall", foot, wall[mi].label, {{"box_m", wall[mi].value}, {"sim_box_m", kDemBox}}, sim,
               runs(foot + "_base", b, bk));
    }
    for (const auto& m : inertia) {
      dem::Scenario r = b;
      r.intrusion.speed_m_per_s = m.value;
      add_pair("inertia", foot, m.label, {{"speed_m_per_s", m.value}, {"sim_speed_m_per_s", kDemSpeed}}, sim,
               runs(foot + "_v" + num_label(m.value), r, bedsB));
    }
  }
  // Case ids shuffled so that file order reveals nothing.
  std::mt19937_64 rng(o.seed ^ 0xDE3ULL);
  std::vector<std::size_t> perm(p.pairs.size());
  for (std::size_t i = 0; i < perm.size(); ++i) perm[i] = i;
  std::shuffle(perm.begin(), perm.end(), rng);
  for (std::size_t i = 0; i < p.pairs.size(); ++i) {
    std::ostringstream id;
    id << "dem_" << std::setw(2) << std::setfill('0') << perm[i] + 1;
    p.pairs[i].id = id.str();
  }
  p.settings = {{"sand", kDemSand},
                {"shape", "spheres"},
                {"size_scale", kDemSizeScale},
                {"box_m", kDemBox},
                {"bed_depth_target_m", kDemBedDepth},
                {"max_depth_m", kDemMaxDepth},
                {"depth_step_m", kDemStep},
                {"average_window_m", kDemStep},
                {"speed_m_per_s", kDemSpeed},
                {"replicates", R},
                {"feet", feet},
                {"foot_scale", base.intrusion.foot_scale}};
  if (!p.skipped.empty()) p.settings["skipped"] = p.skipped;
  return p;
}

// What a lab would know about a curve: foot, scale, medium, speed, the container it used (the measured bed
// depth, surface to floor, and the inner width) and the bed's bulk density (0 = not known). Everything else the
// DEM writes (bed seed, compaction flag, particle count, ...) would reveal the answer and is dropped.
Curve lab_view(Curve c, int replicate, double bed_depth_m, double container_width_m, double bulk_density_kg_m3) {
  CurveMetadata m;
  m.foot = c.meta.foot;
  m.medium = c.meta.medium;
  m.source = CurveMetadata::kSourceDem;
  m.speed_m_per_s = c.meta.speed_m_per_s;
  m.bed_depth_m = bed_depth_m;
  m.container_width_m = container_width_m;
  m.bulk_density_kg_m3 = bulk_density_kg_m3;
  if (c.meta.extra.count("foot_scale")) m.extra["foot_scale"] = c.meta.extra.at("foot_scale");
  c.meta = m;
  c.replicate = std::to_string(replicate + 1);
  c.n_replicates = 1;
  return c;
}

// A number of a bed's or run's facts file (`run.<key>` or `<key>`); 0 when the file or the key is missing.
double run_fact(const fs::path& p, const char* key) {
  if (!fs::exists(p)) return 0.0;
  try {
    const nlohmann::json j = nlohmann::json::parse(io::read_file(p.string()));
    if (j.contains("run") && j["run"].contains(key)) return j["run"][key].get<double>();
    if (j.contains(key)) return j[key].get<double>();
  } catch (const std::exception&) {
  }
  return 0.0;
}

}  // namespace
#endif

DemSuitePlan dem_suite_plan(const DemSuiteOptions& o) {
  std::string err;
  if (!o.IsValid(&err)) throw InputError("conceal --dem options: " + err);
#ifdef TERRAFIT_SUITES_DEM
  const fs::path work = o.work_dir.empty() ? fs::path(o.out_dir) / "dem" / "work" : fs::path(o.work_dir);
  const Plan p = make_plan(o, work);
  DemSuitePlan out;
  out.pairs = p.pairs;
  for (const auto& r : p.runs) out.runs.push_back({r.key, r.bed, dem::scenario_to_json_text(r.s)});
  for (const auto& b : p.beds) out.beds.emplace_back(b.key, dem::scenario_to_json_text(b.s));
  out.settings = p.settings;
  return out;
#else
  throw InputError("conceal --dem: this build has no DEM module");
#endif
}

int generate_dem_pairs(const DemSuiteOptions& o) {
  std::string err;
  if (!o.IsValid(&err)) throw InputError("conceal --dem options: " + err);
#ifdef TERRAFIT_SUITES_DEM
  const fs::path out = fs::path(o.out_dir) / "dem";
  const fs::path work = o.work_dir.empty() ? out / "work" : fs::path(o.work_dir);
  const Plan p = make_plan(o, work);
  fs::create_directories(out / "pairs");
  fs::create_directories(work / "beds");
  fs::create_directories(work / "runs");
  auto pair_done = [&](const DemPairSpec& ps) {
    const fs::path d = out / "pairs" / ps.id;
    return fs::exists(d / "sim.csv") && fs::exists(d / "real.csv");
  };
  auto run_csv = [&](const std::string& key) { return work / "runs" / (key + ".csv"); };
  // Runs needed by pairs not yet written; beds needed by those runs.
  std::set<std::string> needed_runs, needed_beds;
  for (const auto& ps : p.pairs)
    if (!pair_done(ps)) {
      for (const auto& k : ps.sim_runs) needed_runs.insert(k);
      for (const auto& k : ps.real_runs) needed_runs.insert(k);
    }
  for (const auto& r : p.runs)
    if (needed_runs.count(r.key) && !fs::exists(run_csv(r.key))) needed_beds.insert(r.bed);
  // Bed groups (one bed + every run on it) are a process's unit of work, dealt to shards by the longest-first
  // rule on an estimated cost (every group planned, done or not, so the split does not depend on progress):
  // two processes never prepare the same bed.
  std::vector<int> shard_of(p.beds.size(), 0);
  {
    auto volume = [](const dem::Scenario& s) { return s.bed.box_x_m * s.bed.box_y_m * s.bed.bed_depth_m / (kDemBox * kDemBox * kDemBedDepth); };
    std::vector<std::pair<double, std::size_t>> cost;
    for (std::size_t g = 0; g < p.beds.size(); ++g) {
      const dem::Scenario& bs = p.beds[g].s;
      double c = volume(bs) * (bs.bed.compacted ? 4.0 : 1.0);
      for (const auto& r : p.runs)
        if (r.bed == p.beds[g].key) c += 2.0 * volume(r.s) * std::min(1.0, 1.5 * kDemSpeed / r.s.intrusion.speed_m_per_s);
      cost.emplace_back(-c, g);
    }
    std::sort(cost.begin(), cost.end());
    std::vector<double> load(static_cast<std::size_t>(o.shards), 0.0);
    for (const auto& [c, g] : cost) {
      const auto k = static_cast<std::size_t>(std::min_element(load.begin(), load.end()) - load.begin());
      shard_of[g] = static_cast<int>(k);
      load[k] -= c;
    }
  }
  if (o.run_dem) {
    for (std::size_t g = 0; g < p.beds.size(); ++g) {
      if (shard_of[g] != o.shard) continue;
      const PlanBed& pb = p.beds[g];
      if (!needed_beds.count(pb.key)) continue;
      const fs::path bed_path = work / "beds" / (pb.key + ".bin");
      if (!fs::exists(bed_path)) {
        const std::clock_t c0 = std::clock();
        const dem::PreparedBed bed = dem::prepare_bed(pb.s);
        dem::save_bed(bed_path.string(), bed, dem::BedFileFormat::kBinary);
        const double cpu = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
        io::write_file_atomic((work / "beds" / (pb.key + ".json")).string(),
                              nlohmann::json({{"bed", pb.key},
                                              {"seed", pb.s.bed.seed},
                                              {"bodies", bed.bodies.size()},
                                              {"free_surface_z_m", bed.free_surface_z_m},
                                              {"packing_fraction", bed.packing_fraction},
                                              {"steps", bed.steps},
                                              {"cpu_seconds", cpu}})
                                      .dump(1) + "\n");
      }
      for (const auto& r : p.runs) {
        if (r.bed != pb.key || !needed_runs.count(r.key) || fs::exists(run_csv(r.key))) continue;
        const dem::IntrusionResult res = dem::run_intrusion_detailed(r.s);
        io::write_file_atomic((work / "runs" / (r.key + ".scenario.json")).string(), res.scenario_json);
        io::write_curve_csv(run_csv(r.key).string(), res.curve);
      }
    }
  }
  // Assemble every pair whose runs all exist (the last shard to finish assembles the rest).
  std::map<std::string, const PlanRun*> run_of;
  for (const auto& r : p.runs) run_of[r.key] = &r;
  nlohmann::json key = nlohmann::json::array();
  for (const auto& ps : p.pairs) {
    const fs::path d = out / "pairs" / ps.id;
    fs::create_directories(d);
    // SIM's scenario for `diagnose --confirm`: the first replicate's, its bed prepared from the seed (no bed file);
    // run.replicate_bed_seeds lists every replicate's bed seed.
    // The first run's measured free surface goes along (confirm uses it to size a floor); without the work
    // folder an existing file is kept.
    const fs::path first_run = work / "runs" / (ps.sim_runs.front() + ".scenario.json");
    if (fs::exists(first_run) || !fs::exists(d / "sim.scenario.json")) {
      const PlanRun& first = *run_of.at(ps.sim_runs.front());
      dem::Scenario s = first.s;
      s.bed_file.clear();
      // The beds' own preparation physics where it differs from the intrusion's (a shape pair's SIM presses beds
      // prepared with the sand's rolling friction): what a re-simulation needs to make the same beds.
      for (const PlanBed& b : p.beds)
        if (b.key == first.bed &&
            b.s.sand.particle_particle.rolling_friction != s.sand.particle_particle.rolling_friction)
          s.bed.preparation_rolling_friction = b.s.sand.particle_particle.rolling_friction;
      nlohmann::json j = nlohmann::json::parse(dem::scenario_to_json_text(s));
      nlohmann::json seeds = nlohmann::json::array();
      for (const auto& k : ps.sim_runs) seeds.push_back(run_of.at(k)->s.bed.seed);
      j["run"] = {{"replicate_bed_seeds", seeds},
                  {"note", "SIM of terrafit conceal --dem: one DEM run per bed seed, the replicates of sim.csv"}};
      if (fs::exists(first_run)) {
        try {
          const nlohmann::json f = nlohmann::json::parse(io::read_file(first_run.string()));
          for (const char* k : {"free_surface_z_m", "packing_fraction", "version"})
            if (f.contains("run") && f["run"].contains(k)) j["run"][k] = f["run"][k];
        } catch (const nlohmann::json::exception&) {
        }
      }
      io::write_file_atomic((d / "sim.scenario.json").string(), j.dump(2) + "\n");
    }
    io::write_file_atomic((d / "foot").string(), ps.foot + "\n");
    if (!pair_done(ps)) {
      bool all = true;
      for (const auto* list : {&ps.sim_runs, &ps.real_runs})
        for (const auto& k : *list) all = all && fs::exists(run_csv(k));
      if (all) {
        auto load = [&](const std::vector<std::string>& keys) {
          // The container and bed as a lab would record them: the mean measured bed depth of the replicates
          // (to 0.1 mm), the inner width, and the dry bulk density a core sample from the middle of the bed
          // gives, grain density x the central solid fraction (to 1 kg/m^3); 0 = unknown when a run's facts are
          // missing.
          const dem::Scenario& s0 = run_of.at(keys.front())->s;
          auto mean_fact = [&](const char* fact, double scale, double resolution) {
            double sum = 0.0;
            for (const auto& k : keys) {
              const double v = run_fact(work / "runs" / (k + ".scenario.json"), fact);
              if (!(v > 0)) return 0.0;
              sum += scale * v / static_cast<double>(keys.size());
            }
            return std::round(sum / resolution) * resolution;
          };
          const double depth = mean_fact("free_surface_z_m", 1.0, 1e-4);
          const double density = mean_fact("packing_fraction", s0.sand.particle.density_kg_m3, 1.0);
          const double width = std::min(s0.bed.box_x_m, s0.bed.box_y_m);
          std::vector<Curve> cs;
          for (std::size_t i = 0; i < keys.size(); ++i) {
            const Recording rec = io::read_curve_csv(run_csv(keys[i]).string());
            cs.push_back(lab_view(rec.combined, static_cast<int>(i), depth, width, density));
          }
          return cs;
        };
        io::write_replicates_csv((d / "sim.csv").string(), load(ps.sim_runs));
        io::write_replicates_csv((d / "real.csv").string(), load(ps.real_runs));
      }
    }
    key.push_back({{"case", ps.id},
                   {"effect", ps.effect},
                   {"magnitude", ps.magnitude},
                   {"foot", ps.foot},
                   {"foot_scale", 0.25},
                   {"truth", ps.truth},
                   {"sim_runs", ps.sim_runs},
                   {"real_runs", ps.real_runs}});
  }
  std::sort(key.begin(), key.end(), [](const nlohmann::json& a, const nlohmann::json& b) {
    return a["case"].get<std::string>() < b["case"].get<std::string>();
  });
  // Measured cost of what exists in the work folder (beds + runs), for the README and docs.
  double cpu_beds = 0, cpu_runs = 0;
  for (const auto& b : p.beds) cpu_beds += run_fact(work / "beds" / (b.key + ".json"), "cpu_seconds");
  for (const auto& r : p.runs) cpu_runs += run_fact(work / "runs" / (r.key + ".scenario.json"), "cpu_seconds");
  io::write_file_atomic((out / "answer_key.json").string(),
                        nlohmann::json({{"generator", "terrafit conceal --out " + o.out_dir + " --dem"},
                                        {"seed", o.seed},
                                        {"settings", p.settings},
                                        {"beds", p.beds.size()},
                                        {"runs", p.runs.size()},
                                        {"cases", key}})
                                .dump(1) + "\n");
  int done = 0;
  for (const auto& ps : p.pairs) done += pair_done(ps) ? 1 : 0;
  std::string feet_phrase;  // "circular and hemispherical"
  for (std::size_t i = 0; i < o.feet.size(); ++i)
    feet_phrase += (i == 0 ? "" : i + 1 == o.feet.size() ? " and " : ", ") + o.feet[i];
  std::string not_drawn;
  for (const auto& k : p.skipped) not_drawn += "- " + k + "\n";
  if (!not_drawn.empty()) not_drawn = "Not drawn (the DEM cannot set them up):\n" + not_drawn + "\n";
  // The README names the generator's old file (src/diagnosis/concealed.cpp, now tools/suites/dem_suite.cpp), as the
  // checked-in one does: moving the code changed no generated byte; update it when regenerating the suite.
  std::ostringstream rd;
  rd << "# DEM-made concealed pairs\n\n"
     << "Generated by `terrafit conceal --out " << o.out_dir << " --dem` (seed " << o.seed
     << "; src/diagnosis/concealed.cpp, `generate_dem_pairs`; description and measured numbers in\n"
     << "docs/concealed-dem.md). Every curve is terrafit's own DEM: " << kDemSand << " parameters, spheres with\n"
     << "rolling resistance, size scale " << kDemSizeScale << ", quarter-scale " << feet_phrase << " feet, "
     << kDemMaxDepth * 1e3 << " mm intrusion sampled every " << kDemStep * 1e3 << " mm.\n\n"
     << "- `pairs/<case>/sim.csv`, `real.csv`: " << o.replicates << " replicates each (one DEM run per bed seed, long\n"
     << "  form with a `replicate` column). SIM = the base physics on beds A; REAL = one effect switched on\n"
     << "  (cohesion, shape, compaction, floor, wall, inertia; " << o.feet.size() << (o.feet.size() == 1 ? " foot" : " feet")
     << (o.magnitude == "series" ? " x magnitudes drawn at random once per effect (a series over the feet), with decoy conditions"
       : o.magnitude == "random" ? " x magnitudes drawn at random, with decoy conditions" : " x 2 magnitudes")
     << ") on other beds, or nothing (null\n"
     << "  pairs: same physics, other beds). Metadata: foot, foot scale, medium, speed, the container (measured\n"
     << "  bed depth, inner width) and the bed's bulk density (core sample): what a lab would know.\n"
     << "- `pairs/<case>/sim.scenario.json`: SIM's scenario for `terrafit diagnose --confirm`.\n"
     << "- `answer_key.json`: the truth per case; the diagnosis never reads it.\n"
     << "- `work/` (not checked in): prepared beds and single runs; delete it to start over.\n\n"
     << not_drawn << done << " of " << p.pairs.size() << " pairs written; " << p.beds.size() << " beds, " << p.runs.size()
     << " DEM runs planned. CPU of the beds and runs in work/: " << std::fixed << std::setprecision(0) << cpu_beds
     << " s + " << cpu_runs << " s.\n";
  io::write_file_atomic((out / "README.md").string(), rd.str());
  return static_cast<int>(p.pairs.size());
#else
  (void)o;
  throw InputError("conceal --dem: this build has no DEM module");
#endif
}

}  // namespace terrafit::suites
