// wingman/core/signal.h: signals built from known basis functions.
//
// Disturbances (paper eq. 6-7) are d(t) = d0 + sum_b d_b f_b(t) with unknown constant vectors
// d0, d_b and *known* bounded basis functions f_b; the lead UAV's commanded input um(t) has the
// same form. The adaptive law (17)-(18) uses the basis functions themselves.
#pragma once

#include <Eigen/Dense>
#include <vector>

namespace wingman::core {

/// A known scalar basis function f(t) [dimensionless]. Throws std::invalid_argument from
/// validate() for non-finite parameters, period <= 0 or duty outside (0, 1).
struct Basis {
  enum class Kind { kConstant, kStep, kSin, kCos, kSquare };
  Kind kind = Kind::kConstant;
  double t0 = 0;        ///< kStep: switch time [s] (f = 0 before, 1 from t0 on)
  double omega = 0;     ///< kSin, kCos: angular frequency [rad/s]
  double phase = 0;     ///< kSin, kCos, kSquare: phase [rad]
  double period = 1;    ///< kSquare: period [s]
  double duty = 0.5;    ///< kSquare: fraction of the period at +1 (the rest at -1)

  /// f(t). kSin: sin(omega t + phase); kCos: cos(omega t + phase); kSquare: +1 for
  /// frac((t + phase/(2 pi) period) / period) < duty, else -1.
  double operator()(double t) const;
  void validate() const;
};

/// s(t) = offset + sum_b coeff[b] * basis[b](t), a vector of fixed size.
struct Signal {
  Eigen::VectorXd offset;
  std::vector<Basis> basis;
  std::vector<Eigen::VectorXd> coeff;  ///< one vector of offset's size per basis function

  static Signal constant(const Eigen::VectorXd& value) { return Signal{value, {}, {}}; }
  Eigen::Index size() const { return offset.size(); }
  Eigen::VectorXd operator()(double t) const;
  /// Throws std::invalid_argument naming the inconsistency.
  void validate() const;
};

}  // namespace wingman::core
