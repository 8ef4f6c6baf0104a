// The commands' flag listings (cli/flag_table.hpp) against what the CLI does: every flag is
// accepted at its listed default, a value just outside each end of a numeric range and a name
// outside a choice are refused before any work with the wording of source parameters, `--help`
// shows every listed flag with its help, and docs/commands.md embeds each generated table.
#include <doctest/doctest.h>

#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "cli/command.hpp"
#include "cli/flag_table.hpp"
#include "cli_test_helpers.hpp"
#include "subgoal/error.hpp"

namespace {

using subgoal::cli::Command;
using subgoal::cli::FlagDescriptor;
using subgoal::testing::run_cli;

std::vector<const Command*> listed_commands() {
  std::vector<const Command*> out;
  for (const Command& command : subgoal::cli::commands())
    if (command.flags) out.push_back(&command);
  return out;
}

/// Values just outside each finite end of a numeric flag's range, as the command line writes them.
std::vector<std::string> outside_values(const FlagDescriptor& d) {
  std::vector<std::string> out;
  const subgoal::ParamRange& r = d.param.range;
  const bool integral = d.kind == "integer";
  if (std::isfinite(r.lo)) {
    const double below = r.lo_open ? r.lo : (integral ? r.lo - 1 : std::nextafter(r.lo, -HUGE_VAL));
    out.push_back(integral ? fmt::format("{}", static_cast<long long>(below)) : subgoal::format_param_real(below));
  }
  if (std::isfinite(r.hi)) {
    const double above = r.hi_open ? r.hi : (integral ? r.hi + 1 : std::nextafter(r.hi, HUGE_VAL));
    out.push_back(integral ? fmt::format("{}", static_cast<long long>(above)) : subgoal::format_param_real(above));
  }
  return out;
}

}  // namespace

TEST_CASE("flag listings: every command that runs work lists its flags") {
  std::vector<std::string> names;
  for (const Command* command : listed_commands()) names.push_back(command->name);
  CHECK(names == std::vector<std::string>{"detect", "compare", "options", "train", "continuous"});
  for (const Command* command : listed_commands()) {
    CAPTURE(command->name);
    const std::vector<FlagDescriptor> rows = command->flags();
    CHECK(rows.size() >= 10);
    for (std::size_t i = 0; i < rows.size(); ++i)
      for (std::size_t j = 0; j < i; ++j) CHECK(rows[i].param.key != rows[j].param.key);  // listed once
  }
}

TEST_CASE("flag listings: every flag is accepted at its listed default") {
  for (const Command* command : listed_commands()) {
    for (const FlagDescriptor& d : command->flags()) {
      if (d.is_switch || d.param.default_value.empty() || d.param.default_value == "the preset's") continue;
      const std::vector<std::string> args = {"--" + d.param.key, d.param.default_value};
      INFO(command->name << " " << args[0] << " " << args[1]);
      CHECK_NOTHROW(command->check(args));
    }
  }
}

TEST_CASE("flag listings: a value just outside a range is refused with the range before any work") {
  int probes = 0;
  for (const Command* command : listed_commands()) {
    for (const FlagDescriptor& d : command->flags()) {
      if (d.kind != "real" && d.kind != "integer") continue;
      for (const std::string& value : outside_values(d)) {
        INFO(command->name << " --" << d.param.key << " " << value);
        CHECK_THROWS_AS(command->check({"--" + d.param.key, value}), subgoal::ConfigError);
        // The whole CLI: exit 2, the message of a source parameter, nothing printed on stdout.
        const auto result = run_cli({command->name, "--" + d.param.key, value});
        CHECK(result.code == 2);
        CHECK(result.out.empty());
        CHECK(result.err ==
              fmt::format("error: {}: {} is outside the allowed range {}\n", d.param.key, value, d.param.allowed));
        ++probes;
      }
    }
  }
  CHECK(probes >= 100);
}

TEST_CASE("flag listings: a name outside a choice is refused with the allowed names") {
  int probes = 0;
  for (const Command* command : listed_commands()) {
    for (const FlagDescriptor& d : command->flags()) {
      if (d.kind != "choice") continue;
      INFO(command->name << " --" << d.param.key);
      const auto result = run_cli({command->name, "--" + d.param.key, "no-such-name"});
      CHECK(result.code == 2);
      CHECK(result.err ==
            fmt::format("error: {}: 'no-such-name' is not allowed; choose one of: {}\n", d.param.key, d.param.allowed));
      ++probes;
    }
  }
  CHECK(probes >= 20);
}

TEST_CASE("flag listings: --help is generated from the listing") {
  for (const Command* command : listed_commands()) {
    const auto result = run_cli({command->name, "--help"});
    CAPTURE(command->name);
    REQUIRE(result.code == 0);
    for (const FlagDescriptor& d : command->flags()) {
      INFO("--" << d.param.key);
      CHECK(result.out.find("--" + d.param.key) != std::string::npos);
      CHECK(result.out.find(d.param.help) != std::string::npos);
    }
  }
}

TEST_CASE("flag listings: docs/commands.md embeds each command's generated table") {
  std::ifstream in(std::string(SUBGOAL_SOURCE_DIR) + "/docs/commands.md");
  REQUIRE(in);
  std::stringstream buffer;
  buffer << in.rdbuf();
  const std::string page = buffer.str();
  for (const Command* command : listed_commands()) {
    CAPTURE(command->name);
    const std::string opening = "<!-- generated: subgoal list --flags " + command->name +
                                " --format markdown; a test checks that it matches -->\n";
    const std::size_t begin = page.find(opening);
    REQUIRE(begin != std::string::npos);
    const std::size_t body = begin + opening.size();
    const std::size_t end = page.find("<!-- end generated -->", body);
    REQUIRE(end != std::string::npos);
    CHECK(page.substr(body, end - body) == subgoal::cli::flag_table_markdown(command->flags()));
  }
}
