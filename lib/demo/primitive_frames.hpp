#pragma once
// Each motion primitive expressed in its reference frame (the paper's Section III-B and
// Fig. 8; issue 4). With T_c_s0 = T_c_m * meta.T_m_s0 per sample:
//   P1  needle    in the slot frame s0:   T_s0_n  = inv(T_c_s0) * T_c_n
//   P2  driver B  in the slot frame s0:   T_s0_dB = inv(T_c_s0) * T_c_dB
//   P3  needle    in the slot frame s0:   T_s0_n
//   P4  driver A  in the needle frame n:  T_n_dA  = inv(T_c_n) * T_c_dA
//   P5  needle    in n0, the needle's pose at the start of the cycle (sample cycle_begin):
//                                         T_n0_n  = inv(T_c_n[cycle_begin]) * T_c_n
// (the camera and the mandrel are static during a recording, so n0 is taken in c.)
#include <cstddef>
#include <string>
#include <vector>

#include "demo/demonstration.hpp"
#include "demo/segmentation.hpp"
#include "geom/pose.hpp"

namespace stentsew::demo {

struct PrimitiveSamples {
  int primitive = 0;
  std::vector<double> t;              // s, from the segment's first sample
  std::vector<geom::Pose> T_ref_x;    // the moving tool in the reference frame
  std::size_t size() const { return t.size(); }
};

// Precondition: segment inside the trial, cycle_begin < trial.size(), primitive 1..5.
PrimitiveSamples expressInReferenceFrame(const Trial& trial, const Segment& segment,
                                         const DemoMeta& meta, std::size_t cycle_begin);

// "needle", "driver_B", "needle", "driver_A", "needle" for 1..5.
std::string movingTool(int primitive);
// "s0", "s0", "s0", "n", "n0" for 1..5.
std::string referenceFrame(int primitive);

}  // namespace stentsew::demo
