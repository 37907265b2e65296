#pragma once
// Shared by the binding sources of the `fssim._fssim` extension: numpy conversions (copies of
// values the simulation will overwrite; read-only views of what a finished run keeps), JSON to
// Python objects, path arguments, and the per-part bind functions module.cpp calls.

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <Eigen/Core>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace fssim::py {

namespace pyb = pybind11;

/// A fresh (owning) float64 array of `v`, shape (n,).
pyb::array_t<double> copyVector(const Eigen::Ref<const Eigen::VectorXd>& v);
pyb::array_t<double> copyVector(const std::vector<double>& v);
/// A fresh float64 array of `M`, shape (rows, cols), C order.
pyb::array_t<double> copyMatrix(const Eigen::Ref<const Eigen::MatrixXd>& M);

/// A read-only view of memory owned by `owner` (kept alive by the array): `shape` and
/// `strides` in elements of T.
template <class T>
pyb::array viewOf(const T* data, std::vector<pyb::ssize_t> shape,
                  std::vector<pyb::ssize_t> strides_bytes, pyb::handle owner) {
  pyb::array a(pyb::dtype::of<T>(), std::move(shape), std::move(strides_bytes), data, owner);
  pyb::detail::array_proxy(a.ptr())->flags &= ~pyb::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return a;
}

/// A read-only view of an Eigen vector (shape (n,)) or column-major matrix (shape (rows, cols))
/// owned by `owner`.
template <class Derived>
pyb::array eigenView(const Eigen::PlainObjectBase<Derived>& M, pyb::handle owner) {
  constexpr pyb::ssize_t kD = sizeof(double);
  if constexpr (Derived::ColsAtCompileTime == 1)
    return viewOf(M.data(), {M.size()}, {kD}, owner);
  else
    return viewOf(M.data(), {M.rows(), M.cols()}, {kD, kD * M.rows()}, owner);
}

/// Adds the read-only property `name` to `cls`: a view (eigenView) of the Eigen object
/// `get(self)` refers to, which self keeps alive (for immutable objects only).
template <class Cls, class Get>
void viewProperty(Cls& cls, const char* name, Get get, const char* doc) {
  using T = typename Cls::type;
  cls.def_property_readonly(
      name, [get](pyb::object self) { return eigenView(get(self.cast<const T&>()), self); }, doc);
}

/// A JSON value as Python objects (dict, list, float, int, bool, str, None); numbers exact.
pyb::object fromJson(const nlohmann::ordered_json& j);
/// Parses JSON text and converts it (fromJson).
pyb::object fromJsonText(const std::string& text);

/// An optional Python sequence of numbers as a vector (empty when None); a TypeError naming
/// `arg` when it is not one.
Eigen::VectorXd vectorArg(const pyb::object& o, const char* arg);

/// The TypeError of argument `arg` given `o` where `expected` was: "ARG: expected EXPECTED,
/// got TYPE" (pybind11's own message, "Unable to cast Python instance", names neither).
pyb::type_error typeError(const pyb::handle& o, const char* arg, const char* expected);

/// `o` as a T, or typeError(o, arg, expected).
template <class T>
T castArg(const pyb::handle& o, const char* arg, const char* expected) {
  try {
    return o.cast<T>();
  } catch (const pyb::cast_error&) {
    throw typeError(o, arg, expected);
  }
}

/// The bind functions of each binding source.
void bindErrors(pyb::module_& m);
void bindModel(pyb::module_& m);
void bindScenario(pyb::module_& m);
void bindSimulation(pyb::module_& m);
void bindRun(pyb::module_& m);
void bindAnalysis(pyb::module_& m);
void bindRender(pyb::module_& m);
void bindBench(pyb::module_& m);
void bindLab(pyb::module_& m);

}  // namespace fssim::py
