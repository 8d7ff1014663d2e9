#pragma once
// Reading and writing a demonstration folder (DESIGN.md "demonstrations"):
//   meta.yaml   stentsew: demos/1
//               rate: 20                     # Hz, camera frame rate
//               camera: camera/stereo.yaml   # calibration used when recording
//               T_m_s0: {p: [x, y, z], q: [w, x, y, z]}
//               needle: {radius, arc, wire_diameter, grip_angle}   # m, rad
//               [synthetic: false]  [generator: "..."]
//   trial-*.csv header, exactly (spaces after commas tolerated):
//               t, A_x,A_y,A_z,A_qw,A_qx,A_qy,A_qz,A_jaw, B_x,...,B_qz,B_jaw,
//               M_x,...,M_qz, holder, N_x,...,N_qz
//               poses in the camera frame (m, unit quaternion w first), jaw 1 = closed,
//               holder A|B. No comment lines; blank lines only at the end. Sample i is
//               on line i + 2.
// The reader is strict: every problem is an InputError(file, "line N" or key, problem).
// Trials are read in file-name order.
#include <string>
#include <vector>

#include "demo/demonstration.hpp"
#include "demo/segmentation.hpp"

namespace stentsew::demo {

struct ReadOptions {
  // A bad trial is excluded with a warning instead of an error (still an error when
  // fewer than 2 trials remain).
  bool skip_bad_trials = false;
  // Quaternions with |‖q‖ - 1| <= this are renormalised; beyond it they are an error.
  double quaternion_tolerance = 1e-3;
  // Each trial must segment into the five primitives of Table I with these options.
  SegmentationOptions segmentation;
};

struct ReadResult {
  DemoSet set;
  std::vector<std::string> warnings;  // one line per excluded trial: "file: line N: problem"
};

// Reads meta.yaml and every trial-*.csv of `dir`; checks each trial (parse, time stamps,
// finiteness, quaternions, segmentation and holder consistency with Table I). Throws
// InputError for a bad meta.yaml, a bad trial (unless skip_bad_trials), or < 2 trials.
ReadResult readDemoSet(const std::string& dir, const ReadOptions& options = {});

// Parsing from text; `file` names the source in errors. parseTrialCsv checks the format,
// time stamps, finiteness and quaternions but not the segmentation (see checkTrial).
Trial parseTrialCsv(const std::string& text, const std::string& file,
                    const ReadOptions& options = {});
DemoMeta parseMetaYaml(const std::string& text, const std::string& file);
// Segments the trial and checks the holder column against Table I; throws InputError
// naming trial.file and the line of the first offending sample.
void checkTrial(const Trial& trial, const SegmentationOptions& options);

// Writes meta.yaml and trial-01.csv, trial-02.csv, ... (each file atomically: temp +
// rename). Numbers with 17 significant digits, so reading back is exact.
void writeDemoSet(const DemoSet& set, const std::string& dir);
std::string trialCsv(const Trial& trial);
std::string metaYaml(const DemoMeta& meta);

// The CSV header line (without newline) and the file name of trial i (0-based).
std::string trialCsvHeader();
std::string trialFileName(std::size_t index);

}  // namespace stentsew::demo
