#pragma once
// R-scaled timing of a reference trajectory (the paper's Section III-B, task contexts):
// the speed ratio R multiplies durations, so the executed time axis is
//   t'(t) = integral_0^t R(tau) dtau,
// with R piecewise constant, R_k on [t_k, t_k+1) (the convention of learn/primitive.hpp):
//   t'_0 = 0,  t'_k+1 = t'_k + R_k (t_k+1 - t_k).
// Units: s; R dimensionless (2 = twice as slow as demonstrated).
#include <vector>

namespace stentsew::program {

// Preconditions (std::invalid_argument): t.size() == R.size() >= 1, t strictly increasing
// from t[0], every R_k finite and > 0.
std::vector<double> scaledTimes(const std::vector<double>& t, const std::vector<double>& R);

}  // namespace stentsew::program
