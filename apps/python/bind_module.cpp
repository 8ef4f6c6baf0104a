// The module `subgoal._subgoal`: exception translation, then the bindings of each file
// (bind_envs.cpp, bind_sources.cpp, bind_options.cpp; their shared helpers are in bind_common.cpp).
#include "bind_common.hpp"
#include "subgoal/error.hpp"
#include "subgoal/logged_experience.hpp"

PYBIND11_MODULE(_subgoal, m) {
  namespace sp = subgoal::python;
  m.doc() = "subgoal: subgoal (bottleneck) discovery and options for hierarchical RL (C++ core bindings)";
  m.attr("__version__") = SUBGOAL_VERSION;
  // Bad values become ValueError (with the library's message naming the parameter, line or row),
  // other library failures RuntimeError; std::out_of_range stays IndexError (pybind11's default).
  static pybind11::exception<subgoal::Error> error_type(m, "Error", PyExc_RuntimeError);
  pybind11::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const subgoal::ConfigError& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    } catch (const subgoal::ParseError& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    } catch (const subgoal::ExperienceError& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    } catch (const std::invalid_argument& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    } catch (const subgoal::Error& e) {
      error_type(e.what());
    }
  });
  sp::bind_envs(m);
  sp::bind_sources(m);
  sp::bind_options(m);
}
