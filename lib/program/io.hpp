#pragma once
// The program file (`stentsew: program/1`), the inputs compile reads, and file digests.
//
// Layout (SI units; poses {p, q}; angles rad):
//   stentsew: program/1
//   units: SI (m, rad, s, N)
//   sources:                       # what it was compiled from, sha256 of each file's bytes
//     plan: {file, sha256}
//     primitives: {file, sha256}
//     cell: {file, sha256, referenced: [{file, sha256}, ...]}   # robot models, limits, camera
//   sewing_pose: {T_c_sew, T_c_s0_demo, demo_deviation: [m, rad]}
//   T_d_n_nominal: pose            # the nominal grip (needle in the jaw frame)
//   joint_margin: rad
//   demonstrated_stitch: {size: m, sd: m, trials: N}   # optional: the stitch the trials sewed
//   mandrel: {point: [3] m, direction: [3], length: m, outer_diameter: m,
//             centreline: [[3] m, ...] (bent only)}   # optional: the plan's mandrel body, in m
//   cycle:                         # executed by every stitch with s0 -> its slot (program.hpp)
//     duration_demo: s             # sum of the demonstrated durations
//     duration: s                  # after R
//     depth_margin: m              # optional (absent: 0): P1-P3 lowered along -z_s by it
//     needle_circle: {centre: [3] m, axis: [3]}  # optional: P1-P3's in-fabric poses on it (s0)
//     initial_state: {A: closed, B: open, needle: A}
//     primitives:                  # P1..P5 (Table I)
//       - {index, tool, frame, arm, anchor, grip (needle tools: T_d_n), duration_demo, duration,
//          steps: [{t, t_demo, R, pose, sigma: [6], q: [dof]}, ...]}
//     gripper_events: [{after: 1, driver: B, action: close}, ...]
//     tension: {arm: A, direction_s: [3], threshold: N, force_limit: N, max_travel: m, speed: m/s}
//   tolerances: {needle_position, needle_rotation, servo_position, servo_rotation,
//                delivery_position, delivery_rotation, tracking_timeout,
//                needle_slide (optional; absent: 0)}
//   recovery: {restore: cycle_initial_state, retries: N, on_failure: skip|abort}
//   reach: [{arm, min_margin, primitive, step, joint}, ...]     # 0 = the tension pull
//   stitches:
//     - {index, slot: {id, ring, kind, T_m_s}, cycle: [1, 2, 3, 4, 5],
//        delivery: {T_c_m, q, t_offset, t: [...], q_path: [[...]], rewind, note}}
#include <ostream>
#include <string>
#include <vector>

#include "cell/cell_config.hpp"
#include "learn/primitive.hpp"
#include "program/compile.hpp"
#include "program/program.hpp"

namespace stentsew::program {

// sha256 of a file's bytes, lowercase hex. Throws InputError when it cannot be read.
std::string sha256File(const std::string& path);

// The cell file and every file it references (robot models, limits, camera calibration),
// each with its digest; referenced paths relative to the cell file's folder.
CellUsed describeCell(const cell::CellConfig& cell);

// The demonstrations' slot poses: the primitives file's `source.demos` folder (resolved
// against the primitives file's folder, then the working directory) or `demos_dir` when
// given; its meta.yaml (T_m_s0, needle) and the trials the primitives were learned from
// (their sha256 must match the primitives file's record), T_c_s0 = T_c_m * T_m_s0 at each
// trial's first sample. Throws InputError when the folder or a trial is missing or changed.
DemoSlotPoses loadDemoSlotPoses(const learn::PrimitiveSet& primitives, const std::string& primitives_file,
                                const std::string& demos_dir = "");

// Everything compile needs, read strictly (plan, primitives, cell, demonstrations) with the
// digests; the plan's cell compared with `cell_file` after resolving both paths.
CompileInputs loadCompileInputs(const std::string& plan_file, const std::string& primitives_file,
                                const std::string& cell_file, const std::string& demos_dir = "");

std::string programToYaml(const Program& program);

// Strict reader: another kind or a newer version, unknown or missing keys, bad values
// (non-unit quaternions, non-increasing times, R-scaled times that are not the integral of
// R dt, tools/frames/events other than Table I's, inconsistent joint counts, a stitch whose
// T_c_m is not eq. 8 of its slot) are InputErrors naming the file, the key path and line.
Program readProgram(const std::string& path);
Program parseProgram(const std::string& yaml_text, const std::string& name);

// The program's recorded digests against the files now: the cell file given to `run`
// (must be the recorded cell: same digest) and each file the cell references. One line per
// mismatch ("<file>: sha256 <actual> differs from the program's <recorded>"); empty = ok.
std::vector<std::string> verifyProgramDigests(const Program& program, const std::string& cell_file);
// Throws InputError(program_file, "sources.cell", first mismatch) when there is one.
void requireProgramDigests(const Program& program, const std::string& program_file, const std::string& cell_file);

// Console summary: stitches, cycle duration before/after R, reach margins per arm.
void printCompileSummary(std::ostream& out, const Program& program);

}  // namespace stentsew::program
