// Exceptions: fssim::InputError becomes fssim.InputError (a ValueError) carrying .file, .line
// and .key; calib::UndeterminedError becomes fssim.UndeterminedError (a ValueError) with
// .params; a call on a Simulation another thread is using raises fssim.SimulationBusyError (a
// RuntimeError). All keep the C++ message as str(e). An argument pybind11 cannot convert is a
// TypeError (not pybind11's RuntimeError). Other exceptions follow pybind11's mapping
// (std::invalid_argument: ValueError, std::out_of_range: IndexError, others: RuntimeError).
//
// Importing the module also installs fssim's MuJoCo message handlers (mujoco_messages.hpp), as
// the fssim command does: MuJoCo's warnings go to the collector a run reports in its summary,
// never to the terminal or MUJOCO_LOG.TXT, and an mju_error raises instead of exiting.

#include "fssim/calibrate/report.hpp"
#include "fssim/model/mujoco_messages.hpp"
#include "fssim/model/yaml_util.hpp"
#include "py_common.hpp"
#include "py_types.hpp"

namespace fssim::py {

namespace {

// Raises an instance of `type` with message `what` and the given attributes.
void raiseWith(PyObject* type, const char* what, const pyb::dict& attrs) {
  pyb::object exc = pyb::reinterpret_borrow<pyb::object>(type)(what);
  for (auto item : attrs) pyb::setattr(exc, item.first, item.second);
  PyErr_SetObject(type, exc.ptr());
}

PyObject* g_input_error = nullptr;
PyObject* g_undetermined_error = nullptr;
PyObject* g_busy_error = nullptr;

}  // namespace

void bindErrors(pyb::module_& m) {
  g_input_error = PyErr_NewExceptionWithDoc(
      "fssim.InputError",
      "Bad input (a testbed, scenario, CSV or argument): the message reads\n"
      "'FILE:LINE: key 'KEY': MESSAGE', as the fssim command prints it (exit code 2).\n\n"
      "Attributes: file (str), line (int, 1-based; 0 when unknown), key (str).",
      PyExc_ValueError, nullptr);
  g_undetermined_error = PyErr_NewExceptionWithDoc(
      "fssim.UndeterminedError",
      "A calibration's data cannot determine some parameters (too few or too alike\n"
      "captures/maneuvers). Attribute: params (list of parameter names).",
      PyExc_ValueError, nullptr);
  g_busy_error = PyErr_NewExceptionWithDoc(
      "fssim.SimulationBusyError",
      "A call on a Simulation that another thread is inside (step(n), advance, run, render,\n"
      "...): a Simulation serves one call at a time, so the second is refused, never run.",
      PyExc_RuntimeError, nullptr);
  m.add_object("InputError", pyb::handle(g_input_error));
  m.add_object("SimulationBusyError", pyb::handle(g_busy_error));
  installMujocoHandlers();
  m.add_object("UndeterminedError", pyb::handle(g_undetermined_error));
  pyb::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const InputError& e) {
      pyb::dict a;
      a["file"] = e.file();
      a["line"] = e.line();
      a["key"] = e.key();
      raiseWith(g_input_error, e.what(), a);
    } catch (const calib::UndeterminedError& e) {
      pyb::dict a;
      a["params"] = e.params();
      raiseWith(g_undetermined_error, e.what(), a);
    } catch (const SimulationBusy& e) {
      PyErr_SetString(g_busy_error, e.what());
    } catch (const pyb::cast_error& e) {
      PyErr_SetString(PyExc_TypeError, e.what());
    }
  });
}

}  // namespace fssim::py
