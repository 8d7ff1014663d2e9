#include "program/timing.hpp"

#include <cmath>
#include <stdexcept>

namespace stentsew::program {

std::vector<double> scaledTimes(const std::vector<double>& t, const std::vector<double>& R) {
  if (t.empty() || t.size() != R.size()) throw std::invalid_argument("scaledTimes: t and R differ in size");
  std::vector<double> s(t.size(), 0.0);
  for (std::size_t k = 0; k < t.size(); ++k) {
    if (!(std::isfinite(R[k]) && R[k] > 0)) throw std::invalid_argument("scaledTimes: R must be finite and > 0");
    if (k == 0) continue;
    const double dt = t[k] - t[k - 1];
    if (!(dt > 0)) throw std::invalid_argument("scaledTimes: t must increase");
    s[k] = s[k - 1] + R[k - 1] * dt;
  }
  return s;
}

}  // namespace stentsew::program
