// terrafit tables: fit every bundled curve <foot>_quartz-sand-<N>.csv in a folder and print the analogues of
// the seed paper's Tables 4, 5 and 6 beside the published values (Han et al., Energies 2020, 13, 1867).
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <regex>
#include <sstream>

#include "command.h"
#include "read_flags.h"
#include "terrafit/calibration/fit.h"
#include "terrafit/error.h"
#include "terrafit/io/csv.h"
#include "terrafit/io/number_format.h"
#include "terrafit/io/output_set.h"
#include "terrafit/models/han2020.h"

namespace {

namespace fs = std::filesystem;
namespace tc = terrafit::calibration;
namespace geo = terrafit::geometry;
namespace han = terrafit::models::han2020;

struct TablesArgs {
  std::string dir = "test_data/han2020";
  std::string json;
  terrafit::cli::FootFlags foot;  // --foot-scale (and the deprecated --scale) only: the feet come by file name
  terrafit::io::ReadOptions read;
};

int run_tables(const TablesArgs& a) {
  fs::path dir(a.dir);
  if (fs::is_directory(dir / "han2020")) dir /= "han2020";
  if (!fs::is_directory(dir)) throw terrafit::InputError(a.dir + ": not a folder");
  const double scale = a.foot.scale() > 0 ? a.foot.scale() : 1.0;
  terrafit::io::OutputSet outputs;  // checked before the fits (docs/robustness.md)
  outputs.add_file(a.json, "--json");
  // A batch: each bad file is reported on its own line and skipped; the others are fitted; exit 2 at the end.
  nlohmann::json skipped = nlohmann::json::array();
  auto skip = [&skipped](const fs::path& p, const std::string& why) {
    std::cerr << "terrafit: error: " << why << "\n";
    skipped.push_back({{"file", p.string()}, {"error", why}});
  };
  const std::regex pattern(R"(([a-z]+)_quartz-sand-([0-9]+)\.csv)");
  struct Entry {
    geo::FootShape shape;
    int sand;
    fs::path path;
  };
  std::vector<Entry> entries;
  for (const auto& de : fs::directory_iterator(dir)) {
    std::smatch m;
    const std::string name = de.path().filename().string();
    if (!std::regex_match(name, m, pattern)) continue;
    try {
      if (m[2].str().size() > 3) throw terrafit::InputError(de.path().string(), 0, "", "sand number too large");
      entries.push_back({geo::foot_shape_from_string(m[1].str()), std::stoi(m[2].str()), de.path()});
    } catch (const terrafit::InputError& e) {
      skip(de.path(), de.path().string() + ": file name: " + e.what());
    }
  }
  if (entries.empty() && skipped.empty())
    throw terrafit::InputError(dir.string() + ": no <foot>_quartz-sand-<N>.csv curves found");
  std::sort(entries.begin(), entries.end(), [](const Entry& l, const Entry& r) {
    return std::tie(l.shape, l.sand) < std::tie(r.shape, r.sand);
  });
  bool all_usable = true;
  nlohmann::json out = nlohmann::json::array();
  std::ostringstream t4, t6;
  t4 << "Table 4 analogue: P = K Z^n fitted to mean curve / exact A(Z) (K in MPa m^-n; +/- = standard error)\n";
  t4 << "foot             sand  K (ours)              n (ours)            R2 (ours) | K paper   n paper   R2 paper\n";
  t6 << "Table 6 analogue: revised force model, Z_t = thickness (K' = a K in MPa m^(2-b-n), K'' = K A in MPa m^(2-n))\n";
  t6 << "foot             sand  K' (ours)   K'' (ours)  n (ours)  R2     | K' paper   K'' paper\n";
  for (const auto& e : entries) {
    terrafit::Recording rec;
    try {
      rec = terrafit::io::read_curve_csv(e.path.string(), a.read);
    } catch (const terrafit::InputError& x) {
      skip(e.path, x.what());
      continue;
    }
    const geo::Foot foot = geo::Foot::paper(e.shape, scale);
    const tc::FitResult ps = tc::fit_pressure_sinkage(rec.combined, foot);
    const tc::FitResult rv = tc::fit_revised(rec.combined, foot);
    all_usable = all_usable && ps.usable() && rv.usable();
    const auto p4 = han::table4(e.shape, e.sand);
    const std::string fname = std::string(geo::to_string(e.shape));
    char line[256];
    std::snprintf(line, sizeof line, "%-16s %4d  %.5f +/- %.5f  %.5f +/- %.5f  %.5f  ", fname.c_str(), e.sand,
                  ps.value("K") * 1e-6, ps.param("K").stderr_ * 1e-6, ps.value("n"), ps.param("n").stderr_,
                  ps.statistics.r2);
    t4 << line << (ps.usable() ? " " : "!") << "| ";
    if (p4)
      t4 << terrafit::io::number::fixed(p4->K_MPa, 5) << "   " << terrafit::io::number::fixed(p4->n, 5)
         << "   " << terrafit::io::number::fixed(p4->r2, 5);
    else t4 << "-";
    t4 << "\n";
    const double K = rv.value("K"), n = rv.value("n");
    double kp = std::nan(""), kpp = K * foot.full_area_m2(), kp_paper = std::nan(""), kpp_paper = std::nan("");
    if (foot.variable_area()) {
      kp = rv.value("a") * K;
      kpp = K * rv.value("a") * std::pow(rv.value("Z_t"), rv.value("b"));
    }
    if (p4) {
      const auto p5 = han::table5(e.shape);
      if (p5) kp_paper = p5->a * p4->K_MPa * 1e6;
      kpp_paper = p4->K_MPa * 1e6 * foot.full_area_m2();
    }
    std::snprintf(line, sizeof line, "%-16s %4d  %-10s  %-10s  %.5f   %.4f%s | %-10s %-10s\n", fname.c_str(),
                  e.sand, std::isnan(kp) ? "-" : terrafit::io::number::fixed(kp * 1e-6, 5).c_str(),
                  terrafit::io::number::fixed(kpp * 1e-6, 5).c_str(), n, rv.statistics.r2,
                  rv.usable() ? " " : "!",
                  std::isnan(kp_paper) ? "-" : terrafit::io::number::fixed(kp_paper * 1e-6, 5).c_str(),
                  std::isnan(kpp_paper) ? "-" : terrafit::io::number::fixed(kpp_paper * 1e-6, 5).c_str());
    t6 << line;
    out.push_back({{"file", e.path.string()}, {"foot", fname}, {"sand", e.sand}, {"pressure_sinkage", ps.to_json()},
                   {"revised", rv.to_json()}});
  }
  std::ostringstream t5;
  t5 << "Table 5 analogue: A = a Z^b fitted (least squares in A) to the exact A(Z) on (0, 35 mm]\n";
  t5 << "foot             a (ours)            b (ours)            R2 (ours) | a paper  b paper  R2 paper\n";
  for (const auto& row : han::kTable5) {
    const geo::Foot foot = geo::Foot::paper(row.foot, scale);
    const tc::FitResult af = tc::fit_area_law(foot, 200);
    all_usable = all_usable && af.usable();
    char line[256];
    std::snprintf(line, sizeof line, "%-16s %.4f +/- %.4f   %.4f +/- %.4f   %.4f    | %.4f   %.4f   %.4f\n",
                  foot.name().c_str(), af.value("a"), af.param("a").stderr_, af.value("b"), af.param("b").stderr_,
                  af.statistics.r2, row.a, row.b, row.r2);
    t5 << line;
    out.push_back({{"foot", foot.name()}, {"area_law", af.to_json()}});
  }
  std::cout << t4.str() << "\n" << t5.str() << "\n" << t6.str();
  std::cout << "\nCurves: " << dir.string()
            << " (reconstructed from Table 4, not measured; see test_data/README.md). '!' marks a fit that is not "
               "usable.\nTable 5 differs from the paper because the paper fitted differently (docs/models.md).\n";
  if (!skipped.empty())
    std::cout << "Skipped " << skipped.size() << " bad file(s) (listed above on stderr" << (a.json.empty() ? "" : " and in the JSON")
              << ").\n";
  if (!a.json.empty()) {
    // The fits of the good files, and the bad files with their errors, so an unattended batch loses no work and
    // says what is missing.
    const nlohmann::json doc = skipped.empty() ? out : nlohmann::json{{"fits", out}, {"skipped", skipped}};
    outputs.stage(a.json, terrafit::cli::json_text(doc));
    outputs.commit();
  }
  if (!skipped.empty()) return terrafit::cli::kExitInput;
  return all_usable ? terrafit::cli::kExitOk : terrafit::cli::kExitSolver;
}

const bool registered = terrafit::cli::register_command(
    "tables", "Fit every bundled curve and print the paper's Table 4/5/6 analogues beside the published values",
    [](CLI::App& sub) {
      auto a = std::make_shared<TablesArgs>();
      sub.add_option("dir", a->dir, "folder with <foot>_quartz-sand-<N>.csv (or its parent)")->capture_default_str();
      sub.add_option("--json", a->json, "also write every fit as JSON (atomically)");
      terrafit::cli::add_foot_flags(sub, a->foot,
                                    {.foot_default = "",
                                     .scale_default = "default 1; the feet are the paper's, named by the files",
                                     .scale_alias = true,
                                     .shape_only = true});
      terrafit::cli::add_read_flags(sub, a->read);
      sub.footer("Example:\n  terrafit tables test_data\nExit codes: 0 all fits usable, 1 some fit not usable, "
                 "2 bad input.");
      return terrafit::cli::Runner([a] { return run_tables(*a); });
    });

}  // namespace
