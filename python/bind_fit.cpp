// terrafit.fit and the result types: the C++ FitResult bound as is, with the fields of its JSON form
// (parameters with value/stderr/ci95, statistics with usable and unusable_reasons). A fit that is not usable is
// returned (usable False, unusable_reasons say why), as `terrafit fit` still writes its report; fit(...,
// require_usable=True) raises SolverError instead, and Predictor.from_fit always refuses one.
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <cmath>
#include <optional>

#include "bindings.h"
#include "convert.h"
#include "terrafit/calibration/fit.h"
#include "terrafit/error.h"
#include "terrafit/io/csv.h"
#include "terrafit/io/json_input.h"

namespace terrafit::python {
namespace {

namespace tc = calibration;

// The statistics as the JSON writes them: FitStatistics plus the usability verdict of the whole result.
struct Statistics {
  tc::FitStatistics s;
  bool usable = false;
  std::vector<std::string> unusable_reasons;
};

std::string json_text(const nlohmann::json& j) {
  return j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
}

tc::FitResult fit_from_object(const py::handle& obj) {
  if (py::isinstance<tc::FitResult>(obj)) return obj.cast<tc::FitResult>();
  if (py::isinstance<py::str>(obj)) return tc::FitResult::from_json(io::parse_json(obj.cast<std::string>(), "<json>"));
  if (py::isinstance<py::dict>(obj)) return tc::FitResult::from_json(to_json(obj, "fit"));
  throw InputError("fit: expected a terrafit.FitResult, its JSON text or its dict, found a " +
                   std::string(py::str(py::type::of(obj).attr("__name__"))));
}

}  // namespace

tc::FitResult fit_argument(const py::handle& obj) { return fit_from_object(obj); }

void bind_fit(py::module_& m) {
  py::class_<tc::Parameter>(m, "Parameter",
                            "A fitted parameter: value, standard error and 95 % interval in `unit` (SI).")
      .def_readonly("name", &tc::Parameter::name)
      .def_readonly("value", &tc::Parameter::value)
      .def_readonly("stderr", &tc::Parameter::stderr_, "standard error (NaN if fixed or not estimable)")
      .def_property_readonly("ci95", [](const tc::Parameter& p) { return py::make_tuple(p.ci95_low, p.ci95_high); },
                             "(low, high): value -/+ t(0.975, dof) stderr")
      .def_readonly("unit", &tc::Parameter::unit)
      .def_readonly("vary", &tc::Parameter::vary)
      .def_readonly("min", &tc::Parameter::min)
      .def_readonly("max", &tc::Parameter::max)
      .def_readonly("at_bound", &tc::Parameter::at_bound)
      .def("__repr__", [](const tc::Parameter& p) {
        return "<terrafit.Parameter " + p.name + " = " + std::to_string(p.value) + " +/- " +
               std::to_string(p.stderr_) + " " + p.unit + ">";
      });

  py::class_<Statistics>(m, "FitStatistics", "Fit statistics, the `statistics` object of the fit JSON.")
      .def_property_readonly("n_points", [](const Statistics& s) { return s.s.n_points; })
      .def_property_readonly("n_varying", [](const Statistics& s) { return s.s.n_varying; })
      .def_property_readonly("dof", [](const Statistics& s) { return s.s.dof; })
      .def_property_readonly("chi2", [](const Statistics& s) { return s.s.chi2; })
      .def_property_readonly("reduced_chi2", [](const Statistics& s) { return s.s.reduced_chi2; })
      .def_property_readonly("r2", [](const Statistics& s) { return s.s.r2; })
      .def_property_readonly("adj_r2", [](const Statistics& s) { return s.s.adj_r2; })
      .def_property_readonly("rmse", [](const Statistics& s) { return s.s.rmse; }, "in the fitted quantity's unit")
      .def_property_readonly("aic", [](const Statistics& s) { return s.s.aic; })
      .def_property_readonly("aicc", [](const Statistics& s) { return s.s.aicc; })
      .def_property_readonly("bic", [](const Statistics& s) { return s.s.bic; })
      .def_property_readonly("durbin_watson", [](const Statistics& s) { return s.s.durbin_watson; })
      .def_property_readonly("runs_z", [](const Statistics& s) { return s.s.runs_z; })
      .def_property_readonly("runs_p", [](const Statistics& s) { return s.s.runs_p; })
      .def_property_readonly("converged", [](const Statistics& s) { return s.s.converged; })
      .def_property_readonly("termination", [](const Statistics& s) { return std::string(tc::to_string(s.s.termination)); })
      .def_property_readonly("iterations", [](const Statistics& s) { return s.s.iterations; })
      .def_property_readonly("fast_path", [](const Statistics& s) { return s.s.fast_path; },
                             "solved by the power-law fast path (TinySolver, optimum certified), not the general engine")
      .def_property_readonly("covariance_scaled", [](const Statistics& s) { return s.s.covariance_scaled; })
      .def_property_readonly("covariance_ok", [](const Statistics& s) { return s.s.covariance_ok; })
      .def_property_readonly("method", [](const Statistics& s) { return s.s.method; })
      .def_property_readonly("message", [](const Statistics& s) { return s.s.message; })
      .def_readonly("usable", &Statistics::usable)
      .def_readonly("unusable_reasons", &Statistics::unusable_reasons);

  py::class_<tc::FitResult>(m, "FitResult",
                            "A calibration result: the fields of `terrafit fit --json`. Not usable fits are "
                            "returned too: check `usable` (or pass require_usable=True to fit()).")
      .def_readonly("model", &tc::FitResult::model)
      .def_readonly("target", &tc::FitResult::target, "fitted quantity: pressure_Pa, force_N or area_m2")
      .def_property_readonly("parameters",
                             [](const tc::FitResult& f) {
                               py::dict d;  // insertion order = parameter_order
                               for (const auto& p : f.parameters) d[py::str(p.name)] = py::cast(p);
                               return d;
                             },
                             "name -> Parameter, in the fit's parameter order")
      .def_property_readonly("parameter_order",
                             [](const tc::FitResult& f) {
                               std::vector<std::string> names;
                               for (const auto& p : f.parameters) names.push_back(p.name);
                               return names;
                             })
      .def("__getitem__",
           [](const tc::FitResult& f, const std::string& name) {
             for (const auto& p : f.parameters)
               if (p.name == name) return p;
             throw py::key_error(name);
           },
           "fit['K'] is the Parameter K; KeyError for a name the fit does not have")
      .def_readonly("covariance", &tc::FitResult::covariance, "over the varying parameters, parameter order")
      .def_readonly("correlation", &tc::FitResult::correlation)
      .def_property_readonly("statistics",
                             [](const tc::FitResult& f) {
                               return Statistics{f.statistics, f.usable(), f.unusable_reasons()};
                             })
      .def_property_readonly("usable", &tc::FitResult::usable)
      .def_property_readonly("unusable_reasons", &tc::FitResult::unusable_reasons,
                             "one sentence per failed criterion (docs/statistics.md); empty when usable")
      .def_property_readonly("depth_range_m",
                             [](const tc::FitResult& f) {
                               if (f.x.empty()) return py::make_tuple(py::none(), py::none());
                               const auto [lo, hi] = std::minmax_element(f.x.begin(), f.x.end());
                               return py::make_tuple(*lo, *hi);
                             })
      .def_property_readonly("x", [](const tc::FitResult& f) { return to_array(f.x); }, "depth [m]")
      .def_property_readonly("observed", [](const tc::FitResult& f) { return to_array(f.observed); })
      .def_property_readonly("fitted", [](const tc::FitResult& f) { return to_array(f.fitted); })
      .def_property_readonly("residuals", [](const tc::FitResult& f) { return to_array(f.residuals); },
                             "observed - fitted, in the target's unit")
      .def_readonly("warnings", &tc::FitResult::warnings)
      .def_property_readonly("context", [](const tc::FitResult& f) { return to_python(f.context); })
      .def("brief_report", &tc::FitResult::brief_report)
      .def("full_report", &tc::FitResult::full_report, "the lmfit-style report `terrafit fit` prints")
      .def("to_json", [](const tc::FitResult& f) { return to_python(f.to_json()); }, "the fit JSON as a dict")
      .def("to_json_text", [](const tc::FitResult& f) { return json_text(f.to_json()); },
           "the fit JSON as `terrafit fit --json` writes it")
      .def("save", [](const tc::FitResult& f, const py::object& path) {
             io::write_file_atomic(py::str(path), json_text(f.to_json()));
           }, py::arg("path"), "Write the fit JSON (atomically): the input of `terrafit predict --fit`.")
      .def_static("from_json", &fit_from_object, py::arg("document"),
                  "A FitResult from its JSON text or dict. Raises InputError on a malformed document.")
      .def("__repr__", [](const tc::FitResult& f) { std::string b = f.brief_report();
        while (!b.empty() && b.back() == '\n') b.pop_back();
        return "<terrafit.FitResult " + b + ">"; });

  m.def(
      "load_fit",
      [](const py::object& path) {
        const std::string p = py::str(path);
        try {
          return tc::FitResult::from_json(io::parse_json(io::read_file(p), p));
        } catch (const InputError& e) {
          const std::string what = e.what();
          if (what.rfind(p, 0) == 0) throw;
          throw InputError(p + ": " + what);
        }
      },
      py::arg("path"), "Read a fit JSON file (as `terrafit fit --json` writes it).");

  m.def(
      "fit",
      [](const py::object& data, const py::object& force, const py::object& foot, const std::string& model,
         const py::object& foot_scale, const py::object& sd, const std::string& weights, bool absolute_sigma,
         const std::string& loss, double loss_scale, const py::object& zt, int max_iterations, bool require_usable) {
        Curve curve;
        if (py::isinstance<Recording>(data) || py::isinstance<Curve>(data)) {
          if (!force.is_none()) throw InputError("fit: force_N goes with a depth array, not with a Curve or Recording");
          curve = py::isinstance<Recording>(data) ? data.cast<Recording>().combined : data.cast<Curve>();
        } else {
          if (force.is_none()) throw InputError("fit: expected force_N [N] beside depth_m [m]");
          curve.depth_m = to_vector(data, "depth_m");
          curve.force_N = to_vector(force, "force_N");
          if (!sd.is_none()) curve.sd_N = to_vector(sd, "sd_N");
          curve.validate("fit data");
        }
        geometry::Foot f;
        if (foot.is_none()) {
          // As `terrafit fit`: the curve's own `# foot:` and `# foot_scale:` lines.
          if (curve.meta.foot.empty())
            throw InputError("fit: foot is required (a name or a terrafit.Foot; the data carry no '# foot:' line)");
          const double scale = foot_scale.is_none() ? geometry::foot_scale_from_metadata(curve.meta, 1.0, "curve")
                                                    : foot_scale.cast<double>();
          f = foot_argument(py::str(curve.meta.foot), py::float_(scale));
        } else {
          f = foot_argument(foot, foot_scale);
        }
        tc::ModelOptions mo;
        mo.fit.weights = tc::weight_kind_from_string(weights);
        mo.fit.absolute_sigma = absolute_sigma;
        mo.fit.loss = tc::loss_kind_from_string(loss);
        mo.fit.loss_scale = loss_scale;
        mo.fit.max_iterations = max_iterations;
        std::string why;
        if (!mo.fit.IsValid(&why)) throw InputError("fit options: " + why);
        if (py::isinstance<py::str>(zt)) {
          if (zt.cast<std::string>() != "auto")
            throw InputError("zt: expected 'auto', a depth in m or None, found '" + zt.cast<std::string>() + "'");
          mo.zt_mode = tc::ZtMode::kAuto;
        } else if (!zt.is_none()) {
          mo.zt_m = zt.cast<double>();
          if (!(mo.zt_m > 0) || !std::isfinite(mo.zt_m))
            throw InputError("zt: expected a positive depth in m, found " + std::to_string(mo.zt_m));
        }
        const auto kind = models::model_kind_from_string(model);
        tc::FitResult r;
        {
          py::gil_scoped_release release;
          r = tc::fit_model(kind, curve, f, mo);
        }
        if (require_usable && !r.usable()) throw SolverError("the fit is not usable: " + r.why_not_usable());
        return r;
      },
      py::arg("depth_m"), py::arg("force_N") = py::none(), py::kw_only(), py::arg("foot") = py::none(),
      py::arg("model") = "pressure-sinkage", py::arg("foot_scale") = py::none(), py::arg("sd_N") = py::none(),
      py::arg("weights") = "none", py::arg("absolute_sigma") = false, py::arg("loss") = "none",
      py::arg("loss_scale") = 0.0, py::arg("zt") = py::none(), py::arg("max_iterations") = 200,
      py::arg("require_usable") = false,
      R"(Fit one of the paper's models to a force-depth curve (what `terrafit fit` does).

depth_m: depths [m] (strictly increasing, >= 0) with force_N [N]; or a terrafit.Curve / Recording (its
  combined curve) in place of both.
foot: a paper foot's name (hemispherical, semicylindrical, rectangular, circular) with foot_scale (linear
  scale, default 1; 0.25 = the DEM feet), or a terrafit.Foot. None: the curve's '# foot:' metadata.
model: pressure-sinkage (P = K Z^n; K [Pa m^-n], n [-]), revised (Table 6; K, n, a, b, Z_t [m]) or area.
sd_N: per-point force SD [N] (with weights='sd': weights 1/sigma^2). loss: none | huber | cauchy, loss_scale in
  the residuals' unit (0 = from the MAD). zt: revised-model breakpoint, None (the foot's thickness), 'auto'
  or a depth [m].
Returns a FitResult. A fit that is not usable is returned with usable False and unusable_reasons; with
require_usable=True it raises SolverError instead. Bad input raises InputError.)");
}

}  // namespace terrafit::python
