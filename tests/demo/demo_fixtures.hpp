#pragma once
// Shared inputs of the demo tests: a demonstration set from the synthesiser on a slot
// placed like design A's s0, and helpers to build trials with given jaw events.
#include <Eigen/Core>
#include <vector>

#include "demo/segmentation.hpp"
#include "demo/synthesiser.hpp"
#include "geom/so3.hpp"

namespace stentsew::testing {

inline demo::DemoMeta testMeta() {
  demo::DemoMeta m;
  m.camera = "camera/stereo.yaml";
  // Design A's slot 0 (designs/A.yaml): radius 22 mm, z = 33 mm, normal +x, long axis +z.
  Eigen::Matrix3d R;
  R.col(0) = Eigen::Vector3d::UnitZ();
  R.col(2) = Eigen::Vector3d::UnitX();
  R.col(1) = R.col(2).cross(R.col(0));
  m.T_m_s0 = geom::makePose(R, Eigen::Vector3d(0.022, 0, 0.033));
  return m;
}

// The mandrel ~0.45 m in front of the camera, slot normal roughly towards it.
inline geom::Pose testMandrelPose() {
  return geom::makePose(geom::expSO3(Eigen::Vector3d(0.1, 1.7, 0.2)), Eigen::Vector3d(0.01, -0.02, 0.45));
}

inline demo::SynthResult synthSet(const demo::SynthOptions& o = {}) {
  return demo::synthesiseDemos(o, testMeta(), testMandrelPose());
}

// A trial at `rate` whose jaws and holder follow Table I with primitive k starting at
// starts[k - 1] seconds and the trial ending at `end`; poses are identities.
inline demo::Trial tableTrial(const std::vector<double>& starts, double end, double rate = 20) {
  demo::Trial tr;
  tr.file = "trial-test.csv";
  for (int i = 0; double(i) / rate <= end + 1e-9; ++i) {
    const double t = double(i) / rate;
    int k = 1;
    while (k < 5 && t >= starts[k] - 1e-12) ++k;
    const demo::PrimitiveStatus s = demo::tableStatus(k);
    const geom::Pose I = geom::Pose::Identity();
    tr.push(t, I, s.jaw_A, I, s.jaw_B, I, s.holder, I);
  }
  return tr;
}

}  // namespace stentsew::testing
