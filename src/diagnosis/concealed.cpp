// Analytic intrusion simulator, concealed-suite generator and benchmark scorer. docs/diagnosis.md.
#include "terrafit/diagnosis/concealed.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <map>
#include <random>
#include <set>
#include <sstream>

#include "terrafit/error.h"
#if __has_include("terrafit/dem/scenario.h") && defined(TERRAFIT_DIAGNOSIS_HAS_DEM)
#include "terrafit/dem/scenario.h"
#define TERRAFIT_DIAG_DEM 1
#endif
#include "terrafit/io/csv.h"
#include "terrafit/models/han2020.h"

namespace terrafit::diagnosis {

namespace fs = std::filesystem;

bool AnalyticScenario::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error) *error = m;
    return false;
  };
  if (!(K_Pa > 0) || !std::isfinite(K_Pa)) return fail("K_Pa must be positive");
  if (!(n > 0 && n < 3)) return fail("n must lie in (0, 3)");
  if (!(max_depth_m > 0) || !std::isfinite(max_depth_m)) return fail("max_depth_m must be positive");
  if (points < 20) return fail("points must be >= 20");
  if (cohesion_q_Pa < 0 || overburden_g_N_m3 < 0 || floor_depth_m < 0 || wall_strength < 0 || drag_coefficient < 0 ||
      transient_coefficient < 0 || compliance_m_per_N < 0)
    return fail("effect magnitudes must be >= 0");
  if (floor_depth_m > 0 && floor_depth_m <= max_depth_m + std::fabs(datum_shift_m))
    return fail("floor_depth_m must lie below the deepest point");
  if (!(shape_factor > 0) || !(compaction_alpha > 0)) return fail("shape_factor and compaction_alpha must be positive");
  if (!(transient_length_m > 0) || !(bulk_density_kg_m3 > 0) || !(speed_m_per_s > 0))
    return fail("transient_length_m, bulk_density_kg_m3, speed_m_per_s must be positive");
  if (noise.rel_corr < 0 || noise.rel_white < 0 || noise.abs_N < 0 || !(noise.corr_length_m > 0))
    return fail("noise: SDs must be >= 0 and the correlation length positive");
  return true;
}

namespace {

double physical_force(const AnalyticScenario& s, double z) {
  if (z <= 0) return 0.0;
  const geometry::Foot& f = s.foot;
  const double B = std::min(f.extent_x_m(), f.extent_y_m());
  const double A = s.constant_area ? f.full_area_m2() : f.cross_section_m2(z);
  const double zref = 0.5 * s.max_depth_m;
  double soil = s.K_Pa * A * std::pow(z, s.n) * s.shape_factor * s.compaction_alpha * std::pow(z / zref, s.compaction_delta);
  soil += s.cohesion_q_Pa * f.cross_section_m2(z) * (1.0 + 0.4 * z / B);
  soil += s.overburden_g_N_m3 * f.displaced_volume_m3(z) * (1.0 + 0.2 * z / B);
  if (s.floor_depth_m > 0) {
    const double h = std::max(s.floor_depth_m - z, 1e-6);
    soil *= 1.0 + s.floor_beta * B / (4.0 * h) * std::exp(-h / B);
  }
  if (s.wall_onset_m >= 0 && z > s.wall_onset_m) soil *= 1.0 + s.wall_strength * std::pow((z - s.wall_onset_m) / B, 1.5);
  const double rv2 = s.bulk_density_kg_m3 * s.speed_m_per_s * s.speed_m_per_s;
  soil += rv2 * (s.drag_coefficient * f.cross_section_m2(z) +
                 s.transient_coefficient * f.cross_section_m2(z + s.transient_length_m) * std::exp(-z / s.transient_length_m));
  return soil;
}

}  // namespace

double analytic_force(const AnalyticScenario& s, double zr) {
  const double z0 = zr - s.datum_shift_m;
  if (!(s.compliance_m_per_N > 0)) return physical_force(s, z0);
  // F = F_phys(z0 - C F): bisection on [0, F_phys(z0)] (F_phys increases with depth).
  double lo = 0.0, hi = std::max(0.0, physical_force(s, z0));
  for (int i = 0; i < 200 && hi - lo > 1e-13 * std::max(1.0, hi); ++i) {
    const double mid = 0.5 * (lo + hi);
    if (mid - physical_force(s, z0 - s.compliance_m_per_N * mid) > 0) hi = mid; else lo = mid;
  }
  return 0.5 * (lo + hi);
}

Curve simulate_analytic(const AnalyticScenario& s, int replicate) {
  std::string err;
  if (!s.IsValid(&err)) throw InputError("analytic scenario: " + err);
  s.foot.validate();
  std::mt19937_64 rng(s.seed * 1000003ULL + static_cast<std::uint64_t>(replicate) * 7919ULL + 17ULL);
  std::normal_distribution<double> g(0.0, 1.0);
  Curve c;
  const double dz = s.max_depth_m / static_cast<double>(s.points);
  const double rho = std::exp(-dz / s.noise.corr_length_m);
  double u = g(rng);
  for (std::size_t i = 1; i <= s.points; ++i) {
    const double z = dz * static_cast<double>(i);
    const double f = analytic_force(s, z);
    u = rho * u + std::sqrt(1.0 - rho * rho) * g(rng);
    double v = f;
    if (!s.noise_free) v = f * (1.0 + s.noise.rel_corr * u + s.noise.rel_white * g(rng)) + s.noise.abs_N * g(rng);
    c.depth_m.push_back(z);
    c.force_N.push_back(v);
  }
  c.meta.foot = s.foot.name();
  c.meta.speed_m_per_s = s.speed_m_per_s;
  c.replicate = std::to_string(replicate + 1);
  return c;
}

Curve paper_constant_area_curve(geometry::FootShape shape, int sand) {
  const auto row = models::han2020::table4(shape, sand);
  if (!row) throw InputError("paper case: expected sand 1, 2 or 3, found " + std::to_string(sand));
  const geometry::Foot foot = geometry::Foot::paper(shape);
  Curve c;
  for (int i = 1; i <= 240; ++i) {
    const double z = 0.00025 * i;
    c.depth_m.push_back(z);
    c.force_N.push_back(models::constant_area_force(z, row->K_Pa(), row->n, foot.full_area_m2()));
  }
  c.meta.foot = foot.name();
  c.meta.medium = "quartz-sand-" + std::to_string(sand);
  c.meta.speed_m_per_s = 0.002;
  c.meta.source = "constant-area Bernstein-Goriatchkin model F = K A_full Z^n, Han et al. 2020 Table 4 (K, n)";
  return c;
}

bool ConcealOptions::IsValid(std::string* error) const {
  if (out_dir.empty()) {
    if (error) *error = "out_dir must not be empty";
    return false;
  }
  return true;
}

namespace {

struct Spec {
  std::string effect, magnitude;
  geometry::FootShape foot;
  double scale;
  int sand;
};

double solve_floor_gap(double B, double beta, double target) {
  // ratio(h) = 1 + beta B / (4h) exp(-h/B) decreases with h; find h with ratio - 1 = target.
  double lo = 1e-6 * B, hi = 20 * B;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    const double r = beta * B / (4 * mid) * std::exp(-mid / B);
    if (r > target) lo = mid; else hi = mid;
  }
  return 0.5 * (lo + hi);
}

}  // namespace

int generate_concealed_suite(const ConcealOptions& o) {
  std::string err;
  if (!o.IsValid(&err)) throw InputError("conceal options: " + err);
  using geometry::FootShape;
  const FootShape feet[4] = {FootShape::kHemispherical, FootShape::kSemicylindrical, FootShape::kRectangular,
                             FootShape::kCircular};
  std::vector<Spec> specs;
  const std::vector<std::string> effects = {"cohesion", "overburden", "floor", "wall", "shape", "compaction",
                                            "inertia", "variable-area", "datum", "compliance"};
  for (std::size_t k = 0; k < effects.size(); ++k) {
    for (int f = 0; f < 2; ++f) {
      FootShape foot = feet[(k + static_cast<std::size_t>(f)) % 4];
      if (effects[k] == "variable-area") foot = f == 0 ? FootShape::kHemispherical : FootShape::kSemicylindrical;
      for (int m = 0; m < 2; ++m) {
        const double scale = ((k + static_cast<std::size_t>(f + m)) % 2 == 0) ? 1.0 : 0.25;
        const int sand = 1 + static_cast<int>((k + static_cast<std::size_t>(2 * f + m)) % 3);
        specs.push_back({effects[k], m == 0 ? "small" : "large", foot, scale, sand});
      }
    }
  }
  for (int j = 0; j < 10; ++j)
    specs.push_back({"none", "-", feet[j % 4], j % 2 == 0 ? 1.0 : 0.25, 1 + (j % 3)});

  std::mt19937_64 rng(o.seed);
  std::vector<std::size_t> perm(specs.size());
  for (std::size_t i = 0; i < perm.size(); ++i) perm[i] = i;
  std::shuffle(perm.begin(), perm.end(), rng);
  std::uniform_real_distribution<double> U(0.0, 1.0);

  const fs::path out(o.out_dir);
  fs::create_directories(out / "pairs");
  nlohmann::json key = nlohmann::json::array();
  for (std::size_t idx = 0; idx < specs.size(); ++idx) {
    const Spec& sp = specs[idx];
    std::ostringstream id;
    id << "case_" << std::setw(2) << std::setfill('0') << perm[idx] + 1;
    const auto row = models::han2020::table4(sp.foot, sp.sand);
    AnalyticScenario base;
    base.foot = geometry::Foot::paper(sp.foot, sp.scale);
    base.K_Pa = row->K_Pa();
    base.n = row->n;
    base.max_depth_m = sp.scale == 1.0 ? 0.05 : 0.0125;
    base.points = sp.scale == 1.0 ? 500 : 250;
    base.noise.rel_corr = 0.01 + 0.02 * U(rng);
    base.noise.corr_length_m = (0.5 + 1.5 * U(rng)) * 1e-3 * (sp.scale == 1.0 ? 1.0 : 0.5);
    base.noise.rel_white = 0.005 + 0.01 * U(rng);
    base.noise.abs_N = 0.01 * (sp.scale == 1.0 ? 1.0 : 0.1);
    AnalyticScenario sim = base, real = base;
    sim.seed = o.seed + 2 * idx + 1;
    real.seed = o.seed + 2 * idx + 2;
    const double B = std::min(base.foot.extent_x_m(), base.foot.extent_y_m());
    const double zmax = base.max_depth_m, zm = 0.5 * zmax;
    const bool big = sp.magnitude == "large";
    const double pz = base.K_Pa * std::pow(zm, base.n);  // static pressure at mid-depth [Pa]
    nlohmann::json truth;
    if (sp.effect == "cohesion") {
      real.cohesion_q_Pa = (big ? 0.35 : 0.12) * pz / (1 + 0.4 * zm / B);
      truth["q_c_Pa"] = real.cohesion_q_Pa;
    } else if (sp.effect == "overburden") {
      const double F = base.K_Pa * base.foot.cross_section_m2(zmax) * std::pow(zmax, base.n);
      real.overburden_g_N_m3 = (big ? 0.35 : 0.12) * F / (base.foot.displaced_volume_m3(zmax) * (1 + 0.2 * zmax / B));
      truth["g_v_N_m3"] = real.overburden_g_N_m3;
    } else if (sp.effect == "floor") {
      real.floor_depth_m = zmax + solve_floor_gap(B, 1.0, big ? 0.45 : 0.15);
      truth["H_m"] = real.floor_depth_m;
    } else if (sp.effect == "wall") {
      real.wall_onset_m = 0.35 * zmax;
      real.wall_strength = (big ? 0.4 : 0.15) / std::pow((zmax - real.wall_onset_m) / B, 1.5);
      truth["z_w_m"] = real.wall_onset_m;
    } else if (sp.effect == "shape") {
      real.shape_factor = big ? 1.3 : 1.1;
      truth["s"] = real.shape_factor;
    } else if (sp.effect == "compaction") {
      real.compaction_alpha = big ? 1.2 : 1.08;
      real.compaction_delta = big ? 0.35 : 0.15;
      truth["alpha"] = real.compaction_alpha;
      truth["delta"] = real.compaction_delta;
    } else if (sp.effect == "inertia") {
      real.speed_m_per_s = big ? 2.0 : 1.0;
      const double rv2 = real.bulk_density_kg_m3 * real.speed_m_per_s * real.speed_m_per_s;
      real.drag_coefficient = (big ? 0.4 : 0.15) * pz / rv2;
      real.transient_coefficient = 3.0 * real.drag_coefficient;
      real.transient_length_m = 0.04 * zmax;
      truth["C_d"] = real.drag_coefficient;
      truth["speed_m_per_s"] = real.speed_m_per_s;
    } else if (sp.effect == "variable-area") {
      sim.constant_area = true;
      sim.noise_free = true;
      truth["model"] = "SIM = K A_full z^n (constant-area model), REAL = K A(z) z^n";
    } else if (sp.effect == "datum") {
      real.datum_shift_m = (big ? -0.06 : 0.025) * zmax;
      truth["delta_z_m"] = real.datum_shift_m;
    } else if (sp.effect == "compliance") {
      const double F = base.K_Pa * base.foot.cross_section_m2(zmax) * std::pow(zmax, base.n);
      real.compliance_m_per_N = (big ? 0.06 : 0.025) * zmax / F;
      truth["C_m_per_N"] = real.compliance_m_per_N;
    }
    const int reps = idx % 3 == 0 ? 3 : 1;
    std::vector<Curve> rr;
    for (int r = 0; r < reps; ++r) {
      Curve c = simulate_analytic(real, r);
      c.meta.source = "terrafit concealed suite (analytic simulator)";
      c.meta.extra["foot_scale"] = std::to_string(sp.scale);
      rr.push_back(std::move(c));
    }
    Curve sc = simulate_analytic(sim, 0);
    sc.meta.source = "terrafit concealed suite (analytic simulator)";
    sc.meta.extra["foot_scale"] = std::to_string(sp.scale);
    const fs::path dir = out / "pairs" / id.str();
    fs::create_directories(dir);
    io::write_curve_csv((dir / "sim.csv").string(), sc);
    if (reps > 1) io::write_replicates_csv((dir / "real.csv").string(), rr);
    else io::write_curve_csv((dir / "real.csv").string(), rr[0]);
    io::write_file_atomic((dir / "foot").string(), base.foot.name() + "\n");
    key.push_back({{"case", id.str()},
                   {"effect", sp.effect},
                   {"magnitude", sp.magnitude},
                   {"foot", geometry::Foot::paper(sp.foot).name()},
                   {"foot_scale", sp.scale},
                   {"sand", sp.sand},
                   {"real_replicates", reps},
                   {"truth", truth},
                   {"noise", {{"rel_corr", base.noise.rel_corr}, {"corr_length_m", base.noise.corr_length_m},
                              {"rel_white", base.noise.rel_white}, {"abs_N", base.noise.abs_N}}}});
  }
  // The paper's case: SIM = the constant-area Bernstein-Goriatchkin model F = K A_full Z^n with Table 4's K, n
  // (a model curve, no noise), to be diagnosed against the bundled curved-foot curves test_data/han2020/.
  fs::create_directories(out / "paper");
  for (FootShape shape : {FootShape::kHemispherical, FootShape::kSemicylindrical}) {
    const Curve c = paper_constant_area_curve(shape, 2);
    const geometry::Foot foot = geometry::Foot::paper(shape);
    io::write_curve_csv((out / "paper" / (foot.name() + "_quartz-sand-2_constant-area_sim.csv")).string(), c);
  }
  std::sort(key.begin(), key.end(), [](const nlohmann::json& a, const nlohmann::json& b) {
    return a["case"].get<std::string>() < b["case"].get<std::string>();
  });
  io::write_file_atomic((out / "answer_key.json").string(),
                        nlohmann::json({{"generator", "terrafit conceal"}, {"seed", o.seed}, {"cases", key}}).dump(1) + "\n");
  std::ostringstream readme;
  readme << "# Concealed diagnosis suite\n\n"
         << "Generated by `terrafit conceal --out " << o.out_dir << " --seed " << o.seed << "` (tools/terrafit/cmd_conceal.cpp,\n"
         << "src/diagnosis/concealed.cpp). **Analytic simulator, not the DEM**: terrafit's DEM is too slow to make\n"
         << "~50 pairs in one generator run on two cores; the simulator's laws are physically derived and differ from\n"
         << "the diagnosis' fitting forms (docs/diagnosis.md).\n\n"
         << "- `pairs/<case>/sim.csv`, `pairs/<case>/real.csv`, `pairs/<case>/foot`: one SIM/REAL pair per case (and\n"
         << "  the foot's name). REAL has one effect that\n"
         << "  SIM lacks, or none (null pairs: same physics, another noise realisation). Metadata: `# foot`,\n"
         << "  `# foot_scale`, `# speed_m_per_s` (what a lab would know). Some REAL files carry 3 replicates.\n"
         << "- `answer_key.json`: the truth per case. The diagnosis never reads it; only `terrafit diagnose-bench`\n"
         << "  does, to score.\n"
         << "- `paper/<foot>_quartz-sand-2_constant-area_sim.csv`: the paper's case. SIM is the constant-area\n"
         << "  model F = K A_full Z^n (Table 4); REAL is `test_data/han2020/<foot>_quartz-sand-2.csv`. Expected\n"
         << "  verdict: variable-area (the paper's revised model, Tables 5-6).\n";
  io::write_file_atomic((out / "README.md").string(), readme.str());
  return static_cast<int>(specs.size());
}

int generate_dem_pairs(const std::string& out_dir, std::uint64_t seed, int threads, bool run_dem) {
#ifdef TERRAFIT_DIAG_DEM
  struct DemSpec {
    std::string effect, foot;
  };
  const std::vector<DemSpec> specs = {{"none", "circular"},        {"none", "hemispherical"}, {"cohesion", "circular"},
                                      {"shape", "circular"},       {"compaction", "circular"}, {"floor", "circular"},
                                      {"wall", "circular"},        {"inertia", "circular"}};
  const fs::path out = fs::path(out_dir) / "dem";
  fs::create_directories(out / "pairs");
  nlohmann::json key = nlohmann::json::array();
  int k = 0;
  for (const auto& sp : specs) {
    ++k;
    dem::Scenario sim = dem::Scenario::preset(sp.foot, "quartz-sand-3");
    sim.numerics.threads = threads;
    sim.bed.seed = seed + 2 * static_cast<std::uint64_t>(k);
    dem::Scenario real = sim;
    real.bed.seed = sim.bed.seed + 1;
    nlohmann::json truth;
    if (sp.effect == "cohesion") {
      real.physics.cohesion = dem::CohesionModel::kSjkr;
      real.sand.particle_particle.cohesion_energy_density_J_m3 = 3e5;
      real.sand.particle_foot.cohesion_energy_density_J_m3 = 3e5;
      truth["sjkr_J_m3"] = 3e5;
    } else if (sp.effect == "shape") {
      sim.shape = dem::ShapeMix::kSpheres;
      truth["sim"] = "spheres";
      truth["real"] = "irregular mix";
    } else if (sp.effect == "compaction") {
      real.bed.compacted = true;
      truth["compaction_pressure_Pa"] = real.bed.compaction_pressure_Pa;
    } else if (sp.effect == "floor") {
      // The DEM keeps the foot at least two largest grains (~19 mm at the default coarse graining) off the
      // floor; 20 mm below the deepest point is the shallowest bed it accepts.
      real.bed.bed_depth_m = sim.intrusion.max_depth_m + 0.020;
      truth["bed_depth_m"] = real.bed.bed_depth_m;
    } else if (sp.effect == "wall") {
      // The narrowest box the DEM accepts: the foot plus two largest grains (and 3 mm).
      double dmax = 0.0;
      for (const auto& c : sim.sand.size_distribution) dmax = std::max(dmax, c.d_max_m * sim.sand.size_scale);
      const double w = sim.intrusion.foot_scale * geometry::Foot::paper(sp.foot).extent_x_m() + 2.0 * dmax + 0.003;
      real.bed.box_x_m = real.bed.box_y_m = w;
      truth["box_m"] = w;
    } else if (sp.effect == "inertia") {
      real.intrusion.speed_m_per_s = 20.0 * sim.intrusion.speed_m_per_s;
      truth["speed_m_per_s"] = real.intrusion.speed_m_per_s;
    }
    std::ostringstream id;
    id << "dem_" << std::setw(2) << std::setfill('0') << (k * 7919 % 97);
    const fs::path dir = out / "pairs" / id.str();
    fs::create_directories(dir);
    io::write_file_atomic((dir / "sim.scenario.json").string(), dem::scenario_to_json_text(sim));
    io::write_file_atomic((dir / "foot").string(), sp.foot + "\n");
    // Resumable: a pair whose two curves already exist is kept (the runs are deterministic).
    if (run_dem && !(fs::exists(dir / "sim.csv") && fs::exists(dir / "real.csv"))) {
      Curve cs = dem::run_intrusion(sim), cr = dem::run_intrusion(real);
      io::write_curve_csv((dir / "sim.csv").string(), cs);
      io::write_curve_csv((dir / "real.csv").string(), cr);
    }
    key.push_back({{"case", id.str()}, {"effect", sp.effect}, {"foot", sp.foot}, {"foot_scale", sim.intrusion.foot_scale},
                   {"truth", truth}});
  }
  io::write_file_atomic((out / "answer_key.json").string(),
                        nlohmann::json({{"generator", "terrafit conceal --dem"}, {"seed", seed}, {"cases", key}}).dump(1) + "\n");
  return static_cast<int>(specs.size());
#else
  (void)out_dir;
  (void)seed;
  (void)threads;
  (void)run_dem;
  throw InputError("conceal --dem: this build has no DEM module");
#endif
}

// ---- Bench --------------------------------------------------------------------------------------------------
BenchResult run_bench(const std::string& dir, const DiagnoseOptions& options, const std::vector<std::string>& only) {
  const fs::path root(dir);
  // Answer key: answer_key.json (or key.json / answers.json) as {"cases": [{"case", "effect", ...}]}, a bare
  // array of such objects, or an object {id: effect} / {id: {"effect": ...}}. "id" is accepted for "case".
  fs::path key_path = root / "answer_key.json";
  for (const char* alt : {"key.json", "answers.json"})
    if (!fs::exists(key_path) && fs::exists(root / alt)) key_path = root / alt;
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
    effect_from_string(k.effect);  // validates the id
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
  BenchResult br;
  br.labels.push_back("none");
  for (Effect e : catalogue()) br.labels.push_back(std::string(to_string(e)));
  std::map<std::string, int> li;
  for (std::size_t i = 0; i < br.labels.size(); ++i) li[br.labels[i]] = static_cast<int>(i);
  br.confusion.assign(br.labels.size(), std::vector<int>(br.labels.size(), 0));
  double sum = 0, sum_eff = 0, red = 0;
  int n_eff = 0, n_tp = 0, fa = 0;
  for (const auto& [id, entry] : entries) {
    const std::string& eff = entry.effect;
    if (!only.empty() && std::find(only.begin(), only.end(), id) == only.end()) continue;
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
        rc.meta, geometry::foot_scale_from_metadata(sim.combined.meta, entry.scale > 0 ? entry.scale : 1.0, sp.string()),
        rp.string());
    const geometry::Foot foot = geometry::Foot::paper(foot_name, scale);
    const Diagnosis d = diagnose(sim.combined, rc, foot, options);
    BenchCase bc;
    bc.id = id;
    bc.truth = eff;
    bc.verdict = std::string(to_string(d.verdict.effect));
    for (Effect e : d.verdict.ambiguous_with) bc.ambiguous_with.push_back(std::string(to_string(e)));
    bc.score = bc.verdict == eff ? 1.0
               : (std::find(bc.ambiguous_with.begin(), bc.ambiguous_with.end(), eff) != bc.ambiguous_with.end() ? 0.5 : 0.0);
    bc.rmse_before_N = d.rmse_before_N;
    bc.rmse_after_N = d.rmse_after_N;
    bc.seconds = d.seconds;
    br.max_seconds = std::max(br.max_seconds, d.seconds);
    if (li.count(eff) && li.count(bc.verdict)) br.confusion[static_cast<std::size_t>(li[eff])][static_cast<std::size_t>(li[bc.verdict])]++;
    sum += bc.score;
    if (eff == "none") {
      ++br.n_null;
      if (bc.verdict != "none") ++fa;
    } else {
      ++n_eff;
      sum_eff += bc.score;
      if (bc.verdict == eff && bc.rmse_before_N > 0) {
        ++n_tp;
        red += 1.0 - bc.rmse_after_N / bc.rmse_before_N;
      }
    }
    br.cases.push_back(bc);
  }
  if (br.cases.empty()) throw InputError(dir + ": expected pairs listed in the answer key, found none to run");
  br.top1 = sum / static_cast<double>(br.cases.size());
  br.top1_effects = n_eff ? sum_eff / n_eff : 0.0;
  br.false_alarm_rate = br.n_null ? static_cast<double>(fa) / br.n_null : 0.0;
  br.rmse_reduction = n_tp ? red / n_tp : 0.0;
  return br;
}

std::string BenchResult::table() const {
  std::ostringstream os;
  os << std::fixed << std::setprecision(3);
  os << "case       truth          verdict        ambiguous_with        score  RMSE before -> after [N]   ms\n";
  for (const auto& c : cases) {
    std::string amb;
    for (const auto& a : c.ambiguous_with) amb += (amb.empty() ? "" : ",") + a;
    os << std::left << std::setw(11) << c.id << std::setw(15) << c.truth << std::setw(15) << c.verdict << std::setw(22)
       << (amb.empty() ? "-" : amb) << std::right << std::setw(5) << std::setprecision(1) << c.score << "  "
       << std::setprecision(4) << std::setw(9) << c.rmse_before_N << " -> " << std::setw(9) << c.rmse_after_N << "  "
       << std::setprecision(0) << std::setw(6) << c.seconds * 1e3 << "\n";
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
     << 100 * top1_effects << " % over effect pairs)\n"
     << "false-alarm rate on " << n_null << " null pairs: " << 100 * false_alarm_rate << " %\n"
     << "mean RMSE reduction on true positives: " << 100 * rmse_reduction << " %\n"
     << std::setprecision(0) << "slowest diagnosis: " << max_seconds * 1e3 << " ms\n";
  return os.str();
}

nlohmann::json BenchResult::to_json() const {
  nlohmann::json cs = nlohmann::json::array();
  for (const auto& c : cases)
    cs.push_back({{"case", c.id}, {"truth", c.truth}, {"verdict", c.verdict}, {"ambiguous_with", c.ambiguous_with},
                  {"score", c.score}, {"rmse_before_N", c.rmse_before_N}, {"rmse_after_N", c.rmse_after_N},
                  {"seconds", c.seconds}});
  return {{"top1", top1},           {"top1_effects", top1_effects}, {"false_alarm_rate", false_alarm_rate},
          {"n_null", n_null},       {"rmse_reduction", rmse_reduction}, {"max_seconds", max_seconds},
          {"labels", labels},       {"confusion", confusion},       {"cases", cs}};
}

}  // namespace terrafit::diagnosis
