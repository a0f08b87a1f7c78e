// terrafit.simulate: one DEM intrusion (docs/dem.md) from a scenario given as a dict, JSON text or a preset
// (foot + sand) with overrides, merged as a JSON merge patch (RFC 7386) onto it and read by the same reader as
// `terrafit simulate --scenario` (unknown keys, wrong types and invalid values raise InputError naming the key).
// The run releases the GIL; at each progress tick of the DEM (every 100-200 steps, outside its parallel
// regions) it takes the GIL back to check for signals (Ctrl-C raises KeyboardInterrupt) and to call the caller's
// progress function when the percentage changes; an exception there ends the run and propagates.
#include <pybind11/stl.h>

#include <algorithm>

#include "bindings.h"
#include "convert.h"
#include "terrafit/dem/scenario.h"
#include "terrafit/error.h"
#include "terrafit/io/json_input.h"

namespace terrafit::python {
namespace {

nlohmann::json scenario_document(const py::object& scenario, const py::object& foot, const py::object& sand,
                                 const py::object& overrides) {
  nlohmann::json doc = nlohmann::json::object();
  if (py::isinstance<py::dict>(scenario)) {
    doc = to_json(scenario, "scenario");
  } else if (py::isinstance<py::str>(scenario)) {
    doc = io::parse_json(scenario.cast<std::string>(), "scenario");
    if (!doc.is_object()) throw InputError("scenario: expected a JSON object");
  } else if (!scenario.is_none()) {
    throw InputError("scenario: expected a dict or JSON text, found a " +
                     std::string(py::str(py::type::of(scenario).attr("__name__"))));
  }
  if (!foot.is_none()) {
    if (doc.contains("foot")) throw InputError("simulate: give foot= or the scenario's \"foot\", not both");
    doc["foot"] = foot.cast<std::string>();
  }
  if (!sand.is_none()) {
    if (doc.contains("sand")) throw InputError("simulate: give sand= or the scenario's \"sand\", not both");
    doc["sand"] = sand.cast<std::string>();
  }
  if (!overrides.is_none()) {
    if (!py::isinstance<py::dict>(overrides)) throw InputError("overrides: expected a dict");
    doc.merge_patch(to_json(overrides, "overrides"));
  }
  return doc;
}

dem::Scenario scenario_of(const py::object& scenario, const py::object& foot, const py::object& sand,
                          const py::object& overrides) {
  const nlohmann::json doc = scenario_document(scenario, foot, sand, overrides);
  // As the CLI: a scenario names its foot and sand (they select the preset every other key keeps).
  dem::Scenario s = dem::scenario_from_json_text(doc.dump(), "scenario", {.require_foot_and_sand = true});
  std::string why;
  if (!s.IsValid(&why)) throw InputError("scenario: " + why);
  return s;
}

}  // namespace

void bind_dem(py::module_& m) {
  py::class_<dem::IntrusionResult>(m, "Simulation", "A DEM intrusion's curve and run facts (SI units).")
      .def_readonly("curve", &dem::IntrusionResult::curve, "the force-depth curve (meta.source = 'dem')")
      .def_property_readonly("depth_m", [](const dem::IntrusionResult& r) { return to_array(r.curve.depth_m); },
                             "depth of the foot's lowest point below the free surface [m]")
      .def_property_readonly("force_N", [](const dem::IntrusionResult& r) { return to_array(r.curve.force_N); },
                             "vertical force on the foot [N]")
      .def_property_readonly("pressure_Pa", [](const dem::IntrusionResult& r) { return to_array(r.curve.pressure_Pa); },
                             "force / cross-section [Pa]")
      .def_property_readonly("scenario", [](const dem::IntrusionResult& r) {
        return to_python(nlohmann::json::parse(r.scenario_json));
      }, "every parameter of the run plus its 'run' facts (seed, version, dt, counts), as a dict")
      .def_readonly("dt_s", &dem::IntrusionResult::dt_s, "time step [s]")
      .def_readonly("rayleigh_time_s", &dem::IntrusionResult::rayleigh_time_s, "[s]")
      .def_readonly("n_bodies", &dem::IntrusionResult::n_bodies)
      .def_readonly("n_spheres", &dem::IntrusionResult::n_spheres)
      .def_readonly("free_surface_z_m", &dem::IntrusionResult::free_surface_z_m, "[m] above the floor")
      .def_readonly("packing_fraction", &dem::IntrusionResult::packing_fraction)
      .def_readonly("max_inertial_number", &dem::IntrusionResult::max_inertial_number)
      .def_readonly("quasi_static", &dem::IntrusionResult::quasi_static)
      .def_readonly("steps", &dem::IntrusionResult::steps)
      .def_readonly("intrusion_steps", &dem::IntrusionResult::intrusion_steps)
      .def_readonly("wall_seconds", &dem::IntrusionResult::wall_seconds, "[s]")
      .def_readonly("cpu_seconds", &dem::IntrusionResult::cpu_seconds, "[s]");

  m.def(
      "scenario",
      [](const py::object& scenario, const py::object& foot, const py::object& sand, const py::object& overrides) {
        return to_python(nlohmann::json::parse(dem::scenario_to_json_text(scenario_of(scenario, foot, sand, overrides))));
      },
      py::arg("scenario") = py::none(), py::kw_only(), py::arg("foot") = py::none(), py::arg("sand") = py::none(),
      py::arg("overrides") = py::none(),
      "The complete scenario simulate() would run, as a dict (every parameter; docs/dem.md lists the keys).");

  m.def(
      "simulate",
      [](const py::object& scenario, const py::object& foot, const py::object& sand, const py::object& overrides,
         const py::object& progress) {
        const dem::Scenario s = scenario_of(scenario, foot, sand, overrides);
        int last_pct = -1;
        const dem::ProgressFn tick = [&progress, &last_pct](double fraction, const std::string& phase) {
          py::gil_scoped_acquire acquire;
          if (PyErr_CheckSignals() != 0) throw py::error_already_set();
          const int pct = static_cast<int>(100.0 * std::clamp(fraction, 0.0, 1.0));
          if (progress.is_none() || pct == last_pct) return;
          last_pct = pct;
          progress(fraction, phase);
        };
        py::gil_scoped_release release;
        return dem::run_intrusion_detailed(s, tick);
      },
      py::arg("scenario") = py::none(), py::kw_only(), py::arg("foot") = py::none(), py::arg("sand") = py::none(),
      py::arg("overrides") = py::none(), py::arg("progress") = py::none(),
      R"(Run one DEM intrusion (what `terrafit simulate` does) and return a Simulation.

scenario: a dict or JSON text in the scenario-file form (docs/dem.md; it names "foot" and "sand"), or None with
  foot= (hemispherical, semicylindrical, rectangular, circular) and sand= (quartz-sand-1/2/3, or a calibrated
  preset quartz-sand-N-calibrated, docs/dem-calibration.md) naming the preset. overrides: a dict merged onto it as a JSON merge patch, e.g.
  {"intrusion": {"max_depth_m": 0.004}, "numerics": {"threads": 1}}. Lengths [m], speeds [m/s], times [s].
progress: None or a function progress(fraction, phase) called when the whole run's percentage changes
  (phase 'settle', 'compact', 'intrude', 'done'); an exception it raises ends the run. Ctrl-C ends it too.
Raises InputError for an invalid scenario, SolverError if the bed does not settle.)");
}

}  // namespace terrafit::python
