// `terrafit compare A.csv B.csv [--out X.html] [--json X.json]`: curve A (candidate: simulation or model)
// against curve B (reference: test) -- overlay, difference A - B, ratio A / B, RMSE / max error / bias
// overall and by depth band. Prints the metrics; writes the HTML page and JSON sidecar when asked. See
// docs/report.md.
#include <cmath>
#include <iostream>
#include <memory>

#include "command.h"
#include "read_flags.h"
#include "terrafit/error.h"
#include "terrafit/io/csv.h"
#include "terrafit/io/number_format.h"
#include "terrafit/io/output_set.h"
#include "terrafit/report/report.h"

namespace terrafit::cli {
namespace {

struct CompareCliOptions {
  std::string a, b;
  std::string out, json, title = "terrafit curve comparison";
  double ratio_floor_N = report::CompareOptions{}.ratio_floor_N;
  io::ReadOptions read;
};

int run_compare(const CompareCliOptions& o) {
  report::CompareOptions opt;
  opt.ratio_floor_N = o.ratio_floor_N;
  std::string why;
  if (!opt.IsValid(&why)) throw InputError("compare: " + why);
  io::OutputSet outputs;  // checked now, written together at the end (docs/robustness.md)
  outputs.add_file(o.out, "--out");
  outputs.add_file(o.json, "--json");
  const Recording a = io::read_curve_csv(o.a, o.read);
  const Recording b = io::read_curve_csv(o.b, o.read);
  const report::Report r = report::build_curve_comparison_report(a, b, opt, o.title);
  if (!o.out.empty()) outputs.stage(o.out, r.page.render());
  if (!o.json.empty()) outputs.stage(o.json, json_text(r.json));
  outputs.commit();
  const auto& m = r.json["metrics"];
  auto num = [](const nlohmann::json& v, double scale = 1.0) {
    return v.is_number() ? io::number::readable(v.get<double>() * scale, 4) : std::string("n/a");
  };
  std::cout << "A = " << o.a << "\nB = " << o.b << "\n";
  std::cout << "overlap " << num(r.json["overlap_m"][0], 1e3) << " - " << num(r.json["overlap_m"][1], 1e3)
            << " mm, " << m["n"].get<int>() << " points (error = A - B)\n";
  std::cout << "  RMSE " << num(m["rmse"]) << " N, max |A-B| " << num(m["max_abs_error"]) << " N at "
            << num(m["x_at_max_error"], 1e3) << " mm, bias " << num(m["bias"]) << " N, NRMSE "
            << num(m["nrmse"]) << ", R^2 " << num(m["r2"]) << ", median A/B " << num(r.json["median_ratio"])
            << "\n";
  for (const auto& band : r.json["bands"]) {
    const auto& bm = band["metrics"];
    std::cout << "  " << num(band["low_m"], 1e3) << " - "
              << (band["high_m"].is_number() ? num(band["high_m"], 1e3) : "inf") << " mm: n "
              << bm["n"].get<int>() << ", RMSE " << num(bm["rmse"]) << " N, bias " << num(bm["bias"])
              << " N\n";
  }
  if (!o.out.empty()) std::cout << "report: " << o.out << "\n";
  if (!o.json.empty()) std::cout << "data:   " << o.json << "\n";
  return kExitOk;
}

const bool registered = register_command(
    "compare", "Compare curve A (simulation/model) with curve B (test): overlay, difference, ratio, metrics",
    [](CLI::App& sub) {
      auto o = std::make_shared<CompareCliOptions>();
      sub.add_option("A", o->a, "candidate curve CSV (simulation or model)")->required();
      sub.add_option("B", o->b, "reference curve CSV (test)")->required();
      add_read_flags(sub, o->read);
      sub.add_option("--out,-o", o->out, "HTML page to write");
      sub.add_option("--json", o->json, "JSON sidecar to write");
      sub.add_option("--title", o->title, "page title")->capture_default_str();
      sub.add_option("--ratio-floor", o->ratio_floor_N, "A/B only where |B| >= this force [N]")
          ->capture_default_str();
      return Runner([o] { return run_compare(*o); });
    });

}  // namespace
}  // namespace terrafit::cli
