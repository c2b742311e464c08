// numpy <-> ViSP conversions: vpColVector and vpRowVector are 1-D arrays, vpMatrix a 2-D array,
// vpHomogeneousMatrix a 4x4 array. Wrong shapes raise ValueError naming the expected shape.
#pragma once

#include <algorithm>
#include <cstdint>
#include <sstream>
#include <limits>
#include <string>
#include <type_traits>
#include <vector>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <visp3/core/vpColVector.h>
#include <visp3/core/vpHomogeneousMatrix.h>
#include <visp3/core/vpImage.h>
#include <visp3/core/vpImagePoint.h>
#include <visp3/core/vpMatrix.h>
#include <visp3/core/vpRect.h>
#include <visp3/core/vpRowVector.h>

namespace visp_active_py
{
namespace py = pybind11;
using DoubleArray = py::array_t<double, py::array::c_style | py::array::forcecast>;

inline std::string shapeOf(const py::array &a)
{
  std::ostringstream out;
  out << "(";
  for (py::ssize_t i = 0; i < a.ndim(); ++i)
    out << (i ? ", " : "") << a.shape(i);
  out << (a.ndim() == 1 ? ",)" : ")");
  return out.str();
}

/*! numpy, imported once and never released (a static py::object would be destroyed after the
    interpreter, at exit). */
inline py::module_ &numpy()
{
  static py::module_ *np = new py::module_(py::module_::import("numpy"));
  return *np;
}

/*! Whether src holds real numbers only: a float or integer array, or a sequence numpy reads as
    one. Strings, booleans, complex numbers, datetimes, objects and masked arrays are not: they
    would be coerced (or their mask dropped) where no caller meant it. */
inline bool realNumbers(py::handle src)
{
  static py::object *masked = new py::object(numpy().attr("ma").attr("MaskedArray"));
  if (py::isinstance(src, *masked))
    return false;
  py::array arr;
  if (py::isinstance<py::array>(src)) {
    arr = py::reinterpret_borrow<py::array>(src);
  } else {
    if (py::isinstance<py::str>(src) || py::isinstance<py::bytes>(src))
      return false;
    try {
      arr = numpy().attr("asarray")(src);
    } catch (const py::error_already_set &) {
      return false;
    }
  }
  const char kind = arr.dtype().kind();
  return kind == 'f' || kind == 'i' || kind == 'u';
}

/*! ValueError when an array has more elements than ViSP's containers count (unsigned int: their
    sizes would wrap and the copy run past the allocation). */
inline void requireViSPSize(const py::array &a, const char *what)
{
  constexpr py::ssize_t kMax = std::numeric_limits<unsigned int>::max();
  if (a.size() > kMax)
    throw py::value_error(std::string(what) + ": " + std::to_string(a.size()) + " elements, more than ViSP's " +
                          std::to_string(kMax) + " (shape " + shapeOf(a) + ")");
}

/*! Converts src to a C-contiguous float64 array of ndim dimensions: false when src is not real
    numbers (pybind11 then raises TypeError listing the arguments the function takes and those it
    was given), ValueError naming the expected shape when the dimensions differ. */
inline bool requireArray(py::handle src, py::ssize_t ndim, const char *what, DoubleArray &out)
{
  if (!realNumbers(src))
    return false;
  const bool given = py::isinstance<py::array>(src);
  if (given) // before the copy to float64 would allocate it
    requireViSPSize(py::reinterpret_borrow<py::array>(src), what);
  out = DoubleArray::ensure(src);
  if (!out)
    return false;
  if (out.ndim() != ndim)
    throw py::value_error(std::string(what) + ": expected a " + std::to_string(ndim) + "-D array, got shape " +
                          shapeOf(out));
  if (!given) // a sequence: the array numpy made of it
    requireViSPSize(out, what);
  return true;
}

/*! The settable properties of a bound settings struct, name -> value: its pickled state. */
inline py::dict settableState(py::handle self)
{
  py::dict state;
  const py::object type = py::type::of(self), property = py::module_::import("builtins").attr("property");
  for (py::handle name : py::module_::import("builtins").attr("dir")(type)) {
    const py::object attr = py::getattr(type, name);
    if (py::isinstance(attr, property) && !attr.attr("fset").is_none() && !py::str(name).cast<std::string>().empty() &&
        py::str(name).cast<std::string>()[0] != '_')
      state[name] = py::getattr(self, name);
  }
  return state;
}

/*! Pickling of a settings struct bound with def_readwrite: default-constructed, then each
    property set back (nested settings structs pickle themselves). */
template <typename T, typename Class> void definePickle(Class &cls)
{
  cls.def(py::pickle([](py::object self) { return settableState(self); },
                     [](const py::dict &state) {
                       T value;
                       const py::object target = py::cast(&value, py::return_value_policy::reference);
                       for (auto item : state)
                         py::setattr(target, item.first, item.second);
                       return value;
                     }));
}

/*! The getter of the read-only property _address: the C++ object's address, by which the Python
    package's thread guard (visp_active._guards) asks whether another thread is using it. */
template <typename T> auto address()
{
  return [](const T &self) { return reinterpret_cast<std::uintptr_t>(&self); };
}

/*! A copy of row-major samples as an array of shape (size / cols, cols), or (size,) when cols == 0. */
template <typename T> py::array_t<T> samples(const std::vector<T> &v, size_t cols = 0)
{
  std::vector<py::ssize_t> shape;
  if (cols == 0)
    shape = {static_cast<py::ssize_t>(v.size())};
  else
    shape = {static_cast<py::ssize_t>(v.size() / cols), static_cast<py::ssize_t>(cols)};
  py::array_t<T> out(shape);
  std::copy(v.begin(), v.end(), out.mutable_data());
  return out;
}
/*! Image points as an array of their pixel coordinates, one a row (N x 2: u, v). */
inline py::array_t<double> pixelArray(const std::vector<vpImagePoint> &points)
{
  py::array_t<double> px({static_cast<py::ssize_t>(points.size()), static_cast<py::ssize_t>(2)});
  for (size_t k = 0; k < points.size(); ++k) {
    px.mutable_at(k, 0) = points[k].get_u();
    px.mutable_at(k, 1) = points[k].get_v();
  }
  return px;
}

/*! A window as (u_min, v_min, u_max, v_max) pixels, None when it is empty. */
inline py::object windowBounds(const vpRect &w)
{
  if (w.getWidth() <= 0 || w.getHeight() <= 0)
    return py::none();
  return py::make_tuple(w.getLeft(), w.getTop(), w.getRight(), w.getBottom());
}

/*! A C++ loop's runSteps(k) (it returns how many steps ran, fewer once the loop has ended) for up to
    \p n steps, in chunks of \p chunk with the GIL released, the interpreter's signals checked
    between two: Ctrl-C (SIGTERM's handler) stops it there, resumable. Returns the steps run. */
template <typename RunSteps> unsigned int runInChunks(unsigned int n, RunSteps runSteps, unsigned int chunk = 10000)
{
  unsigned int done = 0;
  while (done < n) {
    const unsigned int size = std::min(n - done, chunk);
    unsigned int ran;
    {
      py::gil_scoped_release release;
      ran = runSteps(size);
    }
    done += ran;
    if (ran < size)
      break;
    if (PyErr_CheckSignals() != 0)
      throw py::error_already_set();
  }
  return done;
}

/*! TypeError unless every C++ part of the pybind11 instance obj was constructed: an object made
    by Cls.__new__(Cls) alone has storage but no object in it, and C++ must never see it. */
inline void requireConstructed(py::handle obj)
{
  auto *inst = reinterpret_cast<py::detail::instance *>(obj.ptr());
  if (!inst->owned) // a view of a C++ object another one owns (return_value_policy::reference)
    return;
  for (auto v_h : py::detail::values_and_holders(inst))
    if (!v_h.holder_constructed()) {
      const std::string name = py::str(py::type::handle_of(obj).attr("__name__"));
      throw py::type_error(name + " object was not constructed (made by __new__ without __init__): make it with " +
                           name + "(...)");
    }
}

/*! Whether T is one of visp-active's own classes (declared in namespace visp_active, found by
    by argument-dependent lookup of the marker below), not a template instance over one. */
template <typename T> struct IsInstance : std::false_type {};
template <template <typename...> class C, typename... A> struct IsInstance<C<A...>> : std::true_type {};
} // namespace visp_active_py

namespace visp_active
{
void visp_active_py_marker(const volatile void *); // declared only: found by ADL for our types
}

namespace visp_active_py
{
template <typename T, typename = void> struct OwnType : std::false_type {};
template <typename T>
struct OwnType<T, std::void_t<decltype(visp_active_py_marker(static_cast<T *>(nullptr)))>>
  : std::bool_constant<std::is_class_v<T> && !IsInstance<T>::value> {};
} // namespace visp_active_py

namespace pybind11
{
namespace detail
{
template <typename Vector> struct vector_caster {
  bool loadVector(Vector &value, handle src, const char *what)
  {
    visp_active_py::DoubleArray arr;
    if (!visp_active_py::requireArray(src, 1, what, arr))
      return false;
    value.resize(static_cast<unsigned int>(arr.shape(0)));
    std::copy(arr.data(), arr.data() + arr.shape(0), value.data);
    return true;
  }
  static handle castVector(const Vector &v)
  {
    array_t<double> out(static_cast<ssize_t>(v.size()));
    std::copy(v.data, v.data + v.size(), out.mutable_data());
    return out.release();
  }
};

template <> struct type_caster<vpColVector> : vector_caster<vpColVector> {
  PYBIND11_TYPE_CASTER(vpColVector, const_name("numpy.ndarray[float64[n]]"));
  bool load(handle src, bool) { return loadVector(value, src, "vpColVector"); }
  static handle cast(const vpColVector &v, return_value_policy, handle) { return castVector(v); }
};

template <> struct type_caster<vpRowVector> : vector_caster<vpRowVector> {
  PYBIND11_TYPE_CASTER(vpRowVector, const_name("numpy.ndarray[float64[n]]"));
  bool load(handle src, bool) { return loadVector(value, src, "vpRowVector"); }
  static handle cast(const vpRowVector &v, return_value_policy, handle) { return castVector(v); }
};

template <typename Matrix> handle castMatrix(const Matrix &m)
{
  array_t<double> out({static_cast<ssize_t>(m.getRows()), static_cast<ssize_t>(m.getCols())});
  std::copy(m.data, m.data + m.size(), out.mutable_data());
  return out.release();
}

template <> struct type_caster<vpMatrix> {
  PYBIND11_TYPE_CASTER(vpMatrix, const_name("numpy.ndarray[float64[m, n]]"));
  bool load(handle src, bool)
  {
    visp_active_py::DoubleArray arr;
    if (!visp_active_py::requireArray(src, 2, "vpMatrix", arr))
      return false;
    value.resize(static_cast<unsigned int>(arr.shape(0)), static_cast<unsigned int>(arr.shape(1)));
    std::copy(arr.data(), arr.data() + arr.size(), value.data);
    return true;
  }
  static handle cast(const vpMatrix &m, return_value_policy, handle) { return castMatrix(m); }
};

template <> struct type_caster<vpHomogeneousMatrix> {
  PYBIND11_TYPE_CASTER(vpHomogeneousMatrix, const_name("numpy.ndarray[float64[4, 4]]"));
  bool load(handle src, bool)
  {
    visp_active_py::DoubleArray arr;
    if (!visp_active_py::requireArray(src, 2, "vpHomogeneousMatrix", arr))
      return false;
    if (arr.shape(0) != 4 || arr.shape(1) != 4)
      throw value_error("vpHomogeneousMatrix: expected a 4x4 array, got shape " + visp_active_py::shapeOf(arr));
    std::copy(arr.data(), arr.data() + 16, value.data);
    const double *r = value.data; // rows of 4: the rotation is r[0..2], r[4..6], r[8..10]
    const double det = r[0] * (r[5] * r[10] - r[6] * r[9]) - r[1] * (r[4] * r[10] - r[6] * r[8]) +
                       r[2] * (r[4] * r[9] - r[5] * r[8]);
    const bool lastRow = r[12] == 0 && r[13] == 0 && r[14] == 0 && r[15] == 1;
    if (!value.isAnHomogeneousMatrix() || !(det > 0) || !lastRow)
      throw value_error("vpHomogeneousMatrix: not a rigid transformation (rotation not orthonormal with "
                        "determinant +1, a reflection, or last row not (0, 0, 0, 1))");
    return true;
  }
  static handle cast(const vpHomogeneousMatrix &m, return_value_policy, handle) { return castMatrix(m); }
};
template <> struct type_caster<vpImage<unsigned char>> {
  PYBIND11_TYPE_CASTER(vpImage<unsigned char>, const_name("numpy.ndarray[uint8[h, w]]"));
  bool load(handle src, bool)
  {
    if (!visp_active_py::realNumbers(src))
      return false;
    const std::string expected = "vpImage: expected a 2-D uint8 array (grey levels 0-255), got ";
    if (!isinstance<array>(src))
      throw value_error(expected + std::string(str(type::handle_of(src))));
    const dtype kind = reinterpret_borrow<array>(src).dtype();
    if (kind.kind() != 'u' || kind.itemsize() != 1)
      throw value_error(expected + std::string(str(kind)));
    visp_active_py::requireViSPSize(reinterpret_borrow<array>(src), "vpImage");
    auto arr = array_t<unsigned char, array::c_style | array::forcecast>::ensure(src);
    if (!arr || arr.ndim() != 2)
      throw value_error("vpImage: expected a 2-D uint8 array, got shape " +
                        (arr ? visp_active_py::shapeOf(arr) : std::string("?")));
    value.resize(static_cast<unsigned int>(arr.shape(0)), static_cast<unsigned int>(arr.shape(1)));
    std::copy(arr.data(), arr.data() + arr.size(), value.bitmap);
    return true;
  }
  static handle cast(const vpImage<unsigned char> &I, return_value_policy, handle)
  {
    array_t<unsigned char> out({static_cast<ssize_t>(I.getHeight()), static_cast<ssize_t>(I.getWidth())});
    std::copy(I.bitmap, I.bitmap + I.getSize(), out.mutable_data());
    return out.release();
  }
};
/*! Every visp-active object a Python caller passes to C++ (self included: methods, properties,
    arguments) is checked to be constructed first (visp_active_py::requireConstructed). */
template <typename T> class type_caster<T, enable_if_t<visp_active_py::OwnType<T>::value>> : public type_caster_base<T>
{
public:
  bool load(handle src, bool convert)
  {
    // src itself, when it is a bound instance (not None for a null pointer, nor what an implicit
    // conversion makes the value from), before the base caster allocates storage for it
    if (src && !src.is_none() && get_type_info(reinterpret_cast<PyTypeObject *>(src.get_type().ptr())))
      visp_active_py::requireConstructed(src);
    return type_caster_base<T>::load(src, convert);
  }
};

} // namespace detail
} // namespace pybind11
