#pragma once
// Shared helpers of the binding files: numpy conversions checked at the boundary, the source
// registry and the SARSA settings every entry point accepts.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "subgoal/grid_map.hpp"
#include "subgoal/grid_world.hpp"
#include "subgoal/sarsa.hpp"
#include "subgoal/source.hpp"

namespace subgoal::python {

namespace py = pybind11;

/// Array arguments as signatures, `help()` and the typed stubs show them: numpy arrays of their
/// dtype, where pybind11 would print `handle`. They accept any object; the column readers below
/// check and convert it (docs/python.md lists what each accepts).
inline bool accept_any_object(PyObject*) { return true; }
class IntArray : public py::object {
 public:
  PYBIND11_OBJECT_DEFAULT(IntArray, py::object, accept_any_object)
};
class RealArray : public py::object {
 public:
  PYBIND11_OBJECT_DEFAULT(RealArray, py::object, accept_any_object)
};
class FlagArray : public py::object {
 public:
  PYBIND11_OBJECT_DEFAULT(FlagArray, py::object, accept_any_object)
};

/// The registry with the core and baseline sources (baselines::all_sources(): the CLI's table).
const SourceRegistry& registry();

/// A 1-D integer array as int64 (no copy when it already is C-contiguous int64). Throws
/// TypeError naming `what` for a non-integer dtype, ValueError for another dimension.
py::array_t<std::int64_t, py::array::c_style> int_column(const py::handle& value, const char* what);
/// A 1-D float array as float64 (integers are accepted and converted). Bools, complex, objects:
/// TypeError.
py::array_t<double, py::array::c_style> real_column(const py::handle& value, const char* what);
/// A 1-D bool (or 0/1 integer) array as uint8.
py::array_t<std::uint8_t, py::array::c_style> flag_column(const py::handle& value, const char* what);
/// A (rows, cols) float64 table; TypeError/ValueError on dtype or shape, ValueError on NaN/inf.
py::array_t<double, py::array::c_style> real_table(const py::handle& value, const char* what, py::ssize_t rows,
                                                   py::ssize_t cols);

/// A map from a GridMap object, a built-in room name or map text (contains a newline).
std::shared_ptr<const GridMap> to_map(const py::handle& value);
/// The `start=` argument: "map" or "random-corner", else ConfigError("start", ...).
StartMode start_mode(const std::string& start);
/// An undirected graph's edges {v, w}, v < w, as an (E, 2) int64 array (vertex = state id).
py::array_t<std::int64_t> edge_array(const CompactGraph& graph);

/// SARSA settings from keyword values (None = the preset's value).
SarsaConfig make_sarsa(double discount, const std::string& schedule, const py::object& epsilon,
                       const py::object& epsilon_decay, const py::object& learning_rate,
                       const py::object& learning_rate_decay, double initial_q);
/// Parameter values as the registry's strings: bools as true/false, numbers by repr.
ParamMap to_params(const py::object& params);

/// Copies a vector into a new numpy array.
template <class T>
py::array_t<T> to_numpy(const std::vector<T>& values) {
  py::array_t<T> out(static_cast<py::ssize_t>(values.size()));
  std::copy(values.begin(), values.end(), out.mutable_data());
  return out;
}
/// A state id from Python, range-checked (IndexError naming `what`).
StateId checked_state(long long s, int num_states, const char* what);
ActionId checked_action(long long a, int num_actions, const char* what);

void bind_envs(py::module_& m);
void bind_sources(py::module_& m);
void bind_options(py::module_& m);

}  // namespace subgoal::python

namespace pybind11::detail {
template <>
struct handle_type_name<subgoal::python::IntArray> {
  static constexpr auto name = const_name("numpy.typing.NDArray[numpy.integer[typing.Any]]");
};
template <>
struct handle_type_name<subgoal::python::RealArray> {
  static constexpr auto name = const_name("numpy.typing.NDArray[numpy.floating[typing.Any]]");
};
template <>
struct handle_type_name<subgoal::python::FlagArray> {
  static constexpr auto name = const_name("numpy.typing.NDArray[numpy.bool_]");
};
}  // namespace pybind11::detail
