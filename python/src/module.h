// What every extension module of visp_active does when it is imported.
#pragma once

#include <initializer_list>

#include <pybind11/pybind11.h>

#include "casters.h"

namespace visp_active_py
{
/*! Imports the modules whose classes this one's derive from or take (pybind11 shares the types
    between modules once they are registered). */
inline void importModules(std::initializer_list<const char *> names)
{
  for (const char *name : names)
    pybind11::module_::import(name);
}

/*! What every module does last: numpy and numpy.ma imported now, not by a caster's first call
    (which, holding its static's guard, could wait for a thread that waits for the GIL), then
    visp_active._guards wraps the module's classes (threads, construction, enum values). */
inline void finishModule(pybind11::module_ &m)
{
  pybind11::module_::import("numpy.ma");
  visp_active_py::realNumbers(pybind11::none()); // initialises the casters' statics
  pybind11::module_::import("visp_active._guards").attr("finish_module")(m);
}
} // namespace visp_active_py
