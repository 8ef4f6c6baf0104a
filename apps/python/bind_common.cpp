// The shared helpers of the binding files (bind_common.hpp): numpy conversions checked at the
// boundary, the source registry and the SARSA settings. The binding files call these; these call
// nothing of theirs.
#include "bind_common.hpp"

#include <cmath>

#include <fmt/format.h>

#include "subgoal/baselines/register.hpp"
#include "subgoal/benchmark_rooms.hpp"
#include "subgoal/error.hpp"

namespace subgoal::python {

const SourceRegistry& registry() { return baselines::all_sources(); }

namespace {
py::array as_array(const py::handle& value, const char* what) {
  if (!py::isinstance<py::array>(value)) {
    // Lists and scalars are accepted through numpy's own conversion (one copy).
    try {
      return py::array(py::module_::import("numpy").attr("asarray")(value));
    } catch (const py::error_already_set&) {
      throw py::type_error(fmt::format("{}: expected a numpy array", what));
    }
  }
  return py::reinterpret_borrow<py::array>(value);
}

void require_1d(const py::array& a, const char* what) {
  if (a.ndim() != 1) throw py::value_error(fmt::format("{}: expected a 1-D array, got {} dimensions", what, a.ndim()));
}

std::string dtype_name(const py::array& a) { return py::str(a.dtype()).cast<std::string>(); }
}  // namespace

py::array_t<std::int64_t, py::array::c_style> int_column(const py::handle& value, const char* what) {
  const py::array a = as_array(value, what);
  require_1d(a, what);
  const char kind = a.dtype().kind();
  if (kind != 'i' && kind != 'u' && !(a.size() == 0 && kind == 'f'))
    throw py::type_error(fmt::format("{}: expected an integer array, got dtype {}", what, dtype_name(a)));
  return py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>::ensure(a);
}

py::array_t<double, py::array::c_style> real_column(const py::handle& value, const char* what) {
  const py::array a = as_array(value, what);
  require_1d(a, what);
  const char kind = a.dtype().kind();
  if (kind != 'f' && kind != 'i' && kind != 'u')
    throw py::type_error(fmt::format("{}: expected a float array, got dtype {}", what, dtype_name(a)));
  return py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(a);
}

py::array_t<std::uint8_t, py::array::c_style> flag_column(const py::handle& value, const char* what) {
  const py::array a = as_array(value, what);
  require_1d(a, what);
  const char kind = a.dtype().kind();
  if (kind == 'b') {
    // numpy bools are one byte holding 0 or 1: read them in place.
    if (a.flags() & py::array::c_style) return py::array_t<std::uint8_t, py::array::c_style>(a.attr("view")("uint8"));
    return py::array_t<std::uint8_t, py::array::c_style | py::array::forcecast>::ensure(a.attr("astype")("uint8"));
  }
  if (kind != 'i' && kind != 'u' && !(a.size() == 0 && kind == 'f'))
    throw py::type_error(fmt::format("{}: expected a bool array, got dtype {}", what, dtype_name(a)));
  // Integers must be 0 or 1; checked here so that 256 does not wrap to 0.
  const auto ints = py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>::ensure(a);
  py::array_t<std::uint8_t, py::array::c_style> out(a.size());
  for (py::ssize_t i = 0; i < a.size(); ++i) {
    const std::int64_t v = ints.data()[i];
    if (v != 0 && v != 1) throw py::value_error(fmt::format("{}: entry {} is {}, not 0 or 1", what, i, v));
    out.mutable_data()[i] = static_cast<std::uint8_t>(v);
  }
  return out;
}

py::array_t<double, py::array::c_style> real_table(const py::handle& value, const char* what, py::ssize_t rows,
                                                   py::ssize_t cols) {
  const py::array a = as_array(value, what);
  const char kind = a.dtype().kind();
  if (kind != 'f' && kind != 'i' && kind != 'u')
    throw py::type_error(fmt::format("{}: expected a float array, got dtype {}", what, dtype_name(a)));
  if (a.ndim() != 2 || a.shape(0) != rows || a.shape(1) != cols)
    throw py::value_error(fmt::format("{}: expected shape ({}, {}), got {}", what, rows, cols,
                                      py::str(a.attr("shape")).cast<std::string>()));
  auto table = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(a);
  for (py::ssize_t i = 0; i < table.size(); ++i)
    if (!std::isfinite(table.data()[i]))
      throw py::value_error(fmt::format("{}: entry {} is {}, not a finite number", what, i, table.data()[i]));
  return table;
}

std::shared_ptr<const GridMap> to_map(const py::handle& value) {
  if (py::isinstance<GridMap>(value)) return std::make_shared<const GridMap>(value.cast<const GridMap&>());
  if (py::isinstance<py::str>(value)) {
    const std::string text = value.cast<std::string>();
    if (text.find('\n') != std::string::npos)
      return std::make_shared<const GridMap>(GridMap::parse(text, "<map text>"));
    return std::make_shared<const GridMap>(load_benchmark_room(text));
  }
  if (py::hasattr(value, "grid_map")) return to_map(value.attr("grid_map"));
  throw py::type_error("map: expected a GridMap, a built-in room name, map text or an env with a grid_map");
}

StartMode start_mode(const std::string& start) {
  if (start == "map") return StartMode::map_start;
  if (start == "random-corner") return StartMode::random_corner;
  throw ConfigError("start", fmt::format("'{}' is not 'map' or 'random-corner'", start));
}

py::array_t<std::int64_t> edge_array(const CompactGraph& graph) {
  std::vector<std::int64_t> flat;
  for (int v = 0; v < graph.num_vertices(); ++v)
    for (int u : graph.neighbours(v))
      if (v < u) flat.insert(flat.end(), {v, u});
  py::array_t<std::int64_t> out({static_cast<py::ssize_t>(flat.size() / 2), py::ssize_t{2}});
  std::copy(flat.begin(), flat.end(), out.mutable_data());
  return out;
}

SarsaConfig make_sarsa(double discount, const std::string& schedule, const py::object& epsilon,
                       const py::object& epsilon_decay, const py::object& learning_rate,
                       const py::object& learning_rate_decay, double initial_q) {
  SarsaConfig c;
  c.discount = discount;
  c.schedule = Schedule::preset(schedule);
  if (!epsilon.is_none()) c.schedule.epsilon0 = epsilon.cast<double>();
  if (!epsilon_decay.is_none()) c.schedule.epsilon_decay = epsilon_decay.cast<double>();
  if (!learning_rate.is_none()) c.schedule.learning_rate0 = learning_rate.cast<double>();
  if (!learning_rate_decay.is_none()) c.schedule.learning_rate_decay = learning_rate_decay.cast<double>();
  c.initial_q = initial_q;
  if (!std::isfinite(initial_q)) throw ConfigError("initial_q", "must be a finite number");
  c.validate();
  return c;
}

ParamMap to_params(const py::object& params) {
  ParamMap out;
  if (params.is_none()) return out;
  if (!py::isinstance<py::dict>(params)) throw py::type_error("params: expected a dict of name -> value");
  for (const auto& [key, value] : params.cast<py::dict>()) {
    if (!py::isinstance<py::str>(key)) throw py::type_error("params: keys must be strings");
    std::string text;
    if (py::isinstance<py::bool_>(value))
      text = value.cast<bool>() ? "true" : "false";
    else if (py::isinstance<py::str>(value))
      text = value.cast<std::string>();
    else if (py::isinstance<py::int_>(value) || py::isinstance<py::float_>(value))
      text = py::repr(value).cast<std::string>();
    else
      throw py::type_error(fmt::format("params['{}']: expected a number, bool or string", key.cast<std::string>()));
    out[key.cast<std::string>()] = text;
  }
  return out;
}

StateId checked_state(long long s, int num_states, const char* what) {
  if (s < 0 || s >= num_states) throw py::index_error(fmt::format("{} {} is outside [0, {})", what, s, num_states));
  return static_cast<StateId>(s);
}

ActionId checked_action(long long a, int num_actions, const char* what) {
  if (a < 0 || a >= num_actions) throw py::index_error(fmt::format("{} {} is outside [0, {})", what, a, num_actions));
  return static_cast<ActionId>(a);
}

}  // namespace subgoal::python
