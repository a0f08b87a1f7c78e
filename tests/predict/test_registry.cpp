// The predictor's log forms (src/predict/predictor.cpp: each piece F = c Z^e with the log-derivatives of c and
// e, its fast path) against the registry's one equation of each model and its Ceres autodiff gradient
// (include/terrafit/models/, ModelDefinition::value and ::gradient): the load and the delta-method interval
// g^T C g, on both pieces of the revised model, for every force model the predictor serves.
#include <gsl/gsl_cdf.h>
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "terrafit/models/models.h"
#include "terrafit/predict.h"

namespace {

namespace mdl = terrafit::models;
using terrafit::geometry::Foot;
using terrafit::geometry::FootShape;
using terrafit::predict::ModelParameters;
using terrafit::predict::Predictor;

constexpr int kDof = 40;

// A symmetric positive definite k x k covariance, row-major, with entries of the parameters' scales.
std::vector<double> covariance(const std::vector<double>& scale) {
  const std::size_t k = scale.size();
  std::vector<double> c(k * k);
  for (std::size_t i = 0; i < k; ++i)
    for (std::size_t j = 0; j < k; ++j)
      c[i * k + j] = scale[i] * scale[j] * (i == j ? 1.0 : 0.3 / (1.0 + static_cast<double>(i + j)));
  return c;
}

struct Case {
  std::string name;
  ModelParameters p;
  const mdl::ModelDefinition* def;
  std::vector<double> theta;  // the definition's parameters
  mdl::PointInputs in;
  bool pressure;              // the definition gives a pressure: F = value A(Z)
};

std::vector<Case> cases() {
  std::vector<Case> out;
  {  // pressure-sinkage on a curved foot (exact A(Z)) and a flat one
    for (FootShape s : {FootShape::kHemispherical, FootShape::kCircular}) {
      ModelParameters p;
      p.model = mdl::ModelKind::kPressureSinkage;
      p.foot = Foot::paper(s);
      p.K = 1.4e5;
      p.n = 0.91;
      p.covariance = covariance({1e4, 0.03});
      p.dof = kDof;
      out.push_back({"pressure-sinkage " + p.foot.name(), p, &mdl::definition(p.model), {p.K, p.n}, {}, true});
    }
  }
  {  // revised, curved foot: both pieces
    ModelParameters p;
    p.model = mdl::ModelKind::kRevised;
    p.foot = Foot::paper(FootShape::kHemispherical);
    p.K = 1.4e5;
    p.n = 0.91;
    p.a = 0.1125;
    p.b = 0.8409;
    p.zt_m = 0.035;
    p.covariance = covariance({1e4, 0.03, 0.004, 0.02, 0.001});
    p.dof = kDof;
    out.push_back({"revised curved", p, &mdl::definition(p.model), {p.K, p.n, p.a, p.b, p.zt_m}, {}, false});
  }
  {  // revised, flat foot: F = K A Z^n
    ModelParameters p;
    p.model = mdl::ModelKind::kRevised;
    p.foot = Foot::paper(FootShape::kRectangular);
    p.K = 2.4e5;
    p.n = 1.07;
    std::vector<double> c = covariance({2e4, 0.05, 0, 0, 0});
    p.covariance = c;
    p.dof = kDof;
    mdl::PointInputs in;
    in.area_m2 = p.foot.full_area_m2();
    out.push_back({"revised flat", p, mdl::find_model("revised", "constant cross-section"), {p.K, p.n}, in, false});
  }
  {  // Bekker on a circular plate (w = radius)
    ModelParameters p;
    p.model = mdl::ModelKind::kBekker;
    p.foot = Foot::paper(FootShape::kCircular);
    p.k_c = 3e4;
    p.k_phi = 2.5e6;
    p.n = 1.1;
    p.covariance = covariance({5e3, 2e5, 0.04});
    p.dof = kDof;
    mdl::PointInputs in;
    in.width_m = terrafit::predict::bekker_width_m(p.foot);
    out.push_back({"bekker", p, &mdl::definition(p.model), {p.k_c, p.k_phi, p.n}, in, true});
  }
  return out;
}

}  // namespace

TEST(PredictorRegistry, LoadAndIntervalMatchTheRegistryEquationAndItsAutodiffGradient) {
  const double t = gsl_cdf_tdist_Pinv(0.975, kDof);
  for (const Case& c : cases()) {
    const Predictor pred(c.p);
    const std::size_t k = terrafit::predict::parameter_names(c.p.model).size();
    ASSERT_GE(k, c.def->n_parameters()) << c.name;
    // Both pieces of the revised model and of the exact-area laws (the foot is 35 mm high).
    for (double z : {0.001, 0.01, 0.03, 0.0349, 0.0351, 0.05}) {
      const double area = c.pressure ? c.p.foot.cross_section_m2(z) : 1.0;
      const double f = c.def->value(z, c.theta.data(), c.in) * area;
      std::vector<double> g(k, 0.0);
      c.def->gradient(z, c.theta.data(), c.in, g.data());
      for (double& v : g) v *= area;
      double var = 0.0;
      for (std::size_t i = 0; i < k; ++i)
        for (std::size_t j = 0; j < k; ++j) var += g[i] * c.p.covariance[i * k + j] * g[j];
      const auto q = pred.load_at_depth(z);
      ASSERT_TRUE(q.ok()) << c.name << " at " << z;
      EXPECT_NEAR(q.value, f, 1e-12 * f) << c.name << " at Z = " << z;
      EXPECT_NEAR(q.high - q.value, t * std::sqrt(var), 1e-9 * t * std::sqrt(var)) << c.name << " at Z = " << z;
    }
  }
}

TEST(PredictorRegistry, ParameterNamesAreTheRegistrysInItsOrder) {
  for (mdl::ModelKind kind : {mdl::ModelKind::kPressureSinkage, mdl::ModelKind::kRevised, mdl::ModelKind::kBekker}) {
    const auto names = terrafit::predict::parameter_names(kind);
    const mdl::ModelDefinition& def = mdl::definition(kind);
    ASSERT_EQ(names.size(), def.n_parameters());
    for (std::size_t i = 0; i < names.size(); ++i) EXPECT_EQ(names[i], def.parameters[i].name);
  }
  EXPECT_TRUE(terrafit::predict::parameter_names(mdl::ModelKind::kArea).empty());
}
