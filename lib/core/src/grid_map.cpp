#include "subgoal/grid_map.hpp"

#include <algorithm>
#include <deque>
#include <optional>
#include <sstream>

#include <fmt/format.h>

#include "subgoal/error.hpp"
#include "subgoal/io.hpp"
#include "subgoal/parse_number.hpp"

namespace subgoal {
namespace {

struct Line {
  int number;  // 1-based
  std::string_view text;
};

std::vector<Line> split_lines(std::string_view text) {
  std::vector<Line> lines;
  int number = 1;
  std::size_t pos = 0;
  while (pos <= text.size()) {
    auto end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    std::string_view line = text.substr(pos, end - pos);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    lines.push_back({number++, line});
    if (end == text.size()) break;
    pos = end + 1;
  }
  return lines;
}

/// Splits on spaces, recording each token's 1-based column.
std::vector<std::pair<std::string_view, int>> tokens(std::string_view line) {
  std::vector<std::pair<std::string_view, int>> out;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
    const std::size_t start = i;
    while (i < line.size() && line[i] != ' ' && line[i] != '\t') ++i;
    if (i > start) out.emplace_back(line.substr(start, i - start), static_cast<int>(start) + 1);
  }
  return out;
}

bool is_grid_char(char c) { return c == '#' || c == '.' || c == 'S' || c == 'G' || c == 'D'; }

}  // namespace

bool GridMap::is_wall(Cell c) const noexcept { return !state_at(c).has_value(); }

std::optional<StateId> GridMap::state_at(Cell c) const noexcept {
  if (!in_bounds(c)) return std::nullopt;
  const StateId id = index_[static_cast<std::size_t>(c.row * cols_ + c.col)];
  if (id < 0) return std::nullopt;
  return id;
}

GridMap GridMap::parse(std::string_view text, const std::string& source_name) {
  GridMap map;
  map.name_ = source_name;
  std::vector<std::string> grid;
  std::vector<int> grid_line_numbers;
  struct PendingJump {
    Jump jump;
    int line;
    bool teleport;
  };
  std::vector<PendingJump> jumps;
  struct PendingGroup {
    std::vector<Cell> cells;
    int line;
    std::vector<int> columns;
  };
  std::vector<PendingGroup> explicit_groups;
  int motion_line = 0;

  auto fail = [&](int line, int column, const std::string& message) -> void {
    throw ParseError(source_name, line, column, message);
  };
  auto read_int = [&](std::pair<std::string_view, int> token, int line) {
    const std::optional<int> value = parse_whole_number<int>(token.first);
    if (!value) fail(line, token.second, fmt::format("expected an integer, found '{}'", token.first));
    return *value;
  };

  for (const Line& line : split_lines(text)) {
    std::string_view body = line.text;
    if (body.empty() || body.front() == ';') continue;
    if (body.front() >= 'a' && body.front() <= 'z') {
      const auto toks = tokens(body);
      const std::string_view keyword = toks.front().first;
      if (keyword == "name") {
        // The name is the rest of the line (it may contain spaces), trimmed.
        if (toks.size() < 2) fail(line.number, 1, "'name' needs a name");
        std::string_view rest = body.substr(static_cast<std::size_t>(toks[1].second - 1));
        while (!rest.empty() && (rest.back() == ' ' || rest.back() == '\t' || rest.back() == '\r'))
          rest.remove_suffix(1);
        // Control characters (CR, NUL, ESC, ...) would not survive to_text() or garble messages.
        for (std::size_t i = 0; i < rest.size(); ++i)
          if (static_cast<unsigned char>(rest[i]) < 0x20 || rest[i] == 0x7F)
            fail(line.number, toks[1].second + static_cast<int>(i),
                 fmt::format("the name contains the control character 0x{:02X} (not allowed)",
                             static_cast<unsigned char>(rest[i])));
        map.name_ = std::string(rest);
      } else if (keyword == "motion") {
        if (toks.size() != 2 || (toks[1].first != "compass" && toks[1].first != "heading"))
          fail(line.number, toks.size() > 1 ? toks[1].second : 1,
               "'motion' takes one word: compass (up, down, left, right) or heading (turn left, turn right, forward)");
        map.motion_ = toks[1].first == "heading" ? Motion::heading : Motion::compass;
        motion_line = line.number;
      } else if (keyword == "cap") {
        if (toks.size() != 2) fail(line.number, 1, "'cap' takes one positive integer");
        map.episode_cap_ = read_int(toks[1], line.number);
        if (map.episode_cap_ < 1) fail(line.number, toks[1].second, "'cap' must be at least 1");
      } else if (keyword == "teleport" || keyword == "transfer") {
        // teleport R C -> R C   (the arrow is optional)
        std::vector<std::pair<std::string_view, int>> numbers;
        for (std::size_t i = 1; i < toks.size(); ++i)
          if (toks[i].first != "->") numbers.push_back(toks[i]);
        if (numbers.size() != 4)
          fail(line.number, 1, fmt::format("'{}' takes four integers: from-row from-col -> to-row to-col", keyword));
        Jump j{{read_int(numbers[0], line.number), read_int(numbers[1], line.number)},
               {read_int(numbers[2], line.number), read_int(numbers[3], line.number)}};
        jumps.push_back({j, line.number, keyword == "teleport"});
      } else if (keyword == "bottleneck") {
        if (toks.size() < 3 || toks.size() % 2 == 0)
          fail(line.number, 1, "'bottleneck' takes pairs of integers: row col [row col ...]");
        PendingGroup group{{}, line.number, {}};
        for (std::size_t i = 1; i + 1 < toks.size(); i += 2) {
          group.cells.push_back({read_int(toks[i], line.number), read_int(toks[i + 1], line.number)});
          group.columns.push_back(toks[i].second);
        }
        explicit_groups.push_back(std::move(group));
      } else {
        fail(line.number, 1,
             fmt::format("unknown directive '{}' (allowed: name, cap, motion, teleport, transfer, bottleneck)",
                         keyword));
      }
      continue;
    }
    // A grid row.
    for (std::size_t c = 0; c < body.size(); ++c) {
      if (!is_grid_char(body[c]))
        fail(line.number, static_cast<int>(c) + 1,
             fmt::format("unknown map character {} (allowed: # wall, . free, S start, G goal, D doorway)",
                         body[c] > 0x20 && body[c] < 0x7F
                             ? fmt::format("'{}'", body[c])
                             : fmt::format("(byte 0x{:02X})", static_cast<unsigned char>(body[c]))));
    }
    if (!grid.empty() && body.size() != grid.front().size())
      fail(line.number, static_cast<int>(std::min(body.size(), grid.front().size())) + 1,
           fmt::format("ragged row: {} columns, the first row has {}", body.size(), grid.front().size()));
    grid.emplace_back(body);
    grid_line_numbers.push_back(line.number);
  }
  if (grid.empty()) fail(1, 0, "the map has no grid rows");

  map.rows_ = static_cast<int>(grid.size());
  map.cols_ = static_cast<int>(grid.front().size());
  map.index_.assign(static_cast<std::size_t>(map.rows_ * map.cols_), -1);
  int starts = 0, goals = 0;
  std::vector<Cell> doorway_cells;
  for (int r = 0; r < map.rows_; ++r) {
    for (int c = 0; c < map.cols_; ++c) {
      const char ch = grid[r][c];
      if (ch == '#') continue;
      const auto id = static_cast<StateId>(map.cells_.size());
      map.index_[static_cast<std::size_t>(r * map.cols_ + c)] = id;
      map.cells_.push_back({r, c});
      if (ch == 'S') {
        if (++starts > 1) fail(grid_line_numbers[r], c + 1, "a second start cell 'S' (exactly one allowed)");
        map.start_ = id;
      } else if (ch == 'G') {
        if (++goals > 1) fail(grid_line_numbers[r], c + 1, "a second goal cell 'G' (exactly one allowed)");
        map.goal_ = id;
      } else if (ch == 'D') {
        doorway_cells.push_back({r, c});
      }
    }
  }
  const int last_line = grid_line_numbers.back();
  if (starts == 0) fail(last_line, 0, "the map has no start cell 'S'");
  if (goals == 0) fail(last_line, 0, "the map has no goal cell 'G'");

  auto check_cell = [&](Cell cell, int line, const char* what) {
    if (!map.in_bounds(cell))
      fail(line, 1,
           fmt::format("{} ({}, {}) is outside the {}x{} grid", what, cell.row, cell.col, map.rows_, map.cols_));
    if (map.is_wall(cell)) fail(line, 1, fmt::format("{} ({}, {}) is a wall", what, cell.row, cell.col));
  };
  for (const auto& pending : jumps) {
    const char* kind = pending.teleport ? "teleport" : "transfer";
    check_cell(pending.jump.from, pending.line, pending.teleport ? "teleport source" : "transfer source");
    check_cell(pending.jump.to, pending.line, pending.teleport ? "teleport target" : "transfer target");
    if (pending.jump.from == pending.jump.to)
      fail(pending.line, 1, fmt::format("{} goes nowhere (source = target)", kind));
    if (pending.teleport && *map.state_at(pending.jump.from) == map.goal_)
      fail(pending.line, 1, "a teleport cannot start at the goal");
    auto& list = pending.teleport ? map.teleports_ : map.transfers_;
    for (const Jump& other : list)
      if (other.from == pending.jump.from) fail(pending.line, 1, fmt::format("a second {} from the same cell", kind));
    list.push_back(pending.jump);
    if (!pending.teleport && map.motion_ == Motion::heading)
      fail(pending.line, 1,
           fmt::format("a transfer action, which heading motion (line {}) does not have", motion_line));
  }
  for (const auto& pending : jumps) {
    if (!pending.teleport) continue;
    for (const Jump& u : map.teleports_)
      if (pending.jump.to == u.from)
        fail(pending.line, 1,
             fmt::format("teleport target ({}, {}) is itself a teleport source (no chains)", pending.jump.to.row,
                         pending.jump.to.col));
  }

  // Ground-truth groups: 4-connected components of 'D' cells, then explicit `bottleneck` lines.
  std::vector<bool> seen(map.index_.size(), false);
  for (Cell d : doorway_cells) {
    if (seen[static_cast<std::size_t>(d.row * map.cols_ + d.col)]) continue;
    std::vector<StateId> group;
    std::deque<Cell> queue{d};
    seen[static_cast<std::size_t>(d.row * map.cols_ + d.col)] = true;
    while (!queue.empty()) {
      const Cell cur = queue.front();
      queue.pop_front();
      group.push_back(*map.state_at(cur));
      const Cell next[4] = {
          {cur.row - 1, cur.col}, {cur.row + 1, cur.col}, {cur.row, cur.col - 1}, {cur.row, cur.col + 1}};
      for (Cell n : next) {
        if (!map.in_bounds(n)) continue;
        const auto k = static_cast<std::size_t>(n.row * map.cols_ + n.col);
        if (!seen[k] && grid[n.row][n.col] == 'D') {
          seen[k] = true;
          queue.push_back(n);
        }
      }
    }
    std::sort(group.begin(), group.end());
    map.groups_.push_back(std::move(group));
  }
  for (const auto& pending : explicit_groups) {
    std::vector<StateId> group;
    for (std::size_t i = 0; i < pending.cells.size(); ++i) {
      const Cell cell = pending.cells[i];
      if (!map.in_bounds(cell) || map.is_wall(cell))
        fail(pending.line, pending.columns[i],
             fmt::format("bottleneck cell ({}, {}) is not a free cell", cell.row, cell.col));
      group.push_back(*map.state_at(cell));
    }
    std::sort(group.begin(), group.end());
    group.erase(std::unique(group.begin(), group.end()), group.end());
    map.groups_.push_back(std::move(group));
  }

  // The goal must be reachable from the start by deterministic moves, teleports and transfers.
  const std::vector<bool> reached = map.reached_from_start(map.goal_);
  if (!reached[map.goal_]) {
    const Cell g = map.cells_[map.goal_];
    fail(grid_line_numbers[g.row], g.col + 1, "the goal is unreachable from the start");
  }
  return map;
}

GridMap GridMap::load(const std::string& path) { return parse(read_file(path), path); }

std::string GridMap::to_text() const {
  std::vector<std::string> grid(static_cast<std::size_t>(rows_), std::string(static_cast<std::size_t>(cols_), '#'));
  for (StateId s = 0; s < num_states(); ++s) grid[cells_[s].row][cells_[s].col] = '.';
  // Ground-truth groups are written as explicit `bottleneck` lines, so groups survive exactly.
  std::ostringstream out;
  out << "name " << name_ << "\n";
  if (episode_cap_ > 0) out << "cap " << episode_cap_ << "\n";
  if (motion_ == Motion::heading) out << "motion heading\n";
  for (StateId s = 0; s < num_states(); ++s) {
    if (s == start_) grid[cells_[s].row][cells_[s].col] = 'S';
    if (s == goal_) grid[cells_[s].row][cells_[s].col] = 'G';
  }
  for (const auto& row : grid) out << row << "\n";
  for (const Jump& t : teleports_)
    out << fmt::format("teleport {} {} -> {} {}\n", t.from.row, t.from.col, t.to.row, t.to.col);
  for (const Jump& t : transfers_)
    out << fmt::format("transfer {} {} -> {} {}\n", t.from.row, t.from.col, t.to.row, t.to.col);
  for (const auto& group : groups_) {
    out << "bottleneck";
    for (StateId s : group) out << ' ' << cells_[s].row << ' ' << cells_[s].col;
    out << "\n";
  }
  return out.str();
}

GridMap GridMap::with_heading_motion() const {
  if (!transfers_.empty())
    throw ConfigError("env", fmt::format("map '{}' has a transfer action, which heading motion does not have", name_));
  GridMap copy = *this;
  if (motion_ != Motion::heading) copy.name_ = "heading:" + name_;
  copy.motion_ = Motion::heading;
  return copy;
}

std::vector<bool> GridMap::reached_from_start(StateId stop_at) const {
  std::vector<bool> reached(cells_.size(), false);
  std::deque<StateId> queue{start_};
  reached[static_cast<std::size_t>(start_)] = true;
  auto land = [&](Cell cell) -> std::optional<StateId> {
    auto id = state_at(cell);
    if (!id) return std::nullopt;
    for (const Jump& t : teleports_)
      if (t.from == cell) return state_at(t.to);
    return id;
  };
  while (!queue.empty()) {
    const StateId s = queue.front();
    queue.pop_front();
    if (s == stop_at) break;
    const Cell cur = cells_[static_cast<std::size_t>(s)];
    std::vector<Cell> next = {
        {cur.row - 1, cur.col}, {cur.row + 1, cur.col}, {cur.row, cur.col - 1}, {cur.row, cur.col + 1}};
    for (const Jump& j : transfers_)
      if (j.from == cur) next.push_back(j.to);
    for (Cell n : next) {
      if (auto id = land(n); id && !reached[static_cast<std::size_t>(*id)]) {
        reached[static_cast<std::size_t>(*id)] = true;
        queue.push_back(*id);
      }
    }
  }
  return reached;
}

std::vector<StateId> GridMap::reachable_states() const {
  const std::vector<bool> reached = reached_from_start(-1);
  std::vector<StateId> states;
  for (StateId s = 0; s < num_states(); ++s)
    if (reached[static_cast<std::size_t>(s)]) states.push_back(s);
  return states;
}

GridMap GridMap::with_goal(Cell goal) const {
  const auto id = state_at(goal);
  if (!id) throw ConfigError("goal", fmt::format("({}, {}) is not a free cell of map '{}'", goal.row, goal.col, name_));
  if (*id == start_) throw ConfigError("goal", fmt::format("({}, {}) is the start cell", goal.row, goal.col));
  // Rewrite the grid: the old goal becomes free, the new one 'G'; parsing re-validates.
  GridMap copy = *this;
  copy.goal_ = *id;
  try {
    return parse(copy.to_text(), name_);
  } catch (const ParseError& e) {
    throw ConfigError("goal", fmt::format("({}, {}): {}", goal.row, goal.col, e.what()));
  }
}

}  // namespace subgoal
