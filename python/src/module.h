// What every extension module of visp_active does when it is imported.
#pragma once

#include <initializer_list>

#include <pybind11/pybind11.h>

namespace visp_active_py
{
/*! Imports the modules whose classes this one's derive from or take (pybind11 shares the types
    between modules once they are registered). */
inline void importModules(std::initializer_list<const char *> names)
{
  for (const char *name : names)
    pybind11::module_::import(name);
}

/*! One thread at a time per simulation: visp_active._threads wraps the calls of the classes that a
    CaseSimulation run takes for its thread (the run itself is refused in C++, ExclusiveUse). */
inline void guardThreads(pybind11::module_ &m) { pybind11::module_::import("visp_active._threads").attr("guard_module")(m); }
} // namespace visp_active_py
