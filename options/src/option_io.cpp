#include "subgoal/options/option_io.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "subgoal/error.hpp"
#include "subgoal/io.hpp"

namespace subgoal::options {
namespace {

using nlohmann::json;

/// The action encoding of every grid world (docs/specification.md): the four moves in the order
/// of `Direction`, then `transfer` on maps with transfer directives.
struct ActionCode {
  const char* name;
  int drow;
  int dcol;
};
constexpr ActionCode moves[] = {{"up", -1, 0}, {"down", 1, 0}, {"left", 0, -1}, {"right", 0, 1}};

json action_encoding(int num_actions) {
  json list = json::array();
  for (int a = 0; a < num_actions; ++a) {
    if (a < 4)
      list.push_back({{"id", a}, {"name", moves[a].name}, {"move", {moves[a].drow, moves[a].dcol}}});
    else
      list.push_back({{"id", a}, {"name", "transfer"}, {"move", nullptr}});
  }
  return list;
}

json cell_json(const GridMap& map, StateId s) {
  const Cell c = map.cell(s);
  return json::array({c.row, c.col});
}

json string_map_json(const ParamMap& values) {
  json out = json::object();
  for (const auto& [key, value] : values) out[key] = value;
  return out;
}

/// Field access that reports the path of a missing or mistyped field as a ParseError.
class Reader {
 public:
  explicit Reader(std::string source) : source_(std::move(source)) {}
  [[noreturn]] void fail(const std::string& message) const { throw ParseError(source_, 0, 0, message); }
  const std::string& source() const noexcept { return source_; }
  const json& field(const json& object, const char* key, const std::string& where) const {
    if (!object.is_object()) fail(fmt::format("{}: expected an object", where));
    const auto it = object.find(key);
    if (it == object.end()) fail(fmt::format("{}: missing field '{}'", where, key));
    return *it;
  }
  long long integer(const json& value, const std::string& where, long long lo, long long hi) const {
    if (!value.is_number_integer()) fail(fmt::format("{}: expected an integer", where));
    const long long v =
        value.is_number_unsigned() && value.get<unsigned long long>() > 1ULL << 62 ? hi + 1 : value.get<long long>();
    if (v < lo || v > hi) fail(fmt::format("{}: {} is outside [{}, {}]", where, value.dump(), lo, hi));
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
  Cell cell(const json& value, const std::string& where) const {
    if (!value.is_array() || value.size() != 2) fail(fmt::format("{}: expected [row, col]", where));
    return {static_cast<int>(integer(value[0], where + "[0]", -1'000'000, 1'000'000)),
            static_cast<int>(integer(value[1], where + "[1]", -1'000'000, 1'000'000))};
  }
  ParamMap strings(const json& value, const std::string& where) const {
    if (!value.is_object()) fail(fmt::format("{}: expected an object of strings", where));
    ParamMap out;
    for (const auto& [key, v] : value.items()) out[key] = string(v, fmt::format("{}.{}", where, key));
    return out;
  }
  /// Keys of `object` must be among `allowed` (a misspelt key is an error, not ignored).
  void only_keys(const json& object, std::initializer_list<const char*> allowed, const std::string& where) const {
    for (const auto& item : object.items()) {
      const std::string& key = item.key();  // a plain reference: clang 14 cannot capture a structured binding
      if (std::none_of(allowed.begin(), allowed.end(), [&](const char* k) { return key == k; }))
        fail(fmt::format("{}: unknown field '{}'", where, key));
    }
  }

 private:
  std::string source_;
};

json parse_document(std::string_view text, const std::string& source_name) {
  try {
    return json::parse(text.begin(), text.end());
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
  } catch (const json::exception& e) {
    // A number too large for a double (e.g. 1e400) is out_of_range, not parse_error (a fuzz finding:
    // tests/fuzz/corpus/options_json/number-overflow.json).
    throw ParseError(source_name, 0, 0, fmt::format("malformed JSON: {}", e.what()));
  }
}

/// The format version of `doc`: 2 from "format_version", 1 from the 0.1.0 key "version".
int document_version(const json& doc, const Reader& r) {
  if (!doc.is_object()) r.fail("document: expected an object");
  if (r.string(r.field(doc, "format", "document"), "format") != option_format_name)
    r.fail(fmt::format("format: expected '{}'", option_format_name));
  if (doc.contains("format_version")) {
    const long long v = r.integer(doc["format_version"], "format_version", 1, 1'000'000);
    if (v != 2)
      r.fail(
          fmt::format("format_version: {} is not supported (this library reads 2, and 1 under the key 'version')", v));
    return 2;
  }
  if (!doc.contains("version")) r.fail("document: missing field 'format_version'");
  const long long v = r.integer(doc["version"], "version", 1, 1'000'000);
  if (v != 1) r.fail(fmt::format("version: {} is not supported (files since version 2 use 'format_version')", v));
  return 1;
}

/// One option entry, common to versions 1 and 2 (version 2 checks more: sorted initiation ids,
/// cells against the table, unique policy rows and actions, values).
Option read_option(const json& entry, const std::string& where, const Reader& r, int num_states, int num_actions,
                   const GridMap* table, std::vector<double>* values) {
  const std::string name = r.string(r.field(entry, "name", where), where + ".name");
  StateId subgoal = -1;
  const json& sg = r.field(entry, "subgoal", where);
  if (!sg.is_null()) {
    subgoal = static_cast<StateId>(
        r.integer(r.field(sg, "state", where + ".subgoal"), where + ".subgoal.state", 0, num_states - 1));
    if (table && r.cell(r.field(sg, "cell", where + ".subgoal"), where + ".subgoal.cell") != table->cell(subgoal))
      r.fail(fmt::format("{}.subgoal.cell: not the cell of state {} in the map", where, subgoal));
  }
  std::vector<StateId> initiation;
  for (const json& s : r.array(r.field(entry, "initiation", where), where + ".initiation")) {
    initiation.push_back(static_cast<StateId>(r.integer(s, where + ".initiation", 0, num_states - 1)));
    if (table && initiation.size() > 1 && initiation[initiation.size() - 2] >= initiation.back())
      r.fail(fmt::format("{}.initiation: state ids must be strictly increasing ({} after {})", where, initiation.back(),
                         initiation[initiation.size() - 2]));
  }
  const json& beta_list = r.array(r.field(entry, "termination", where), where + ".termination");
  if (static_cast<int>(beta_list.size()) != num_states)
    r.fail(fmt::format("{}.termination: {} values for {} states", where, beta_list.size(), num_states));
  std::vector<double> beta;
  beta.reserve(beta_list.size());
  for (const json& b : beta_list) beta.push_back(r.real(b, where + ".termination", 0.0, 1.0));
  // pi(.|s) uniform over the recorded greedy actions; uniform over all where none is recorded.
  std::vector<double> policy(static_cast<std::size_t>(num_states) * static_cast<std::size_t>(num_actions),
                             1.0 / num_actions);
  std::vector<char> seen(table ? static_cast<std::size_t>(num_states) : 0, 0);
  for (const json& row : r.array(r.field(entry, "policy", where), where + ".policy")) {
    const std::string at = where + ".policy";
    const auto s = static_cast<StateId>(r.integer(r.field(row, "state", at), at + ".state", 0, num_states - 1));
    if (table) {
      if (seen[static_cast<std::size_t>(s)]) r.fail(fmt::format("{}: state {} is listed twice", at, s));
      seen[static_cast<std::size_t>(s)] = 1;
      r.only_keys(row, {"state", "actions"}, at);
    }
    const json& actions = r.array(r.field(row, "actions", at), at + ".actions");
    if (actions.empty()) r.fail(fmt::format("{}: state {} has no action", at, s));
    double* p = policy.data() + static_cast<std::size_t>(s) * static_cast<std::size_t>(num_actions);
    std::fill(p, p + num_actions, 0.0);
    const double share = 1.0 / static_cast<double>(actions.size());
    for (const json& a : actions) {
      const auto id = r.integer(a, at + ".actions", 0, num_actions - 1);
      if (table && p[id] > 0.0) r.fail(fmt::format("{}: state {} lists action {} twice", at, s, id));
      p[id] += share;
    }
  }
  if (values) {
    const json& v = r.field(entry, "values", where);
    if (!v.is_null()) {
      if (!v.is_array() || static_cast<int>(v.size()) != num_states)
        r.fail(fmt::format("{}.values: expected null or {} numbers", where, num_states));
      for (const json& x : v)
        values->push_back(
            r.real(x, where + ".values", -std::numeric_limits<double>::max(), std::numeric_limits<double>::max()));
    }
  }
  try {
    return Option(name, initiation, std::move(beta), std::move(policy), num_states, num_actions, subgoal);
  } catch (const ConfigError& e) {
    r.fail(fmt::format("{}: {}", where, e.what()));
  }
}

/// Version 1 (0.1.0): map name and sizes only; options as in version 2 without values.
OptionSet read_version_1(const json& doc, const Reader& r, const GridMap* map) {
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
                                               r.source(), name, rows, cols, num_states, num_actions, map->name()));
  }
  OptionSet set(num_states, num_actions);
  const json& list = r.array(r.field(doc, "options", "document"), "options");
  for (std::size_t i = 0; i < list.size(); ++i)
    set.add(read_option(list[i], fmt::format("options[{}]", i), r, num_states, num_actions, nullptr, nullptr));
  return set;
}

OptionFile read_version_2(const json& doc, const Reader& r) {
  r.only_keys(doc, {"format", "format_version", "map", "actions", "states", "slip", "source", "options"}, "document");
  OptionFile file;
  file.format_version = 2;
  // The map: its text must parse, and agree with the recorded name, size, start and goal.
  const json& m = r.field(doc, "map", "document");
  r.only_keys(m, {"name", "text", "rows", "cols", "num_states", "start", "goal"}, "map");
  const std::string text = r.string(r.field(m, "text", "map"), "map.text");
  try {
    file.map = std::make_shared<const GridMap>(GridMap::parse(text, "map.text"));
  } catch (const ParseError& e) {
    r.fail(fmt::format("map.text does not parse: {}", e.what()));
  }
  const GridMap& map = *file.map;
  if (r.string(r.field(m, "name", "map"), "map.name") != map.name())
    r.fail(fmt::format("map.name: the map text names '{}'", map.name()));
  if (r.integer(r.field(m, "rows", "map"), "map.rows", 1, 1'000'000) != map.rows() ||
      r.integer(r.field(m, "cols", "map"), "map.cols", 1, 1'000'000) != map.cols())
    r.fail(fmt::format("map.rows, map.cols: the map text is {} x {}", map.rows(), map.cols()));
  const int num_states = map.num_states();
  if (r.integer(r.field(m, "num_states", "map"), "map.num_states", 1, 100'000'000) != num_states)
    r.fail(fmt::format("map.num_states: the map text has {} free cells", num_states));
  if (r.cell(r.field(m, "start", "map"), "map.start") != map.cell(map.start()))
    r.fail("map.start: not the start cell of the map text");
  if (r.cell(r.field(m, "goal", "map"), "map.goal") != map.cell(map.goal()))
    r.fail("map.goal: not the goal cell of the map text");
  // The action encoding must be the library's for this map.
  const int num_actions = map.num_actions();
  const json& actions = r.array(r.field(doc, "actions", "document"), "actions");
  if (actions != action_encoding(num_actions))
    r.fail(fmt::format("actions: expected the encoding {} for this map", action_encoding(num_actions).dump()));
  // The state table: row s is the cell of state s (free cells in row-major order).
  const json& states = r.array(r.field(doc, "states", "document"), "states");
  if (static_cast<int>(states.size()) != num_states)
    r.fail(fmt::format("states: {} rows for {} states", states.size(), num_states));
  for (StateId s = 0; s < num_states; ++s)
    if (r.cell(states[static_cast<std::size_t>(s)], fmt::format("states[{}]", s)) != map.cell(s))
      r.fail(fmt::format("states[{}]: the map text puts state {} at [{}, {}]", s, s, map.cell(s).row, map.cell(s).col));
  const json& slip = r.field(doc, "slip", "document");
  if (!slip.is_null()) file.info.slip = r.real(slip, "slip", 0.0, 1.0);
  const json& source = r.field(doc, "source", "document");
  r.only_keys(source, {"producer", "name", "parameters", "settings"}, "source");
  file.info.provenance.producer = r.string(r.field(source, "producer", "source"), "source.producer");
  file.info.provenance.name = r.string(r.field(source, "name", "source"), "source.name");
  file.info.provenance.parameters = r.strings(r.field(source, "parameters", "source"), "source.parameters");
  file.info.provenance.settings = r.strings(r.field(source, "settings", "source"), "source.settings");
  OptionSet set(num_states, num_actions);
  const json& list = r.array(r.field(doc, "options", "document"), "options");
  int with_values = 0;
  for (std::size_t i = 0; i < list.size(); ++i) {
    const std::string where = fmt::format("options[{}]", i);
    if (list[i].is_object())
      r.only_keys(list[i], {"name", "subgoal", "initiation", "termination", "policy", "values"}, where);
    std::vector<double> values;
    set.add(read_option(list[i], where, r, num_states, num_actions, &map, &values));
    with_values += values.empty() ? 0 : 1;
    file.info.values.push_back(std::move(values));
  }
  if (with_values == 0)
    file.info.values.clear();
  else if (with_values != static_cast<int>(list.size()))
    r.fail("options[].values: either every option records its values or none does");
  file.options = std::move(set);
  return file;
}

}  // namespace

std::string options_to_json(const OptionSet& options, const GridMap& map, const OptionExportInfo& info) {
  if (options.num_states() != map.num_states() || options.num_actions() != map.num_actions())
    throw ConfigError("options",
                      fmt::format("the option set has {} states x {} actions, map '{}' {} x {}", options.num_states(),
                                  options.num_actions(), map.name(), map.num_states(), map.num_actions()));
  if (!std::isnan(info.slip) && !(info.slip >= 0.0 && info.slip <= 1.0))
    throw ConfigError("slip", fmt::format("{} is outside [0, 1]", info.slip));
  if (!info.values.empty() && static_cast<int>(info.values.size()) != options.num_extended())
    throw ConfigError("values",
                      fmt::format("{} value vectors for {} options", info.values.size(), options.num_extended()));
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
      policy.push_back({{"state", s}, {"actions", option.greedy_actions(s)}});
    }
    entry["policy"] = std::move(policy);
    entry["values"] = nullptr;
    if (!info.values.empty()) {
      const auto& v = info.values[static_cast<std::size_t>(o - options.num_actions())];
      if (static_cast<int>(v.size()) != options.num_states() ||
          !std::all_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); }))
        throw ConfigError("values",
                          fmt::format("option '{}': expected {} finite values", option.name(), options.num_states()));
      entry["values"] = v;
    }
    list.push_back(std::move(entry));
  }
  json doc;
  doc["format"] = option_format_name;
  doc["format_version"] = option_format_version;
  doc["map"] = {{"name", map.name()},
                {"text", map.to_text()},
                {"rows", map.rows()},
                {"cols", map.cols()},
                {"num_states", map.num_states()},
                {"start", cell_json(map, map.start())},
                {"goal", cell_json(map, map.goal())}};
  doc["actions"] = action_encoding(options.num_actions());
  json states = json::array();
  for (StateId s = 0; s < map.num_states(); ++s) states.push_back(cell_json(map, s));
  doc["states"] = std::move(states);
  doc["slip"] = std::isnan(info.slip) ? json(nullptr) : json(info.slip);
  doc["source"] = {{"producer", info.provenance.producer},
                   {"name", info.provenance.name},
                   {"parameters", string_map_json(info.provenance.parameters)},
                   {"settings", string_map_json(info.provenance.settings)}};
  doc["options"] = std::move(list);
  return doc.dump(2) + "\n";
}

OptionFile option_file_from_json(std::string_view text, const std::string& source_name) {
  const json doc = parse_document(text, source_name);
  const Reader r(source_name);
  if (document_version(doc, r) == 1)
    r.fail("version 1 files carry no map text: load them with load_options(path, &map) / options_from_json");
  return read_version_2(doc, r);
}

OptionSet options_from_json(std::string_view text, const std::string& source_name, const GridMap* map) {
  const json doc = parse_document(text, source_name);
  const Reader r(source_name);
  if (document_version(doc, r) == 1) return read_version_1(doc, r, map);
  OptionFile file = read_version_2(doc, r);
  if (map && file.map->to_text() != map->to_text())
    throw ConfigError("options", fmt::format("{} was written for map '{}' ({}x{}, {} states), not for this '{}'",
                                             source_name, file.map->name(), file.map->rows(), file.map->cols(),
                                             file.map->num_states(), map->name()));
  return std::move(file.options);
}

void save_options(const std::string& path, const OptionSet& options, const GridMap& map, const OptionExportInfo& info) {
  write_file_atomically(path, options_to_json(options, map, info));
}

OptionSet load_options(const std::string& path, const GridMap* map) {
  return options_from_json(read_file(path), path, map);
}

OptionFile load_option_file(const std::string& path) { return option_file_from_json(read_file(path), path); }

}  // namespace subgoal::options
