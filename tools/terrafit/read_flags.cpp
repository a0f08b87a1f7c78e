#include "read_flags.h"

#include "command.h"


namespace terrafit::cli {

void add_read_flags(CLI::App& sub, io::ReadOptions& options) {
  static const CLI::Validator non_negative =
      number_where([](double x) { return x >= 0; }, "a depth >= 0 in m", "METRES>=0");
  sub.add_option("--depth-tolerance", options.depth_tolerance_m,
                 "largest depth reversal read as jitter and resolved by isotonic regression [m] "
                 "(default: from each replicate's depth resolution and jitter)")
      ->check(non_negative);
  sub.add_flag("--remove-tare", options.remove_tare,
               "subtract the measured force offset at zero depth (tare) from the curves");
  sub.add_flag("--strict-depth", options.strict_monotone,
               "refuse any depth that does not increase (reversal, repeat, unloading) instead of resolving it");
}

}  // namespace terrafit::cli

#include <iostream>

#include "terrafit/error.h"
#include "terrafit/geometry/foot_json.h"
#include "terrafit/io/json_input.h"

namespace terrafit::cli {

namespace {
// A length option: a finite number > 0 in m.
const CLI::Validator& length_check() {
  static const CLI::Validator v = number_where([](double x) { return x > 0; }, "a positive length in m", "METRES>0");
  return v;
}
}  // namespace

bool FootFlags::dimensioned() const {
  return diameter > 0 || radius > 0 || length > 0 || width > 0 || height > 0;
}

double FootFlags::scale() const {
  if (alias_scale > 0 && foot_scale > 0)
    throw InputError("--scale is the old spelling of --foot-scale: give one of them");
  if (alias_scale > 0 && !alias_noted) {
    std::cerr << "terrafit: note: --scale is deprecated; use --foot-scale\n";
    alias_noted = true;
  }
  return alias_scale > 0 ? alias_scale : foot_scale;
}

void FootFlags::check() const {
  if (alias_scale > 0 && foot_scale > 0)
    throw InputError("--scale is the old spelling of --foot-scale: give one of them");
  const bool scaled = alias_scale > 0 || foot_scale > 0;
  const char* scale_name = alias_scale > 0 ? "--scale" : "--foot-scale";
  // The dimensions given, by name, for the messages.
  std::vector<std::string> dims;
  if (diameter > 0) dims.push_back("--diameter");
  if (radius > 0) dims.push_back("--radius");
  if (length > 0) dims.push_back("--length");
  if (width > 0) dims.push_back("--width");
  if (height > 0) dims.push_back("--height");
  if (!foot_json.empty()) {
    if (!foot.empty()) throw InputError("--foot-json gives the whole foot: it does not combine with --foot");
    if (!dims.empty()) throw InputError("--foot-json gives the whole foot: it does not combine with " + dims.front());
    if (scaled) throw InputError(std::string("--foot-json gives the whole foot: it does not combine with ") + scale_name);
    return;
  }
  if (dims.empty()) return;
  if (foot.empty())
    throw InputError(dims.front() + " is a dimension of a foot: give --foot SHAPE with it (e.g. --foot circular "
                                    "--diameter 0.08)");
  if (scaled)
    throw InputError(std::string(scale_name) + " scales the paper's foot; a foot given by its dimensions (" +
                     dims.front() + ") is not scaled: give one of them");
  const geometry::FootShape shape = geometry::foot_shape_from_string(foot);
  const std::string name(geometry::to_string(shape));
  // What each shape takes: required, optional.
  std::vector<std::string> takes;
  switch (shape) {
    case geometry::FootShape::kCircular: takes = {"--diameter", "--radius", "--height"}; break;
    case geometry::FootShape::kRectangular: takes = {"--length", "--width", "--height"}; break;
    case geometry::FootShape::kHemispherical: takes = {"--radius", "--height"}; break;
    case geometry::FootShape::kSemicylindrical: takes = {"--radius", "--height", "--length"}; break;
  }
  for (const std::string& d : dims)
    if (std::find(takes.begin(), takes.end(), d) == takes.end())
      throw InputError(d + " is not a dimension of a " + name + " foot (it takes " + [&] {
        std::string t;
        for (const auto& x : takes) t += (t.empty() ? "" : ", ") + x;
        return t;
      }() + ")");
  auto need = [&](bool ok, const std::string& what) {
    if (!ok) throw InputError("--foot " + name + " given by its dimensions needs " + what);
  };
  switch (shape) {
    case geometry::FootShape::kCircular:
      if (diameter > 0 && radius > 0) throw InputError("--diameter and --radius give the same size: give one of them");
      need(diameter > 0 || radius > 0, "--diameter or --radius");
      break;
    case geometry::FootShape::kRectangular: need(length > 0 && width > 0, "--length and --width"); break;
    case geometry::FootShape::kHemispherical: need(radius > 0 && height > 0, "--radius and --height"); break;
    case geometry::FootShape::kSemicylindrical:
      need(radius > 0 && height > 0 && length > 0, "--radius, --height and --length");
      break;
  }
}

std::optional<geometry::Foot> FootFlags::from_options(double default_scale) const {
  check();
  if (!foot_json.empty())
    return geometry::foot_from_json(io::parse_json(io::read_file(foot_json), foot_json), foot_json);
  if (foot.empty()) return std::nullopt;
  const geometry::FootShape shape = geometry::foot_shape_from_string(foot);
  if (!dimensioned()) {
    const double s = scale();
    return geometry::Foot::paper(shape, s > 0 ? s : default_scale);
  }
  geometry::Foot f;
  f.shape = shape;
  f.thickness_m = height > 0 ? height : geometry::kPaperThickness_m;
  f.radius_m = diameter > 0 ? diameter / 2 : radius;
  f.length_m = length;
  f.width_m = width;
  try {
    f.validate();
  } catch (const InputError& e) {
    throw InputError(std::string("--foot: ") + e.what());
  }
  return f;
}

geometry::Foot FootFlags::for_curve(const CurveMetadata& meta, const std::string& source, double default_scale) const {
  check();
  if (named()) return *from_options(geometry::foot_scale_from_metadata(meta, default_scale, source));
  const double s = scale();
  if (s > 0) {
    // --foot-scale alone: the file's shape at that scale (a file's dimensioned foot is not rescaled).
    if (meta.extra.count("foot_json"))
      throw InputError(source, 0, "foot_json",
                       "the file gives its foot by its dimensions ('# foot_json:'); --foot-scale scales the paper's "
                       "feet: give --foot SHAPE with it");
    if (meta.foot.empty())
      throw InputError(source, 0, "foot", "--foot-scale scales the paper's foot, and the file names none ('# foot:'): "
                                          "give --foot SHAPE with it");
    return geometry::Foot::paper(meta.foot, s);
  }
  if (auto f = geometry::foot_from_metadata(meta, source, default_scale)) return *f;
  throw InputError(source, 0, "", "--foot NAME is required (the file has no '# foot:' line)");
}

void add_foot_flags(CLI::App& sub, FootFlags& f, const FootFlagsHelp& help) {
  const std::string paren = [](const std::string& d) { return d.empty() ? std::string() : " (" + d + ")"; }(help.foot_default);
  const std::string sparen = [](const std::string& d) { return d.empty() ? std::string() : "; " + d; }(help.scale_default);
  if (!help.shape_only) {
    sub.add_option("--foot", f.foot,
                   "foot: hemispherical, semicylindrical, rectangular, circular; the paper's foot of that shape, or "
                   "with --diameter/--radius/--length/--width/--height a foot of those dimensions" + paren);
    sub.add_option("--foot-json", f.foot_json,
                   "the foot as a JSON file {\"shape\", \"thickness_m\", \"radius_m\", \"length_m\", \"width_m\"} [m]");
    sub.add_option("--diameter", f.diameter, "circular foot: diameter [m]")->check(length_check());
    sub.add_option("--radius", f.radius,
                   "circular foot: radius; hemispherical: sphere radius; semicylindrical: cylinder radius [m]")
        ->check(length_check());
    sub.add_option("--length", f.length, "rectangular foot: length; semicylindrical: axis length [m]")
        ->check(length_check());
    sub.add_option("--width", f.width, "rectangular foot: width [m]")->check(length_check());
    sub.add_option("--height", f.height,
                   "hemispherical/semicylindrical foot: height of the curved part; flat feet: thickness "
                   "(default 0.035) [m]")
        ->check(length_check());
  }
  sub.add_option("--foot-scale", f.foot_scale,
                 "linear scale of the paper's foot (0.25 = the DEM feet)" + sparen)
      ->check(kPositive);
  if (help.scale_alias)
    sub.add_option("--scale", f.alias_scale, "deprecated spelling of --foot-scale")->check(kPositive);
}

}  // namespace terrafit::cli
