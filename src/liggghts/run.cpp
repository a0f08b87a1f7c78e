// Run directories: writing (deck, meshes, scenario, job script), running LIGGGHTS as a child process, and
// reading the outputs back into a terrafit curve.
#include "terrafit/liggghts/run.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "terrafit/dem/scenario.h"
#include "terrafit/error.h"
#include "terrafit/geometry/foot_json.h"
#include "terrafit/io/csv.h"
#include "terrafit/io/number_format.h"

extern char** environ;

namespace terrafit::liggghts {
namespace fs = std::filesystem;

namespace {

std::string path_in(const std::string& dir, const char* name) { return (fs::path(dir) / name).string(); }

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    out.push_back(line);
  }
  return out;
}

std::string read_required(const std::string& dir, const char* name, const std::string& expected) {
  const std::string p = path_in(dir, name);
  if (!fs::is_regular_file(p)) throw InputError(p + ": missing: expected " + expected);
  return io::read_file(p);
}

bool parse_double(const std::string& s, double* v) {
  try {
    std::size_t used = 0;
    *v = std::stod(s, &used);
    return used == s.size() && std::isfinite(*v);
  } catch (const std::exception&) {
    return false;
  }
}

struct Facts {
  std::map<std::string, std::string> values;  // last value of each key
  std::string status;                          // last "status ..." line's text
};

Facts read_facts(const std::string& dir) {
  const std::string p = path_in(dir, kFactsFile);
  const std::string text = read_required(dir, kFactsFile, "the \"key value\" lines a terrafit LIGGGHTS deck prints (is " +
                                                             dir + " a terrafit LIGGGHTS run directory?)");
  Facts f;
  for (const std::string& line : lines_of(text)) {
    if (line.empty()) continue;
    const std::size_t sp = line.find(' ');
    const std::string key = line.substr(0, sp), value = sp == std::string::npos ? "" : line.substr(sp + 1);
    if (key == "status")
      f.status = value;
    else
      f.values[key] = value;
  }
  if (f.status.empty()) throw InputError(p + ": no 'status' line: expected a file the terrafit LIGGGHTS deck wrote");
  if (f.status != "complete")
    throw InputError(p + ": the LIGGGHTS run did not finish: status '" + f.status + "' (expected 'complete')");
  return f;
}

double fact(const Facts& f, const std::string& dir, const std::string& key) {
  const auto it = f.values.find(key);
  double v = 0.0;
  if (it == f.values.end() || !parse_double(it->second, &v))
    throw InputError(path_in(dir, kFactsFile) + ": expected a number for '" + key + "', found " +
                     (it == f.values.end() ? std::string("no such line") : "'" + it->second + "'"));
  return v;
}

struct LogFacts {
  std::string version;
  int ranks = 0;
  double loop_seconds = 0.0, total_seconds = 0.0;
  std::string last_error;
};

LogFacts read_log(const std::string& dir) {
  const std::string p = path_in(dir, kLogFile);
  const std::string text = read_required(dir, kLogFile, "the LIGGGHTS log (liggghts -log " + std::string(kLogFile) + ")");
  LogFacts l;
  for (const std::string& line : lines_of(text)) {
    if (line.rfind("LIGGGHTS (Version ", 0) == 0) {
      const std::size_t a = std::string("LIGGGHTS (Version ").size(), b = line.find_first_of(",)", a);
      l.version = line.substr(a, b == std::string::npos ? std::string::npos : b - a);
    } else if (line.rfind("Loop time of ", 0) == 0) {
      std::istringstream in(line.substr(13));
      double t = 0.0;
      std::string on;
      int n = 0;
      if (in >> t >> on >> n) {
        l.loop_seconds += t;
        l.ranks = n;
      }
    } else if (line.rfind("Total wall time: ", 0) == 0) {
      int h = 0, m = 0, s = 0;
      if (std::sscanf(line.c_str() + 17, "%d:%d:%d", &h, &m, &s) == 3) l.total_seconds = 3600.0 * h + 60.0 * m + s;
    } else if (line.find("ERROR") != std::string::npos) {
      l.last_error = line;
    }
  }
  if (l.version.empty())
    throw InputError(p + ": no 'LIGGGHTS (Version ...)' line: expected a LIGGGHTS log");
  return l;
}

}  // namespace

Curve sample_force_trace(const std::vector<double>& depth, const std::vector<double>& force,
                         const dem::IntrusionOptions& io_, const geometry::Foot& foot) {
  const std::size_t n = static_cast<std::size_t>(std::floor(io_.max_depth_m / io_.depth_step_m + 1e-9));
  std::vector<double> sum(n, 0.0);
  std::vector<std::size_t> cnt(n, 0);
  for (std::size_t r = 0; r < depth.size() && r < force.size(); ++r) {
    // Samples j whose window (dk - window, dk] holds this depth: dk in [depth, depth + window).
    const double q = depth[r];
    const long lo = static_cast<long>(std::ceil(q / io_.depth_step_m - 1e-9)) - 1;
    for (long j = std::max(0L, lo); j < static_cast<long>(n); ++j) {
      const double dk = (j + 1) * io_.depth_step_m;
      if (dk - io_.average_window_m >= q) break;
      if (q > dk) continue;
      sum[j] += force[r];
      ++cnt[j];
    }
  }
  Curve c;
  for (std::size_t j = 0; j < n; ++j) {
    if (cnt[j] == 0) continue;
    const double dk = (j + 1) * io_.depth_step_m, f = sum[j] / static_cast<double>(cnt[j]);
    const double a = foot.cross_section_m2(dk);
    c.depth_m.push_back(dk);
    c.force_N.push_back(f);
    c.pressure_Pa.push_back(a > 0.0 ? f / a : 0.0);
  }
  return c;
}

std::string slurm_script(const dem::Scenario& s, const Deck& deck, const RunOptions& o) {
  double hours = o.job_hours;
  if (!(hours > 0.0)) {
    const dem::RunEstimate e = dem::estimate_run(s);
    const int parallel = s.shape == dem::ShapeMix::kSpheres ? o.ranks : 1;
    hours = std::max(0.5, 3.0 * e.hours / parallel);
  }
  const long minutes = static_cast<long>(std::ceil(hours * 60.0));
  char t[32];
  std::snprintf(t, sizeof t, "%ld:%02ld:00", minutes / 60, minutes % 60);
  std::ostringstream x;
  x << "#!/bin/bash\n"
    << "# terrafit LIGGGHTS run: " << s.intrusion.foot << " foot into " << s.sand.name << " (" << to_string(s.shape)
    << ", seed " << s.bed.seed << "), time step " << io::number::significant(deck.dt_s, 6) << " s.\n"
    << "# Submit from this folder: sbatch " << kJobFile << "; afterwards: terrafit ingest <this folder>\n"
    << "#SBATCH --job-name=terrafit-" << s.intrusion.foot << "\n"
    << "#SBATCH --ntasks=" << o.ranks << "\n"
    << "#SBATCH --time=" << t << "\n"
    << "#SBATCH --output=slurm-%j.out\n"
    << "# Load LIGGGHTS and MPI the way your site provides them (e.g. `module load liggghts`) before submitting,\n"
    << "# or add the line here.\n"
    << "set -e\ncd \"${SLURM_SUBMIT_DIR:-$(dirname \"$0\")}\"\n"
    << "if command -v srun >/dev/null 2>&1 && [ -n \"${SLURM_JOB_ID:-}\" ]; then\n"
    << "  srun " << o.liggghts << " -in " << kDeckFile << " -log " << kLogFile << "\n"
    << "else\n"
    << "  mpirun -np " << o.ranks << " " << o.liggghts << " -in " << kDeckFile << " -log " << kLogFile << "\n"
    << "fi\n";
  return x.str();
}

void write_run_dir(const std::string& dir, const dem::Scenario& s, const Deck& deck, const RunOptions& o) {
  std::error_code ec;
  if (fs::exists(dir)) {
    if (!fs::is_directory(dir)) throw InputError(dir + ": exists and is not a folder: expected a new run folder");
    if (!fs::is_empty(dir)) throw InputError(dir + ": folder is not empty: expected a new (or empty) run folder");
  } else if (!fs::create_directories(dir, ec) || ec) {
    throw InputError(dir + ": cannot create the run folder: " + ec.message());
  }
  io::write_file_atomic(path_in(dir, kDeckFile), deck.input);
  for (const DeckFile& f : deck.files) io::write_file_atomic(path_in(dir, f.name.c_str()), f.content);
  io::write_file_atomic(path_in(dir, kScenarioFile), dem::scenario_to_json_text(s));
  io::write_file_atomic(path_in(dir, kJobFile), slurm_script(s, deck, o));
  fs::permissions(path_in(dir, kJobFile), fs::perms::owner_exec | fs::perms::group_exec, fs::perm_options::add, ec);
}

RunResult ingest_run_dir(const std::string& dir) {
  if (!fs::is_directory(dir)) throw InputError(dir + ": not a folder: expected a LIGGGHTS run folder");
  const std::string scen_path = path_in(dir, kScenarioFile);
  const dem::Scenario s = dem::scenario_from_json_text(
      read_required(dir, kScenarioFile, "the scenario the deck was rendered from"), scen_path);
  const Facts facts = read_facts(dir);
  const LogFacts log = read_log(dir);

  // force.txt: fix ave/time output, "# ..." header lines then "step depth_m force_N".
  const std::string force_path = path_in(dir, kForceFile);
  const std::string text = read_required(dir, kForceFile, "the foot force the deck writes (fix ave/time)");
  std::vector<double> depth, force;
  long line_no = 0;
  for (const std::string& line : lines_of(text)) {
    ++line_no;
    if (line.empty() || line[0] == '#') continue;
    std::istringstream in(line);
    std::string a, b, c, extra;
    double step = 0.0, dq = 0.0, fq = 0.0;
    if (!(in >> a >> b >> c) || (in >> extra) || !parse_double(a, &step) || !parse_double(b, &dq) || !parse_double(c, &fq))
      throw InputError(force_path + ":" + std::to_string(line_no) +
                       ": expected 3 numbers (step, depth [m], foot force [N]), found '" + line + "'");
    if (!depth.empty() && !(dq > depth.back()))
      throw InputError(force_path + ":" + std::to_string(line_no) + ": depth " + io::number::significant(dq, 9) +
                       " m does not increase (previous row " + io::number::significant(depth.back(), 9) + " m)");
    depth.push_back(dq);
    force.push_back(fq);
  }
  if (depth.empty()) throw InputError(force_path + ": no data rows: expected the foot force rows of the intrusion");
  const dem::IntrusionOptions& io_ = s.intrusion;
  const std::size_t n_samples = static_cast<std::size_t>(std::floor(io_.max_depth_m / io_.depth_step_m + 1e-9));
  const double end_depth = static_cast<double>(n_samples) * io_.depth_step_m;
  if (depth.back() < end_depth - 1e-9)
    throw InputError(force_path + ": rows end at depth " + io::number::significant(depth.back(), 6) +
                     " m: expected them to reach intrusion.max_depth_m's last sample, " +
                     io::number::significant(end_depth, 6) + " m (a run cut short?)");

  const geometry::Foot foot = io_.solid();
  RunResult r;
  r.curve = sample_force_trace(depth, force, io_, foot);
  r.dt_s = fact(facts, dir, "dt_s");
  r.free_surface_z_m = fact(facts, dir, "free_surface_z_m");
  r.foot_start_z_m = fact(facts, dir, "foot_start_z_m");
  r.n_bodies = static_cast<std::size_t>(fact(facts, dir, "bodies"));
  r.n_spheres = static_cast<std::size_t>(fact(facts, dir, "spheres"));
  r.steps = static_cast<std::size_t>(fact(facts, dir, "total_steps"));
  r.intrusion_steps = static_cast<std::size_t>(fact(facts, dir, "intrusion_steps"));
  const double d_mean = fact(facts, dir, "mean_diameter_m");
  r.liggghts_version = log.version;
  r.ranks = log.ranks;
  r.loop_seconds = log.loop_seconds;
  r.wall_seconds = log.total_seconds;

  // Quasi-static check as the thin DEM's (dem::IntrusionOptions::inertial_number_limit).
  const double width = std::min(foot.extent_x_m(), foot.extent_y_m());
  for (std::size_t j = 0; j < r.curve.size(); ++j) {
    const double dk = r.curve.depth_m[j], f = r.curve.force_N[j], a = foot.cross_section_m2(dk);
    if (f > 0.0 && a > 0.0 && dk >= d_mean)
      r.max_inertial_number = std::max(r.max_inertial_number,
                                       io_.speed_m_per_s / width * d_mean * std::sqrt(s.sand.particle.density_kg_m3 / (f / a)));
  }
  r.quasi_static = r.max_inertial_number <= io_.inertial_number_limit;
  if (r.curve.size() < 3)
    throw InputError(force_path + ": only " + std::to_string(r.curve.size()) +
                     " depth samples: expected at least 3 (intrusion.max_depth_m / depth_step_m)");

  CurveMetadata& m = r.curve.meta;
  m.foot = foot.name();
  m.medium = s.sand.name;
  m.source = CurveMetadata::kSourceDem;
  m.speed_m_per_s = io_.speed_m_per_s;
  m.extra["engine"] = "liggghts";
  m.extra["liggghts_version"] = log.version;
  m.extra["ranks"] = std::to_string(log.ranks);
  m.extra["shape_mix"] = std::string(to_string(s.shape));
  m.extra["compacted"] = s.bed.compacted ? "true" : "false";
  m.extra["seed"] = std::to_string(s.bed.seed);
  if (io_.foot_geometry)
    geometry::foot_to_metadata(*io_.foot_geometry, &m);
  else
    m.extra["foot_scale"] = io::number::significant(io_.foot_scale, 6);
  m.extra["size_scale"] = io::number::significant(s.sand.size_scale, 6);
  m.extra["particles"] = std::to_string(r.n_bodies);
  m.extra["dt_s"] = io::number::significant(r.dt_s, 6);
  m.extra["max_inertial_number"] = io::number::significant(r.max_inertial_number, 6);
  m.extra["quasi_static"] = r.quasi_static ? "true" : "false";
  m.extra["version"] = std::string(dem::dem_version());
  r.curve.validate("LIGGGHTS curve");

  nlohmann::json j = nlohmann::json::parse(dem::scenario_to_json_text(s));
  j["run"] = {{"engine", "liggghts"},
              {"liggghts_version", log.version},
              {"version", std::string(dem::dem_version())},
              {"ranks", log.ranks},
              {"seed", s.bed.seed},
              {"dt_s", r.dt_s},
              {"skin_m", fact(facts, dir, "skin_m")},
              {"bodies", r.n_bodies},
              {"spheres", r.n_spheres},
              {"bed_mass_kg", fact(facts, dir, "mass_kg")},
              {"free_surface_z_m", r.free_surface_z_m},
              {"foot_start_z_m", r.foot_start_z_m},
              {"bed_compacted", s.bed.compacted},
              {"max_inertial_number", r.max_inertial_number},
              {"quasi_static", r.quasi_static},
              {"steps", r.steps},
              {"intrusion_steps", r.intrusion_steps},
              {"wall_seconds", r.wall_seconds},
              {"liggghts_loop_seconds", r.loop_seconds},
              {"run_dir", fs::absolute(dir).lexically_normal().string()}};
  r.scenario_json = j.dump(2) + "\n";
  return r;
}

RunResult run_liggghts(const std::string& dir, const RunOptions& o) {
  if (o.ranks < 1) throw InputError("LIGGGHTS run: ranks must be >= 1, got " + std::to_string(o.ranks));
  if (!fs::is_regular_file(path_in(dir, kDeckFile)))
    throw InputError(path_in(dir, kDeckFile) + ": missing: expected a rendered deck (write_run_dir)");
  std::vector<std::string> args;
  if (o.ranks > 1) args = {o.mpirun, "-np", std::to_string(o.ranks)};
  for (const char* a : {"-in", kDeckFile, "-log", kLogFile}) args.emplace_back(a);
  args.insert(args.begin() + (o.ranks > 1 ? 3 : 0), o.liggghts);
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  // Open MPI refuses to start as root unless told; a container's root user is the common case.
  std::vector<std::string> env_store;
  for (char** e = environ; e && *e; ++e) env_store.emplace_back(*e);
  if (geteuid() == 0 && o.ranks > 1) {
    env_store.emplace_back("OMPI_ALLOW_RUN_AS_ROOT=1");
    env_store.emplace_back("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1");
  }
  std::vector<char*> envp;
  for (auto& e : env_store) envp.push_back(e.data());
  envp.push_back(nullptr);

  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  const std::string abs_dir = fs::absolute(dir).string();
  posix_spawn_file_actions_addchdir_np(&fa, abs_dir.c_str());
  posix_spawn_file_actions_addopen(&fa, 1, "stdout.txt", O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&fa, 1, 2);
  pid_t pid = 0;
  const auto t0 = std::chrono::steady_clock::now();
  const int rc = posix_spawnp(&pid, argv[0], &fa, nullptr, argv.data(), envp.data());
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0)
    throw InputError(std::string("cannot start '") + argv[0] + "': " + std::strerror(rc) +
                     " (is LIGGGHTS installed and on PATH? --export writes the run folder to run elsewhere)");
  int status = 0;
  while (waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) throw SolverError(std::string("waiting for LIGGGHTS failed: ") + std::strerror(errno));
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const bool ok = WIFEXITED(status) && WEXITSTATUS(status) == 0;
  // A phase the deck could not complete (bed not settled, ...) prints its reason and quits (exit code 1).
  const std::string facts_path = path_in(dir, kFactsFile);
  if (fs::is_regular_file(facts_path)) {
    std::string last;
    for (const std::string& line : lines_of(io::read_file(facts_path)))
      if (line.rfind("status ", 0) == 0) last = line.substr(7);
    if (!last.empty() && last != "started" && last != "complete")
      throw SolverError("LIGGGHTS stopped the run: " + last + " (see " + path_in(dir, kLogFile) + ")");
  }
  if (!ok) {
    std::string why = WIFEXITED(status) ? "exit code " + std::to_string(WEXITSTATUS(status)) : "killed by a signal";
    try {
      const LogFacts l = read_log(dir);
      if (!l.last_error.empty()) why += ": " + l.last_error;
    } catch (const InputError&) {
    }
    throw SolverError("LIGGGHTS failed (" + why + "); see " + path_in(dir, kLogFile) + " and " + path_in(dir, "stdout.txt"));
  }
  RunResult r;
  try {
    r = ingest_run_dir(dir);
  } catch (const InputError& e) {
    throw SolverError(std::string("LIGGGHTS run gave no usable curve: ") + e.what());
  }
  r.wall_seconds = wall;
  nlohmann::json j = nlohmann::json::parse(r.scenario_json);
  j["run"]["wall_seconds"] = wall;
  r.scenario_json = j.dump(2) + "\n";
  r.curve.meta.extra["wall_seconds"] = io::number::significant(wall, 6);
  return r;
}

}  // namespace terrafit::liggghts
