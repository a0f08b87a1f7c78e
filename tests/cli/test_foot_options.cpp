// The foot options every command that takes a foot shares (tools/terrafit/read_flags.h, docs/cli.md "The
// foot"): a foot given by its dimensions, by a JSON file or as the paper's foot at --foot-scale; the deprecated
// --scale; the conflicts (exit 2, one line); and Bekker across plates from their diameters.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <numbers>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cli_run.h"
#include "terrafit/calibration/fit.h"
#include "terrafit/geometry/foot.h"
#include "terrafit/geometry/foot_json.h"
#include "terrafit/io/csv.h"

namespace fs = std::filesystem;
namespace geo = terrafit::geometry;
using terrafit::test::CliRun;

namespace {

constexpr double kPi = std::numbers::pi;

fs::path tmp(const std::string& name) {
  const fs::path p = terrafit::test::scratch("foot_cli", name);
  fs::remove_all(p);
  return p;
}
CliRun run(const std::string& args) { return terrafit::test::run_cli("foot_cli", args); }
bool one_line(const std::string& err) { return !err.empty() && err.find('\n') == err.size() - 1; }
std::string exact(double v) {
  std::ostringstream s;
  s.precision(17);
  s << v;
  return s.str();
}

// A force-depth curve F = K A Z^n for a foot of sole area `area` (no metadata), with a small deterministic wobble.
fs::path force_curve(const std::string& name, double area) {
  const fs::path p = tmp(name);
  std::ofstream out(p);
  out << "depth_m,force_N\n";
  for (int i = 1; i <= 60; ++i) {
    const double z = 0.0005 * i;
    out << exact(z) << "," << exact(3.0e5 * std::pow(z, 1.2) * area * (1.0 + 0.01 * ((i % 3) - 1))) << "\n";
  }
  return p;
}

terrafit::calibration::FitResult fit_json(const fs::path& json) {
  return terrafit::calibration::FitResult::from_json(nlohmann::json::parse(terrafit::io::read_file(json.string())));
}

// `fit` with these foot options; the foot its result records (context.foot).
geo::Foot fitted_foot(const std::string& foot_options) {
  const fs::path in = force_curve("shape.csv", 0.005), json = tmp("shape.json");
  const CliRun r = run("fit " + in.string() + " --model pressure-sinkage " + foot_options + " --json " + json.string());
  EXPECT_EQ(r.code, 0) << foot_options << ": " << r.err;
  return geo::foot_from_json(fit_json(json).context.at("foot"), "context.foot");
}

}  // namespace

TEST(FootOptions, EachDimensionFormGivesTheFootItNames) {
  const geo::Foot c = fitted_foot("--foot circular --diameter 0.08");
  EXPECT_EQ(c.shape, geo::FootShape::kCircular);
  EXPECT_DOUBLE_EQ(c.radius_m, 0.04);
  EXPECT_DOUBLE_EQ(c.full_area_m2(), kPi * 0.04 * 0.04);
  EXPECT_DOUBLE_EQ(c.thickness_m, geo::kPaperThickness_m);  // a flat foot's default thickness
  EXPECT_DOUBLE_EQ(fitted_foot("--foot circular --radius 0.04 --height 0.01").full_area_m2(), kPi * 0.04 * 0.04);

  const geo::Foot r = fitted_foot("--foot rectangular --length 0.1 --width 0.05 --height 0.02");
  EXPECT_EQ(r.shape, geo::FootShape::kRectangular);
  EXPECT_DOUBLE_EQ(r.full_area_m2(), 0.1 * 0.05);
  EXPECT_DOUBLE_EQ(r.thickness_m, 0.02);

  // Spherical cap, sphere radius R, height h: footprint radius^2 = h (2R - h).
  const geo::Foot h = fitted_foot("--foot hemispherical --radius 0.05 --height 0.02");
  EXPECT_EQ(h.shape, geo::FootShape::kHemispherical);
  EXPECT_DOUBLE_EQ(h.full_area_m2(), kPi * 0.02 * (2 * 0.05 - 0.02));
  EXPECT_DOUBLE_EQ(h.plantar_area_m2(), 2 * kPi * 0.05 * 0.02);

  // Cylinder segment, radius r, height h, length L: footprint 2 sqrt(h (2r - h)) L.
  const geo::Foot s = fitted_foot("--foot semicylindrical --radius 0.03 --height 0.02 --length 0.1");
  EXPECT_EQ(s.shape, geo::FootShape::kSemicylindrical);
  EXPECT_NEAR(s.full_area_m2(), 2 * std::sqrt(0.02 * (2 * 0.03 - 0.02)) * 0.1, 1e-15);

  // The foot's JSON form from a file.
  const fs::path fj = tmp("foot.json");
  std::ofstream(fj) << R"({"shape": "rectangular", "length_m": 0.12, "width_m": 0.04, "thickness_m": 0.01})";
  const geo::Foot j = fitted_foot("--foot-json " + fj.string());
  EXPECT_DOUBLE_EQ(j.full_area_m2(), 0.12 * 0.04);
  EXPECT_DOUBLE_EQ(j.thickness_m, 0.01);

  // --foot NAME alone is still the paper's foot; at --foot-scale s its lengths scale by s.
  EXPECT_DOUBLE_EQ(fitted_foot("--foot circular").full_area_m2(), geo::kPaperPlantarArea_m2);
  EXPECT_NEAR(fitted_foot("--foot circular --foot-scale 0.5").full_area_m2(), 0.25 * geo::kPaperPlantarArea_m2, 1e-15);
}

TEST(FootOptions, SameFitFromTheDiameterAndFromThePaperFootAtItsScale) {
  const double s = 0.25;
  const geo::Foot paper = geo::Foot::paper(geo::FootShape::kCircular, s);
  const fs::path in = force_curve("scaled.csv", paper.full_area_m2()), a = tmp("a.json"), b = tmp("b.json");
  for (const char* model : {"pressure-sinkage", "revised"}) {
    SCOPED_TRACE(model);
    CliRun r = run("fit " + in.string() + " --model " + model + " --foot circular --foot-scale 0.25 --json " + a.string());
    ASSERT_EQ(r.code, 0) << r.err;
    r = run("fit " + in.string() + " --model " + model + " --foot circular --diameter " + exact(2 * paper.radius_m) +
            " --height " + exact(paper.thickness_m) + " --json " + b.string());
    ASSERT_EQ(r.code, 0) << r.err;
    const auto fa = fit_json(a), fb = fit_json(b);
    ASSERT_EQ(fa.parameters.size(), fb.parameters.size());
    for (std::size_t i = 0; i < fa.parameters.size(); ++i) {
      // Identical up to the last bits of the radius (printed with 17 digits and halved).
      EXPECT_NEAR(fa.parameters[i].value, fb.parameters[i].value, 1e-9 * std::abs(fa.parameters[i].value))
          << fa.parameters[i].name;
      EXPECT_NEAR(fa.parameters[i].stderr_, fb.parameters[i].stderr_, 1e-9 * std::abs(fa.parameters[i].stderr_));
    }
    EXPECT_NEAR(fa.value("K"), 3.0e5, 0.05 * 3.0e5);
    EXPECT_DOUBLE_EQ(fa.context.at("foot_scale").get<double>(), 0.25);
    EXPECT_FALSE(fb.context.contains("foot_scale"));  // a foot given by its dimensions has no paper scale
  }
}

TEST(FootOptions, DimensionsOverrideTheFilesFootMetadata) {
  const fs::path in = tmp("meta.csv"), json = tmp("meta.json");
  {
    std::ifstream src(force_curve("plain.csv", 0.004).string());
    std::ofstream out(in);
    out << "# foot: hemispherical\n# foot_scale: 0.25\n" << src.rdbuf();
  }
  const CliRun r = run("fit " + in.string() + " --foot rectangular --length 0.08 --width 0.05 --json " + json.string());
  ASSERT_EQ(r.code, 0) << r.err;
  const geo::Foot f = geo::foot_from_json(fit_json(json).context.at("foot"), "context.foot");
  EXPECT_EQ(f.shape, geo::FootShape::kRectangular);
  EXPECT_DOUBLE_EQ(f.full_area_m2(), 0.08 * 0.05);
  EXPECT_NEAR(fit_json(json).value("K"), 3.0e5, 0.05 * 3.0e5);  // the force on a 0.004 m^2 sole
}

TEST(FootOptions, OldScaleSpellingStillWorksAndSaysItIsDeprecated) {
  const fs::path in = force_curve("alias.csv", geo::Foot::paper(geo::FootShape::kCircular, 0.5).full_area_m2());
  const fs::path a = tmp("alias_a.json"), b = tmp("alias_b.json");
  CliRun r = run("fit " + in.string() + " --foot circular --scale 0.5 --json " + a.string());
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err, "terrafit: note: --scale is deprecated; use --foot-scale\n");
  r = run("fit " + in.string() + " --foot circular --foot-scale 0.5 --json " + b.string());
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  EXPECT_DOUBLE_EQ(fit_json(a).value("K"), fit_json(b).value("K"));
  EXPECT_DOUBLE_EQ(fit_json(a).context.at("foot_scale").get<double>(), 0.5);

  r = run("tables " + std::string(TERRAFIT_SOURCE_DIR) + "/test_data --scale 1");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err, "terrafit: note: --scale is deprecated; use --foot-scale\n");
  const CliRun t = run("tables " + std::string(TERRAFIT_SOURCE_DIR) + "/test_data --foot-scale 1");
  EXPECT_EQ(t.code, 0) << t.err;
  EXPECT_EQ(t.out, r.out);
}

TEST(FootOptions, ConflictsExitTwoWithAOneLineMessage) {
  const std::string in = force_curve("conflict.csv", 0.005).string();
  const fs::path fj = tmp("conflict_foot.json");
  std::ofstream(fj) << R"({"shape": "circular", "radius_m": 0.03})";
  const std::string good = std::string(TERRAFIT_SOURCE_DIR) + "/test_data/han2020/circular_quartz-sand-2.csv";
  const struct {
    std::string args, message;
  } cases[] = {
      {"fit " + in + " --foot circular --diameter 0.08 --foot-scale 0.5",
       "terrafit: error: --foot-scale scales the paper's foot; a foot given by its dimensions (--diameter) is not "
       "scaled: give one of them\n"},
      {"fit " + in + " --foot rectangular --diameter 0.08",
       "terrafit: error: --diameter is not a dimension of a rectangular foot (it takes --length, --width, --height)\n"},
      {"fit " + in + " --diameter 0.08",
       "terrafit: error: --diameter is a dimension of a foot: give --foot SHAPE with it (e.g. --foot circular "
       "--diameter 0.08)\n"},
      {"fit " + in + " --foot circular --diameter 0.08 --radius 0.04",
       "terrafit: error: --diameter and --radius give the same size: give one of them\n"},
      {"fit " + in + " --foot hemispherical --radius 0.05",
       "terrafit: error: --foot hemispherical given by its dimensions needs --radius and --height\n"},
      {"fit " + in + " --foot-json " + fj.string() + " --foot circular",
       "terrafit: error: --foot-json gives the whole foot: it does not combine with --foot\n"},
      {"fit " + in + " --foot circular --scale 0.5 --foot-scale 0.5",
       "terrafit: error: --scale is the old spelling of --foot-scale: give one of them\n"},
      {"fit " + in + " --foot circular --diameter 0", "--diameter: expected a positive length in m, found '0'"},
      {"fit " + in + " --foot hemispherical --radius 0.01 --height 0.02", "must not exceed the sphere radius"},
      {"predict --terrain quartz-sand-2 --foot circular --diameter 0.08 --foot-scale 0.5 --load 10",
       "--foot-scale scales the paper's foot"},
      {"predict --terrain quartz-sand-2 --diameter 0.08 --load 10", "--diameter is a dimension of a foot"},
      {"diagnose --sim " + good + " --real " + good + " --foot circular --width 0.05",
       "--width is not a dimension of a circular foot"},
      {"simulate --foot rectangular --length 0.05 --no-progress", "needs --length and --width"},
      {"simulate --diameter 0.02 --no-progress", "--diameter is a dimension of a foot"},
      {"simulate --foot circular --diameter 0.02 --foot-scale 0.5 --no-progress", "--foot-scale scales the paper's foot"},
  };
  for (const auto& c : cases) {
    const CliRun r = run(c.args);
    EXPECT_EQ(r.code, 2) << c.args << "\n" << r.err;
    EXPECT_TRUE(one_line(r.err)) << c.args << "\n" << r.err;
    EXPECT_NE(r.err.find(c.message), std::string::npos) << c.args << "\n" << r.err;
  }
}

TEST(FootOptions, EveryCommandThatTakesAFootTakesItByItsDimensions) {
  // predict: a pressure-sinkage fit of the paper's circular foot carried to a circular foot of the paper's
  // diameter answers as the fit's own foot does ...
  const geo::Foot paper = geo::Foot::paper(geo::FootShape::kCircular);
  const std::string good = std::string(TERRAFIT_SOURCE_DIR) + "/test_data/han2020/circular_quartz-sand-2.csv";
  const fs::path fj = tmp("ps_fit.json");
  ASSERT_EQ(run("fit " + good + " --foot circular --model pressure-sinkage --json " + fj.string()).code, 0);
  CliRun a = run("predict --fit " + fj.string() + " --load 20");
  CliRun b = run("predict --fit " + fj.string() + " --foot circular --diameter " + exact(2 * paper.radius_m) +
                 " --height " + exact(paper.thickness_m) + " --load 20");
  ASSERT_EQ(a.code, 0) << a.err;
  ASSERT_EQ(b.code, 0) << b.err;
  EXPECT_EQ(a.out.substr(a.out.find("load 20")), b.out.substr(b.out.find("load 20")));
  // ... and a larger plate sinks less under the same load.
  const fs::path pa = tmp("predict_a.json"), pb = tmp("predict_b.json");
  ASSERT_EQ(run("predict --fit " + fj.string() + " --load 20 --json " + pa.string()).code, 0);
  const CliRun c = run("predict --fit " + fj.string() + " --foot circular --diameter 0.2 --load 20 --json " + pb.string());
  ASSERT_EQ(c.code, 0) << c.err;
  const auto ja = nlohmann::json::parse(terrafit::io::read_file(pa.string()));
  const auto jb = nlohmann::json::parse(terrafit::io::read_file(pb.string()));
  EXPECT_DOUBLE_EQ(jb.at("foot_geometry").at("radius_m").get<double>(), 0.1);
  EXPECT_LT(jb.at("depth_m").get<double>(), ja.at("depth_m").get<double>());
  // The terrain library holds revised models, whose a, b, Z_t belong to their foot: refused for another foot.
  const CliRun t = run("predict --terrain quartz-sand-2 --foot circular --diameter 0.2 --load 20");
  EXPECT_EQ(t.code, 2) << t.err;
  EXPECT_TRUE(one_line(t.err)) << t.err;

  // simulate: the scenario carries the foot's dimensions, and reads them back.
  const fs::path scen = tmp("scenario.json");
  const CliRun s = run("simulate --foot circular --diameter 0.02 --height 0.005 --print-scenario");
  ASSERT_EQ(s.code, 0) << s.err;
  const auto sj = nlohmann::json::parse(s.out);
  EXPECT_EQ(sj.at("foot").get<std::string>(), "circular");
  EXPECT_DOUBLE_EQ(sj.at("intrusion").at("foot_geometry").at("radius_m").get<double>(), 0.01);
  EXPECT_DOUBLE_EQ(sj.at("intrusion").at("foot_geometry").at("thickness_m").get<double>(), 0.005);
  std::ofstream(scen) << s.out;
  const CliRun s2 = run("simulate --scenario " + scen.string() + " --print-scenario");
  ASSERT_EQ(s2.code, 0) << s2.err;
  EXPECT_EQ(nlohmann::json::parse(s2.out), sj);

  // diagnose: the same curves with the foot given by its dimensions run (exit 0).
  const CliRun d = run("diagnose --sim " + good + " --real " + good + " --foot circular --diameter " +
                       exact(2 * paper.radius_m) + " --quiet");
  EXPECT_EQ(d.code, 0) << d.err;
}

// ---- Bekker across plate sizes from the plates' diameters (the measured pavlov-2022 plates) ----

namespace {

std::string pavlov(const char* box) {
  return std::string(TERRAFIT_SHARED_DIR) + "/data/pavlov-2022/pavlov_cmu_plate_sinkage_" + box + "_box.csv";
}

// Splits the Pavlov file into one file per plate diameter (in the scratch folder, never the repository), in
// the order the diameters first appear, each headed by `header(diameter)`.
std::vector<fs::path> split_by_plate(const std::string& path, const std::string& tag,
                                     const std::function<std::string(double)>& header) {
  std::istringstream in(terrafit::io::read_file(path));
  std::string head, line;
  std::getline(in, head);
  std::vector<double> order;
  std::map<double, std::string> body;
  while (std::getline(in, line)) {
    std::stringstream ls(line);
    std::string trial, diameter;
    std::getline(ls, trial, ',');
    std::getline(ls, diameter, ',');
    const double d = std::stod(diameter);
    if (!body.count(d)) order.push_back(d);
    body[d] += line + "\n";
  }
  std::vector<fs::path> out;
  for (double d : order) {
    out.push_back(tmp(tag + "_" + std::to_string(static_cast<int>(std::lround(d * 1000))) + "mm.csv"));
    std::ofstream(out.back()) << header(d) << head << "\n" << body[d];
  }
  return out;
}

std::string joined(const std::vector<fs::path>& files) {
  std::string s;
  for (const auto& f : files) s += " " + f.string();
  return s;
}

}  // namespace

TEST(FootOptions, BekkerOnThePavlovPlatesFromTheirDiametersMatchesTheColumnAndTheScaledPaperFoot) {
  if (!fs::exists(pavlov("small"))) GTEST_SKIP() << pavlov("small") << " absent";
  for (const char* box : {"small", "large"}) {
    SCOPED_TRACE(box);
    // (1) the diameters from the file's plate_diameter_m column
    const fs::path a = tmp(std::string(box) + "_column.json");
    CliRun r = run("fit " + pavlov(box) + " --model bekker --plate-column plate_diameter_m --json " + a.string());
    ASSERT_EQ(r.code, 0) << r.err;
    // (2) one file per plate, each naming its plate by its dimensions (# foot_json:, as simulate writes it)
    const auto dims = split_by_plate(pavlov(box), std::string(box) + "_dims", [](double d) {
      geo::Foot plate;
      plate.shape = geo::FootShape::kCircular;
      plate.radius_m = d / 2;
      terrafit::CurveMetadata m;
      geo::foot_to_metadata(plate, &m);
      return "# foot: " + m.foot + "\n# foot_json: " + m.extra.at("foot_json") + "\n";
    });
    const fs::path b = tmp(std::string(box) + "_dims.json");
    r = run("fit" + joined(dims) + " --model bekker --json " + b.string());
    ASSERT_EQ(r.code, 0) << r.err;
    // (3) one file per plate as the paper's circular foot at a hand-computed scale D / D_paper
    const double d_paper = 2 * geo::Foot::paper(geo::FootShape::kCircular).radius_m;
    const auto scaled = split_by_plate(pavlov(box), std::string(box) + "_scaled", [&](double d) {
      return "# foot: circular\n# foot_scale: " + exact(d / d_paper) + "\n";
    });
    const fs::path c = tmp(std::string(box) + "_scaled.json");
    r = run("fit" + joined(scaled) + " --model bekker --json " + c.string());
    ASSERT_EQ(r.code, 0) << r.err;

    // (4) the library on the whole file with b = D / 2
    const auto rec = terrafit::io::read_curve_csv(pavlov(box));
    std::map<std::string, double> diameter;  // trial -> plate_diameter_m
    {
      std::istringstream in(terrafit::io::read_file(pavlov(box)));
      std::string line;
      std::getline(in, line);
      while (std::getline(in, line)) {
        std::stringstream ls(line);
        std::string trial, d;
        std::getline(ls, trial, ',');
        std::getline(ls, d, ',');
        diameter[trial] = std::stod(d);
      }
    }
    std::vector<double> widths;
    for (const auto& cv : rec.replicates) widths.push_back(diameter.at(cv.replicate) / 2);
    const auto lib = terrafit::calibration::fit_bekker(rec.replicates, widths);

    // (5) no option at all: each replicate's plate_diameter_m (a per-replicate column kept in its metadata)
    const fs::path e = tmp(std::string(box) + "_meta.json");
    r = run("fit " + pavlov(box) + " --model bekker --json " + e.string());
    ASSERT_EQ(r.code, 0) << r.err;

    const auto fa = fit_json(a), fb = fit_json(b), fc = fit_json(c), fe = fit_json(e);
    for (const char* p : {"k_c", "k_phi", "n"}) {
      SCOPED_TRACE(p);
      EXPECT_NEAR(fe.value(p), lib.value(p), 1e-9 * std::abs(lib.value(p)));
      EXPECT_NEAR(fa.value(p), lib.value(p), 1e-9 * std::abs(lib.value(p)));
      EXPECT_NEAR(fb.value(p), lib.value(p), 1e-9 * std::abs(lib.value(p)));
      EXPECT_NEAR(fc.value(p), lib.value(p), 1e-9 * std::abs(lib.value(p)));
      EXPECT_NEAR(fb.param(p).stderr_, lib.param(p).stderr_, 1e-6 * std::abs(lib.param(p).stderr_));
    }
    EXPECT_EQ(fb.context.at("plates").size(), rec.replicates.size());
    EXPECT_DOUBLE_EQ(fb.context.at("plates")[0].at("b_m").get<double>(), 0.03);
    std::cout << "[pavlov " << box << " Bekker from the plates' diameters]\n" << fb.full_report();
  }
}
