// The parameter tables of the core configs (subgoal/param_table.hpp): the facility on a tiny
// hand-written table, then FreeEnergyConfig and PostprocessConfig checked key by key; the
// whole-text number rule every reader shares (parse_number.hpp).
#include <doctest/doctest.h>

#include <cmath>
#include <cstdint>
#include <string_view>

#include "../param_table_checks.hpp"
#include "subgoal/free_energy.hpp"
#include "subgoal/param_table.hpp"
#include "subgoal/parse_number.hpp"
#include "subgoal/postprocess.hpp"

using namespace subgoal;

namespace {

enum class Colour { red, green };

// A hand-written table with one parameter of each kind.
struct TinyConfig {
  double rate = 0.5;
  int steps = 3;
  bool verbose = false;
  Colour colour = Colour::green;
  template <class V>
  void visit(V& v) {
    static constexpr std::array<ParamChoice<Colour>, 2> colours{{{"red", Colour::red}, {"green", Colour::green}}};
    v.real("rate", rate, ParamRange::open_closed(0, 1), "a rate", "eq. 1");
    v.integer("steps", steps, ParamRange::closed(1, 10), "how many steps");
    v.boolean("verbose", verbose, "say more | or less");
    v.choice("colour", colour, colours, "which colour");
  }
  void validate() const { check_params(*this); }
};

TinyConfig read_tiny(const ParamMap& params) { return read_params(TinyConfig{}, params, "tiny"); }

}  // namespace

TEST_CASE("param table: ranges print with their open and closed ends") {
  CHECK(ParamRange::closed(0, 1).text() == "[0, 1]");
  CHECK(ParamRange::open(0, 3).text() == "(0, 3)");
  CHECK(ParamRange::open_closed(1e-9, 1e9).text() == "(1e-09, 1000000000]");
  CHECK(ParamRange::closed(0, 1e6).text(true) == "[0, 1000000]");
  CHECK(ParamRange::open(0, 3).contains(1e-300));
  CHECK_FALSE(ParamRange::open(0, 3).contains(0));
  CHECK_FALSE(ParamRange::open(0, 3).contains(3));
  CHECK_FALSE(ParamRange::closed(0, 3).contains(std::nan("")));
}

TEST_CASE("param table: a hand-written table is read, checked, described and listed") {
  const TinyConfig c = read_tiny({{"rate", "1"}, {"steps", "10"}, {"verbose", "yes"}, {"colour", "red"}});
  CHECK(c.rate == 1.0);
  CHECK(c.steps == 10);
  CHECK(c.verbose);
  CHECK(c.colour == Colour::red);
  try {
    (void)read_tiny({{"rate", "0"}});
    FAIL("accepted rate=0");
  } catch (const ConfigError& e) {
    CHECK(std::string(e.what()) == "tiny.rate: 0 is outside the allowed range (0, 1]");
  }
  try {
    (void)read_tiny({{"steps", "x"}});
    FAIL("accepted steps=x");
  } catch (const ConfigError& e) {
    CHECK(std::string(e.what()) == "tiny.steps: 'x' is not an integer; allowed range [1, 10]");
  }
  try {
    (void)read_tiny({{"colour", "blue"}});
    FAIL("accepted colour=blue");
  } catch (const ConfigError& e) {
    CHECK(std::string(e.what()) == "tiny.colour: 'blue' is not allowed; choose one of: red, green");
  }
  try {
    (void)read_tiny({{"colur", "red"}});
    FAIL("accepted colur");
  } catch (const ConfigError& e) {
    CHECK(std::string(e.what()) == "tiny.colur: unknown parameter (known: colour, rate, steps, verbose)");
  }
  TinyConfig built;
  built.steps = 0;
  try {
    built.validate();
    FAIL("validate accepted steps=0");
  } catch (const ConfigError& e) {
    CHECK(std::string(e.what()) == "steps: 0 is outside the allowed range [1, 10]");
  }
  const auto rows = describe_params(TinyConfig{});
  CHECK(param_table_markdown(rows) ==
        "| key | default | allowed | meaning |\n"
        "|---|---|---|---|\n"
        "| `rate` | `0.5` | (0, 1] | a rate (eq. 1) |\n"
        "| `steps` | `3` | [1, 10] | how many steps |\n"
        "| `verbose` | `false` | true, false | say more \\| or less |\n"
        "| `colour` | `green` | red, green | which colour |\n");
  CHECK(param_table_text(rows) ==
        "  rate=0.5       real (0, 1]: a rate (eq. 1)\n"
        "  steps=3        integer [1, 10]: how many steps\n"
        "  verbose=false  boolean true, false: say more | or less\n"
        "  colour=green   enumeration red, green: which colour\n");
  param_table_checks::check_table(TinyConfig{}, read_tiny, "tiny");
}

TEST_CASE("param table: FreeEnergyConfig, every key at its bounds, NaN, unknown keys, validate() = from_params") {
  param_table_checks::check_table(
      FreeEnergyConfig{}, [](const ParamMap& p) { return FreeEnergyConfig::from_params(p); }, "free-energy");
  std::vector<std::string> keys;
  for (const auto& d : describe_params(FreeEnergyConfig{})) keys.push_back(d.key);
  CHECK(keys ==
        std::vector<std::string>{"alpha", "beta", "nu", "L", "tie-tolerance", "kernel", "nms-radius", "nms", "otsu"});
}

TEST_CASE("param table: PostprocessConfig checks its keys in validate()") {
  PostprocessConfig p;
  CHECK_NOTHROW(p.validate());
  p.nms_radius = 1001;
  CHECK_THROWS_WITH_AS(p.validate(), "nms-radius: 1001 is outside the allowed range [0, 1000]", ConfigError);
  std::vector<std::string> keys;
  for (const auto& d : describe_params(PostprocessConfig{})) keys.push_back(d.key);
  CHECK(keys == std::vector<std::string>{"nms-radius", "nms", "otsu"});
}

TEST_CASE("parse_whole_number: the whole text is one number of the type, or nothing") {
  CHECK(parse_whole_number<int>("12") == 12);
  CHECK(parse_whole_number<int>("-7") == -7);
  CHECK_FALSE(parse_whole_number<int>("").has_value());
  CHECK_FALSE(parse_whole_number<int>(" 1").has_value());          // no leading space
  CHECK_FALSE(parse_whole_number<int>("+1").has_value());          // no '+'
  CHECK_FALSE(parse_whole_number<int>("1x").has_value());          // nothing after the number
  CHECK_FALSE(parse_whole_number<int>("1.5").has_value());         // an int has no fraction
  CHECK_FALSE(parse_whole_number<int>("2147483648").has_value());  // out of range
  CHECK(parse_whole_number<std::int64_t>("2147483648") == 2147483648LL);
  CHECK_FALSE(parse_whole_number<std::uint64_t>("-1").has_value());  // no wrap-around
  CHECK(parse_whole_number<double>("1e3") == 1000.0);
  CHECK(parse_whole_number<double>("0.25") == 0.25);
  CHECK(std::isnan(*parse_whole_number<double>("nan")));  // callers that need finite numbers check
  CHECK(std::isinf(*parse_whole_number<double>("inf")));
  CHECK_FALSE(parse_whole_number<double>("1e999").has_value());         // out of range
  const std::string_view part = std::string_view("42,7").substr(0, 2);  // a view into a longer text
  CHECK(parse_whole_number<int>(part) == 42);
}
