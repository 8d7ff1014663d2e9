#pragma once
// A set of recorded (or synthesised) demonstrations of one stitch cycle on slot s0: the
// folder DESIGN.md describes (`meta.yaml`, `stentsew: demos/1`, plus `trial-*.csv`).
// Plain data; read and written by demo/io.hpp. Units: m, rad, s.
#include <cstddef>
#include <string>
#include <vector>

#include "geom/pose.hpp"
#include "vision/needle_model.hpp"

namespace stentsew::demo {

// meta.yaml. rate: the camera frame rate of the recording (Hz); camera: the calibration
// file name / id used when recording; T_m_s0: the slot the demonstrations were recorded on,
// in the mandrel frame m; needle: the needle's model (lib/vision/needle_model.hpp).
// synthetic / generator: set when the trials were produced by `stentsew synth-demos`
// (generator holds the exact command line).
struct DemoMeta {
  double rate = 20;
  std::string camera;
  geom::Pose T_m_s0 = geom::Pose::Identity();
  vision::NeedleModel needle;
  bool synthetic = false;
  std::string generator;
};

// One trial-*.csv, one stitch cycle. All poses are in the camera frame c: needle driver
// A's and B's jaw frames (dA, dB), the mandrel m and the needle n. jaw_*: true = closed;
// holder: who holds the needle, 'A' or 'B'. Sample i is CSV line i + 2 (line 1 = header).
struct Trial {
  std::string file;            // the path it was read from (errors name it), or a name
  std::vector<double> t;       // s, strictly increasing
  std::vector<geom::Pose> T_c_dA, T_c_dB, T_c_m, T_c_n;
  std::vector<bool> jaw_A, jaw_B;
  std::vector<char> holder;

  std::size_t size() const { return t.size(); }
  // Appends one sample (all fields).
  void push(double time, const geom::Pose& dA, bool jawA, const geom::Pose& dB, bool jawB,
            const geom::Pose& m, char hold, const geom::Pose& n);
};

struct DemoSet {
  std::string dir;
  DemoMeta meta;
  std::vector<Trial> trials;
};

}  // namespace stentsew::demo
