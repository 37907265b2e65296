#pragma once
/// @file dopri5.hpp
/// @brief Dormand-Prince 5(4) explicit Runge-Kutta with error control (Hairer, Norsett and
/// Wanner, Solving ODEs I, II.5), for small fixed-capacity states (no heap allocation).

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace fssim::dyn {

/// Error-control settings: per component, |err_i| <= atol + rtol max(|y_i|, |y_new_i|) in the
/// RMS sense.
struct Dopri5Options {
  double rtol = 1e-12;
  double atol = 1e-13;
  double h_init = 1e-3;      ///< first trial step [s]
  double h_min = 1e-14;      ///< below this the integration is declared failed [s]
  long max_steps = 50'000'000;
};

/// Counters of one integration.
struct Dopri5Stats {
  long accepted = 0;
  long rejected = 0;
  long evaluations = 0;
  double h_last = 0.0;       ///< last proposed step, to warm-start the next interval
};

/// A projection after each step changes the state, so the first-same-as-last stage is
/// re-evaluated; NoProjection keeps it.
struct NoProjection {
  template <class Vec>
  void operator()(Vec&) const {}
};
template <class After>
constexpr bool changesState(const After&) {
  return true;
}
constexpr bool changesState(const NoProjection&) { return false; }

/// Integrates y' = f(t, y) from t0 to t1 (t1 >= t0), in place. `f(t, y, ydot)` writes ydot.
/// `after_step(y)` may project the state after each accepted step (e.g. renormalize a
/// quaternion). State type: a fixed-capacity Eigen vector.
template <class Vec, class F, class After>
void dopri5(F&& f, double t0, double t1, Vec& y, const Dopri5Options& opt, Dopri5Stats& st,
            After&& after_step) {
  // Butcher tableau (Dormand-Prince 1980), 5th-order solution, error = b5 - b4.
  constexpr double c2 = 1.0 / 5, c3 = 3.0 / 10, c4 = 4.0 / 5, c5 = 8.0 / 9;
  constexpr double a21 = 1.0 / 5;
  constexpr double a31 = 3.0 / 40, a32 = 9.0 / 40;
  constexpr double a41 = 44.0 / 45, a42 = -56.0 / 15, a43 = 32.0 / 9;
  constexpr double a51 = 19372.0 / 6561, a52 = -25360.0 / 2187, a53 = 64448.0 / 6561,
                   a54 = -212.0 / 729;
  constexpr double a61 = 9017.0 / 3168, a62 = -355.0 / 33, a63 = 46732.0 / 5247,
                   a64 = 49.0 / 176, a65 = -5103.0 / 18656;
  constexpr double a71 = 35.0 / 384, a73 = 500.0 / 1113, a74 = 125.0 / 192,
                   a75 = -2187.0 / 6784, a76 = 11.0 / 84;
  constexpr double e1 = 71.0 / 57600, e3 = -71.0 / 16695, e4 = 71.0 / 1920,
                   e5 = -17253.0 / 339200, e6 = 22.0 / 525, e7 = -1.0 / 40;
  if (!(t1 >= t0)) throw std::invalid_argument("dopri5: t1 must not precede t0");
  if (t1 == t0) return;
  Vec k1 = y, k2 = y, k3 = y, k4 = y, k5 = y, k6 = y, k7 = y, yt = y, yn = y, err = y;
  double t = t0;
  double h = std::min(st.h_last > 0 ? st.h_last : opt.h_init, t1 - t0);
  f(t, y, k1);
  ++st.evaluations;
  long steps = 0;
  while (t < t1) {
    if (++steps > opt.max_steps) throw std::runtime_error("dopri5: too many steps");
    bool last = false;
    const double h_prop = h;
    if (t + 1.01 * h >= t1) {
      h = t1 - t;
      last = true;
    }
    yt = y + h * a21 * k1;
    f(t + c2 * h, yt, k2);
    yt = y + h * (a31 * k1 + a32 * k2);
    f(t + c3 * h, yt, k3);
    yt = y + h * (a41 * k1 + a42 * k2 + a43 * k3);
    f(t + c4 * h, yt, k4);
    yt = y + h * (a51 * k1 + a52 * k2 + a53 * k3 + a54 * k4);
    f(t + c5 * h, yt, k5);
    yt = y + h * (a61 * k1 + a62 * k2 + a63 * k3 + a64 * k4 + a65 * k5);
    f(t + h, yt, k6);
    yn = y + h * (a71 * k1 + a73 * k3 + a74 * k4 + a75 * k5 + a76 * k6);
    f(t + h, yn, k7);
    st.evaluations += 6;
    err = h * (e1 * k1 + e3 * k3 + e4 * k4 + e5 * k5 + e6 * k6 + e7 * k7);
    double sum = 0.0;
    for (Eigen::Index i = 0; i < y.size(); ++i) {
      const double sc = opt.atol + opt.rtol * std::max(std::abs(y[i]), std::abs(yn[i]));
      sum += (err[i] / sc) * (err[i] / sc);
    }
    const double e = std::sqrt(sum / static_cast<double>(y.size()));
    const double fac = e > 0 ? std::clamp(0.9 * std::pow(e, -0.2), 0.2, 5.0) : 5.0;
    if (e <= 1.0) {
      t = last ? t1 : t + h;
      y = yn;
      after_step(y);
      if (changesState(after_step)) {
        f(t, y, k1);
        ++st.evaluations;
      } else {
        k1 = k7;  // first same as last
      }
      ++st.accepted;
      h *= fac;
      st.h_last = last ? std::max(h, h_prop) : h;
    } else {
      ++st.rejected;
      h *= std::min(1.0, fac);
      (void)h_prop;
      if (h < opt.h_min) throw std::runtime_error("dopri5: step size underflow");
    }
  }
}

}  // namespace fssim::dyn
