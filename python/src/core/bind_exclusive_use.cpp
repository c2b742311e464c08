#include "casters.h"

#include <cstdint>

#include <visp_active/core/ExclusiveUse.h>

namespace py = pybind11;

void bindExclusiveUse(py::module_ &m)
{
  m.def(
      "_in_use_elsewhere",
      [](std::uintptr_t address) { return visp_active::ExclusiveUse::inUseElsewhere(reinterpret_cast<const void *>(address)); },
      py::arg("address"), "whether another thread is running the object at this address (visp_active._threads)");
}
