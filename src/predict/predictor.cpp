// Predictor: exact forward and inverse evaluation of the paper's force laws, with delta-method intervals.
// Equations and derivations: docs/predict.md.
#include <gsl/gsl_cdf.h>

#include <array>
#include <cmath>
#include <string>

#include "terrafit/error.h"
#include "terrafit/io/number_format.h"
#include "terrafit/predict.h"

namespace terrafit::predict {

namespace {

constexpr int kMaxParams = 5;
using Vec = std::array<double, kMaxParams>;

bool finite(double v) { return std::isfinite(v); }

bool fail(std::string* error, const std::string& message) {
  if (error) *error = message;
  return false;
}

// x^T C y over the first k entries; C row-major k x k.
double quad(const std::vector<double>& c, int k, const Vec& x, const Vec& y) {
  double s = 0.0;
  for (int i = 0; i < k; ++i)
    for (int j = 0; j < k; ++j) s += x[i] * c[i * k + j] * y[j];
  return s;
}

}  // namespace

std::string_view to_string(Status status) {
  switch (status) {
    case Status::kOk: return "ok";
    case Status::kInvalidInput: return "invalid-input";
    case Status::kNotConverged: return "not-converged";
    case Status::kBeyondRange: return "beyond-range";
  }
  return "unknown";
}

Status status_from_string(std::string_view name) {
  for (Status s : {Status::kOk, Status::kInvalidInput, Status::kNotConverged, Status::kBeyondRange})
    if (name == to_string(s)) return s;
  throw InputError("unknown prediction status '" + std::string(name) +
                   "': expected one of ok, invalid-input, not-converged, beyond-range");
}

std::string_view to_string(DepthBound bound) {
  switch (bound) {
    case DepthBound::kNone: return "none";
    case DepthBound::kFootHeight: return "foot-height";
    case DepthBound::kCalibratedDepth: return "calibrated-depth";
    case DepthBound::kBedDepth: return "bed-depth";
  }
  return "none";
}

DepthLimit model_depth_limit(const geometry::Foot& foot, double fitted_depth_max_m, double bed_depth_m) noexcept {
  // The foot's own shape is known to its height; deeper, the geometry assumes a prism of the full
  // cross-section above it, which holds for a lab fixture only as far as the calibration went.
  DepthLimit limit{foot.thickness_m, DepthBound::kFootHeight};
  if (std::isfinite(fitted_depth_max_m) && fitted_depth_max_m > limit.depth_m)
    limit = {fitted_depth_max_m, DepthBound::kCalibratedDepth};
  // The floor of the container ends the half-space every law here assumes.
  if (bed_depth_m > 0.0 && std::isfinite(bed_depth_m) && bed_depth_m < limit.depth_m)
    limit = {bed_depth_m, DepthBound::kBedDepth};
  return limit;
}

std::string_view to_string(IntervalKind kind) {
  return kind == IntervalKind::kPrediction ? "prediction" : "confidence";
}

IntervalKind interval_kind_from_string(std::string_view name) {
  if (name == "confidence") return IntervalKind::kConfidence;
  if (name == "prediction") return IntervalKind::kPrediction;
  throw InputError("unknown interval kind '" + std::string(name) + "': expected confidence or prediction");
}

std::span<const std::string_view> parameter_names(models::ModelKind model) noexcept {
  // The registry's parameter order (for the revised model, its curved-foot form, of which the flat-foot
  // form's K, n are the first two). The area law predicts no load.
  if (model == models::ModelKind::kArea) return {};
  for (const models::ModelDefinition& d : models::all_models())
    if (d.kind == model) return d.parameter_names;
  return {};
}

double bekker_width_m(const geometry::Foot& foot) {
  switch (foot.shape) {
    case geometry::FootShape::kRectangular:
    case geometry::FootShape::kSemicylindrical: return std::min(foot.extent_x_m(), foot.extent_y_m());
    case geometry::FootShape::kCircular:
    case geometry::FootShape::kHemispherical: return 0.5 * foot.extent_x_m();
  }
  return kNaN;
}

bool PredictorOptions::IsValid(std::string* error) const {
  if (!(confidence > 0.0 && confidence < 1.0))
    return fail(error, "confidence must lie in (0, 1), got " + io::number::significant(confidence, 6));
  return true;
}

bool StanceOptions::IsValid(std::string* error) const {
  if (!(gravity_m_s2 > 0.0) || !finite(gravity_m_s2))
    return fail(error, "gravity_m_s2 must be a positive acceleration in m s^-2, got " +
                           io::number::significant(gravity_m_s2, 6));
  if (!(load_factor >= 1.0) || !finite(load_factor))
    return fail(error,
                "load_factor must be a finite number >= 1, got " + io::number::significant(load_factor, 6));
  return true;
}

bool ModelParameters::IsValid(std::string* error) const {
  using models::ModelKind;
  if (model == ModelKind::kArea)
    return fail(error, "the area law A = a Z^b predicts a cross-section, not a load: use a force model "
                       "(pressure-sinkage, revised or bekker)");
  try {
    foot.validate();
  } catch (const InputError& e) {
    return fail(error, e.what());
  }
  auto positive = [&](double v, const char* what) {
    if (v > 0.0 && finite(v)) return true;
    return fail(error, std::string(models::to_string(model)) + " model: " + what +
                           " must be a positive finite number (the load must grow with depth), got " +
                           io::number::significant(v, 6));
  };
  switch (model) {
    case ModelKind::kPressureSinkage:
      if (!positive(K, "K [Pa m^-n]") || !positive(n, "n")) return false;
      break;
    case ModelKind::kRevised: {
      if (!positive(K, "K [Pa m^-n]") || !positive(n, "n")) return false;
      const bool any = !std::isnan(a) || !std::isnan(b) || !std::isnan(zt_m);
      if (!std::isnan(area_m2) && !positive(area_m2, "area_m2 [m^2]")) return false;
      if (any || foot.variable_area()) {
        if (!positive(a, "a [m^(2-b)]") || !positive(zt_m, "Zt [m]")) return false;
        if (!finite(b))
          return fail(error,
                      "revised model: b must be a finite number, got " + io::number::significant(b, 6));
        if (!(n + b > 0.0))
          return fail(error,
                      "revised model: n + b must be positive, got " + io::number::significant(n + b, 6));
      }
      break;
    }
    case ModelKind::kBekker: {
      if (!positive(n, "n")) return false;
      if (!finite(k_c) || !finite(k_phi))
        return fail(error, "bekker model: k_c and k_phi must be finite numbers");
      const double q = k_c / bekker_width_m(foot) + k_phi;
      if (!positive(q, "k_c / w + k_phi [N m^-(n+2)]")) return false;
      break;
    }
    case ModelKind::kArea: break;
  }
  const std::size_t k = parameter_names(model).size();
  if (!covariance.empty()) {
    if (covariance.size() != k * k)
      return fail(error, "covariance must have " + std::to_string(k * k) + " entries (" + std::to_string(k) +
                             " x " + std::to_string(k) + " over " + std::string(models::to_string(model)) +
                             " parameters), got " + std::to_string(covariance.size()));
    for (std::size_t i = 0; i < k; ++i) {
      for (std::size_t j = 0; j < k; ++j) {
        const double cij = covariance[i * k + j], cji = covariance[j * k + i];
        if (!finite(cij)) return fail(error, "covariance entries must be finite");
        if (std::abs(cij - cji) > 1e-9 * (std::abs(cij) + std::abs(cji)) + 1e-300)
          return fail(error, "covariance must be symmetric");
      }
      if (covariance[i * k + i] < 0.0) return fail(error, "covariance diagonal must not be negative");
    }
  }
  if (!std::isnan(residual_sd) && !(residual_sd >= 0.0 && finite(residual_sd)))
    return fail(error, "residual_sd must be a finite number >= 0 (or NaN = unknown), got " +
                           io::number::significant(residual_sd, 6));
  if (!(depth_min_m >= 0.0) || !finite(depth_min_m))
    return fail(error,
                "depth_min_m must be a finite depth >= 0 m, got " + io::number::significant(depth_min_m, 6));
  if (!(depth_max_m > depth_min_m))
    return fail(error, "depth_max_m must exceed depth_min_m, got [" +
                           io::number::significant(depth_min_m, 6) + ", " +
                           io::number::significant(depth_max_m, 6) + "] m");
  if (!(valid_depth_max_m > 0.0))
    return fail(error, "valid_depth_max_m must be a depth > 0 m (kInf = no bound), got " +
                           io::number::significant(valid_depth_max_m, 6));
  if ((valid_depth_bound == DepthBound::kNone) != std::isinf(valid_depth_max_m))
    return fail(error, "valid_depth_bound must name what sets a finite valid_depth_max_m (and be none without one)");
  return true;
}

Predictor::Predictor(const ModelParameters& parameters, const PredictorOptions& options)
    : params_(parameters), options_(options) {
  std::string error;
  if (!options_.IsValid(&error)) throw InputError("predictor options: " + error);
  if (!params_.IsValid(&error)) throw InputError(error);
  build();
}

void Predictor::build() {
  using models::ModelKind;
  const ModelParameters& p = params_;
  const int k = static_cast<int>(parameter_names(p.model).size());
  // Log-derivatives of the coefficient (dlnc) and derivatives of the exponent (de) with respect to the
  // parameters, per piece: dF/dtheta = F (dlnc + de ln Z).
  Vec dlnc_low{}, de_low{}, dlnc_high{}, de_high{};
  const double full_area = p.foot.full_area_m2();
  switch (p.model) {
    case ModelKind::kPressureSinkage:
    case ModelKind::kBekker: {
      double q = 0.0;
      Vec dlnq{}, dn{};
      if (p.model == ModelKind::kPressureSinkage) {
        q = p.K;
        dlnq = {1.0 / p.K, 0.0};
        dn = {0.0, 1.0};
      } else {
        const double w = bekker_width_m(p.foot);
        q = p.k_c / w + p.k_phi;
        dlnq = {1.0 / (w * q), 1.0 / q, 0.0};
        dn = {0.0, 0.0, 1.0};
      }
      ln_q_ = std::log(q);
      n_ = p.n;
      exact_area_ = p.foot.variable_area();
      zt_ = p.foot.transition_depth_m();
      high_.ln_c = ln_q_ + std::log(full_area);
      high_.e = p.n;
      dlnc_low = dlnc_high = dlnq;
      de_low = de_high = dn;
      low_ = high_;  // used for the covariance contraction; the low piece is solved numerically
      break;
    }
    case ModelKind::kRevised: {
      const bool piecewise = !std::isnan(p.a);
      if (piecewise) {
        zt_ = p.zt_m;
        low_.ln_c = std::log(p.a * p.K);
        low_.e = p.n + p.b;
        high_.ln_c = std::log(p.a * p.K) + p.b * std::log(p.zt_m);
        high_.e = p.n;
        dlnc_low = {1.0 / p.K, 0.0, 1.0 / p.a, 0.0, 0.0};
        de_low = {0.0, 1.0, 0.0, 1.0, 0.0};
        dlnc_high = {1.0 / p.K, 0.0, 1.0 / p.a, std::log(p.zt_m), p.b / p.zt_m};
        de_high = {0.0, 1.0, 0.0, 0.0, 0.0};
      } else {  // flat foot: F = K A Z^n
        zt_ = 0.0;
        high_.ln_c = std::log(p.K * (std::isnan(p.area_m2) ? full_area : p.area_m2));
        high_.e = p.n;
        dlnc_high = {1.0 / p.K, 0.0, 0.0, 0.0, 0.0};
        de_high = {0.0, 1.0, 0.0, 0.0, 0.0};
        low_ = high_;
        dlnc_low = dlnc_high;
        de_low = de_high;
      }
      break;
    }
    case ModelKind::kArea: break;
  }
  low_.inv_e = 1.0 / low_.e;
  high_.inv_e = 1.0 / high_.e;
  f_t_ = zt_ > 0.0 ? std::exp(high_.ln_c + high_.e * std::log(zt_)) : 0.0;

  has_interval_ = !p.covariance.empty() && p.dof > 0;
  if (has_interval_) {
    t_ = gsl_cdf_tdist_Pinv(0.5 * (1.0 + options_.confidence), static_cast<double>(p.dof));
    has_interval_ = std::isfinite(t_);
  }
  if (has_interval_ && options_.interval == IntervalKind::kPrediction) {
    has_interval_ = std::isfinite(p.residual_sd);
    noise_var_ = has_interval_ ? p.residual_sd * p.residual_sd : 0.0;
    noise_pressure_ = p.residual_in_pressure;
  }
  if (has_interval_) {
    auto contract = [&](Piece& piece, const Vec& dlnc, const Vec& de) {
      piece.alpha = quad(p.covariance, k, dlnc, dlnc);
      piece.beta = quad(p.covariance, k, dlnc, de);
      piece.gamma = quad(p.covariance, k, de, de);
    };
    contract(low_, dlnc_low, de_low);
    contract(high_, dlnc_high, de_high);
  }
}

bool Predictor::beyond(double z) const noexcept { return z > params_.valid_depth_max_m * (1.0 + 1e-12); }

Prediction Predictor::beyond_range() const noexcept {
  Prediction out;
  out.status = Status::kBeyondRange;
  out.extrapolated = true;
  out.beyond_fitted_m = kNaN;
  return out;
}

// z: the depth the answer involves [m] (NaN for bad input), for the extrapolation flag and distance.
Prediction Predictor::finish(double value, double var, Status status, double z) const noexcept {
  Prediction out;
  out.value = value;
  out.status = status;
  if (!(z >= 0.0)) {
    out.beyond_fitted_m = kNaN;
  } else if (z > 0.0) {  // F(0) = 0 holds exactly for every law: depth 0 is never an extrapolation
    if (z < params_.depth_min_m * (1.0 - 1e-12)) out.beyond_fitted_m = params_.depth_min_m - z;
    if (z > params_.depth_max_m * (1.0 + 1e-12)) out.beyond_fitted_m = z - params_.depth_max_m;
    out.extrapolated = out.beyond_fitted_m > 0.0;
  }
  if (has_interval_ && var >= 0.0) {
    const double half = t_ * std::sqrt(var);
    out.low = std::max(0.0, value - half);
    out.high = value + half;
  }
  return out;
}

double Predictor::noise_var_at(double z) const noexcept {
  if (!noise_pressure_) return noise_var_;
  const double area = params_.foot.cross_section_m2(z);  // pressure fits: P = F / A(Z) with the exact A
  return noise_var_ * area * area;
}

double Predictor::exact_area_load(double z) const noexcept {
  return std::exp(ln_q_ + n_ * std::log(z)) * params_.foot.cross_section_m2(z);
}

double Predictor::exact_area_log_slope(double z) const noexcept {
  // Z A'(Z) / A(Z) + n. At Z = thickness the geometry reports the right-hand slope 0; use the left one.
  const double zs = z >= zt_ ? std::nextafter(zt_, 0.0) : z;
  return zs * params_.foot.cross_section_slope_m(zs) / params_.foot.cross_section_m2(zs) + n_;
}

double Predictor::load_N(double z) const noexcept {
  if (!(z >= 0.0) || !std::isfinite(z) || beyond(z)) return kNaN;
  if (z == 0.0) return 0.0;
  if (exact_area_ && z <= zt_) return exact_area_load(z);
  const Piece& pc = piece_at(z);
  return std::exp(pc.ln_c + pc.e * std::log(z));
}

// Safeguarded Newton on g(u) = ln(q A(e^u) e^(n u)) - ln F in u = ln Z over (-inf, ln Zt]. g is increasing;
// for the paper's curved feet it is concave, so Newton converges monotonically from the left after at most one
// overshoot; a bracket with bisection guards any other geometry.
double Predictor::invert_exact_area(double load, bool* converged) const noexcept {
  const double target = std::log(load);
  const double u_top = std::log(zt_);
  const double m_top = exact_area_log_slope(zt_);
  double lo = -kInf, hi = u_top;
  double u = u_top + (target - std::log(f_t_)) / (m_top > 0.0 ? m_top : n_);
  if (!(u < u_top)) u = u_top;
  *converged = false;
  for (int it = 0; it < 100; ++it) {
    const double z = std::exp(u);
    const double a = params_.foot.cross_section_m2(z);
    const double g = ln_q_ + n_ * u + std::log(a) - target;
    if (std::abs(g) <= 1e-14 * std::max(1.0, std::abs(target))) {
      *converged = true;
      return z;
    }
    if (g < 0.0) lo = u; else hi = u;
    const double slope = z * params_.foot.cross_section_slope_m(z) / a + n_;
    double next = (slope > 0.0 && std::isfinite(slope) && std::isfinite(g)) ? u - g / slope : kNaN;
    if (!(next > lo && next < hi)) {
      if (std::isfinite(lo)) {
        next = 0.5 * (lo + hi);
      } else {
        next = hi - std::max(1.0, std::abs(std::isfinite(g) ? g / n_ : 1.0));  // walk down to find a bracket
      }
    }
    if (std::abs(next - u) <= 4e-16 * std::abs(u)) {
      *converged = true;
      return std::exp(next);
    }
    u = next;
  }
  return std::exp(u);
}

double Predictor::depth_m(double load) const noexcept {
  if (!(load >= 0.0) || !std::isfinite(load)) return kNaN;
  if (load == 0.0) return 0.0;
  double z;
  if (load > f_t_) {
    z = std::exp((std::log(load) - high_.ln_c) * high_.inv_e);
  } else if (exact_area_) {
    bool converged = false;
    z = invert_exact_area(load, &converged);
  } else {
    z = std::exp((std::log(load) - low_.ln_c) * low_.inv_e);
  }
  return beyond(z) ? kNaN : z;
}

Prediction Predictor::load_at_depth(double z) const noexcept {
  if (!(z >= 0.0) || !std::isfinite(z)) return finish(kNaN, kNaN, Status::kInvalidInput, kNaN);
  if (z == 0.0) return finish(0.0, 0.0, Status::kOk, 0.0);
  if (beyond(z)) return beyond_range();
  const double f = load_N(z);
  const Piece& pc = piece_at(z);
  const double l = std::log(z);
  const double var = f * f * (pc.alpha + l * (2.0 * pc.beta + l * pc.gamma)) + noise_var_at(z);
  return finish(f, var, Status::kOk, z);
}

Prediction Predictor::depth_for_load(double load) const noexcept {
  if (!(load >= 0.0) || !std::isfinite(load)) return finish(kNaN, kNaN, Status::kInvalidInput, kNaN);
  if (load == 0.0) return finish(0.0, 0.0, Status::kOk, 0.0);
  const double ln_f = std::log(load);
  double z, l, slope;  // depth, ln Z, d ln F / d ln Z
  const Piece* pc;
  Status status = Status::kOk;
  if (load > f_t_) {
    pc = &high_;
    l = (ln_f - high_.ln_c) * high_.inv_e;
    z = std::exp(l);
    slope = high_.e;
  } else if (exact_area_) {
    pc = &low_;
    bool converged = false;
    z = invert_exact_area(load, &converged);
    if (!converged) status = Status::kNotConverged;
    l = std::log(z);
    slope = exact_area_log_slope(z);
  } else {
    pc = &low_;
    l = (ln_f - low_.ln_c) * low_.inv_e;
    z = std::exp(l);
    slope = low_.e;
  }
  if (beyond(z)) return beyond_range();
  // var Z = var F / F'(Z)^2 with F' = F slope / Z:  (var F / F^2) (Z / slope)^2.
  const double rel = pc->alpha + l * (2.0 * pc->beta + l * pc->gamma) + noise_var_at(z) / (load * load);
  const double zs = z / slope;
  return finish(z, rel * zs * zs, status, z);
}

Prediction Predictor::stiffness(double z) const noexcept {
  if (!(z >= 0.0) || !std::isfinite(z)) return finish(kNaN, kNaN, Status::kInvalidInput, kNaN);
  if (beyond(z)) return beyond_range();
  const double f = load_N(z);
  if (z == 0.0) {
    // F ~ c Z^e near 0: dF/dZ -> 0 (e > 1), c (e = 1) or infinity (e < 1).
    const double e = exact_area_ ? exact_area_log_slope(1e-9 * zt_) : piece_at(0.0).e;
    double s = kInf;
    if (e > 1.0) s = 0.0;
    else if (e == 1.0 && !exact_area_) s = std::exp(piece_at(0.0).ln_c);
    return finish(s, kNaN, Status::kOk, 0.0);
  }
  const Piece& pc = piece_at(z);
  const double slope = (exact_area_ && z <= zt_) ? exact_area_log_slope(z) : pc.e;
  const double s = f * slope / z;
  // dS/dtheta = S dlnc + de (S L + F / Z).
  const double l = std::log(z);
  const double w = s * l + f / z;
  const double var = s * s * pc.alpha + 2.0 * s * w * pc.beta + w * w * pc.gamma;
  return finish(s, var, Status::kOk, z);
}

namespace {
template <typename Out, typename Fn>
bool batch(std::span<const double> in, std::span<Out> out, Fn fn) noexcept {
  if (in.size() != out.size()) return false;
  for (std::size_t i = 0; i < in.size(); ++i) out[i] = fn(in[i]);
  return true;
}
}  // namespace

bool Predictor::load_at_depth(std::span<const double> z, std::span<Prediction> out) const noexcept {
  return batch(z, out, [this](double v) { return load_at_depth(v); });
}
bool Predictor::depth_for_load(std::span<const double> f, std::span<Prediction> out) const noexcept {
  return batch(f, out, [this](double v) { return depth_for_load(v); });
}
bool Predictor::stiffness(std::span<const double> z, std::span<Prediction> out) const noexcept {
  return batch(z, out, [this](double v) { return stiffness(v); });
}
bool Predictor::load_N(std::span<const double> z, std::span<double> out) const noexcept {
  return batch(z, out, [this](double v) { return load_N(v); });
}
bool Predictor::depth_m(std::span<const double> f, std::span<double> out) const noexcept {
  return batch(f, out, [this](double v) { return depth_m(v); });
}

std::string Predictor::describe() const {
  const ModelParameters& p = params_;
  const std::string foot = p.foot.name() + " foot";
  if (p.model == models::ModelKind::kArea) return "area law";
  const models::ModelDefinition& def = p.model == models::ModelKind::kRevised && std::isnan(p.a)
                                           ? *models::find_model(models::RevisedConstantArea::kName, models::RevisedConstantArea::kVariant)
                                           : models::definition(p.model);
  const std::string head = std::string(def.name) + " " + std::string(def.load_equation) + " on the " + foot;
  switch (p.model) {
    case models::ModelKind::kPressureSinkage:
      return head + ": K = " + io::number::significant(p.K, 6) + " Pa m^-n, n = " + io::number::significant(p.n, 6);
    case models::ModelKind::kRevised:
      if (std::isnan(p.a))
        return head + " (A = " +
               io::number::significant(std::isnan(p.area_m2) ? p.foot.full_area_m2() : p.area_m2, 6) +
               " m^2): K = " + io::number::significant(p.K, 6) +
               " Pa m^-n, n = " + io::number::significant(p.n, 6);
      return head + ": K = " + io::number::significant(p.K, 6) + " Pa m^-n, n = " + io::number::significant(p.n, 6) +
             ", a = " + io::number::significant(p.a, 6) + " m^(2-b), b = " + io::number::significant(p.b, 6) +
             ", Zt = " + io::number::significant(p.zt_m, 6) + " m";
    case models::ModelKind::kBekker:
      return head + " (w = " + io::number::significant(bekker_width_m(p.foot), 6) +
             " m): k_c = " + io::number::significant(p.k_c, 6) +
             " N m^-(n+1), k_phi = " + io::number::significant(p.k_phi, 6) +
             " N m^-(n+2), n = " + io::number::significant(p.n, 6);
    case models::ModelKind::kArea: break;
  }
  return "area law";
}

std::string Predictor::describe_range() const {
  const ModelParameters& p = params_;
  if (p.valid_depth_bound == DepthBound::kNone) return "at every depth (no bound given)";
  const std::string s = "to " + io::number::fixed(p.valid_depth_max_m * 1e3, 3) + " mm";
  const std::string height = io::number::fixed(p.foot.thickness_m * 1e3, 3) + " mm";
  switch (p.valid_depth_bound) {
    case DepthBound::kFootHeight: return s + " (the foot's height)";
    case DepthBound::kCalibratedDepth:
      return s + " (the deepest fitted depth, beyond the foot's height " + height + ")";
    case DepthBound::kBedDepth: return s + " (the bed's depth: deeper, the foot stands on the container floor)";
    case DepthBound::kNone: break;
  }
  return s;
}

// ---- Stance helper ----------------------------------------------------------------------------------------
namespace {
// StanceOptions::IsValid without building a message (the stance functions are noexcept and allocate nothing).
bool stance_ok(const StanceOptions& o) noexcept {
  return o.gravity_m_s2 > 0.0 && std::isfinite(o.gravity_m_s2) && o.load_factor >= 1.0 && std::isfinite(o.load_factor);
}
}  // namespace

StanceResult stance_sinkage(const Predictor& predictor, double robot_weight_N, int feet_in_stance,
                            const StanceOptions& options) noexcept {
  StanceResult r;
  if (!stance_ok(options) || feet_in_stance < 1 || !(robot_weight_N >= 0.0) ||
      !std::isfinite(robot_weight_N))
    return r;  // status kInvalidInput
  r.load_per_foot_N = options.load_factor * robot_weight_N / feet_in_stance;
  r.sinkage = predictor.depth_for_load(r.load_per_foot_N);
  return r;
}

StanceResult stance_sinkage_for_mass(const Predictor& predictor, double robot_mass_kg, int feet_in_stance,
                                     const StanceOptions& options) noexcept {
  if (!stance_ok(options)) return {};
  return stance_sinkage(predictor, robot_mass_kg * options.gravity_m_s2, feet_in_stance, options);
}

StanceCapacity stance_capacity(const Predictor& predictor, double sinkage_limit_m, int feet_in_stance,
                               const StanceOptions& options) noexcept {
  StanceCapacity c;
  if (!stance_ok(options) || feet_in_stance < 1) return c;
  const Prediction f = predictor.load_at_depth(sinkage_limit_m);
  if (!f.ok()) {
    c.max_robot_weight_N.status = f.status;  // e.g. a limit beyond the model's range
    c.max_robot_weight_N.extrapolated = f.extrapolated;
    return c;
  }
  const double scale = feet_in_stance / options.load_factor;
  c.max_load_per_foot_N = f.value;
  c.max_robot_weight_N = f;
  c.max_robot_weight_N.value = f.value * scale;
  c.max_robot_weight_N.low = f.low * scale;
  c.max_robot_weight_N.high = f.high * scale;
  c.max_robot_mass_kg = c.max_robot_weight_N.value / options.gravity_m_s2;
  return c;
}

}  // namespace terrafit::predict
