// Virtual bulk tests: drawing plate, funnel, bulk density (docs/dem-bulk-tests.md).
#include "terrafit/dem/bulk.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iomanip>
#include <limits>
#include <random>
#include <sstream>

#include "terrafit/dem/bed.h"
#include "terrafit/error.h"

namespace terrafit::dem {

namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
}  // namespace

std::string_view to_string(BulkMethod m) {
  switch (m) {
    case BulkMethod::kDrawingPlate: return "drawing-plate";
    case BulkMethod::kFunnel: return "funnel";
    case BulkMethod::kDensity: return "density";
  }
  return "?";
}

BulkMethod bulk_method_from_string(std::string_view s) {
  for (BulkMethod m : {BulkMethod::kDrawingPlate, BulkMethod::kFunnel, BulkMethod::kDensity})
    if (s == to_string(m)) return m;
  throw InputError("unknown bulk test method '" + std::string(s) + "' (expected drawing-plate, funnel or density)");
}

MeasuredBulk measured_bulk(std::string_view sand) {
  // Han et al. 2020, Table 2 (docs: /work/shared/seed/tables.md in the project's seed material).
  if (sand == "quartz-sand-1") return {true, 1464.44, 4.01, 30.93, 0.45, 31.80, 1.57, 31.37, 1.14};
  if (sand == "quartz-sand-2") return {true, 1394.90, 4.78, 31.47, 1.01, 33.23, 0.91, 32.35, 1.29};
  if (sand == "quartz-sand-3") return {true, 1294.59, 4.21, 33.27, 0.40, 34.37, 1.26, 33.82, 1.03};
  return {};
}

bool BulkTestOptions::IsValid(std::string* error) const {
  auto fail = [&](const char* what) {
    if (error) *error = what;
    return false;
  };
  auto pos = [](double v) { return std::isfinite(v) && v > 0.0; };
  auto nonneg = [](double v) { return std::isfinite(v) && v >= 0.0; };
  if (!pos(plate_box_x_m) || !pos(plate_box_y_m) || !pos(plate_fill_height_m))
    return fail("drawing plate: box and fill height must be positive");
  if (!pos(plate_speed_m_per_s)) return fail("drawing plate: plate speed must be positive");
  if (!pos(base_radius_m)) return fail("funnel: base radius must be positive");
  if (!nonneg(orifice_radius_m) || !nonneg(orifice_height_m)) return fail("funnel: orifice radius and height must be >= 0");
  if (!pos(pour_excess) || !pos(pour_time_s)) return fail("funnel: pour excess and pour time must be positive");
  if (!pos(density_box_x_m) || !pos(density_box_y_m) || !pos(density_fill_height_m))
    return fail("density: box and fill height must be positive");
  if (!pos(bin_dmean) || !nonneg(wall_margin_dmean) || !nonneg(toe_margin_dmean) || !nonneg(min_top_dmean))
    return fail("profile: bin width must be positive and the margins >= 0");
  return true;
}

// ---- profile and fit ----------------------------------------------------------------------------------------
std::vector<SurfaceSphere> surface_spheres(const System& sys) {
  std::vector<SurfaceSphere> out(sys.n_spheres());
  for (std::size_t s = 0; s < sys.n_spheres(); ++s) out[s] = {sys.sphere_position(s), sys.sphere_radius(s)};
  return out;
}

std::vector<ProfileBin> profile_along_x(const std::vector<SurfaceSphere>& spheres, double x0, double x1, double y0,
                                        double y1, double w) {
  const int nb = std::max(1, static_cast<int>(std::floor((x1 - x0) / w)));
  const int ny = std::max(1, static_cast<int>(std::floor((y1 - y0) / w)));
  const double bx = (x1 - x0) / nb, by = (y1 - y0) / ny;
  std::vector<double> top(static_cast<std::size_t>(nb) * ny, -std::numeric_limits<double>::infinity());
  for (const auto& sp : spheres) {
    const int i = static_cast<int>(std::floor((sp.centre.x() - x0) / bx));
    const int j = static_cast<int>(std::floor((sp.centre.y() - y0) / by));
    if (i < 0 || j < 0 || i >= nb || j >= ny) continue;
    double& t = top[static_cast<std::size_t>(i) * ny + j];
    t = std::max(t, sp.centre.z() + sp.radius);
  }
  std::vector<ProfileBin> out(nb);
  for (int i = 0; i < nb; ++i) {
    double sum = 0.0;
    std::size_t n = 0;
    for (int j = 0; j < ny; ++j) {
      const double t = top[static_cast<std::size_t>(i) * ny + j];
      if (std::isfinite(t)) {
        sum += t;
        ++n;
      }
    }
    out[i] = {x0 + (i + 0.5) * bx, n ? sum / n : kNaN, n};
  }
  return out;
}

std::vector<ProfileBin> profile_radial(const std::vector<SurfaceSphere>& spheres, double cx, double cy, double r_max,
                                       double w) {
  const int nb = std::max(1, static_cast<int>(std::floor(r_max / w)));
  const double br = r_max / nb;
  std::vector<int> nsec(nb);
  std::vector<std::size_t> first(nb + 1, 0);
  for (int i = 0; i < nb; ++i) {
    nsec[i] = std::max(1, static_cast<int>(std::round(2.0 * kPi * (i + 0.5) * br / w)));
    first[i + 1] = first[i] + nsec[i];
  }
  std::vector<double> top(first[nb], -std::numeric_limits<double>::infinity());
  for (const auto& sp : spheres) {
    const double dx = sp.centre.x() - cx, dy = sp.centre.y() - cy;
    const double r = std::sqrt(dx * dx + dy * dy);
    const int i = static_cast<int>(std::floor(r / br));
    if (i < 0 || i >= nb) continue;
    double phi = std::atan2(dy, dx) + kPi;  // [0, 2 pi]
    int k = std::min(nsec[i] - 1, static_cast<int>(phi / (2.0 * kPi) * nsec[i]));
    double& t = top[first[i] + k];
    t = std::max(t, sp.centre.z() + sp.radius);
  }
  std::vector<ProfileBin> out(nb);
  for (int i = 0; i < nb; ++i) {
    double sum = 0.0;
    std::size_t n = 0;
    for (std::size_t k = first[i]; k < first[i + 1]; ++k)
      if (std::isfinite(top[k])) {
        sum += top[k];
        ++n;
      }
    out[i] = {(i + 0.5) * br, n ? sum / n : kNaN, n};
  }
  return out;
}

std::string heap_problem(const SlopeFit& f, double dmean_m) {
  double lo = INFINITY, hi = -INFINITY;
  for (std::size_t k = 0; k < f.profile.size(); ++k)
    if (f.used[k]) lo = std::min(lo, f.profile[k].s), hi = std::max(hi, f.profile[k].s);
  const double rise = std::fabs(f.slope) * (hi - lo);
  if (rise >= kMinHeapRiseDmean * dmean_m) return "";
  std::ostringstream m;
  m << "the fitted surface rises " << rise * 1e3 << " mm over its " << (hi - lo) * 1e3 << " mm range, less than "
    << kMinHeapRiseDmean << " mean grain diameters (" << kMinHeapRiseDmean * dmean_m * 1e3
    << " mm): a layer of grains, not a heap's slope (" << f.angle_deg << " deg is not an angle of stability)";
  return m.str();
}

std::string runout_problem(const SlopeFit& f, double edge_s, double max_height_m) {
  const double z_edge = f.intercept + f.slope * edge_s;
  if (f.n > 0 && z_edge <= max_height_m) return "";
  std::ostringstream m;
  m << "the fitted surface ends " << z_edge * 1e3 << " mm above the floor at the edge, above half the bed's height ("
    << max_height_m * 1e3 << " mm): the bed stood (its face held up), so " << f.angle_deg
    << " deg is its crest's slope, not an angle of stability";
  return m.str();
}

SlopeFit fit_surface_slope(const std::vector<ProfileBin>& profile, double s_lo, double s_hi, double min_top) {
  SlopeFit f;
  f.profile = profile;
  f.used.assign(profile.size(), 0);
  f.s_lo = s_lo;
  f.s_hi = s_hi;
  double ms = 0.0, mt = 0.0;
  for (std::size_t k = 0; k < profile.size(); ++k) {
    const ProfileBin& b = profile[k];
    if (!(b.s >= s_lo && b.s <= s_hi) || !(b.top >= min_top)) continue;
    f.used[k] = 1;
    ++f.n;
    ms += b.s;
    mt += b.top;
  }
  if (f.n < 3) {
    std::ostringstream m;
    m << "angle of stability: only " << f.n << " profile bins on the slope (need 3): the heap is too small or "
      << "flat for the fit range [" << s_lo << ", " << s_hi << "] m";
    throw SolverError(m.str());
  }
  ms /= f.n;
  mt /= f.n;
  double sxx = 0.0, sxy = 0.0;
  for (std::size_t k = 0; k < profile.size(); ++k)
    if (f.used[k]) {
      sxx += (profile[k].s - ms) * (profile[k].s - ms);
      sxy += (profile[k].s - ms) * (profile[k].top - mt);
    }
  f.slope = sxy / sxx;
  f.intercept = mt - f.slope * ms;
  double ssr = 0.0;
  for (std::size_t k = 0; k < profile.size(); ++k)
    if (f.used[k]) {
      const double e = profile[k].top - (f.intercept + f.slope * profile[k].s);
      ssr += e * e;
    }
  const double se_b = f.n > 2 ? std::sqrt(ssr / static_cast<double>(f.n - 2) / sxx) : 0.0;
  f.angle_deg = std::atan(std::abs(f.slope)) * 180.0 / kPi;
  f.angle_se_deg = se_b / (1.0 + f.slope * f.slope) * 180.0 / kPi;
  return f;
}

// ---- runs -------------------------------------------------------------------------------------------------
namespace {

struct Sizes {
  double dmean = 0.0, dmax = 0.0;
};
Sizes sizes_of(const System& sys) {
  Sizes z;
  for (std::size_t b = 0; b < sys.n_bodies(); ++b) {
    z.dmean += sys.body_diameter(b);
    z.dmax = std::max(z.dmax, sys.body_diameter(b));
  }
  if (sys.n_bodies()) z.dmean /= static_cast<double>(sys.n_bodies());
  return z;
}

double top_of(const System& sys) {
  double top = 0.0;
  for (std::size_t k = 0; k < sys.n_spheres(); ++k) top = std::max(top, sys.sphere_position(k).z() + sys.sphere_radius(k));
  return top;
}

// Runs in blocks of `block` steps, calling each(t) after every block (t = time since the start), until
// done(t) after `t_min`, deleting the bodies that fell below z_kill. SolverError after t_max.
template <typename Each>
void run_until_still(System& sys, const BedOptions& bed, double t_ready, double z_kill, std::size_t block, Each each,
                     const ProgressFn& progress, double p0, double p1, const char* what) {
  const double t0 = sys.time();
  double t_flow_end = std::numeric_limits<double>::infinity();  // when each() first reported ready
  for (;;) {
    sys.run(block);
    const double t = sys.time() - t0;
    const bool ready = each(t);
    if (ready && !std::isfinite(t_flow_end)) t_flow_end = t;
    sys.remove_bodies_below(z_kill);
    if (progress) progress(p0 + (p1 - p0) * std::min(1.0, t / std::max(t_ready + 3.0 * bed.min_settle_time_s, 1e-9)), what);
    if (ready && t >= std::max(t_ready, t_flow_end) + bed.min_settle_time_s && settle_measure(sys) < bed.settle_ke_fraction)
      return;
    if (t > t_ready + bed.max_settle_time_s) {
      std::ostringstream m;
      m << what << ": the grains did not come to rest within bed.max_settle_time_s = " << bed.max_settle_time_s
        << " s after the " << (ready ? "start" : "flow") << " (kinetic energy measure " << settle_measure(sys) << " > "
        << bed.settle_ke_fraction << ")";
      throw SolverError(m.str());
    }
  }
}

PreparedBed prepare(const Scenario& s0, double lx, double ly, double h, uint64_t seed, const ProgressFn& progress,
                    double p1, Scenario* used) {
  Scenario s = s0;
  s.bed.box_x_m = lx;
  s.bed.box_y_m = ly;
  s.bed.bed_depth_m = h;
  s.bed.seed = seed;
  s.bed.compacted = false;
  s.bed_file.clear();
  s.output = OutputOptions{};
  // The intrusion is not run: a foot small enough for any test box keeps Scenario::IsValid's box checks quiet.
  s.intrusion.foot_scale = 0.01;
  s.intrusion.max_depth_m = std::min(s.intrusion.max_depth_m, 0.25 * h);
  s.intrusion.depth_step_m = std::min(s.intrusion.depth_step_m, 0.1 * s.intrusion.max_depth_m);
  s.intrusion.average_window_m = std::min(s.intrusion.average_window_m, s.intrusion.depth_step_m);
  *used = s;
  ProgressFn sub;
  if (progress) sub = [&](double f, const std::string& ph) { progress(f * p1, ph); };
  return prepare_bed(s, sub);
}

}  // namespace

BulkTestResult run_bulk_test(const Scenario& s0, const BulkTestOptions& o, uint64_t seed, const ProgressFn& progress) {
  std::string err;
  if (!o.IsValid(&err)) throw InputError("bulk test: " + err);
  if (!s0.IsValid(&err)) throw InputError("scenario: " + err);
  const auto wall0 = std::chrono::steady_clock::now();
  BulkTestResult r;
  r.method = o.method;
  r.seed = seed;
  Scenario s = s0;
  const double dt = choose_time_step(s);
  r.dt_s = dt;
  const int threads = resolve_threads(s.numerics.threads);

  if (o.method == BulkMethod::kDensity || o.method == BulkMethod::kDrawingPlate) {
    const bool plate = o.method == BulkMethod::kDrawingPlate;
    const double lx = plate ? o.plate_box_x_m : o.density_box_x_m, ly = plate ? o.plate_box_y_m : o.density_box_y_m;
    const double h = plate ? o.plate_fill_height_m : o.density_fill_height_m;
    const PreparedBed bed = prepare(s0, lx, ly, h, seed, progress, plate ? 0.4 : 1.0, &s);
    System sys(system_options(s, dt, threads));
    load_into(sys, bed.bodies, lx, ly);
    r.packing_fraction = measure_packing_fraction(sys, lx, ly, bed.free_surface_z_m);
    r.bulk_density_kg_m3 = measure_bulk_density(sys, lx, ly, bed.free_surface_z_m);
    r.bodies_initial = sys.n_bodies();
    r.steps = bed.steps;
    r.domain_x_m = lx;
    r.domain_z_m = std::max(h, top_of(sys));
    if (plate) {
      const Sizes z = sizes_of(sys);
      const double top = top_of(sys);
      Walls& w = sys.walls();
      w.floor_x_max = lx;  // the floor ends under the plate: a ledge
      w.x_max_bottom_z = 0.0;
      w.x_max_bottom_vz = o.plate_speed_m_per_s;
      const double t_out = (top + z.dmax) / o.plate_speed_m_per_s;
      const double t0 = sys.time();
      run_until_still(
          sys, s.bed, t_out, -2.0 * z.dmax, 100,
          [&](double) {
            if (w.wall_x1 && w.x_max_bottom_z > top + z.dmax) {
              w.wall_x1 = false;
              w.x_max_bottom_vz = 0.0;
            }
            return !w.wall_x1;
          },
          progress, 0.4, 1.0, "drawing plate");
      r.sim_time_s = sys.time() - t0;
      const auto sp = surface_spheres(sys);
      const double wbin = o.bin_dmean * z.dmean;
      const auto prof = profile_along_x(sp, 0.0, lx, 0.0, ly, wbin);
      r.fit = fit_surface_slope(prof, o.wall_margin_dmean * z.dmean, lx - o.toe_margin_dmean * z.dmean,
                                o.min_top_dmean * z.dmean);
      // The back part may keep the filled height when the slope meets the back wall below it: a plateau is no
      // slope. Bins within half a mean diameter of the initial surface are left out and the line refitted.
      std::vector<ProfileBin> sloped = prof;
      for (auto& b : sloped)
        if (b.top > bed.free_surface_z_m - 0.5 * z.dmean) b.top = kNaN;
      std::size_t n_sloped = 0;
      for (const auto& b : sloped) n_sloped += b.s >= r.fit.s_lo && b.s <= r.fit.s_hi && b.top >= o.min_top_dmean * z.dmean;
      if (n_sloped >= 3 && n_sloped < r.fit.n) {
        r.fit = fit_surface_slope(sloped, r.fit.s_lo, r.fit.s_hi, o.min_top_dmean * z.dmean);
        r.fit.profile = prof;
      }
      r.heap_problem = heap_problem(r.fit, z.dmean);
      if (r.heap_problem.empty()) r.heap_problem = runout_problem(r.fit, lx, 0.5 * bed.free_surface_z_m);
    }
    r.steps += sys.steps();
    r.bodies_final = sys.n_bodies();
    r.spheres_final = sys.n_spheres();
    r.picture = surface_spheres(sys);
  } else {
    // Funnel.
    System sys(system_options(s, dt, threads));
    const auto cls = used_size_classes(s.sand);
    double dmax = 0.0;
    for (const auto& c : cls) dmax = std::max(dmax, c.d_max_m);
    const double R = o.base_radius_m;
    const double r_o = o.orifice_radius_m > 0.0 ? o.orifice_radius_m : 1.5 * dmax;
    const double h_o = o.orifice_height_m > 0.0 ? o.orifice_height_m : R + 2.0 * dmax;
    // Poured solid volume: pour_excess x a 45-degree cone on the base at solid fraction 0.6.
    Scenario sc = s;
    sc.bed.assumed_packing = 1.0;
    sc.bed.box_x_m = sc.bed.box_y_m = 1.0;
    sc.bed.bed_depth_m = o.pour_excess * 0.6 * kPi * R * R * R / 3.0;
    std::vector<BodyState> bodies = sample_bodies(sc, seed);
    r.bodies_initial = bodies.size();
    Walls& w = sys.walls();
    w.floor = true;
    w.sides = false;
    w.floor_radius = R;
    w.floor_cx = w.floor_cy = 0.0;
    std::mt19937_64 rng(seed ^ 0x5bd1e995ULL);
    std::uniform_real_distribution<double> u01(0.0, 1.0);
    const double v0 = 1.0;  // entry speed through the orifice [m/s]
    auto bounding = [&](int shape, double d) { return clump_template(static_cast<ParticleShape>(shape)).bounding_radius * d; };
    std::size_t next = 0;
    const double t0 = sys.time();
    double t_pour_end = o.pour_time_s;
    auto insert = [&](double t) {
      while (next < bodies.size() && t >= o.pour_time_s * static_cast<double>(next) / bodies.size()) {
        const BodyState& b = bodies[next];
        const double rb = bounding(b.shape, b.diameter);
        bool placed = false;
        for (int attempt = 0; attempt < 20 && !placed; ++attempt) {
          const double rr = std::max(0.0, r_o - rb) * std::sqrt(u01(rng)), ph = 2.0 * kPi * u01(rng);
          const Vec3 p(rr * std::cos(ph), rr * std::sin(ph), h_o);
          bool ok = true;
          for (std::size_t k = 0; k < sys.n_bodies() && ok; ++k) {
            const Vec3 q = sys.body_position(k);
            if (q.z() < h_o - 2.0 * dmax) continue;
            const double rk = bounding(sys.body_shape(k), sys.body_diameter(k));
            if ((q - p).squaredNorm() < (rb + rk) * (rb + rk)) ok = false;
          }
          if (!ok) continue;
          sys.add_body(clump_template(static_cast<ParticleShape>(b.shape)), b.diameter, p, b.orientation,
                       Vec3(0, 0, -v0));
          placed = true;
        }
        if (!placed) return false;  // the orifice is crowded: try again after the next block
        ++next;
      }
      if (next == bodies.size() && t_pour_end > t) t_pour_end = t;
      return next == bodies.size();
    };
    insert(0.0);
    // The pour may fall behind its schedule when the orifice is crowded; the rest time counts from its end.
    run_until_still(
        sys, s.bed, o.pour_time_s, -2.0 * dmax, 20, [&](double t) { return insert(t); }, progress, 0.0, 1.0,
        "funnel");
    r.sim_time_s = sys.time() - t0;
    (void)t_pour_end;
    const Sizes z = sizes_of(sys);
    const auto sp = surface_spheres(sys);
    const auto prof = profile_radial(sp, 0.0, 0.0, R, o.bin_dmean * z.dmean);
    r.fit = fit_surface_slope(prof, o.wall_margin_dmean * z.dmean, R - o.toe_margin_dmean * z.dmean,
                              o.min_top_dmean * z.dmean);
    r.heap_problem = heap_problem(r.fit, z.dmean);
    r.steps = sys.steps();
    r.bodies_final = sys.n_bodies();
    r.spheres_final = sys.n_spheres();
    r.picture = sp;
    for (auto& p : r.picture) p.centre.x() += R;  // picture x in [0, 2R], axis at R
    r.axis_x_m = R;
    r.domain_x_m = 2.0 * R;
    r.domain_z_m = std::max(top_of(sys), R * std::tan(40.0 * kPi / 180.0));
  }
  r.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return r;
}

std::string bulk_test_svg(const BulkTestResult& r, const std::string& title) {
  const double W = 800.0, margin = 20.0, caption = 40.0;
  const double sx = (W - 2 * margin) / std::max(r.domain_x_m, 1e-9);
  const double H = r.domain_z_m * sx + 2 * margin + caption;
  auto X = [&](double x) { return margin + x * sx; };
  auto Z = [&](double z) { return H - caption - margin - z * sx; };
  std::ostringstream o;
  o << std::setprecision(5);
  o << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << W << "\" height=\"" << H << "\" viewBox=\"0 0 " << W
    << " " << H << "\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  o << "<line x1=\"" << X(0) << "\" y1=\"" << Z(0) << "\" x2=\"" << X(r.domain_x_m) << "\" y2=\"" << Z(0)
    << "\" stroke=\"black\" stroke-width=\"2\"/>\n<g fill=\"#c8b27a\" fill-opacity=\"0.5\" stroke=\"#6b5a2e\" "
       "stroke-width=\"0.5\">\n";
  // Back to front is not needed for a silhouette: every sphere is drawn, the heap's outline is their envelope.
  for (const auto& p : r.picture) {
    if (p.centre.z() < -p.radius) continue;
    o << "<circle cx=\"" << X(p.centre.x()) << "\" cy=\"" << Z(p.centre.z()) << "\" r=\"" << p.radius * sx << "\"/>\n";
  }
  o << "</g>\n";
  const bool radial = r.method == BulkMethod::kFunnel;
  if (r.fit.n > 0) {
    for (int side : {1, -1}) {
      if (!radial && side < 0) continue;
      auto px = [&](double s) { return radial ? r.axis_x_m + side * s : s; };
      for (std::size_t k = 0; k < r.fit.profile.size(); ++k) {
        const ProfileBin& b = r.fit.profile[k];
        if (!std::isfinite(b.top)) continue;
        o << "<circle cx=\"" << X(px(b.s)) << "\" cy=\"" << Z(b.top) << "\" r=\"3\" fill=\""
          << (r.fit.used[k] ? "#c0392b" : "#999999") << "\"/>\n";
      }
      o << "<line x1=\"" << X(px(r.fit.s_lo)) << "\" y1=\"" << Z(r.fit.intercept + r.fit.slope * r.fit.s_lo)
        << "\" x2=\"" << X(px(r.fit.s_hi)) << "\" y2=\"" << Z(r.fit.intercept + r.fit.slope * r.fit.s_hi)
        << "\" stroke=\"#1f4e9c\" stroke-width=\"2.5\"/>\n";
    }
  }
  o << "<text x=\"" << margin << "\" y=\"" << H - 14 << "\" font-family=\"sans-serif\" font-size=\"14\">" << title;
  if (r.fit.n > 0)
    o << ": angle " << std::fixed << std::setprecision(2) << r.fit.angle_deg << " \u00b1 " << r.fit.angle_se_deg
      << " deg (fit over " << r.fit.n << " bins, red)";
  o << "</text>\n</svg>\n";
  return o.str();
}

}  // namespace terrafit::dem
