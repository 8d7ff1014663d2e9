#include "demo/demonstration.hpp"

namespace stentsew::demo {

void Trial::push(double time, const geom::Pose& dA, bool jawA, const geom::Pose& dB, bool jawB,
                 const geom::Pose& m, char hold, const geom::Pose& n) {
  t.push_back(time);
  T_c_dA.push_back(dA);
  jaw_A.push_back(jawA);
  T_c_dB.push_back(dB);
  jaw_B.push_back(jawB);
  T_c_m.push_back(m);
  holder.push_back(hold);
  T_c_n.push_back(n);
}

}  // namespace stentsew::demo
