// io::JsonFields, the checked reader of JSON fields every terrafit JSON input uses: one line per failure naming
// the file, the field's path, what was expected and what was found.
#include <gtest/gtest.h>

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>

#include "terrafit/error.h"
#include "terrafit/io/json_input.h"

using nlohmann::json;
using terrafit::io::JsonFields;
using Want = JsonFields::Want;

namespace {
template <typename F>
std::string refusal(F f) {
  try {
    f();
  } catch (const terrafit::InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "accepted";
  return "";
}
}  // namespace

TEST(JsonFields, OptionalFieldsKeepTheirDefaultWhenAbsentAndAreReadWhenPresent) {
  const json j = json::parse(R"({"x": 0.5, "n": 3, "seed": 7, "on": true, "name": "a"})");
  JsonFields r(j, "f.json");
  double x = 1.0, absent = 2.0;
  int n = 0;
  std::uint64_t seed = 0;
  bool on = false;
  std::string name;
  r.read("x", x);
  r.read("absent", absent);
  r.read("n", n);
  r.read("seed", seed);
  r.read("on", on);
  r.read("name", name);
  r.finish();
  EXPECT_EQ(x, 0.5);
  EXPECT_EQ(absent, 2.0);
  EXPECT_EQ(n, 3);
  EXPECT_EQ(seed, 7u);
  EXPECT_TRUE(on);
  EXPECT_EQ(name, "a");
}

TEST(JsonFields, AWrongTypeNamesFileFieldExpectedAndFound) {
  const json j = json::parse(R"({"bed": {"box_x_m": "wide", "seed": -1, "threads": 2.5}})");
  EXPECT_EQ(refusal([&] {
              JsonFields root(j, "s.json");
              double v = 0;
              root.sub("bed").read("box_x_m", v);
            }),
            "s.json: key 'bed.box_x_m': expected a number, found \"wide\"");
  EXPECT_EQ(refusal([&] {
              JsonFields root(j, "s.json");
              std::uint64_t v = 0;
              root.sub("bed").read("seed", v);
            }),
            "s.json: key 'bed.seed': expected a whole number >= 0, found -1");
  EXPECT_EQ(refusal([&] {
              JsonFields root(j, "s.json");
              int v = 0;
              root.sub("bed").read("threads", v);
            }),
            "s.json: key 'bed.threads': expected an integer, found 2.5");
}

TEST(JsonFields, AKeyNeverAskedForIsAnUnknownKey) {
  const json j = json::parse(R"({"bed": {"box_x_m": 0.07, "boxx_y_m": 0.07}})");
  EXPECT_EQ(refusal([&] {
              JsonFields root(j, "s.json");
              JsonFields bed = root.sub("bed");
              double v = 0;
              bed.read("box_x_m", v);
              bed.read("box_y_m", v);
              bed.finish();
            }),
            "s.json: key 'bed.boxx_y_m': unknown key");
}

TEST(JsonFields, NotAnObjectIsRefusedAtTheRootAndBelowIt) {
  EXPECT_EQ(refusal([] { JsonFields r(json::array(), "d.json"); }), "d.json: expected a JSON object, found an empty array");
  const json j = json::parse(R"({"physics": 3})");
  EXPECT_EQ(refusal([&] {
              JsonFields r(j, "s.json");
              (void)r.sub("physics");
            }),
            "s.json: key 'physics': expected an object, found 3");
}

TEST(JsonFields, RequiredFieldsSayWhatIsMissingOrWrongWithTheirArrayPath) {
  const json j = json::parse(R"({"study": "velocity", "levels": [{"mean_N": 1, "ci95_N": [1, 2, 3]},
                                  {"ci95_N": [1, "2"]}], "n": 0})");
  const JsonFields d(j, "bad.json");
  EXPECT_EQ(refusal([&] { d.one_of("study", {"speed", "size", "shape"}); }),
            "bad.json: key 'study': expected speed, size or shape, found \"velocity\"");
  EXPECT_EQ(refusal([&] { d.element("levels", 1).need("mean_N", Want::kNumber); }),
            "bad.json: key 'levels[1].mean_N': expected a number, found none");
  EXPECT_EQ(refusal([&] { d.element("levels", 0).numbers("ci95_N", 2); }),
            "bad.json: key 'levels[0].ci95_N': expected 2 numbers, found an array of 3");
  EXPECT_EQ(refusal([&] { d.element("levels", 1).numbers("ci95_N", 2); }),
            "bad.json: key 'levels[1].ci95_N[1]': expected a number, found \"2\"");
  EXPECT_EQ(refusal([&] { d.need("tests", Want::kNonEmptyArray); }),
            "bad.json: key 'tests': expected a non-empty array, found none");
  EXPECT_EQ(refusal([&] { d.fail("n", ">= 1", d.need("n", Want::kCount)); }), "bad.json: key 'n': expected >= 1, found 0");
}

TEST(JsonFields, AnEnumerationsOwnRefusalBecomesTheFieldsOneLine) {
  const json j = json::parse(R"({"shape": "cubes"})");
  EXPECT_EQ(refusal([&] {
              JsonFields r(j, "s.json");
              int v = 0;
              r.read_enum("shape", v, [](const std::string& s) -> int {
                throw terrafit::InputError("unknown shape '" + s + "' (expected spheres)");
              });
            }),
            "s.json: key 'shape': unknown shape 'cubes' (expected spheres)");
}
