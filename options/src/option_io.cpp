#include "subgoal/options/option_io.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "subgoal/error.hpp"
#include "subgoal/io.hpp"

namespace subgoal::options {
namespace {

using nlohmann::json;

constexpr const char* format_name = "subgoal-options";
constexpr int format_version = 1;

json cell_json(const GridMap& map, StateId s) {
  const Cell c = map.cell(s);
  return json::array({c.row, c.col});
}

/// Field access that reports the path of a missing or mistyped field as a ParseError.
class Reader {
 public:
  explicit Reader(std::string source) : source_(std::move(source)) {}
  [[noreturn]] void fail(const std::string& message) const { throw ParseError(source_, 0, 0, message); }
  const json& field(const json& object, const char* key, const std::string& where) const {
    if (!object.is_object()) fail(fmt::format("{}: expected an object", where));
    const auto it = object.find(key);
    if (it == object.end()) fail(fmt::format("{}: missing field '{}'", where, key));
    return *it;
  }
  long long integer(const json& value, const std::string& where, long long lo, long long hi) const {
    if (!value.is_number_integer()) fail(fmt::format("{}: expected an integer", where));
    const long long v = value.get<long long>();
    if (v < lo || v > hi) fail(fmt::format("{}: {} is outside [{}, {}]", where, v, lo, hi));
    return v;
  }
  double real(const json& value, const std::string& where, double lo, double hi) const {
    if (!value.is_number()) fail(fmt::format("{}: expected a number", where));
    const double v = value.get<double>();
    if (!(v >= lo && v <= hi)) fail(fmt::format("{}: {} is outside [{}, {}]", where, v, lo, hi));
    return v;
  }
  const json& array(const json& value, const std::string& where) const {
    if (!value.is_array()) fail(fmt::format("{}: expected an array", where));
    return value;
  }
  std::string string(const json& value, const std::string& where) const {
    if (!value.is_string()) fail(fmt::format("{}: expected a string", where));
    return value.get<std::string>();
  }

 private:
  std::string source_;
};

}  // namespace

std::string options_to_json(const OptionSet& options, const GridMap& map) {
  if (options.num_states() != map.num_states())
    throw ConfigError("options", fmt::format("the option set has {} states, map '{}' {}", options.num_states(),
                                             map.name(), map.num_states()));
  json list = json::array();
  for (OptionId o = options.num_actions(); o < options.size(); ++o) {
    const Option& option = options[o];
    json entry;
    entry["name"] = option.name();
    entry["subgoal"] = option.subgoal() >= 0
                           ? json{{"state", option.subgoal()}, {"cell", cell_json(map, option.subgoal())}}
                           : json(nullptr);
    entry["initiation"] = option.initiation_set();
    entry["termination"] = option.termination_probabilities();
    json policy = json::array();
    for (StateId s = 0; s < options.num_states(); ++s) {
      if (!option.can_start(s) && option.termination(s) >= 1.0) continue;  // the policy never acts here
      policy.push_back({{"state", s}, {"cell", cell_json(map, s)}, {"actions", option.greedy_actions(s)}});
    }
    entry["policy"] = std::move(policy);
    list.push_back(std::move(entry));
  }
  json doc;
  doc["format"] = format_name;
  doc["version"] = format_version;
  doc["map"] = {{"name", map.name()},
                {"rows", map.rows()},
                {"cols", map.cols()},
                {"num_states", map.num_states()},
                {"num_actions", options.num_actions()},
                {"goal", cell_json(map, map.goal())}};
  doc["options"] = std::move(list);
  return doc.dump(2) + "\n";
}

OptionSet options_from_json(std::string_view text, const std::string& source_name, const GridMap* map) {
  json doc;
  try {
    doc = json::parse(text.begin(), text.end());
  } catch (const json::parse_error& e) {
    // nlohmann reports a byte offset; turn it into line and column.
    int line = 1;
    int column = 1;
    for (std::size_t i = 0; i + 1 < e.byte && i < text.size(); ++i) {
      if (text[i] == '\n') {
        ++line;
        column = 1;
      } else {
        ++column;
      }
    }
    throw ParseError(source_name, line, column, fmt::format("malformed JSON: {}", e.what()));
  }
  const Reader r(source_name);
  if (r.string(r.field(doc, "format", "document"), "format") != format_name)
    r.fail(fmt::format("format: expected '{}'", format_name));
  if (r.integer(r.field(doc, "version", "document"), "version", 1, 1000) != format_version)
    r.fail(fmt::format("version: only version {} is supported", format_version));
  const json& m = r.field(doc, "map", "document");
  const int num_states = static_cast<int>(r.integer(r.field(m, "num_states", "map"), "map.num_states", 1, 100'000'000));
  const int num_actions = static_cast<int>(r.integer(r.field(m, "num_actions", "map"), "map.num_actions", 1, 16));
  if (map) {
    const std::string name = r.string(r.field(m, "name", "map"), "map.name");
    const long long rows = r.integer(r.field(m, "rows", "map"), "map.rows", 1, 1'000'000);
    const long long cols = r.integer(r.field(m, "cols", "map"), "map.cols", 1, 1'000'000);
    const json& goal = r.array(r.field(m, "goal", "map"), "map.goal");
    const Cell map_goal = map->cell(map->goal());
    if (name != map->name() || rows != map->rows() || cols != map->cols() || num_states != map->num_states() ||
        num_actions != map->num_actions() || goal.size() != 2 || goal[0] != map_goal.row || goal[1] != map_goal.col)
      throw ConfigError("options", fmt::format("{} was written for map '{}' ({}x{}, {} states, {} actions), not '{}'",
                                               source_name, name, rows, cols, num_states, num_actions, map->name()));
  }
  OptionSet set(num_states, num_actions);
  const json& list = r.array(r.field(doc, "options", "document"), "options");
  for (std::size_t i = 0; i < list.size(); ++i) {
    const json& entry = list[i];
    const std::string where = fmt::format("options[{}]", i);
    const std::string name = r.string(r.field(entry, "name", where), where + ".name");
    StateId subgoal = -1;
    const json& sg = r.field(entry, "subgoal", where);
    if (!sg.is_null())
      subgoal = static_cast<StateId>(
          r.integer(r.field(sg, "state", where + ".subgoal"), where + ".subgoal.state", 0, num_states - 1));
    std::vector<StateId> initiation;
    for (const json& s : r.array(r.field(entry, "initiation", where), where + ".initiation"))
      initiation.push_back(static_cast<StateId>(r.integer(s, where + ".initiation", 0, num_states - 1)));
    const json& beta_list = r.array(r.field(entry, "termination", where), where + ".termination");
    if (static_cast<int>(beta_list.size()) != num_states)
      r.fail(fmt::format("{}.termination: {} values for {} states", where, beta_list.size(), num_states));
    std::vector<double> beta;
    beta.reserve(beta_list.size());
    for (const json& b : beta_list) beta.push_back(r.real(b, where + ".termination", 0.0, 1.0));
    // pi(.|s) uniform over the recorded greedy actions; uniform over all where none is recorded.
    std::vector<double> policy(static_cast<std::size_t>(num_states) * static_cast<std::size_t>(num_actions),
                               1.0 / num_actions);
    for (const json& row : r.array(r.field(entry, "policy", where), where + ".policy")) {
      const std::string at = where + ".policy";
      const auto s = static_cast<StateId>(r.integer(r.field(row, "state", at), at + ".state", 0, num_states - 1));
      const json& actions = r.array(r.field(row, "actions", at), at + ".actions");
      if (actions.empty()) r.fail(fmt::format("{}: state {} has no action", at, s));
      double* p = policy.data() + static_cast<std::size_t>(s) * static_cast<std::size_t>(num_actions);
      std::fill(p, p + num_actions, 0.0);
      const double share = 1.0 / static_cast<double>(actions.size());
      for (const json& a : actions) p[r.integer(a, at + ".actions", 0, num_actions - 1)] += share;
    }
    try {
      set.add(Option(name, initiation, std::move(beta), std::move(policy), num_states, num_actions, subgoal));
    } catch (const ConfigError& e) {
      r.fail(fmt::format("{}: {}", where, e.what()));
    }
  }
  return set;
}

void save_options(const std::string& path, const OptionSet& options, const GridMap& map) {
  write_file_atomically(path, options_to_json(options, map));
}

OptionSet load_options(const std::string& path, const GridMap* map) {
  return options_from_json(read_file(path), path, map);
}

}  // namespace subgoal::options
