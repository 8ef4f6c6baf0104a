#include "cli/common.hpp"

#include <algorithm>
#include <cmath>
#include <iostream>
#include <optional>
#include <sstream>

#include <unistd.h>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "cli/validate.hpp"
#include "subgoal/baselines/register.hpp"
#include "subgoal/benchmark_rooms.hpp"
#include "subgoal/error.hpp"
#include "subgoal/free_energy_fast.hpp"
#include "subgoal/io.hpp"
#include "subgoal/large_maps.hpp"
#include "subgoal/parse_number.hpp"
#include "subgoal/room_generator.hpp"

#ifndef SUBGOAL_VERSION
#define SUBGOAL_VERSION "unknown"
#endif

namespace subgoal::cli {

const SourceRegistry& all_sources() { return baselines::all_sources(); }

void require_compass_motion(const GridMap& map, std::string_view command) {
  if (map.motion() == Motion::heading)
    throw ConfigError("env", fmt::format("'{}' has heading motion, which `subgoal {}` does not run on: options and "
                                         "training are built on compass moves; heading rooms run in compare and "
                                         "detect (docs/heading-rooms.md)",
                                         escape_for_message(map.name()), command));
}

std::shared_ptr<const GridMap> resolve_map(const std::string& env_name, const std::string& map_file) {
  if (!env_name.empty() && !map_file.empty())
    throw ConfigError("env", "give either --env NAME or --map FILE, not both");
  if (!map_file.empty()) {
    auto map = load_map_file(map_file);
    check_map_names({map});
    return map;
  }
  if (env_name.empty()) throw ConfigError("env", "an environment is required: --env NAME or --map FILE");
  return std::make_shared<const GridMap>(load_benchmark_room(env_name));
}

namespace {

// The comma-separated items of an --envs list, trimmed, empty ones dropped.
std::vector<std::string> split_env_items(const std::string& text) {
  std::vector<std::string> items;
  std::size_t begin = 0;
  while (begin <= text.size()) {
    const std::size_t end = std::min(text.find(',', begin), text.size());
    std::string item = text.substr(begin, end - begin);
    item.erase(0, item.find_first_not_of(' '));
    item.erase(item.find_last_not_of(' ') + 1);
    if (!item.empty()) items.push_back(std::move(item));
    begin = end + 1;
  }
  return items;
}

}  // namespace

std::vector<std::shared_ptr<const GridMap>> load_env_list(const std::string& envs) {
  std::vector<std::string> room_names;
  for (const auto& room : benchmark_rooms()) room_names.emplace_back(room.name);
  for (const auto& room : benchmark_rooms()) room_names.emplace_back(room.alias);
  // Generated maps (rooms-v1:seed=N, :seeds=A..B, :dev, :test) are split off first; the rest of
  // the list names built-in rooms.
  std::vector<std::string> generated, builtin, heading;
  for (const auto& item : split_env_items(envs)) {
    if (is_heading_name(item)) {  // heading:NAME, NAME any list item but a large map: after the others
      heading.emplace_back(without_heading_prefix(item));
      continue;
    }
    if (is_large_map_name(item)) {  // open:RxC, rooms:RxC:seed=N, open-1e6, ... (large_maps.hpp)
      std::string name = canonical_room_name(item);
      if (std::find(generated.begin(), generated.end(), name) == generated.end()) generated.push_back(std::move(name));
      continue;
    }
    if (!is_generated_rooms_name(item)) {
      builtin.push_back(item);
      continue;
    }
    for (auto& name : expand_generated_rooms(item))
      if (std::find(generated.begin(), generated.end(), name) == generated.end()) generated.push_back(std::move(name));
  }
  const std::string builtin_list =
      generated.empty() && heading.empty()
          ? envs
          : (builtin.empty() ? std::string("none") : fmt::format("{}", fmt::join(builtin, ",")));
  std::vector<std::shared_ptr<const GridMap>> maps;
  if (!builtin_list.empty() && builtin_list != "none") {
    std::vector<std::string> canonical;
    for (const auto& name : expand_list("envs", builtin_list, room_names)) {
      const std::string c = canonical_room_name(name);
      if (std::find(canonical.begin(), canonical.end(), c) == canonical.end()) canonical.push_back(c);
    }
    // "all" lists versioned names and aliases; keep each room once, in the suite's order.
    for (const auto& room : benchmark_rooms())
      if (std::find(canonical.begin(), canonical.end(), std::string(room.name)) != canonical.end())
        maps.push_back(std::make_shared<const GridMap>(load_benchmark_room(room.name)));
  }
  for (const auto& name : generated) maps.push_back(std::make_shared<const GridMap>(load_benchmark_room(name)));
  for (const auto& inner : heading) {
    if (is_heading_name(inner))
      throw ConfigError("envs", fmt::format("'heading:{}': 'heading:' is given twice", inner));
    if (is_large_map_name(inner)) (void)canonical_room_name("heading:" + inner);  // throws the reason
    for (const auto& map : load_env_list(inner)) {
      auto with_heading = std::make_shared<const GridMap>(map->with_heading_motion());
      const bool listed =
          std::any_of(maps.begin(), maps.end(), [&](const auto& m) { return m->name() == with_heading->name(); });
      if (!listed) maps.push_back(std::move(with_heading));
    }
  }
  return maps;
}

std::vector<std::string> expand_list(const std::string& parameter, const std::string& text,
                                     const std::vector<std::string>& all_values) {
  std::vector<std::string> out, explicit_items;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    item.erase(0, item.find_first_not_of(' '));
    item.erase(item.find_last_not_of(' ') + 1);
    if (item.empty()) continue;
    if (item == "all") {
      for (const auto& v : all_values)
        if (std::find(out.begin(), out.end(), v) == out.end()) out.push_back(v);
      continue;
    }
    if (std::find(all_values.begin(), all_values.end(), item) == all_values.end())
      throw ConfigError(parameter, fmt::format("unknown value '{}' (allowed: all, {})", escape_for_message(item),
                                               fmt::join(all_values, ", ")));
    if (std::find(explicit_items.begin(), explicit_items.end(), item) != explicit_items.end())
      throw ConfigError(parameter, fmt::format("'{}' is listed twice (each value may appear once)", item));
    explicit_items.push_back(item);
    if (std::find(out.begin(), out.end(), item) == out.end()) out.push_back(item);
  }
  if (out.empty())
    throw ConfigError(parameter, fmt::format("the list is empty (allowed: all, {})", fmt::join(all_values, ", ")));
  return out;
}

std::vector<double> parse_real_list(const std::string& parameter, const std::string& text, double lo, double hi) {
  std::vector<double> out;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    const std::optional<double> v = parse_whole_number<double>(item);
    if (!v)
      throw ConfigError(parameter,
                        fmt::format("'{}' is not a number (allowed range [{}, {}])", escape_for_message(item), lo, hi));
    require_in_range(parameter.c_str(), *v, lo, hi);
    out.push_back(*v);
  }
  if (out.empty()) throw ConfigError(parameter, "the list is empty");
  return out;
}

void write_json(const std::string& path, const nlohmann::json& value) {
  write_file_atomically(path, value.dump(1) + "\n");
}

std::string library_version() { return SUBGOAL_VERSION; }

std::uint64_t fnv1a64(std::string_view text) noexcept {
  std::uint64_t hash = 14695981039346656037ull;
  for (const char c : text) hash = (hash ^ static_cast<unsigned char>(c)) * 1099511628211ull;
  return hash;
}

nlohmann::json source_params_json(const SourceParams& params) {
  nlohmann::json out = nlohmann::json::object();
  for (const auto& [source, p] : params) {
    nlohmann::json entry = nlohmann::json::object();
    for (const auto& [key, value] : p) entry[key] = value;
    out[source] = entry;
  }
  return out;
}

nlohmann::json map_config_json(const GridMap& map) {
  std::string text = map.to_text();
  if (is_large_map_name(map.name())) {
    // Only a map whose text is its name's generator output: a map file may carry any name.
    try {
      if (load_large_map(map.name()).to_text() == text)
        return {{"name", map.name()}, {"generated", true}, {"text_fnv1a64", fmt::format("{:016x}", fnv1a64(text))}};
    } catch (const ConfigError&) {  // a file's name in the large-map syntax that no generator gives
    }
  }
  return {{"name", map.name()}, {"text", std::move(text)}};
}

namespace {
/// The sources of a "source_params" object that ask for kernel=fast.
std::vector<std::string> sources_asking_fast_kernel(const nlohmann::json& source_params) {
  std::vector<std::string> names;
  if (!source_params.is_object()) return names;
  for (const auto& [source, params] : source_params.items())
    if (params.is_object() && params.contains("kernel") && params["kernel"] == "fast") names.push_back(source);
  return names;
}
}  // namespace

std::string fast_kernel_fallback(const nlohmann::json& source_params) {
  const std::vector<std::string> asking = sources_asking_fast_kernel(source_params);
  if (asking.empty() || fast_kernel_available()) return {};
  const char* why = cpu_has_fast_kernel() ? "SUBGOAL_FAST_KERNEL=off is set"
                                          : "this CPU (or build) has no AVX2 + FMA, which the fast kernel needs";
  return fmt::format("kernel=fast was asked for {}, but {}: the exact kernel runs (its results, its speed)",
                     fmt::join(asking, ", "), why);
}

void note_fast_kernel_fallback(const nlohmann::json& source_params, std::ostream& err) {
  const std::string note = fast_kernel_fallback(source_params);
  if (!note.empty()) err << "note: " << note << "\n";
}

nlohmann::json make_manifest(const std::string& command, const std::vector<std::string>& argv,
                             const nlohmann::json& config) {
  nlohmann::json manifest = {
      {"tool", "subgoal"},
      {"version", library_version()},
      {"command", command},
      {"argv", argv},
      {"config", config},
      {"replay", "run `subgoal` with the arguments in argv (maps given by file are embedded in config)"}};
  if (config.is_object() && config.contains("source_params") &&
      !sources_asking_fast_kernel(config["source_params"]).empty()) {
    const std::string fallback = fast_kernel_fallback(config["source_params"]);
    manifest["free_energy_kernel"] = fallback.empty() ? "fast" : "exact: " + fallback;
  }
  return manifest;
}

bool progress_enabled(std::ostream& err, int flag) {
  if (flag > 0) return true;
  if (flag < 0) return false;
  return &err == &std::cerr && ::isatty(2);
}

ProgressBar::ProgressBar(std::ostream& err, std::string label, bool enabled)
    : err_(err), label_(std::move(label)), enabled_(enabled) {}

void ProgressBar::update(long long done, long long total) {
  if (!enabled_ || total <= 0) return;
  std::lock_guard lock(mutex_);
  const int permille = static_cast<int>(1000 * done / total);
  if (permille / 5 == last_permille_ / 5 && done != total) return;  // redraw every 0.5%
  last_permille_ = permille;
  constexpr int width = 30;
  const int filled = width * permille / 1000;
  std::string eta;
  if (done > 0 && done < total) {
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    const auto left = static_cast<long long>(elapsed * static_cast<double>(total - done) / static_cast<double>(done));
    eta = left >= 60 ? fmt::format(" ETA {} min {:02} s", left / 60, left % 60) : fmt::format(" ETA {} s", left);
  }
  // Padded so that a shorter line fully overwrites a longer one.
  err_ << fmt::format("\r{} [{}{}] {:5.1f}% ({}/{}){:<18}", label_, std::string(static_cast<std::size_t>(filled), '#'),
                      std::string(static_cast<std::size_t>(width - filled), '.'), permille / 10.0, done, total, eta)
       << std::flush;
}

void ProgressBar::finish() {
  if (!enabled_ || finished_) return;
  finished_ = true;
  err_ << "\n" << std::flush;
}

std::string format_table(const std::vector<std::vector<std::string>>& rows) {
  std::vector<std::size_t> widths;
  for (const auto& row : rows)
    for (std::size_t c = 0; c < row.size(); ++c) {
      if (widths.size() <= c) widths.push_back(0);
      widths[c] = std::max(widths[c], row[c].size());
    }
  std::string out;
  for (std::size_t r = 0; r < rows.size(); ++r) {
    std::string line;
    for (std::size_t c = 0; c < rows[r].size(); ++c) {
      line += rows[r][c];
      if (c + 1 < rows[r].size()) line += std::string(widths[c] - rows[r][c].size() + 2, ' ');
    }
    out += line + "\n";
    if (r == 0) {
      std::size_t total = 0;
      for (std::size_t c = 0; c < widths.size(); ++c) total += widths[c] + (c + 1 < widths.size() ? 2 : 0);
      out += std::string(total, '-') + "\n";
    }
  }
  return out;
}

std::string format_csv(const std::vector<std::vector<std::string>>& rows) {
  std::string out;
  for (const auto& row : rows) {
    for (std::size_t c = 0; c < row.size(); ++c) {
      const std::string& v = row[c];
      if (v.find_first_of(",\"\n") != std::string::npos) {
        out += '"';
        for (char ch : v) {
          if (ch == '"') out += '"';
          out += ch;
        }
        out += '"';
      } else {
        out += v;
      }
      if (c + 1 < row.size()) out += ',';
    }
    out += "\n";
  }
  return out;
}

}  // namespace subgoal::cli
