#include "cli/checkpoint.hpp"

#include <algorithm>
#include <cerrno>
#include <climits>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <stdexcept>

#include <fcntl.h>
#include <unistd.h>

#include <fmt/format.h>

#include "cli/common.hpp"
#include "cli/fault_point.hpp"
#include "cli/output_set.hpp"
#include "cli/validate.hpp"
#include "subgoal/error.hpp"
#include "subgoal/io.hpp"
#include "subgoal/options/learners.hpp"
#include "subgoal/parse_number.hpp"

namespace subgoal::cli {

namespace fs = std::filesystem;

namespace {

constexpr const char* fingerprint_file = "configuration.json";
constexpr const char* segment_prefix = "units-";
constexpr const char* segment_suffix = ".seg";

void put_u64(std::vector<std::uint8_t>& out, std::uint64_t v) {
  for (int k = 0; k < 8; ++k) out.push_back(static_cast<std::uint8_t>(v >> (8 * k)));
}

std::uint64_t get_u64(const std::string& bytes, std::size_t at) {
  std::uint64_t v = 0;
  for (int k = 0; k < 8; ++k) v |= static_cast<std::uint64_t>(static_cast<std::uint8_t>(bytes[at + k])) << (8 * k);
  return v;
}

/// The valid records of one segment file, in order; reading stops at the first torn or altered
/// record (a kill mid-append leaves at most the last one torn).
std::vector<std::pair<std::size_t, std::string>> read_segment(const std::string& path) {
  std::vector<std::pair<std::size_t, std::string>> records;
  std::string bytes;
  try {
    bytes = read_file(path);
  } catch (const Error&) {
    return records;
  }
  std::size_t at = 0;
  while (bytes.size() - at >= 24) {
    const std::uint64_t index = get_u64(bytes, at);
    const std::uint64_t length = get_u64(bytes, at + 8);
    if (length > bytes.size() - at - 24) break;
    // The hash covers index, length and body: a torn or altered record fails it.
    const std::string_view hashed(bytes.data() + at, 16 + static_cast<std::size_t>(length));
    if (get_u64(bytes, at + 16 + length) != fnv1a64(hashed)) break;
    records.emplace_back(static_cast<std::size_t>(index), bytes.substr(at + 16, static_cast<std::size_t>(length)));
    at += 24 + static_cast<std::size_t>(length);
  }
  return records;
}

/// The segment files of a checkpoint folder with their numbers, in the order they were written.
std::vector<std::pair<long, fs::path>> segments(const std::string& folder) {
  std::vector<std::pair<long, fs::path>> found;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(folder, ec)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind(segment_prefix, 0) != 0 || !name.ends_with(segment_suffix)) continue;
    const std::string number =
        name.substr(std::string_view(segment_prefix).size(),
                    name.size() - std::string_view(segment_prefix).size() - std::string_view(segment_suffix).size());
    if (const auto n = parse_whole_number<long>(number)) found.emplace_back(*n, entry.path());
  }
  std::sort(found.begin(), found.end());
  return found;
}

std::vector<std::uint8_t> as_bytes(const std::string& text) { return {text.begin(), text.end()}; }

/// A stored integer: a JSON integer within int's range (get<int>() of a real would be an unchecked
/// cast); anything else throws, so a damaged unit is recomputed, not misread.
int stored_int(const nlohmann::json& j) {
  if (!j.is_number_integer()) throw std::out_of_range("a stored integer is not an integer");
  const auto v = j.get<long long>();
  if (j.is_number_unsigned() ? j.get<unsigned long long>() > static_cast<unsigned long long>(INT_MAX)
                             : (v < INT_MIN || v > INT_MAX))
    throw std::out_of_range("a stored integer is outside int's range");
  return static_cast<int>(v);
}

nlohmann::json interval_to(const Interval& i) { return nlohmann::json::array({i.mean, i.lo, i.hi, i.n}); }
Interval interval_from(const nlohmann::json& j) {
  return {j.at(0).get<double>(), j.at(1).get<double>(), j.at(2).get<double>(), stored_int(j.at(3))};
}

}  // namespace

Checkpoints::Checkpoints(const std::string& target, const nlohmann::json& fingerprint, bool resume)
    : folder_(OutputSet::resume_folder(target)) {
  std::error_code ec;
  const std::string expected = fingerprint.dump();
  if (resume && fs::is_directory(folder_)) {
    std::string stored;
    try {
      stored = read_file(folder_ + "/" + fingerprint_file);
    } catch (const Error&) {
      stored.clear();  // killed before the configuration was written: nothing to resume
    }
    if (!stored.empty() && stored != expected)
      throw ConfigError("resume", fmt::format("the checkpoints in '{}' belong to a different configuration; rerun with "
                                              "the same arguments, or without --resume to start over",
                                              escape_for_message(folder_)));
    if (stored.empty()) fs::remove_all(folder_, ec);
  } else {
    fs::remove_all(folder_, ec);
  }
  fs::create_directories(folder_, ec);
  if (ec) throw Error(fmt::format("cannot create the checkpoint folder '{}': {}", folder_, ec.message()));
  if (!fs::exists(folder_ + "/" + fingerprint_file)) write_file_atomically(folder_ + "/" + fingerprint_file, expected);
  // Every unit stored so far (a later record of an index supersedes an earlier one), then a new
  // segment of this process's own: one file per attempt, whatever the number of units.
  long next = 0;
  for (const auto& [number, segment] : segments(folder_)) {
    for (auto& [index, body] : read_segment(segment.string())) stored_[index] = std::move(body);
    next = number + 1;
  }
  segment_path_ = fmt::format("{}/{}{}{}", folder_, segment_prefix, next, segment_suffix);
  segment_fd_ = ::open(segment_path_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_APPEND | O_CLOEXEC, 0644);
  if (segment_fd_ < 0)
    throw Error(fmt::format("cannot create the checkpoint file '{}': {}", segment_path_, std::strerror(errno)));
}

Checkpoints::~Checkpoints() {
  if (segment_fd_ >= 0) ::close(segment_fd_);
}

std::optional<nlohmann::json> Checkpoints::load(std::size_t index) const {
  const auto it = stored_.find(index);
  if (it == stored_.end()) return std::nullopt;
  try {
    nlohmann::json value = nlohmann::json::from_cbor(as_bytes(it->second));
    std::lock_guard lock(mutex_);
    ++loaded_;
    return value;
  } catch (const std::exception&) {
    return std::nullopt;  // not a unit: recompute it
  }
}

void Checkpoints::save(std::size_t index, const nlohmann::json& value) {
  const std::vector<std::uint8_t> body = nlohmann::json::to_cbor(value);
  std::vector<std::uint8_t> record;
  record.reserve(body.size() + 24);
  put_u64(record, index);
  put_u64(record, body.size());
  record.insert(record.end(), body.begin(), body.end());
  put_u64(record, fnv1a64({reinterpret_cast<const char*>(record.data()), record.size()}));
  {
    std::lock_guard lock(mutex_);
    // One append per record, under the lock: records never interleave, and a kill tears at most
    // the last one, which the hash then drops.
    std::size_t done = 0;
    while (done < record.size()) {
      const ssize_t n = ::write(segment_fd_, record.data() + done, record.size() - done);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0)
        throw Error(fmt::format("cannot write the checkpoint file '{}': {}", segment_path_,
                                std::strerror(n < 0 ? errno : ENOSPC)));
      done += static_cast<std::size_t>(n);
    }
    ++saved_;
  }
  fault_point(FaultKind::unit);
}

std::size_t count_stored_units(const std::string& target) {
  const std::string folder = OutputSet::resume_folder(target);
  std::map<std::size_t, bool> indices;
  for (const auto& [number, segment] : segments(folder))
    for (const auto& record : read_segment(segment.string())) indices[record.first] = true;
  return indices.size();
}

void Checkpoints::reject(std::size_t) {
  std::lock_guard lock(mutex_);
  --loaded_;
}

std::size_t Checkpoints::loaded() const {
  std::lock_guard lock(mutex_);
  return loaded_;
}

void Checkpoints::remove() {
  std::error_code ec;
  fs::remove_all(folder_, ec);
}

std::vector<std::string> argv_without_resume(const std::vector<std::string>& argv) {
  std::vector<std::string> out;
  for (const std::string& a : argv)
    if (a != "--resume") out.push_back(a);
  return out;
}

nlohmann::json run_result_to_json(const RunResult& run) {
  nlohmann::json episodes = nlohmann::json::array();
  for (const EpisodeSummary& e : run.episodes)
    episodes.push_back(nlohmann::json::array({e.steps, e.total_reward, e.terminated, e.truncated}));
  nlohmann::json history = nlohmann::json::array();
  for (const auto& source : run.history) {
    nlohmann::json per = nlohmann::json::array();
    for (const SourceEpisode& h : source)
      per.push_back({{"s", h.subgoals}, {"t", h.threshold ? nlohmann::json(*h.threshold) : nlohmann::json(nullptr)}});
    history.push_back(std::move(per));
  }
  nlohmann::json diagnostics = nlohmann::json::array();
  for (const auto& source : run.diagnostics) {
    nlohmann::json per = nlohmann::json::array();
    for (const NamedMap& d : source) per.push_back({{"name", d.name}, {"values", d.values}});
    diagnostics.push_back(std::move(per));
  }
  return {{"map", run.map_index}, {"slip", run.slip_index},     {"run", run.run},
          {"seed", run.seed},     {"episodes", episodes},       {"epsilons", run.epsilons},
          {"history", history},   {"scores", run.final_scores}, {"diagnostics", diagnostics}};
}

RunResult run_result_from_json(const nlohmann::json& j) {
  RunResult run;
  run.map_index = stored_int(j.at("map"));
  run.slip_index = stored_int(j.at("slip"));
  run.run = stored_int(j.at("run"));
  run.seed = j.at("seed").get<std::uint64_t>();
  for (const auto& e : j.at("episodes"))
    run.episodes.push_back({stored_int(e.at(0)), e.at(1).get<double>(), e.at(2).get<bool>(), e.at(3).get<bool>()});
  run.epsilons = j.at("epsilons").get<std::vector<double>>();
  for (const auto& source : j.at("history")) {
    std::vector<SourceEpisode> per;
    for (const auto& h : source) {
      SourceEpisode episode;
      episode.subgoals = h.at("s").get<SubgoalList>();
      if (!h.at("t").is_null()) episode.threshold = h.at("t").get<double>();
      per.push_back(std::move(episode));
    }
    run.history.push_back(std::move(per));
  }
  run.final_scores = j.at("scores").get<std::vector<std::vector<double>>>();
  for (const auto& source : j.at("diagnostics")) {
    std::vector<NamedMap> per;
    for (const auto& d : source)
      per.push_back({d.at("name").get<std::string>(), d.at("values").get<std::vector<double>>()});
    run.diagnostics.push_back(std::move(per));
  }
  return run;
}

std::optional<RunResult> run_result_from_stored(const nlohmann::json& json) {
  try {
    return run_result_from_json(json);
  } catch (const std::exception&) {
    return std::nullopt;  // a missing field, a value of another type, an integer out of range
  }
}

nlohmann::json downstream_result_to_json(const options::DownstreamResult& r) {
  using namespace options;
  nlohmann::json tasks = nlohmann::json::array();
  for (const TaskInfo& t : r.tasks)
    tasks.push_back(
        nlohmann::json::array({t.name, t.goal.row, t.goal.col, t.transfer, t.optimal_steps, t.converged_steps}));
  nlohmann::json results = nlohmann::json::array();
  for (const ConfigurationResult& c : r.results) {
    nlohmann::json curve = nlohmann::json::array();
    for (const Interval& i : c.curve) curve.push_back(interval_to(i));
    results.push_back({{"task", c.task},
                       {"from", c.options_from},
                       {"learner", std::string(options::learner_name(c.learner))},
                       {"steps", c.steps},
                       {"built", c.options_built},
                       {"curve", curve},
                       {"area", interval_to(c.area)},
                       {"near", interval_to(c.episodes_to_near_optimal)},
                       {"runs_near", c.runs_near_optimal},
                       {"final", interval_to(c.final_steps)}});
  }
  return {{"name", r.map_name},     {"tasks", tasks},     {"configurations", r.configurations},
          {"detected", r.detected}, {"oracle", r.oracle}, {"results", results}};
}

options::DownstreamResult downstream_result_from_json(const nlohmann::json& j) {
  using namespace options;
  DownstreamResult r;
  r.map_name = j.at("name").get<std::string>();
  for (const auto& t : j.at("tasks"))
    r.tasks.push_back({t.at(0).get<std::string>(), Cell{stored_int(t.at(1)), stored_int(t.at(2))}, t.at(3).get<bool>(),
                       t.at(4).get<double>(), t.at(5).get<double>()});
  r.configurations = j.at("configurations").get<std::vector<std::string>>();
  r.detected = j.at("detected").get<std::vector<std::vector<SubgoalList>>>();
  r.oracle = j.at("oracle").get<SubgoalList>();
  for (const auto& c : j.at("results")) {
    ConfigurationResult out;
    out.task = c.at("task").get<std::size_t>();
    out.options_from = c.at("from").get<std::string>();
    out.learner = options::parse_learner(c.at("learner").get<std::string>());
    out.steps = c.at("steps").get<std::vector<std::vector<double>>>();
    out.options_built = c.at("built").get<std::vector<int>>();
    for (const auto& i : c.at("curve")) out.curve.push_back(interval_from(i));
    out.area = interval_from(c.at("area"));
    out.episodes_to_near_optimal = interval_from(c.at("near"));
    out.runs_near_optimal = stored_int(c.at("runs_near"));
    out.final_steps = interval_from(c.at("final"));
    r.results.push_back(std::move(out));
  }
  return r;
}

}  // namespace subgoal::cli
