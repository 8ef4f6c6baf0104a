#include "subgoal/room_generator.hpp"

#include <algorithm>
#include <numeric>
#include <optional>

#include <fmt/format.h>

#include "subgoal/error.hpp"
#include "subgoal/parse_number.hpp"
#include "subgoal/random.hpp"

namespace subgoal {
namespace {

// The frozen parameters of rooms-v1 (docs/held-out.md).
constexpr int min_room_side = 3;
constexpr int max_room_side = 7;
constexpr double extra_doorway_probability = 0.25;
constexpr double single_width_probability = 0.7;
constexpr double obstacle_map_probability = 0.5;
constexpr int cells_per_obstacle_attempt = 12;
constexpr int min_cap = 100;
constexpr int max_cap = 500;
constexpr std::uint64_t max_expanded_maps = 100000;

constexpr SeedRange dev_range{0, 200};
constexpr SeedRange test_range{1000000, 200};

constexpr std::string_view allowed_forms =
    "allowed: rooms-v1:seed=N, rooms-v1:seeds=A..B, rooms-v1:dev, rooms-v1:test; N, A, B integers >= 0";

// A wall segment between two adjacent rooms, where a doorway can go.
struct RoomEdge {
  int room_a;
  int room_b;
  bool side_by_side;  // a vertical wall between them (else room_b is below room_a)
};

int find_root(std::vector<int>& parent, int x) {
  while (parent[static_cast<std::size_t>(x)] != x) {
    parent[static_cast<std::size_t>(x)] = parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(x)])];
    x = parent[static_cast<std::size_t>(x)];
  }
  return x;
}

// Integer in [lo, hi] from the reference stream's choice rule.
int draw_between(Rng& rng, int lo, int hi) { return lo + rng.below(hi - lo + 1); }

std::uint64_t parse_seed(std::string_view text, std::string_view address) {
  const std::optional<std::uint64_t> value = parse_whole_number<std::uint64_t>(text);
  if (!value || *value >= (1ULL << 63))
    throw ConfigError("env", fmt::format("'{}': '{}' is not a seed ({})", address, text, allowed_forms));
  return *value;
}

}  // namespace

SeedRange development_seeds() noexcept { return dev_range; }
SeedRange test_seeds() noexcept { return test_range; }

GeneratedRooms generate_rooms(std::uint64_t seed) {
  Rng rng(derive_seed(seed, 0x726f6f6d73ULL));  // "rooms": keeps map seeds apart from run seeds
  GeneratedRooms g;
  g.seed = seed;
  g.name = fmt::format("{}:seed={}", generated_rooms_family, seed);
  do {
    g.room_rows = draw_between(rng, 1, 3);
    g.room_cols = draw_between(rng, 1, 3);
  } while (g.room_rows * g.room_cols < 2);
  std::vector<int> heights(static_cast<std::size_t>(g.room_rows));
  std::vector<int> widths(static_cast<std::size_t>(g.room_cols));
  for (int& h : heights) h = draw_between(rng, min_room_side, max_room_side);
  for (int& w : widths) w = draw_between(rng, min_room_side, max_room_side);
  // First interior row/column of every room row/column; walls are one cell thick.
  std::vector<int> row0(heights.size()), col0(widths.size());
  int at = 1;
  for (std::size_t i = 0; i < heights.size(); ++i) row0[i] = at, at += heights[i] + 1;
  g.grid_rows = at;
  at = 1;
  for (std::size_t j = 0; j < widths.size(); ++j) col0[j] = at, at += widths[j] + 1;
  g.grid_cols = at;

  auto index = [&](int r, int c) { return static_cast<std::size_t>(r * g.grid_cols + c); };
  g.room_of_cell.assign(static_cast<std::size_t>(g.grid_rows * g.grid_cols), -1);
  for (int i = 0; i < g.room_rows; ++i)
    for (int j = 0; j < g.room_cols; ++j)
      for (int r = row0[static_cast<std::size_t>(i)];
           r < row0[static_cast<std::size_t>(i)] + heights[static_cast<std::size_t>(i)]; ++r)
        for (int c = col0[static_cast<std::size_t>(j)];
             c < col0[static_cast<std::size_t>(j)] + widths[static_cast<std::size_t>(j)]; ++c)
          g.room_of_cell[index(r, c)] = i * g.room_cols + j;

  // Doorways: a random spanning tree of the room grid (Kruskal over shuffled edges), plus extras.
  std::vector<RoomEdge> edges;
  for (int i = 0; i < g.room_rows; ++i)
    for (int j = 0; j < g.room_cols; ++j) {
      const int room = i * g.room_cols + j;
      if (j + 1 < g.room_cols) edges.push_back({room, room + 1, true});
      if (i + 1 < g.room_rows) edges.push_back({room, room + g.room_cols, false});
    }
  for (std::size_t k = edges.size(); k > 1; --k)  // Fisher-Yates on the reference stream
    std::swap(edges[k - 1], edges[static_cast<std::size_t>(rng.below(static_cast<int>(k)))]);
  std::vector<int> parent(static_cast<std::size_t>(g.num_rooms()));
  std::iota(parent.begin(), parent.end(), 0);
  for (const RoomEdge& e : edges) {
    const int ra = find_root(parent, e.room_a), rb = find_root(parent, e.room_b);
    const bool tree_edge = ra != rb;
    if (tree_edge) parent[static_cast<std::size_t>(ra)] = rb;
    // Both draws are taken for every edge, so one edge's outcome never shifts another's stream.
    const bool extra = rng.uniform() < extra_doorway_probability;
    const int width = rng.uniform() < single_width_probability ? 1 : 2;
    if (!tree_edge && !extra) continue;
    const int ia = e.room_a / g.room_cols, ja = e.room_a % g.room_cols;
    const bool vertical_wall = e.side_by_side;
    const int length = vertical_wall ? heights[static_cast<std::size_t>(ia)] : widths[static_cast<std::size_t>(ja)];
    const int offset = rng.below(length - width + 1);
    GeneratedDoorway door{{}, e.room_a, e.room_b};
    for (int k = 0; k < width; ++k) {
      const Cell cell = vertical_wall ? Cell{row0[static_cast<std::size_t>(ia)] + offset + k,
                                             col0[static_cast<std::size_t>(ja)] + widths[static_cast<std::size_t>(ja)]}
                                      : Cell{row0[static_cast<std::size_t>(ia)] + heights[static_cast<std::size_t>(ia)],
                                             col0[static_cast<std::size_t>(ja)] + offset + k};
      door.cells.push_back(cell);
      g.room_of_cell[index(cell.row, cell.col)] = -2;
    }
    g.doorways.push_back(std::move(door));
  }
  std::sort(g.doorways.begin(), g.doorways.end(), [](const GeneratedDoorway& a, const GeneratedDoorway& b) {
    return std::pair(a.cells.front().row, a.cells.front().col) < std::pair(b.cells.front().row, b.cells.front().col);
  });

  // Obstacles: single cells whose eight neighbours are free cells of the same room, so a room stays
  // connected without a cut cell (a ring around an obstacle has none).
  if (rng.uniform() < obstacle_map_probability) {
    for (int i = 0; i < g.room_rows; ++i)
      for (int j = 0; j < g.room_cols; ++j) {
        const int room = i * g.room_cols + j;
        const int h = heights[static_cast<std::size_t>(i)], w = widths[static_cast<std::size_t>(j)];
        for (int attempt = 0; attempt < h * w / cells_per_obstacle_attempt; ++attempt) {
          const int r = row0[static_cast<std::size_t>(i)] + rng.below(h);
          const int c = col0[static_cast<std::size_t>(j)] + rng.below(w);
          bool clear = true;
          for (int dr = -1; dr <= 1 && clear; ++dr)
            for (int dc = -1; dc <= 1 && clear; ++dc) clear = g.room_of_cell[index(r + dr, c + dc)] == room;
          if (!clear) continue;
          g.room_of_cell[index(r, c)] = -1;
          ++g.obstacles;
        }
      }
  }

  // Start and goal: random cells of two different random rooms.
  g.start_room = rng.below(g.num_rooms());
  g.goal_room = (g.start_room + 1 + rng.below(g.num_rooms() - 1)) % g.num_rooms();
  auto random_cell_of = [&](int room) {
    std::vector<std::size_t> cells;
    for (std::size_t k = 0; k < g.room_of_cell.size(); ++k)
      if (g.room_of_cell[k] == room) cells.push_back(k);
    return cells[static_cast<std::size_t>(rng.below(static_cast<int>(cells.size())))];
  };
  const std::size_t start = random_cell_of(g.start_room);
  const std::size_t goal = random_cell_of(g.goal_room);

  int free_cells = 0;
  std::string grid;
  for (int r = 0; r < g.grid_rows; ++r) {
    for (int c = 0; c < g.grid_cols; ++c) {
      const std::size_t k = index(r, c);
      const int v = g.room_of_cell[k];
      free_cells += v != -1;
      grid += k == start ? 'S' : k == goal ? 'G' : v == -2 ? 'D' : v >= 0 ? '.' : '#';
    }
    grid += '\n';
  }
  const int cap = std::clamp(2 * free_cells, min_cap, max_cap);
  g.text = fmt::format("name {}\ncap {}\n{}", g.name, cap, grid);
  return g;
}

bool is_generated_rooms_name(std::string_view name) noexcept {
  return name.size() > generated_rooms_family.size() &&
         name.substr(0, generated_rooms_family.size()) == generated_rooms_family &&
         name[generated_rooms_family.size()] == ':';
}

std::uint64_t generated_rooms_seed(std::string_view name) {
  constexpr std::string_view prefix = "rooms-v1:seed=";
  if (name.substr(0, prefix.size()) != prefix)
    throw ConfigError("env", fmt::format("'{}' does not address one generated map ({})", name, allowed_forms));
  return parse_seed(name.substr(prefix.size()), name);
}

GridMap load_generated_rooms(std::string_view name) {
  const GeneratedRooms g = generate_rooms(generated_rooms_seed(name));
  return GridMap::parse(g.text, fmt::format("<generated {}>", g.name));
}

std::vector<std::string> expand_generated_rooms(std::string_view address) {
  auto names_of = [](SeedRange range) {
    std::vector<std::string> out;
    out.reserve(range.count);
    for (std::uint64_t k = 0; k < range.count; ++k)
      out.push_back(fmt::format("{}:seed={}", generated_rooms_family, range.first + k));
    return out;
  };
  constexpr std::string_view family_prefix = "rooms-v1:";
  if (address.substr(0, family_prefix.size()) != family_prefix)
    throw ConfigError("env", fmt::format("'{}' is not a generated-map address ({})", address, allowed_forms));
  const std::string_view rest = address.substr(family_prefix.size());
  if (rest == "dev") return names_of(dev_range);
  if (rest == "test") return names_of(test_range);
  if (rest.substr(0, 5) == "seed=") return names_of({generated_rooms_seed(address), 1});
  if (rest.substr(0, 6) == "seeds=") {
    const std::string_view range = rest.substr(6);
    const auto dots = range.find("..");
    if (dots == std::string_view::npos)
      throw ConfigError("env", fmt::format("'{}': a seed range reads A..B ({})", address, allowed_forms));
    const std::uint64_t first = parse_seed(range.substr(0, dots), address);
    const std::uint64_t last = parse_seed(range.substr(dots + 2), address);
    if (last < first || last - first >= max_expanded_maps)
      throw ConfigError(
          "env", fmt::format("'{}': need A <= B and at most {} maps ({})", address, max_expanded_maps, allowed_forms));
    return names_of({first, last - first + 1});
  }
  throw ConfigError("env", fmt::format("unknown generated-map address '{}' ({})", address, allowed_forms));
}

}  // namespace subgoal
