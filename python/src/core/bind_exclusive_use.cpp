#include "casters.h"

#include <cstdint>
#include <memory>
#include <string>

#include <visp_active/internal/ExclusiveUse.h>

namespace py = pybind11;

namespace
{
// One bound call's hold on its object (visp_active._guards): taken, not checked, so that no other
// thread can start a run between the check and the call.
class Use
{
public:
  explicit Use(py::handle self)
  {
    visp_active_py::requireConstructed(self);
    m_address = self.attr("_address").cast<std::uintptr_t>();
    m_what = "this " + std::string(py::str(py::type::handle_of(self).attr("__name__")));
  }
  void enter()
  {
    m_use = std::make_unique<visp_active::ExclusiveUse>(
        std::initializer_list<const void *>{reinterpret_cast<const void *>(m_address)}, m_what.c_str());
  }
  void exit() { m_use.reset(); }

private:
  std::uintptr_t m_address = 0;
  std::string m_what;
  std::unique_ptr<visp_active::ExclusiveUse> m_use;
};
} // namespace

void bindExclusiveUse(py::module_ &m)
{
  m.def("_require_constructed", &visp_active_py::requireConstructed, py::arg("obj"),
        "TypeError for an object whose C++ part was never constructed (visp_active._guards)");
  py::class_<Use>(m, "_Use", "holds an object for this thread while in a with block (visp_active._guards)")
      .def(py::init<py::handle>(), py::arg("obj"))
      .def("__enter__", [](Use &use) { use.enter(); })
      .def("__exit__", [](Use &use, py::args) { use.exit(); });
}
