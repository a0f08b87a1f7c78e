// Predictor built from calibration results and their JSON; the terrain library.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "terrafit/calibration/fit.h"
#include "terrafit/error.h"
#include "terrafit/io/csv.h"
#include "terrafit/predict.h"
#include "terrafit/predict/terrain.h"

namespace {

using nlohmann::json;
using terrafit::InputError;
using terrafit::calibration::FitResult;
using terrafit::geometry::Foot;
using terrafit::geometry::FootShape;
using terrafit::predict::Predictor;
using terrafit::predict::TerrainLibrary;

double rel(double a, double b) { return std::abs(a - b) / std::abs(b); }

// A noisy-free-ish synthetic hemispherical-foot curve from the revised law, with a deterministic wiggle so the
// fit has residuals (and a covariance).
terrafit::Curve synthetic_curve(const Foot& foot) {
  terrafit::Curve c;
  for (int i = 1; i <= 80; ++i) {
    const double z = 0.0008 * i;
    const double f = foot.cross_section_m2(z) * 1.4e5 * std::pow(z, 0.9);
    c.depth_m.push_back(z);
    c.force_N.push_back(f * (1.0 + 0.02 * std::sin(1.7 * i)));
  }
  c.meta.foot = foot.name();
  c.meta.medium = "test-sand";
  return c;
}

FitResult revised_fit() {
  const Foot foot = Foot::paper(FootShape::kHemispherical);
  return terrafit::calibration::fit_revised(synthetic_curve(foot), foot);
}

TEST(PredictFromFit, MatchesCalibrationEvaluateAndConfidenceBand) {
  const FitResult fit = revised_fit();
  ASSERT_TRUE(fit.statistics.converged);
  ASSERT_TRUE(fit.statistics.covariance_ok);
  const Predictor p = Predictor::from_fit(fit);
  ASSERT_TRUE(p.has_interval());
  const std::vector<double> zs = {0.003, 0.02, 0.034, 0.05, 0.063};
  const terrafit::calibration::Band band = terrafit::calibration::confidence_band(fit, zs);
  for (std::size_t i = 0; i < zs.size(); ++i) {
    const auto f = p.load_at_depth(zs[i]);
    EXPECT_LT(rel(f.value, terrafit::calibration::evaluate(fit, zs[i])), 1e-12) << zs[i];
    EXPECT_LT(rel(f.value, band.y[i]), 1e-12);
    EXPECT_LT(rel(f.high, band.high[i]), 1e-8) << zs[i];
    EXPECT_LT(rel(f.low, band.low[i]), 1e-8) << zs[i];
  }
  // The fitted depth range comes from the data.
  EXPECT_NEAR(p.parameters().depth_min_m, 0.0008, 1e-15);
  EXPECT_NEAR(p.parameters().depth_max_m, 0.064, 1e-15);
}

TEST(PredictFromFit, ResidualScatterComesFromTheFitsChiSquare) {
  const FitResult fit = revised_fit();
  const Predictor p = Predictor::from_fit(fit);
  const auto& st = fit.statistics;
  // Unweighted: chi2 = SS_res = n RMSE^2, so s = RMSE sqrt(n / dof).
  EXPECT_NEAR(p.parameters().residual_sd, st.rmse * std::sqrt(double(st.n_points) / st.dof), 1e-9 * st.rmse);
  EXPECT_FALSE(p.parameters().residual_in_pressure);
  const Foot hemi = Foot::paper(FootShape::kHemispherical);
  const FitResult ps = terrafit::calibration::fit_pressure_sinkage(synthetic_curve(hemi), hemi);
  EXPECT_TRUE(Predictor::from_fit(ps).parameters().residual_in_pressure);
}

TEST(PredictFromFit, JsonRoundTripGivesTheSamePredictor) {
  const FitResult fit = revised_fit();
  const Predictor a = Predictor::from_fit(fit);
  const Predictor b = Predictor::from_json_text(fit.to_json().dump(), "fit.json");
  for (double f : {5.0, 80.0, 400.0}) {
    const auto za = a.depth_for_load(f), zb = b.depth_for_load(f);
    EXPECT_LT(rel(zb.value, za.value), 1e-12);
    EXPECT_LT(rel(zb.high, za.high), 1e-9);
    EXPECT_EQ(za.extrapolated, zb.extrapolated);
  }
  const auto tmp = std::filesystem::temp_directory_path() / "terrafit_predict_fit.json";
  terrafit::io::write_file_atomic(tmp.string(), fit.to_json().dump());
  EXPECT_LT(rel(Predictor::from_json_file(tmp.string()).load_N(0.02), a.load_N(0.02)), 1e-12);
  std::filesystem::remove(tmp);
}

TEST(PredictFromFit, FootOverrideAllowedForSoilLawNotForRevised) {
  const Foot hemi = Foot::paper(FootShape::kHemispherical);
  const Foot plate = Foot::paper(FootShape::kCircular);
  const FitResult ps = terrafit::calibration::fit_pressure_sinkage(synthetic_curve(hemi), hemi);
  const Predictor on_plate = Predictor::from_fit(ps, plate);
  const double z = 0.02;
  EXPECT_LT(rel(on_plate.load_N(z), ps.value("K") * std::pow(z, ps.value("n")) * plate.full_area_m2()), 1e-12);
  EXPECT_THROW(Predictor::from_fit(revised_fit(), plate), InputError);
}

TEST(PredictFromFit, FeetJointFitPredictsForTheGivenFoot) {
  const Foot hemi = Foot::paper(FootShape::kHemispherical), plate = Foot::paper(FootShape::kCircular);
  const FitResult joint = terrafit::calibration::fit_feet_joint({synthetic_curve(hemi), synthetic_curve(plate)},
                                                                {hemi, plate});
  ASSERT_TRUE(joint.statistics.converged);
  const Predictor p = Predictor::from_fit(joint, plate);
  const double z = 0.03;
  EXPECT_LT(rel(p.load_N(z), joint.value("K") * std::pow(z, joint.value("n")) * plate.full_area_m2()), 1e-12);
  EXPECT_LT(rel(p.load_N(z), terrafit::calibration::evaluate(joint, z, 1)), 1e-12);  // group 1 = the plate
  EXPECT_THROW(Predictor::from_fit(joint), InputError);
}

void expect_input_error(const std::string& text, const std::string& needle) {
  try {
    (void)Predictor::from_json_text(text, "bad.json");
    ADD_FAILURE() << "no InputError for " << needle;
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("bad.json"), std::string::npos) << e.what();
  }
}

TEST(PredictFromFit, MalformedJsonIsInputError) {
  json good = revised_fit().to_json();
  expect_input_error("{\"model\": ", "not valid JSON");
  expect_input_error("[1, 2]", "object");
  json j = good;
  j["model"] = "quadratic";
  expect_input_error(j.dump(), "quadratic");
  j = good;
  j["model"] = "area";
  expect_input_error(j.dump(), "area");
  j = good;
  j["parameters"]["K"]["value"] = -5.0;
  j["parameters"]["K"]["ci95"] = {-6.0, -4.0};
  expect_input_error(j.dump(), "K");
  j = good;
  j["context"].erase("foot");
  expect_input_error(j.dump(), "context.foot");
  j = good;
  j["covariance"] = json::array({json::array({1.0})});
  expect_input_error(j.dump(), "covariance");
  j = good;
  j["depth_range_m"] = {0.05, 0.01};
  expect_input_error(j.dump(), "depth_range_m");
  j = good;
  j["surprise"] = 1;
  expect_input_error(j.dump(), "surprise");
  EXPECT_THROW(Predictor::from_json_file("/nonexistent/fit.json"), InputError);
}

TEST(PredictFromFit, UnconvergedFitIsRefusedAsSolverError) {
  FitResult fit = revised_fit();
  fit.statistics.converged = false;
  EXPECT_THROW(Predictor::from_fit(fit), terrafit::SolverError);
}

TEST(PredictFromFit, ParameterNotOfTheModelIsInputError) {
  FitResult fit = revised_fit();
  fit.parameters[0].name = "K_prime";
  EXPECT_THROW(Predictor::from_fit(fit), InputError);
}

// ---- Terrain library --------------------------------------------------------------------------------------

json library_doc() {
  return {{"format", "terrafit-terrain-library"},
          {"version", 1},
          {"model", "revised"},
          {"entries", json::array({{{"medium", "test-sand"}, {"foot", "hemispherical"},
                                    {"source_file", "x.csv"}, {"fit", revised_fit().to_json()}}})}};
}

TEST(TerrainLibrary, ParsesAndFindsEntries) {
  const TerrainLibrary lib = TerrainLibrary::parse(library_doc().dump(), "lib.json");
  ASSERT_EQ(lib.entries().size(), 1u);
  EXPECT_EQ(lib.find("Test Sand", "hemisphere").foot.shape, FootShape::kHemispherical);
  EXPECT_THROW(lib.find("test-sand", "circular"), InputError);
  EXPECT_THROW(lib.find("quartz-sand-9", "hemispherical"), InputError);
  EXPECT_EQ(lib.media(), std::vector<std::string>{"test-sand"});
}

TEST(TerrainLibrary, MalformedLibraryIsInputError) {
  auto bad = [](json j) { EXPECT_THROW(TerrainLibrary::parse(j.dump(), "lib.json"), InputError) << j.dump(); };
  json j = library_doc();
  j["colour"] = "red";
  bad(j);
  j = library_doc();
  j["version"] = 2;
  bad(j);
  j = library_doc();
  j["format"] = "something-else";
  bad(j);
  j = library_doc();
  j["entries"] = json::array();
  bad(j);
  j = library_doc();
  j["entries"][0]["foot"] = "circular";  // disagrees with the fit's context.foot
  bad(j);
  j = library_doc();
  j["entries"].push_back(j["entries"][0]);  // duplicate
  bad(j);
  j = library_doc();
  j["entries"][0]["extra"] = 1;
  bad(j);
  EXPECT_THROW(TerrainLibrary::load("/nonexistent/lib.json"), InputError);
}

TEST(TerrainLibrary, DataDirEnvironmentVariableComesFirst) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("terrafit_data_" + std::to_string(::getpid()));
  fs::create_directories(dir / "terrain");
  terrafit::io::write_file_atomic((dir / "terrain" / "han2020.json").string(), library_doc().dump());
  ::setenv("TERRAFIT_DATA_DIR", dir.c_str(), 1);
  const std::string found = TerrainLibrary::bundled_path();
  EXPECT_EQ(TerrainLibrary::load_bundled().entries().size(), 1u);
  // A folder without the file falls through to the checkout's data.
  ::setenv("TERRAFIT_DATA_DIR", (dir / "terrain").c_str(), 1);
  const std::string fallback = TerrainLibrary::bundled_path();
  ::unsetenv("TERRAFIT_DATA_DIR");
  EXPECT_EQ(found, (dir / "terrain" / "han2020.json").string());
  EXPECT_EQ(fallback, TerrainLibrary::bundled_path());
  EXPECT_EQ(TerrainLibrary::load(fallback).entries().size(), 12u);
  fs::remove_all(dir);
}

TEST(TerrainLibrary, BundledLibraryHoldsTheFourFeetOnThreeSands) {
  const std::string path = TerrainLibrary::bundled_path();
  const TerrainLibrary lib = TerrainLibrary::load(path);
  EXPECT_EQ(lib.entries().size(), 12u);
  EXPECT_EQ(lib.media().size(), 3u);
  for (const char* sand : {"quartz-sand-1", "quartz-sand-2", "quartz-sand-3"})
    for (const char* foot : {"hemispherical", "semicylindrical", "rectangular", "circular"}) {
      const auto& e = lib.find(sand, foot);
      EXPECT_EQ(e.model, "revised");
      EXPECT_GT(e.r2, 0.9) << sand << " " << foot;
      EXPECT_TRUE(e.predictor.has_interval()) << sand << " " << foot;
      const auto z = e.predictor.depth_for_load(80.0);
      EXPECT_TRUE(z.ok());
      EXPECT_LT(rel(e.predictor.load_N(z.value), 80.0), 1e-12);
    }
}

TEST(TerrainLibrary, BundledFitsReproduceTheBundledCurves) {
  // Each entry predicts its own source curve (the mean of 5 replicates) within a few percent of the load at
  // mid-range depth: an end-to-end check of library build, JSON and Predictor.
  const TerrainLibrary lib = TerrainLibrary::load_bundled();
  const std::string dir = std::string(TERRAFIT_SOURCE_DIR) + "/test_data/han2020/";
  for (const auto& e : lib.entries()) {
    const auto rec = terrafit::io::read_curve_csv(dir + e.source_file);
    const auto& c = rec.combined;
    const std::size_t i = c.size() * 2 / 3;
    const double f = e.predictor.load_N(c.depth_m[i]);
    EXPECT_LT(rel(f, c.force_N[i]), 0.15) << e.medium << " " << e.foot.name() << " at " << c.depth_m[i];
  }
}

}  // namespace
