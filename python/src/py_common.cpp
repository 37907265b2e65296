// The numpy, JSON and argument helpers of py_common.hpp, and those of py_types.hpp (argument
// conversions, the one-call-at-a-time guard of a Simulation).

#include "py_common.hpp"

#include <fmt/format.h>

#include "fssim/model/testbed_loader.hpp"
#include "fssim/sections/builtin_sections.hpp"
#include "py_types.hpp"

namespace fssim::py {

pyb::array_t<double> copyVector(const Eigen::Ref<const Eigen::VectorXd>& v) {
  pyb::array_t<double> a(v.size());
  std::copy(v.data(), v.data() + v.size(), a.mutable_data());
  return a;
}

pyb::array_t<double> copyVector(const std::vector<double>& v) {
  pyb::array_t<double> a(static_cast<pyb::ssize_t>(v.size()));
  std::copy(v.begin(), v.end(), a.mutable_data());
  return a;
}

pyb::array_t<double> copyMatrix(const Eigen::Ref<const Eigen::MatrixXd>& M) {
  pyb::array_t<double> a({M.rows(), M.cols()});
  auto r = a.mutable_unchecked<2>();
  for (Eigen::Index i = 0; i < M.rows(); ++i)
    for (Eigen::Index j = 0; j < M.cols(); ++j) r(i, j) = M(i, j);
  return a;
}

pyb::object fromJson(const nlohmann::ordered_json& j) {
  using V = nlohmann::ordered_json::value_t;
  switch (j.type()) {
    case V::null:
    case V::discarded:
      return pyb::none();
    case V::boolean:
      return pyb::bool_(j.get<bool>());
    case V::number_integer:
      return pyb::int_(j.get<long long>());
    case V::number_unsigned:
      return pyb::int_(j.get<unsigned long long>());
    case V::number_float:
      return pyb::float_(j.get<double>());
    case V::string:
      return pyb::str(j.get_ref<const std::string&>());
    case V::array: {
      pyb::list l;
      for (const auto& e : j) l.append(fromJson(e));
      return l;
    }
    case V::object: {
      pyb::dict d;
      for (const auto& [k, v] : j.items()) d[pyb::str(k)] = fromJson(v);
      return d;
    }
    case V::binary:
      break;
  }
  return pyb::none();
}

pyb::object fromJsonText(const std::string& text) {
  return fromJson(nlohmann::ordered_json::parse(text));
}

pyb::type_error typeError(const pyb::handle& o, const char* arg, const char* expected) {
  const std::string got = pyb::str(pyb::type::handle_of(o).attr("__name__"));
  return pyb::type_error(fmt::format("{}: expected {}, got {}", arg, expected, got));
}

Eigen::VectorXd vectorArg(const pyb::object& o, const char* arg) {
  if (o.is_none()) return {};
  const auto a = pyb::array_t<double, pyb::array::c_style | pyb::array::forcecast>::ensure(o);
  if (!a) throw typeError(o, arg, "a sequence of numbers");
  if (a.ndim() > 1)
    throw pyb::value_error(
        fmt::format("{}: expected a flat sequence of numbers, got {} dimensions", arg, a.ndim()));
  Eigen::VectorXd v(a.size());
  for (pyb::ssize_t i = 0; i < a.size(); ++i) v[i] = a.data()[i];
  return v;
}

namespace {
constexpr const char* kPathType = "a path (str or os.PathLike)";
}

std::shared_ptr<const Scenario> scenarioArg(const pyb::handle& o, const char* arg) {
  if (pyb::isinstance<ScenarioRef>(o)) return o.cast<const ScenarioRef&>().s;
  const std::filesystem::path p =
      inputPath(castArg<std::filesystem::path>(o, arg, "an fssim.Scenario or a path"));
  pyb::gil_scoped_release release;
  return std::make_shared<const Scenario>(loadScenario(p));
}

Testbed testbedArg(const pyb::handle& o, const char* arg) {
  if (pyb::isinstance<Testbed>(o)) return o.cast<const Testbed&>();
  return loadTestbed(
      inputPath(castArg<std::filesystem::path>(o, arg, "an fssim.Testbed or a path")).string());
}

int linkArg(const Testbed& tb, const pyb::handle& link, const char* arg) {
  if (pyb::isinstance<pyb::str>(link)) {
    const std::string name = link.cast<std::string>();
    const int i = tb.linkIndex(name);
    if (i < 0)
      throw pyb::key_error(fmt::format("{}: no link '{}' in testbed {}", arg, name, tb.name));
    return i;
  }
  if (!PyIndex_Check(link.ptr()) || pyb::isinstance<pyb::bool_>(link))
    throw typeError(link, arg, "a link name (str) or index (int)");
  const long long i = link.cast<long long>();
  if (i < 0 || i >= tb.numJoints())
    throw pyb::index_error(
        fmt::format("{}: link {} of a testbed with {} links", arg, i, tb.numJoints()));
  return static_cast<int>(i);
}

SimUse::SimUse(const SimRef& s, const char* call) : s_(s) {
  const char* other = nullptr;
  if (!s.in_use.compare_exchange_strong(other, call, std::memory_order_acquire))
    throw SimulationBusy(fmt::format(
        "Simulation.{} refused: another thread is inside Simulation.{} on this simulation (one "
        "call at a time: use one Simulation per thread, or a lock around every call)",
        call, other));
}

}  // namespace fssim::py
