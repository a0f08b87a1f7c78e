// Scenario -> LIGGGHTS deck. Every number is written with 17 significant digits; the deck is one file that runs
// top to bottom with LIGGGHTS's own loops (label / jump / next) for the phases whose length is decided by the
// state: insertion until every body is in, settling until the kinetic-energy criterion holds, pressing until
// the plate pressure is reached. docs/liggghts.md walks through it.
#include "terrafit/liggghts/deck.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "terrafit/dem/bed.h"
#include "terrafit/dem/system.h"
#include "terrafit/error.h"
#include "terrafit/geometry/foot.h"
#include "terrafit/io/number_format.h"
#include "terrafit/liggghts/foot_mesh.h"

namespace terrafit::liggghts {
namespace {
constexpr double kPi = 3.14159265358979323846;

std::string num(double v) { return io::number::significant(v, 17); }

[[noreturn]] void refuse(const std::string& key, const std::string& value, const std::string& why) {
  throw InputError("scenario key '" + key + "' = '" + value + "' has no LIGGGHTS counterpart: " + why);
}

// LIGGGHTS wants its random seeds prime and above 10000; the k-th seed of a scenario seed.
long long prime_seed(uint64_t seed, int k) {
  auto is_prime = [](long long n) {
    if (n % 2 == 0) return false;
    for (long long d = 3; d * d <= n; d += 2)
      if (n % d == 0) return false;
    return true;
  };
  long long n = 10007 + static_cast<long long>((seed * 7919 + static_cast<uint64_t>(k) * 104729) % 50000000ULL);
  while (!is_prime(n)) ++n;
  return n;
}

// Volume of a unit-diameter template over that of its bounding sphere.
double bounding_ratio(int shape) {
  const dem::ClumpTemplate& t = dem::clump_template(static_cast<dem::ParticleShape>(shape));
  return (kPi / 6.0) / (4.0 / 3.0 * kPi * std::pow(t.bounding_radius, 3));
}
}  // namespace

bool DeckOptions::IsValid(std::string* error) const {
  auto fail = [error](const std::string& m) {
    if (error) *error = m;
    return false;
  };
  if (ranks < 1 || ranks > 4096) return fail("ranks must be in [1, 4096], got " + std::to_string(ranks));
  if (sizes_per_class < 1 || sizes_per_class > 20)
    return fail("sizes_per_class must be in [1, 20], got " + std::to_string(sizes_per_class));
  if (!(insertion_fraction > 0.01 && insertion_fraction < 0.4))
    return fail("insertion_fraction must be in (0.01, 0.4), got " + io::number::significant(insertion_fraction, 6));
  if (!(insertion_height_beds >= 1.2 && insertion_height_beds <= 20.0))
    return fail("insertion_height_beds must be in [1.2, 20] bed depths, got " +
                io::number::significant(insertion_height_beds, 6));
  if (!(foot_prism_height_m > 0.0)) return fail("foot_prism_height_m must be positive");
  if (samples_per_window < 1) return fail("samples_per_window must be >= 1");
  return true;
}

void check_mappable(const dem::Scenario& s, const DeckOptions& o) {
  std::string why;
  if (!s.IsValid(&why)) throw InputError("scenario: " + why);
  if (!o.IsValid(&why)) throw InputError("LIGGGHTS deck options: " + why);
  const dem::ContactModels& p = s.physics;
  if (p.normal == dem::NormalModel::kNone)
    refuse("physics.normal", std::string(to_string(p.normal)),
           "pair gran and fix wall/gran need a normal model (hertz, hooke, ...); there is no 'none'");
  if (p.rolling != dem::RollingModel::kNone && p.rolling != dem::RollingModel::kConstantTorque)
    refuse("physics.rolling", std::string(to_string(p.rolling)),
           "LIGGGHTS's rolling_friction cdt is terrafit's constant-torque (lever arm R*, relative rotation), not "
           "EDEM's form; run it with physics.rolling = constant-torque (simulate --rolling constant-torque)");
  if (!s.bed_file.empty())
    refuse("bed_file", s.bed_file, "the LIGGGHTS engine makes its own bed (insertion, settling, compaction)");
  if (!s.output.save_bed.empty())
    refuse("output.save_bed", s.output.save_bed, "LIGGGHTS's bed is not written as a terrafit bed file");
  if (!s.output.vtk_dir.empty())
    refuse("output.vtk_dir", s.output.vtk_dir,
           "terrafit's VTK snapshots are not mapped; add a LIGGGHTS dump command to an exported deck");
  if (s.numerics.threads != 1)
    refuse("numerics.threads", std::to_string(s.numerics.threads),
           "LIGGGHTS-PUBLIC runs MPI ranks, not threads: leave it at 1 and give --np");
  if (!(s.numerics.gravity_m_s2 > 0.0))
    refuse("numerics.gravity_m_s2", io::number::significant(s.numerics.gravity_m_s2, 6),
           "the LIGGGHTS bed is made by settling under gravity");
  if (s.shape == dem::ShapeMix::kIrregular && o.ranks > 1)
    refuse("shape", "irregular",
           "LIGGGHTS-PUBLIC's fix multisphere runs on one process only; use --np 1 or shape 'spheres' (asked for " +
               std::to_string(o.ranks) + " ranks)");
}

std::vector<TemplateEntry> discrete_distribution(const dem::Scenario& s, int k) {
  std::vector<TemplateEntry> out;
  const double shares[3] = {s.sand.share_sphere, s.sand.share_strip, s.sand.share_polygon};
  const double ssum = shares[0] + shares[1] + shares[2];
  for (const dem::SizeClass& c : dem::used_size_classes(s.sand)) {
    const double a = c.d_min_m, b = c.d_max_m;
    const int parts = b > a ? k : 1;
    for (int i = 0; i < parts; ++i) {
      const double lo = a + (b - a) * i / parts, hi = a + (b - a) * (i + 1) / parts;
      // Sizes are uniform in d within a class (as dem::sample_bodies draws them): the part's mass share is its
      // share of the integral of d^3, and its diameter the cube root of its mean d^3.
      const double frac = parts == 1 ? 1.0 : (std::pow(hi, 4) - std::pow(lo, 4)) / (std::pow(b, 4) - std::pow(a, 4));
      const double d = parts == 1 ? a : std::cbrt((std::pow(hi, 4) - std::pow(lo, 4)) / (4.0 * (hi - lo)));
      if (s.shape == dem::ShapeMix::kSpheres) {
        out.push_back({0, d, c.mass_fraction * frac});
        continue;
      }
      // Shapes of one size have one volume, so number shares are mass shares.
      for (int sh = 0; sh < 3; ++sh)
        if (shares[sh] > 0.0) out.push_back({sh, d, c.mass_fraction * frac * shares[sh] / ssum});
    }
  }
  return out;
}

Deck render_deck(const dem::Scenario& s, const DeckOptions& o) {
  check_mappable(s, o);
  Deck d;
  d.dt_s = dem::choose_time_step(s, &d.rayleigh_time_s);
  d.skin_m = dem::system_options(s, d.dt_s, 1).skin;
  d.templates = discrete_distribution(s, o.sizes_per_class);
  const bool clumps = s.shape == dem::ShapeMix::kIrregular;
  const dem::Sand& sand = s.sand;
  const double rho = sand.particle.density_kg_m3, g = s.numerics.gravity_m_s2, dt = d.dt_s;
  const double lx = s.bed.box_x_m, ly = s.bed.box_y_m;

  // Counts, mean size and the bounding-sphere correction of the insertion fraction.
  double inv_mass = 0.0, n_sum = 0.0, nd_sum = 0.0, vol_over_bound = 0.0;
  for (const TemplateEntry& t : d.templates) {
    const double m = rho * kPi / 6.0 * t.diameter_m * t.diameter_m * t.diameter_m;
    inv_mass += t.mass_fraction / m;
    n_sum += t.mass_fraction / m;
    nd_sum += t.mass_fraction / m * t.diameter_m;
    d.max_diameter_m = std::max(d.max_diameter_m, t.diameter_m);
    vol_over_bound += t.mass_fraction / bounding_ratio(t.shape);
  }
  d.mean_diameter_m = nd_sum / n_sum;
  const double fraction = o.insertion_fraction / vol_over_bound;  // solid fraction a wave fills
  const double v_solid = s.bed.assumed_packing * lx * ly * s.bed.bed_depth_m;
  d.insert_mass_kg = rho * v_solid;
  d.insert_bodies = std::max<long long>(1, std::llround(d.insert_mass_kg * inv_mass));
  const double dmax = d.max_diameter_m, dm = d.mean_diameter_m;
  const double margin_ins = 0.5 * dmax * 1.2;  // all_in: a body's bounding sphere inside the region
  const double a_ins = (lx - 2 * margin_ins) * (ly - 2 * margin_ins);
  // The region [z_lo, h], h = insertion_height_beds bed depths (no body falls from higher). A wave tries to fill
  // the region to the insertion fraction; as the bed grows, later waves find less room and insert fewer (LIGGGHTS
  // warns and goes on), so the deck runs the waves the room needs and then adds more until all bodies are in.
  const double z_lo = 0.5 * dmax * 1.2;
  d.insertion_height_m = std::max(o.insertion_height_beds * s.bed.bed_depth_m, z_lo + 2.0 * dmax);
  const double v_body = d.insert_mass_kg / rho / static_cast<double>(d.insert_bodies);  // mean solid volume [m^3]
  d.insert_per_wave = std::clamp<long long>(
      std::llround(fraction * a_ins * (d.insertion_height_m - z_lo) / v_body), 1, d.insert_bodies);
  // Expected waves (reported only; the deck checks after every wave): the empty part of the region shrinks as the bed (packing assumed_packing) rises in it.
  {
    double left = v_solid, top = 0.0;
    d.insert_waves = 0;
    while (left > 0.0 && d.insert_waves < 50) {
      const double room = std::max(0.0, d.insertion_height_m - std::max(z_lo, top));
      const double put = std::min(left, fraction * a_ins * room);
      if (put <= 0.0) break;
      left -= put;
      top += put / (s.bed.assumed_packing * lx * ly);
      ++d.insert_waves;
    }
    d.insert_waves = std::max<long long>(1, d.insert_waves);
  }
  const long long waves_nominal = d.insert_waves;
  // A wave's bodies have fallen out of the region when the next one comes: free fall over its height.
  d.insert_every = static_cast<long long>(std::ceil(std::sqrt(2.0 * d.insertion_height_m / g) / dt));
  const double particle_rate = static_cast<double>(d.insert_per_wave) / (d.insert_every * dt);

  const geometry::Foot foot = s.intrusion.solid();
  FootMeshOptions fo;
  fo.prism_height_m = o.foot_prism_height_m;
  d.files.push_back({kFootFile, stl_text(foot_mesh(foot, fo), "foot")});
  if (s.bed.compacted) d.files.push_back({kPlateFile, stl_text(plate_mesh(lx, ly), "plate")});
  d.domain_top_m = std::max(d.insertion_height_m, 1.5 * s.bed.bed_depth_m + s.intrusion.start_gap_m + foot.thickness_m +
                                                      o.foot_prism_height_m) +
                   2.0 * dmax + 0.01;

  const dem::IntrusionOptions& in = s.intrusion;
  const std::size_t n_samples = static_cast<std::size_t>(std::floor(in.max_depth_m / in.depth_step_m + 1e-9));
  const double end_depth = static_cast<double>(n_samples) * in.depth_step_m;
  const double steps_per_window = in.average_window_m / (in.speed_m_per_s * dt);
  d.output_every = std::max<long long>(1, static_cast<long long>(std::floor(steps_per_window / o.samples_per_window)));

  // ---- contact models ----
  const dem::ContactModels& p = s.physics;
  const bool rolling = p.rolling == dem::RollingModel::kConstantTorque;
  const bool cohesion = p.cohesion == dem::CohesionModel::kSjkr;
  std::string model = "model hertz tangential ";
  model += p.tangential == dem::TangentialModel::kMindlin ? "history" : "no_history";
  if (rolling) model += " rolling_friction cdt";
  if (cohesion) model += " cohesion sjkr";
  // Model keywords follow the models in pair_style, but the wall's own arguments in fix wall/gran.
  const std::string keywords = cohesion ? " tangential_reduce on" : "";

  // Type 1 particle, 2 foot, 3 wall (and plate). Pairs not in contact in a run (foot-wall) take the wall's.
  const dem::PairParameters* pair[3][3] = {{&sand.particle_particle, &sand.particle_foot, &sand.particle_wall},
                                           {&sand.particle_foot, &sand.particle_wall, &sand.particle_wall},
                                           {&sand.particle_wall, &sand.particle_wall, &sand.particle_wall}};
  auto matrix = [&](auto value) {
    std::string m = "3";
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) m += " " + num(value(*pair[i][j]));
    return m;
  };
  const bool damping = p.damping == dem::DampingModel::kRestitution;
  const bool tangential = p.tangential == dem::TangentialModel::kMindlin;

  std::ostringstream x;
  x << "# LIGGGHTS deck written by terrafit (" << dem::dem_version() << ") from a dem::Scenario: "
    << s.intrusion.foot << " foot into " << sand.name << " (" << to_string(s.shape) << ", "
    << (s.bed.compacted ? "compacted" : "loose") << ", seed " << s.bed.seed << "). docs/liggghts.md.\n"
    << "# Types: 1 particle, 2 foot, 3 walls and plate. Units SI. Outputs: " << kForceFile << ", " << kFactsFile << ".\n"
    << "atom_style      granular\n"
    << "atom_modify     map array" << (clumps ? " sort 0 0" : "") << "\n"
    << "boundary        f f f\nnewton          off\ncommunicate     single vel yes\nunits           si\n"
    << "hard_particles  yes\nprocessors      * * 1\n"
    << "region          domain block " << num(-0.002) << " " << num(lx + 0.002) << " " << num(-0.002) << " "
    << num(ly + 0.002) << " " << num(-0.002) << " " << num(d.domain_top_m) << " units box\n"
    << "create_box      3 domain\n"
    << "neighbor        " << num(d.skin_m) << " bin\n"
    // A grain at a curved foot's apex sees every facet of the cap's fan: room for them in the mesh neighbour list.
    << "neigh_modify    delay 0 one 20000 page 2000000\n"
    << "timestep        " << num(dt) << "\n"
    << "print           \"status started\" file " << kFactsFile << "\n"
    << "print           \"dt_s " << num(dt) << "\" append " << kFactsFile << "\n"
    << "print           \"skin_m " << num(d.skin_m) << "\" append " << kFactsFile << "\n"
    << "print           \"mean_diameter_m " << num(d.mean_diameter_m) << "\" append " << kFactsFile << "\n\n";

  x << "# Materials (E = 2 G (1 + nu)) and pair parameters (row-major 3 x 3).\n"
    << "fix m1 all property/global youngsModulus peratomtype " << num(dem::youngs_modulus(sand.particle)) << " "
    << num(dem::youngs_modulus(sand.foot_material)) << " " << num(dem::youngs_modulus(sand.wall_material)) << "\n"
    << "fix m2 all property/global poissonsRatio peratomtype " << num(sand.particle.poisson) << " "
    << num(sand.foot_material.poisson) << " " << num(sand.wall_material.poisson) << "\n"
    << "# damping " << to_string(p.damping) << (damping ? "" : ": restitution 1 (beta = 0, no damping force)") << "\n"
    << "fix m3 all property/global coefficientRestitution peratomtypepair "
    << matrix([&](const dem::PairParameters& q) { return damping ? q.restitution : 1.0; }) << "\n"
    << "# tangential " << to_string(p.tangential)
    << (tangential ? ": history (Mindlin spring)" : ": no_history with friction 0 (no tangential force)") << "\n"
    << "fix m4 all property/global coefficientFriction peratomtypepair "
    << matrix([&](const dem::PairParameters& q) { return tangential ? q.friction : 0.0; }) << "\n";
  if (rolling)
    x << "fix m5 all property/global coefficientRollingFriction peratomtypepair "
      << matrix([](const dem::PairParameters& q) { return q.rolling_friction; }) << "\n";
  if (cohesion)
    x << "fix m6 all property/global cohesionEnergyDensity peratomtypepair "
      << matrix([](const dem::PairParameters& q) { return q.cohesion_energy_density_J_m3; }) << "\n";
  x << "pair_style      gran " << model << keywords << "\npair_coeff      * *\n\n";

  x << "fix gravi all gravity " << num(g) << " vector 0.0 0.0 -1.0\n"
    << "fix wz  all wall/gran " << model << " primitive type 3 zplane 0.0" << keywords << "\n"
    << "fix wx0 all wall/gran " << model << " primitive type 3 xplane 0.0" << keywords << "\n"
    << "fix wx1 all wall/gran " << model << " primitive type 3 xplane " << num(lx) << keywords << "\n"
    << "fix wy0 all wall/gran " << model << " primitive type 3 yplane 0.0" << keywords << "\n"
    << "fix wy1 all wall/gran " << model << " primitive type 3 yplane " << num(ly) << keywords << "\n\n";

  // ---- particle templates ----
  x << "# Size distribution: " << d.templates.size() << " templates (" << o.sizes_per_class
    << " sizes per sieve class, mass fractions)" << (clumps ? ", multisphere clumps with terrafit's layouts and mass properties" : "")
    << ".\n";
  int seed_k = 0, ms_type = 0;
  if (clumps) x << "group singles type 1\n";
  for (std::size_t t = 0; t < d.templates.size(); ++t) {
    const TemplateEntry& e = d.templates[t];
    const double dd = e.diameter_m;
    // Single spheres are plain LIGGGHTS spheres (a multisphere template needs two or more); with clumps they
    // join group 'singles', which nve/sphere integrates while fix multisphere moves the clumps.
    if (!clumps || e.shape == 0) {
      x << "fix pt" << t + 1 << (clumps ? " singles" : " all") << " particletemplate/sphere " << prime_seed(s.bed.seed, seed_k++)
        << " atom_type 1 density constant " << num(rho) << " radius constant " << num(0.5 * dd) << "\n";
      continue;
    }
    const dem::ClumpTemplate& ct = dem::clump_template(static_cast<dem::ParticleShape>(e.shape));
    x << "fix pt" << t + 1 << " all particletemplate/multisphere " << prime_seed(s.bed.seed, seed_k++)
      << " atom_type 1 density constant " << num(rho) << " nspheres " << ct.members.size() << " ntry 100000 spheres";
    for (const dem::SphereMember& m : ct.members)
      x << " " << num(m.offset.x() * dd) << " " << num(m.offset.y() * dd) << " " << num(m.offset.z() * dd) << " "
        << num(m.radius * dd);
    const double mass = rho * kPi / 6.0 * dd * dd * dd, i5 = rho * std::pow(dd, 5);
    x << " type " << ++ms_type << " mass " << num(mass) << " inertia_tensor " << num(ct.principal_inertia.x() * i5)
      << " 0 0 " << num(ct.principal_inertia.y() * i5) << " 0 " << num(ct.principal_inertia.z() * i5)
      << " use_density\n";
  }
  x << "fix pdd all particledistribution/discrete " << prime_seed(s.bed.seed, seed_k++) << " " << d.templates.size();
  for (std::size_t t = 0; t < d.templates.size(); ++t) x << " pt" << t + 1 << " " << num(d.templates[t].mass_fraction);
  x << "\n\n";

  // ---- insertion ----
  auto thermo = [&](const std::string& columns, long long every) {
    x << "thermo_style    custom step atoms " << columns << "\nthermo          " << every
      << "\nthermo_modify   lost ignore norm no\n";
  };
  x << "# Insertion: " << d.insert_bodies << " bodies (" << num(d.insert_mass_kg) << " kg = assumed_packing x box x bed depth"
    << " x density) in waves of up to " << d.insert_per_wave << " every " << d.insert_every << " steps (free fall over the"
    << " region) into [" << num(z_lo) << ", " << num(d.insertion_height_m) << "] m (insertion_height_beds "
    << num(o.insertion_height_beds) << ", insertion_fraction " << num(o.insertion_fraction) << "); about " << waves_nominal
    << " waves: after each, the deck checks whether all are in.\n"
    << "region ins block " << num(margin_ins) << " " << num(lx - margin_ins) << " " << num(margin_ins) << " "
    << num(ly - margin_ins) << " " << num(z_lo) << " " << num(d.insertion_height_m) << " units box\n"
    << "fix ins all insert/rate/region seed " << prime_seed(s.bed.seed, seed_k++) << " distributiontemplate pdd nparticles "
    << d.insert_bodies << " particlerate " << num(particle_rate) << " insert_every " << d.insert_every
    << " overlapcheck yes all_in yes maxattempt 200 vel constant 0.0 0.0 0.0"
    << (clumps ? " orientation random" : "") << " region ins\n";
  if (clumps)
    x << "fix integr all multisphere\nfix integr_s singles nve/sphere\n"
      << "compute kec all ke/multisphere\ncompute erc all erotate/multisphere\n"
      << "compute kes singles ke\ncompute ers singles erotate/sphere\n"
      << "variable ke_total equal c_kec+c_erc+c_kes+c_ers\n";
  else
    x << "fix integr all nve/sphere\ncompute ke all ke\ncompute er all erotate/sphere\n"
      << "variable ke_total equal c_ke+c_er\n";
  x << "compute rad all property/atom radius\nvariable ztop atom z+c_rad\ncompute top all reduce max v_ztop\n"
    << "variable nins equal f_ins[1]\nvariable mins equal f_ins[2]\nvariable stepnow equal step\n"
    << "variable topnow equal c_top\n";
  thermo("v_nins c_top", d.insert_every);
  x << "run             " << d.insert_every << "\n"
    << "variable ins_i loop 50\nlabel ins_loop\n"
    << "if \"${nins} >= " << d.insert_bodies << "\" then \"jump SELF ins_done\"\n"
    << "run             " << d.insert_every << "\nnext ins_i\njump SELF ins_loop\n"
    << "print           \"status insertion_incomplete ${nins} of " << d.insert_bodies << " bodies\" append " << kFactsFile
    << "\nquit\nlabel ins_done\n"
    << "variable mbed equal ${mins}\nvariable nbed equal ${nins}\nunfix ins\n"
    << "print           \"bodies ${nbed}\" append " << kFactsFile << "\n"
    << "print           \"mass_kg ${mbed}\" append " << kFactsFile << "\n\n";

  // ---- settling ----
  // terrafit's criterion: mean kinetic energy per body over (mean body weight x mean diameter); the body count
  // cancels: total kinetic energy / (bed mass g d_mean).
  const long long chunk = 100;
  const long long min_chunks = static_cast<long long>(std::ceil(s.bed.min_settle_time_s / (chunk * dt)));
  const long long max_chunks = static_cast<long long>(std::ceil(s.bed.max_settle_time_s / (chunk * dt)));
  x << "variable kem equal v_ke_total/(${mbed}*" << num(g) << "*" << num(dm) << ")\n";
  auto settle = [&](const std::string& tag) {
    x << "# Settle (" << tag << "): every " << chunk << " steps, after " << min_chunks << " chunks (bed.min_settle_time_s), until "
      << "v_kem < bed.settle_ke_fraction; not settled after " << max_chunks << " chunks (bed.max_settle_time_s) is a failure.\n";
    thermo("v_kem c_top", chunk);
    x << "run             0\n"
      << "variable " << tag << "_i loop " << max_chunks << "\nlabel " << tag << "_loop\n"
      << "run             " << chunk << " pre no post no\n"
      << "if \"${kem} < " << num(s.bed.settle_ke_fraction) << " && ${" << tag << "_i} >= " << min_chunks
      << "\" then \"jump SELF " << tag << "_done\"\n"
      << "next " << tag << "_i\njump SELF " << tag << "_loop\n"
      << "print           \"status settle_failed kinetic energy measure ${kem} > " << num(s.bed.settle_ke_fraction)
      << " after bed.max_settle_time_s = " << num(s.bed.max_settle_time_s) << " s\" append " << kFactsFile << "\nquit\n"
      << "label " << tag << "_done\n"
      << "print           \"" << tag << "_step ${stepnow}\" append " << kFactsFile << "\n\n";
  };
  settle("settle1");

  // ---- compaction ----
  if (s.bed.compacted) {
    const double vc = s.bed.compaction_speed_m_per_s, area = lx * ly;
    const long long press_chunk = 10;
    // terrafit's limit: the plate travels at most twice the bed top plus 0.1 s.
    x << "# Compaction: plate (wall material) from 0.5 d_max above the top at " << num(vc) << " m/s until "
      << num(s.bed.compaction_pressure_Pa) << " Pa (checked every " << press_chunk << " steps), hold 20 ms, lift to "
      << "the top + d_max, settle again.\n"
      << "variable top0 equal ${topnow}\n";
    x << "variable zp0 equal ${top0}+" << num(0.5 * dmax) << "\n"
      << "fix plate all mesh/surface/stress file " << kPlateFile << " type 3 move 0.0 0.0 ${zp0}\n"
      << "fix platewall all wall/gran " << model << " mesh n_meshes 1 meshes plate" << keywords << "\n"
      << "fix platemove all move/mesh mesh plate linear 0.0 0.0 " << num(-vc) << "\n"
      << "variable pplate equal f_plate[3]/" << num(area) << "\n"
      << "variable cstep0 equal ${stepnow}\n";
    thermo("v_pplate", press_chunk);
    const long long max_press = static_cast<long long>(std::ceil((2.0 * 2.0 * s.bed.bed_depth_m / vc + 0.1) / (press_chunk * dt)));
    x << "run             0\nvariable press_i loop " << max_press << "\nlabel press_loop\n"
      << "run             " << press_chunk << " pre no post no\n"
      << "if \"${pplate} >= " << num(s.bed.compaction_pressure_Pa) << "\" then \"jump SELF press_done\"\n"
      << "next press_i\njump SELF press_loop\n"
      << "print           \"status compaction_failed plate pressure ${pplate} Pa < bed.compaction_pressure_Pa\" append "
      << kFactsFile << "\nquit\nlabel press_done\n"
      << "unfix platemove\n"
      << "variable zphold equal ${zp0}-" << num(vc * dt) << "*(${stepnow}-${cstep0})\n"
      << "print           \"compaction_plate_z_m ${zphold}\" append " << kFactsFile << "\n"
      << "run             " << static_cast<long long>(0.02 / dt) + 1 << "\n"
      << "fix platelift all move/mesh mesh plate linear 0.0 0.0 " << num(vc) << "\n"
      << "variable nlift equal ceil((${top0}+" << num(dmax) << "-${zphold})/" << num(vc * dt) << ")\n"
      << "run             ${nlift}\n"
      << "unfix platelift\nunfix platewall\nunfix plate\n\n";
    settle("settle2");
  }

  // ---- free surface (terrafit's measure_free_surface on the template sizes) and foot placement ----
  const double margin = std::min(2.0 * dmax, 0.25 * std::min(lx, ly));
  const double w = 2.0 * dm;
  const int nx = std::max(1, static_cast<int>((lx - 2 * margin) / w)), ny = std::max(1, static_cast<int>((ly - 2 * margin) / w));
  const double cx = (lx - 2 * margin) / nx, cy = (ly - 2 * margin) / ny;
  x << "# Free surface: mean over " << nx * ny << " columns (" << num(cx) << " x " << num(cy)
    << " m, two mean diameters) of the highest sphere top, " << num(margin) << " m from the walls.\n";
  std::string sum;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const int k = j * nx + i;
      x << "region col" << k << " block " << num(margin + i * cx) << " " << num(margin + (i + 1) * cx) << " "
        << num(margin + j * cy) << " " << num(margin + (j + 1) * cy) << " " << num(-0.002) << " " << num(d.domain_top_m)
        << " units box\ncompute col" << k << " all reduce/region col" << k << " max v_ztop\n";
      sum += (sum.empty() ? "" : "+") + std::string("c_col") + std::to_string(k);
    }
  const double ex = 0.5 * foot.extent_x_m() + 0.5 * dmax, ey = 0.5 * foot.extent_y_m() + 0.5 * dmax;
  x << "region under block " << num(0.5 * lx - ex) << " " << num(0.5 * lx + ex) << " " << num(0.5 * ly - ey) << " "
    << num(0.5 * ly + ey) << " " << num(-0.002) << " " << num(d.domain_top_m) << " units box\n"
    << "compute under all reduce/region under max v_ztop\n"
    << "variable surfnow equal (" << sum << ")/" << nx * ny << "\n"
    << "variable undernow equal c_under\n";
  thermo("v_surfnow v_undernow", 1);
  x << "run             0\n"
    << "variable surface equal ${surfnow}\nvariable topunder equal ${undernow}\n"
    << "variable zgap equal ${surface}+" << num(in.start_gap_m) << "\n"
    << "variable zgrain equal ${topunder}+0.0001\n"
    << "if \"${zgap} > ${zgrain}\" then \"variable z0 equal ${zgap}\" else \"variable z0 equal ${zgrain}\"\n"
    << "print           \"free_surface_z_m ${surface}\" append " << kFactsFile << "\n"
    << "print           \"foot_start_z_m ${z0}\" append " << kFactsFile << "\n\n";

  // ---- intrusion ----
  const double vdt = in.speed_m_per_s * dt;
  x << "# Intrusion: foot (type 2) from z0 down at " << num(in.speed_m_per_s) << " m/s to " << num(end_depth)
    << " m below the free surface; depth and foot force every " << d.output_every << " steps.\n"
    << "fix foot all mesh/surface/stress file " << kFootFile << " type 2 move " << num(0.5 * lx) << " " << num(0.5 * ly)
    << " ${z0}\n"
    << "fix footwall all wall/gran " << model << " mesh n_meshes 1 meshes foot" << keywords << "\n"
    << "fix footmove all move/mesh mesh foot linear 0.0 0.0 " << num(-in.speed_m_per_s) << "\n"
    << "variable s0 equal ${stepnow}\n"
    << "variable depth equal ${surface}-${z0}+" << num(vdt) << "*(step-${s0})\n"
    << "variable fz equal f_foot[3]\n"
    << "fix fout all ave/time 1 1 " << d.output_every << " v_depth v_fz file " << kForceFile << "\n"
    << "variable nint equal ceil((${z0}-${surface}+" << num(end_depth) << ")/" << num(vdt) << ")+" << d.output_every << "\n";
  thermo("v_depth v_fz", 2000);
  x << "print           \"intrusion_start_step ${s0}\" append " << kFactsFile << "\n"
    << "print           \"intrusion_steps ${nint}\" append " << kFactsFile << "\n"
    << "run             ${nint}\n"
    << "variable natoms equal atoms\n"
    << "print           \"spheres ${natoms}\" append " << kFactsFile << "\n"
    << "print           \"total_steps ${stepnow}\" append " << kFactsFile << "\n"
    << "print           \"status complete\" append " << kFactsFile << "\n";
  d.input = x.str();
  return d;
}

}  // namespace terrafit::liggghts
