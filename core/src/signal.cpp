#include "wingman/core/signal.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace wingman::core {

double Basis::operator()(double t) const {
  switch (kind) {
    case Kind::kConstant: return 1.0;
    case Kind::kStep: return t >= t0 ? 1.0 : 0.0;
    case Kind::kSin: return std::sin(omega * t + phase);
    case Kind::kCos: return std::cos(omega * t + phase);
    case Kind::kSquare: {
      const double cycles = t / period + phase / (2 * M_PI);
      return cycles - std::floor(cycles) < duty ? 1.0 : -1.0;
    }
  }
  return 0.0;
}

void Basis::validate() const {
  if (!std::isfinite(t0) || !std::isfinite(omega) || !std::isfinite(phase) ||
      !std::isfinite(period) || !std::isfinite(duty))
    throw std::invalid_argument("basis function has a non-finite parameter");
  if (kind == Kind::kSquare && !(period > 0))
    throw std::invalid_argument("square wave: period must be > 0 s");
  if (kind == Kind::kSquare && !(duty > 0 && duty < 1))
    throw std::invalid_argument("square wave: duty must be in (0, 1)");
}

Eigen::VectorXd Signal::operator()(double t) const {
  Eigen::VectorXd v = offset;
  for (std::size_t b = 0; b < basis.size(); ++b) v += coeff[b] * basis[b](t);
  return v;
}

void Signal::validate() const {
  if (!offset.allFinite()) throw std::invalid_argument("signal offset has a non-finite entry");
  if (coeff.size() != basis.size())
    throw std::invalid_argument("signal: " + std::to_string(basis.size()) +
                                " basis functions but " + std::to_string(coeff.size()) +
                                " coefficient vectors");
  for (std::size_t b = 0; b < basis.size(); ++b) {
    basis[b].validate();
    if (coeff[b].size() != offset.size())
      throw std::invalid_argument("signal term " + std::to_string(b + 1) + ": coefficient has " +
                                  std::to_string(coeff[b].size()) + " entries, expected " +
                                  std::to_string(offset.size()));
    if (!coeff[b].allFinite())
      throw std::invalid_argument("signal term " + std::to_string(b + 1) +
                                  ": coefficient has a non-finite entry");
  }
}

}  // namespace wingman::core
