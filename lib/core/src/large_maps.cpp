#include "subgoal/large_maps.hpp"

#include <algorithm>
#include <array>
#include <optional>
#include <stdexcept>
#include <utility>
#include <vector>

#include <fmt/format.h>

#include "subgoal/error.hpp"
#include "subgoal/parse_number.hpp"
#include "subgoal/random.hpp"

namespace subgoal {
namespace {

constexpr int min_cap = 100;  // the cap rule of rooms-v1: 2 x free cells, clamped
constexpr int max_cap = 500;
constexpr int wall_period = large_map_room_side + 1;
constexpr int min_band_after_wall = 3;

constexpr std::string_view allowed_forms =
    "allowed: open:RxC, rooms:RxC, rooms:RxC:seed=N, open-1e4, open-1e5, open-1e6, rooms-1e4, rooms-1e5, "
    "rooms-1e6 (optionally :seed=N); R, C integers in [1, 10000] with 2 <= R*C <= 4000000, N an integer >= 0";

/// The size aliases: the side of a square map with about 10^k states.
struct Alias {
  std::string_view name;
  LargeMapKind kind;
  int side;
};
constexpr std::array<Alias, 6> aliases{{{"open-1e4", LargeMapKind::open, 100},
                                        {"open-1e5", LargeMapKind::open, 316},
                                        {"open-1e6", LargeMapKind::open, 1000},
                                        {"rooms-1e4", LargeMapKind::rooms, 110},
                                        {"rooms-1e5", LargeMapKind::rooms, 348},
                                        {"rooms-1e6", LargeMapKind::rooms, 1100}}};

[[noreturn]] void reject(std::string_view name, std::string_view why) {
  throw ConfigError("env", fmt::format("'{}': {} ({})", name, why, allowed_forms));
}

template <class T>
T parse_whole(std::string_view text, std::string_view name, std::string_view what) {
  const std::optional<T> value = parse_whole_number<T>(text);
  if (!value) reject(name, fmt::format("'{}' is not {}", text, what));
  return *value;
}

std::uint64_t parse_seed_suffix(std::string_view rest, std::string_view name) {
  // rest is empty or ":seed=N"
  if (rest.empty()) return 0;
  constexpr std::string_view prefix = ":seed=";
  if (rest.substr(0, prefix.size()) != prefix) reject(name, fmt::format("unexpected '{}'", rest));
  const auto seed = parse_whole<std::uint64_t>(rest.substr(prefix.size()), name, "a seed");
  if (seed >= (1ULL << 63)) reject(name, "the seed must be below 2^63");
  return seed;
}

/// Wall indices along an axis of `length` free cells: 10k - 1 for k >= 1 while at least 3 cells
/// remain after the wall.
int walls_along(int length) noexcept { return length >= wall_period + min_band_after_wall ? (length - 3) / 10 : 0; }

/// The free bands [first, last] between the walls of an axis.
std::vector<std::pair<int, int>> bands_along(int length) {
  std::vector<std::pair<int, int>> bands;
  const int walls = walls_along(length);
  int first = 0;
  for (int k = 1; k <= walls; ++k) {
    bands.emplace_back(first, k * wall_period - 2);
    first = k * wall_period;
  }
  bands.emplace_back(first, length - 1);
  return bands;
}

/// A doorway position along a wall segment spanning the band [first, last], away from its ends
/// when the band allows it.
int draw_door(Rng& rng, std::pair<int, int> band) {
  int lo = band.first, hi = band.second;
  if (hi - lo + 1 >= 3) {
    ++lo;
    --hi;
  }
  return lo + rng.below(hi - lo + 1);
}

}  // namespace

bool is_large_map_name(std::string_view name) noexcept {
  for (std::string_view prefix : {"open:", "rooms:", "open-1e", "rooms-1e"})
    if (name.substr(0, prefix.size()) == prefix) return true;
  return false;
}

LargeMapSpec parse_large_map_name(std::string_view name) {
  LargeMapSpec spec;
  for (const Alias& alias : aliases) {
    if (name.substr(0, alias.name.size()) != alias.name) continue;
    const std::string_view rest = name.substr(alias.name.size());
    if (!rest.empty() && rest.front() != ':') continue;  // e.g. open-1e40
    spec.kind = alias.kind;
    spec.rows = spec.cols = alias.side;
    if (alias.kind == LargeMapKind::open && !rest.empty()) reject(name, "an open map takes no seed");
    spec.seed = parse_seed_suffix(rest, name);
    return spec;
  }
  std::string_view rest;
  if (name.substr(0, 5) == "open:") {
    spec.kind = LargeMapKind::open;
    rest = name.substr(5);
  } else if (name.substr(0, 6) == "rooms:") {
    spec.kind = LargeMapKind::rooms;
    rest = name.substr(6);
  } else {
    reject(name, "unknown large map");
  }
  const auto colon = rest.find(':');
  const std::string_view size = rest.substr(0, colon);
  const std::string_view suffix = colon == std::string_view::npos ? std::string_view{} : rest.substr(colon);
  const auto x = size.find('x');
  if (x == std::string_view::npos) reject(name, fmt::format("the size '{}' reads RxC", size));
  const auto rows = parse_whole<long long>(size.substr(0, x), name, "a number of rows");
  const auto cols = parse_whole<long long>(size.substr(x + 1), name, "a number of columns");
  if (rows < 1 || cols < 1 || rows > max_large_map_side || cols > max_large_map_side || rows * cols < 2 ||
      rows * cols > max_large_map_cells)
    reject(name, fmt::format("{}x{} is outside the allowed sizes", rows, cols));
  spec.rows = static_cast<int>(rows);
  spec.cols = static_cast<int>(cols);
  if (spec.kind == LargeMapKind::open && !suffix.empty()) reject(name, "an open map takes no seed");
  spec.seed = parse_seed_suffix(suffix, name);
  return spec;
}

std::string canonical_large_map_name(const LargeMapSpec& spec) {
  if (spec.kind == LargeMapKind::open) return fmt::format("open:{}x{}", spec.rows, spec.cols);
  return fmt::format("rooms:{}x{}:seed={}", spec.rows, spec.cols, spec.seed);
}

long long large_map_states(const LargeMapSpec& spec) noexcept {
  const long long area = static_cast<long long>(spec.rows) * spec.cols;
  if (spec.kind == LargeMapKind::open) return area;
  const long long row_walls = walls_along(spec.rows), col_walls = walls_along(spec.cols);
  const long long row_bands = row_walls + 1, col_bands = col_walls + 1;
  const long long doors = row_bands * (col_bands - 1) + (row_bands - 1) * col_bands;
  return (spec.rows - row_walls) * (spec.cols - col_walls) + doors;
}

std::string large_map_text(const LargeMapSpec& spec) {
  const auto rows = static_cast<std::size_t>(spec.rows), cols = static_cast<std::size_t>(spec.cols);
  const std::size_t width = cols + 3;  // outer walls and the newline
  std::string grid((rows + 2) * width, '#');
  for (std::size_t r = 0; r < rows + 2; ++r) grid[r * width + cols + 2] = '\n';
  auto at = [&](std::size_t r, std::size_t c) -> char& { return grid[(r + 1) * width + c + 1]; };
  for (std::size_t r = 0; r < rows; ++r)
    for (std::size_t c = 0; c < cols; ++c) at(r, c) = '.';
  if (spec.kind == LargeMapKind::rooms) {
    const auto row_bands = bands_along(spec.rows), col_bands = bands_along(spec.cols);
    for (std::size_t k = 1; k < row_bands.size(); ++k)
      for (std::size_t c = 0; c < cols; ++c) at(static_cast<std::size_t>(row_bands[k].first - 1), c) = '#';
    for (std::size_t k = 1; k < col_bands.size(); ++k)
      for (std::size_t r = 0; r < rows; ++r) at(r, static_cast<std::size_t>(col_bands[k].first - 1)) = '#';
    Rng rng(spec.seed);
    // Vertical walls (between side-by-side rooms), row of rooms by row of rooms, then horizontal ones.
    for (const auto& band : row_bands)
      for (std::size_t k = 1; k < col_bands.size(); ++k)
        at(static_cast<std::size_t>(draw_door(rng, band)), static_cast<std::size_t>(col_bands[k].first - 1)) = 'D';
    for (std::size_t k = 1; k < row_bands.size(); ++k)
      for (const auto& band : col_bands)
        at(static_cast<std::size_t>(row_bands[k].first - 1), static_cast<std::size_t>(draw_door(rng, band))) = 'D';
  }
  at(0, 0) = 'S';
  at(rows - 1, cols - 1) = 'G';
  const long long free_cells = large_map_states(spec);
  const int cap = static_cast<int>(std::clamp<long long>(2 * free_cells, min_cap, max_cap));
  return fmt::format("name {}\ncap {}\n", canonical_large_map_name(spec), cap) + grid;
}

GridMap load_large_map(std::string_view name) {
  const LargeMapSpec spec = parse_large_map_name(name);
  return GridMap::parse(large_map_text(spec), fmt::format("<generated {}>", canonical_large_map_name(spec)));
}

std::string regular_rooms_text(int room_rows, int room_cols, int side) {
  if (room_rows < 1 || room_cols < 1 || side < 1)
    throw std::invalid_argument("regular_rooms_text: room counts and side must be at least 1");
  const int rows = room_rows * (side + 1) + 1;
  const int cols = room_cols * (side + 1) + 1;
  const int middle = side / 2 + 1;  // offset of a doorway inside its wall segment
  std::vector<std::string> grid(static_cast<std::size_t>(rows), std::string(static_cast<std::size_t>(cols), '#'));
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      const bool wall_row = r % (side + 1) == 0;
      const bool wall_col = c % (side + 1) == 0;
      char& cell = grid[static_cast<std::size_t>(r)][static_cast<std::size_t>(c)];
      if (!wall_row && !wall_col)
        cell = '.';
      else if (wall_col && !wall_row && c > 0 && c < cols - 1 && r % (side + 1) == middle)
        cell = 'D';
      else if (wall_row && !wall_col && r > 0 && r < rows - 1 && c % (side + 1) == middle)
        cell = 'D';
    }
  }
  grid[1][1] = 'S';
  grid[static_cast<std::size_t>(rows - 2)][static_cast<std::size_t>(cols - 2)] = 'G';
  std::string text;
  for (const auto& line : grid) text += line + "\n";
  return text;
}

}  // namespace subgoal
