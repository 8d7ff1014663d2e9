#pragma once
// Plan file output and input (`stentsew: plan/1`, SI units), the console slot table and the
// unrolled-surface SVG.
#include <ostream>
#include <string>

#include "plan/plan.hpp"
#include "plan/plan_file.hpp"

namespace stentsew::plan {

// YAML text of the plan: planFileToYaml(toPlanFile(plan)).
std::string planToYaml(const Plan& plan);
// What of a plan its file keeps, and that content as YAML text.
PlanFile toPlanFile(const Plan& plan);
std::string planFileToYaml(const PlanFile& plan);

// Strict reader, the inverse of planFileToYaml: rejects another kind or a newer version,
// unknown and missing keys, non-unit quaternions and axes, slot ids out of order, a
// sequence naming unknown or repeated slots, deliveries that disagree with the sequence
// (order, joint counts, segments that do not end at the delivery), non-increasing times.
// Throws InputError naming the file and the key path with its line.
PlanFile readPlan(const std::string& path);
PlanFile parsePlan(const std::string& yaml_text, const std::string& name);

// Readable table: id, ring, kind, theta, h, origin (mm), normal, size.
void printSlotTable(std::ostream& out, const Plan& plan);

// Robot C's delivery of each slot: joint angles (deg), least margin and its joint,
// manipulability, arrival time; rewinds; the cycle time.
void printDeliveryTable(std::ostream& out, const Plan& plan);

// The mandrel surface unrolled: theta (deg) across, h (mm) down; grooves, slot
// rectangles and the sewing sequence numbered.
std::string planToSvg(const Plan& plan);

}  // namespace stentsew::plan
