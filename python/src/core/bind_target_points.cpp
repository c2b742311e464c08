#include "casters.h"

#include <visp_active/internal/TargetPoints.h>

namespace py = pybind11;

void bindTargetPoints(py::module_ &m)
{
  m.def("square_corners", &visp_active::squareCorners, py::arg("size"),
        "the corners (-h,-h,0), (h,-h,0), (h,h,0), (-h,h,0), h = size / 2 (4 x 3): the paper's target for 0.10 m");
  m.def("square_side", &visp_active::squareSide, py::arg("points"),
        "the side of the square whose square_corners() the points are, 0 when they are not");
}
