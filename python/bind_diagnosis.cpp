// terrafit.diagnose: the single-pair mismatch diagnosis (docs/diagnosis.md) on two curve files, Recordings or
// Curves, with the same reading and foot rules as `terrafit diagnose --sim --real`: the recordings' combined
// curves with their replicates and rig evidence, the foot from the argument or the curves' `# foot` lines, the
// scale from REAL's (else SIM's) `# foot_scale`. terrafit.diagnose_joint: `terrafit diagnose --pairs`;
// terrafit.confirm: `terrafit diagnose --confirm` on a Diagnosis (docs/python.md).
#include <pybind11/stl.h>

#include <cmath>

#include "bindings.h"
#include "convert.h"
#include "terrafit/diagnosis/confirm.h"
#include "terrafit/diagnosis/diagnosis.h"
#include "terrafit/diagnosis/joint.h"
#include "terrafit/error.h"
#include "terrafit/io/csv.h"

namespace terrafit::python {
namespace {

namespace td = diagnosis;

std::vector<std::string> names(const std::vector<td::Effect>& effects) {
  std::vector<std::string> out;
  for (td::Effect e : effects) out.emplace_back(td::to_string(e));
  return out;
}

py::dict parameters(const std::vector<calibration::Parameter>& ps) {
  py::dict d;
  for (const auto& p : ps) d[py::str(p.name)] = py::cast(p);
  return d;
}

Recording recording_of(const py::handle& obj, const char* what) {
  if (py::isinstance<Recording>(obj)) return obj.cast<Recording>();
  if (py::isinstance<Curve>(obj)) {
    Recording r;
    r.combined = obj.cast<Curve>();
    r.replicates = {r.combined};
    return r;
  }
  if (py::isinstance<py::str>(obj) || py::hasattr(obj, "__fspath__")) {
    const std::string path = py::str(obj);
    py::gil_scoped_release release;
    return io::read_curve_csv(path);
  }
  throw InputError(std::string(what) + ": expected a curve CSV path, a terrafit.Recording or a terrafit.Curve, found a " +
                   std::string(py::str(py::type::of(obj).attr("__name__"))));
}

void set_condition(double* field, const py::object& v, const char* name) {
  if (v.is_none()) return;
  *field = v.cast<double>();
  if (!(*field > 0) || !std::isfinite(*field))
    throw InputError(std::string(name) + ": expected a positive number, found " + std::to_string(*field));
}

}  // namespace

void bind_diagnosis(py::module_& m) {
  py::class_<td::Verdict>(m, "Verdict", "The diagnosis' answer: the `verdict` object of its JSON.")
      .def_property_readonly("effect", [](const td::Verdict& v) { return std::string(td::to_string(v.effect)); },
                             "best explanation: an effect name, 'none' or 'unexplained'")
      .def_property_readonly("effects", [](const td::Verdict& v) { return names(v.effects); })
      .def_property_readonly("ambiguous_with", [](const td::Verdict& v) { return names(v.ambiguous_with); },
                             "effects the data cannot tell from it (dAICc < 2)")
      .def_property_readonly("parameters", [](const td::Verdict& v) { return parameters(v.parameters); })
      .def_readonly("separating_measurement", &td::Verdict::separating_measurement)
      .def_readonly("delta_aicc_next", &td::Verdict::delta_aicc_next)
      .def_readonly("delta_aicc_none", &td::Verdict::delta_aicc_none)
      .def_readonly("chi2_per_dof", &td::Verdict::chi2_per_dof)
      .def_readonly("lack_of_fit_p", &td::Verdict::lack_of_fit_p)
      .def_readonly("lack_of_fit", &td::Verdict::lack_of_fit)
      .def_readonly("documented_p", &td::Verdict::documented_p)
      .def_readonly("text", &td::Verdict::text, "the sentence a person acts on")
      .def("__repr__", [](const td::Verdict& v) { return "<terrafit.Verdict " + std::string(td::to_string(v.effect)) + ">"; });

  py::class_<td::Diagnosis>(m, "Diagnosis", "A mismatch diagnosis; to_json() gives every field `--json` writes.")
      .def_readonly("foot", &td::Diagnosis::foot)
      .def_readonly("verdict", &td::Diagnosis::verdict)
      .def_readonly("rmse_before_N", &td::Diagnosis::rmse_before_N, "RMS(REAL - SIM) on the grid [N]")
      .def_readonly("rmse_after_N", &td::Diagnosis::rmse_after_N, "RMS(REAL - corrected SIM) [N]")
      .def_readonly("warnings", &td::Diagnosis::warnings)
      .def_property_readonly("depth_m", [](const td::Diagnosis& d) { return to_array(d.grid.z_m); }, "grid [m]")
      .def_property_readonly("difference_N", [](const td::Diagnosis& d) { return to_array(d.difference_N); },
                             "REAL - SIM on the grid [N]")
      .def_property_readonly("candidates", [](const td::Diagnosis& d) { return to_python(td::to_json(d)["candidates"]); },
                             "every fitted candidate as in the JSON (best first)")
      .def("to_json", [](const td::Diagnosis& d) { return to_python(td::to_json(d)); })
      .def("summary", [](const td::Diagnosis& d) { return td::summary_text(d); }, "the text `terrafit diagnose` prints")
      .def("html", [](const td::Diagnosis& d, const std::string& title) { return td::render_html(d, title); },
           py::arg("title") = "Mismatch diagnosis", "a self-contained HTML report");

  m.def(
      "diagnose",
      [](const py::object& sim, const py::object& real, const py::object& foot, const py::object& foot_scale,
         const py::object& speed, const py::object& bed_depth, const py::object& width, const py::object& density,
         bool use_metadata) {
        const Recording s = recording_of(sim, "sim"), r = recording_of(real, "real");
        td::DiagnoseOptions opt;
        set_condition(&opt.speed_m_per_s, speed, "speed_m_per_s");
        set_condition(&opt.bed_depth_m, bed_depth, "bed_depth_m");
        set_condition(&opt.container_width_m, width, "container_width_m");
        set_condition(&opt.bulk_density_kg_m3, density, "bulk_density_kg_m3");
        opt.use_curve_metadata = use_metadata;
        std::string why;
        if (!opt.IsValid(&why)) throw InputError("diagnose: " + why);
        geometry::Foot f;
        if (!foot.is_none() && py::isinstance<geometry::Foot>(foot)) {
          f = foot_argument(foot, foot_scale);
        } else {
          std::string name = foot.is_none() ? "" : foot.cast<std::string>();
          if (name.empty()) name = r.combined.meta.foot.empty() ? s.combined.meta.foot : r.combined.meta.foot;
          if (name.empty() && !r.replicates.empty()) name = r.replicates.front().meta.foot;
          if (name.empty()) throw InputError("diagnose: expected foot= (the curves carry no '# foot' metadata)");
          // REAL's metadata wins over SIM's: the scale is a fact of the test.
          const double scale = foot_scale.is_none()
                                   ? geometry::foot_scale_from_metadata(
                                         r.combined.meta, geometry::foot_scale_from_metadata(s.combined.meta, 1.0, "sim"),
                                         "real")
                                   : foot_scale.cast<double>();
          f = foot_argument(py::str(name), py::float_(scale));
        }
        py::gil_scoped_release release;
        return td::diagnose(s, r, f, opt);
      },
      py::arg("sim"), py::arg("real"), py::kw_only(), py::arg("foot") = py::none(), py::arg("foot_scale") = py::none(),
      py::arg("speed_m_per_s") = py::none(), py::arg("bed_depth_m") = py::none(),
      py::arg("container_width_m") = py::none(), py::arg("bulk_density_kg_m3") = py::none(),
      py::arg("use_curve_metadata") = true,
      R"(Locate and explain the mismatch between a simulated (sim) and a recorded (real) curve.

sim, real: curve CSV paths, terrafit.Recording (replicates used for the noise) or terrafit.Curve.
foot: a paper foot's name or a terrafit.Foot; None = the curves' '# foot' line. foot_scale: None = REAL's
  (else SIM's) '# foot_scale', else 1. REAL's test conditions, None = its metadata: speed_m_per_s [m/s],
  bed_depth_m [m], container_width_m [m], bulk_density_kg_m3 [kg/m^3].
Returns a Diagnosis (verdict.effect, verdict.ambiguous_with, verdict.text, to_json()). Raises InputError for
unusable curves or options.)");

  py::class_<td::JointDiagnosis>(m, "JointDiagnosis",
                                 "One verdict from several test conditions; to_json() gives every field `--json` writes.")
      .def_readonly("labels", &td::JointDiagnosis::labels, "the entries' labels")
      .def_readonly("single", &td::JointDiagnosis::single, "each entry diagnosed on its own (Diagnosis)")
      .def_property_readonly("effect", [](const td::JointDiagnosis& d) { return std::string(td::to_string(d.verdict.effect)); },
                             "the effect named first on the joint evidence, 'none' or 'unexplained'")
      .def_property_readonly("ambiguous_with", [](const td::JointDiagnosis& d) { return names(d.verdict.ambiguous_with); })
      .def_property_readonly("text", [](const td::JointDiagnosis& d) { return d.verdict.text; }, "the joint verdict's sentence")
      .def_property_readonly("proposal", [](const td::JointDiagnosis& d) { return to_python(td::to_json(d)["verdict"]["proposal"]); },
                             "the next test that separates the look-alikes (as in the JSON; empty condition = none)")
      .def_property_readonly("candidates", [](const td::JointDiagnosis& d) { return to_python(td::to_json(d)["candidates"]); },
                             "every joint candidate with its shared parameters (best first)")
      .def("to_json", [](const td::JointDiagnosis& d) { return to_python(td::to_json(d)); })
      .def("summary", [](const td::JointDiagnosis& d) { return td::summary_text(d); }, "the text `terrafit diagnose --pairs` prints")
      .def("html", [](const td::JointDiagnosis& d, const std::string& title) { return td::render_html(d, title); },
           py::arg("title") = "Joint mismatch diagnosis", "a self-contained HTML page")
      .def("__repr__", [](const td::JointDiagnosis& d) {
        return "<terrafit.JointDiagnosis " + std::string(td::to_string(d.verdict.effect)) + " over " +
               std::to_string(d.labels.size()) + " conditions>";
      });

  m.def(
      "diagnose_joint",
      [](const py::object& pairs, bool use_metadata) {
        const std::string path = py::str(pairs);
        td::DiagnoseOptions opt;
        opt.use_curve_metadata = use_metadata;
        py::gil_scoped_release release;
        return td::diagnose_joint(td::read_joint_pairs(path), opt);
      },
      py::arg("pairs"), py::kw_only(), py::arg("use_curve_metadata") = true,
      R"(One verdict from several SIM/REAL pairs (`terrafit diagnose --pairs PAIRS.json`).

pairs: the PAIRS.json path (schema: docs/data-format.md, "Joint diagnosis pairs"); curve paths in it are
relative to its folder. Returns a JointDiagnosis (effect, ambiguous_with, text, proposal, single, to_json()).
Raises InputError naming the file and entry for a bad pairs file.)");

  py::class_<td::ConfirmResult>(m, "ConfirmResult", "The DEM's confirmation of a verdict; to_json() as `--confirm` writes.")
      .def_readonly("confirmable", &td::ConfirmResult::confirmable, "the DEM has a switch for the effect")
      .def_readonly("effect", &td::ConfirmResult::effect)
      .def_readonly("note", &td::ConfirmResult::note, "why not confirmable, or what was done")
      .def_readonly("parameter", &td::ConfirmResult::parameter)
      .def_readonly("unit", &td::ConfirmResult::unit)
      .def_readonly("value", &td::ConfirmResult::value, "the calibrated DEM parameter (NaN unless usable)")
      .def_readonly("ci95_low", &td::ConfirmResult::ci95_low)
      .def_readonly("ci95_high", &td::ConfirmResult::ci95_high)
      .def_readonly("usable", &td::ConfirmResult::usable)
      .def_readonly("unusable_reason", &td::ConfirmResult::unusable_reason)
      .def_readonly("within_noise", &td::ConfirmResult::within_noise)
      .def_readonly("rmse_sim_N", &td::ConfirmResult::rmse_sim_N, "RMS(REAL - SIM) [N]")
      .def("to_json", [](const td::ConfirmResult& r) { return to_python(r.to_json()); })
      .def("__repr__", [](const td::ConfirmResult& r) {
        return "<terrafit.ConfirmResult " + r.effect + (r.usable ? " usable>" : " not usable>");
      });

  m.def(
      "confirm",
      [](const td::Diagnosis& d, const py::object& real, const std::string& scenario, int max_runs, int replicates,
         const std::string& effect, int threads) {
        const Recording r = recording_of(real, "real");
        td::ConfirmOptions co;
        co.scenario_path = scenario;
        co.max_runs = max_runs;
        co.replicates = replicates;
        co.effect = effect;
        co.threads = threads;
        std::string why;
        if (!co.IsValid(&why)) throw InputError("confirm: " + why);
        py::gil_scoped_release release;
        return td::confirm_in_dem(d, r.combined, co);
      },
      py::arg("diagnosis"), py::arg("real"), py::kw_only(), py::arg("scenario"), py::arg("max_runs") = 6,
      py::arg("replicates") = 3, py::arg("effect") = "", py::arg("threads") = 1,
      R"(Re-simulate a verdict's physics in the DEM and calibrate its parameter (`terrafit diagnose --confirm`).

diagnosis: a Diagnosis of a DEM-made SIM; real: REAL's curve (path, Recording or Curve); scenario: SIM's
scenario JSON path. max_runs DEM settings at most, replicates bed seeds each; effect: a look-alike to confirm
instead of the verdict's. Slow (DEM runs). Returns a ConfirmResult; its value is NaN unless usable.)");

  m.def(
      "confirm_ladder",
      [](const td::Diagnosis& d, const std::string& scenario, int max_runs, const std::string& effect) {
        td::ConfirmOptions co;
        co.scenario_path = scenario;
        co.max_runs = max_runs;
        co.effect = effect;
        std::string why;
        if (!co.IsValid(&why)) throw InputError("confirm_ladder: " + why);
        const std::string text = io::read_file(scenario);
        std::vector<std::pair<std::string, py::object>> out;
        for (const auto& [setting, json] : td::confirm_ladder(d, text, co))
          out.emplace_back(setting, to_python(nlohmann::json::parse(json)));
        return out;
      },
      py::arg("diagnosis"), py::arg("scenario"), py::kw_only(), py::arg("max_runs") = 6, py::arg("effect") = "",
      "The DEM settings confirm() would run first, as (setting, scenario dict) pairs; no DEM run.");
}

}  // namespace terrafit::python
