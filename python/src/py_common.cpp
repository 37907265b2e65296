// The numpy, JSON and argument helpers of py_common.hpp.

#include "py_common.hpp"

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

Eigen::VectorXd vectorArg(const pyb::object& o) {
  if (o.is_none()) return {};
  const auto a = pyb::array_t<double, pyb::array::c_style | pyb::array::forcecast>::ensure(o);
  if (!a || a.ndim() > 1) throw pyb::value_error("expected a sequence of numbers");
  Eigen::VectorXd v(a.size());
  for (pyb::ssize_t i = 0; i < a.size(); ++i) v[i] = a.data()[i];
  return v;
}

}  // namespace fssim::py
