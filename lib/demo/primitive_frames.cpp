#include "demo/primitive_frames.hpp"

#include <stdexcept>

namespace stentsew::demo {

PrimitiveSamples expressInReferenceFrame(const Trial& trial, const Segment& segment,
                                         const DemoMeta& meta, std::size_t cycle_begin) {
  if (segment.primitive < 1 || segment.primitive > 5 || segment.begin >= segment.end ||
      segment.end > trial.size() || cycle_begin >= trial.size())
    throw std::invalid_argument("expressInReferenceFrame: segment outside the trial");
  PrimitiveSamples out;
  out.primitive = segment.primitive;
  out.t.reserve(segment.end - segment.begin);
  out.T_ref_x.reserve(segment.end - segment.begin);
  const geom::Pose T_n0_c = trial.T_c_n[cycle_begin].inverse();
  for (std::size_t i = segment.begin; i < segment.end; ++i) {
    out.t.push_back(trial.t[i] - trial.t[segment.begin]);
    const auto T_s0_c = [&] { return (trial.T_c_m[i] * meta.T_m_s0).inverse(); };
    switch (segment.primitive) {
      case 1:
      case 3: out.T_ref_x.push_back(T_s0_c() * trial.T_c_n[i]); break;
      case 2: out.T_ref_x.push_back(T_s0_c() * trial.T_c_dB[i]); break;
      case 4: out.T_ref_x.push_back(trial.T_c_n[i].inverse() * trial.T_c_dA[i]); break;
      case 5: out.T_ref_x.push_back(T_n0_c * trial.T_c_n[i]); break;
    }
  }
  return out;
}

std::string movingTool(int primitive) {
  switch (primitive) {
    case 1: case 3: case 5: return "needle";
    case 2: return "driver_B";
    case 4: return "driver_A";
    default: throw std::invalid_argument("movingTool: primitive must be 1..5");
  }
}

std::string referenceFrame(int primitive) {
  switch (primitive) {
    case 1: case 2: case 3: return "s0";
    case 4: return "n";
    case 5: return "n0";
    default: throw std::invalid_argument("referenceFrame: primitive must be 1..5");
  }
}

}  // namespace stentsew::demo
