#include "plan/io.hpp"

#include <fmt/core.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>

#include "geom/yaml_io.hpp"

namespace stentsew::plan {
namespace {

using geom::emitVector;
using geom::YamlView;

// One plot per joint of robot C: q(t) with its limits and the required margin.
std::string jointPlots(const Plan& plan, double x0, double y0, double W) {
  const DeliveryPlan& d = *plan.delivery;
  const double ph = 100, gap = 30, T = std::max(d.cycle_time, 1e-6);
  std::string s = fmt::format("<text x=\"{}\" y=\"{:.1f}\" font-weight=\"bold\">robot C joint "
                              "positions ({}) over the mandrel trajectory ({:.2f} s); red: limits, "
                              "orange: required margin, red dots: rewinds</text>\n", x0, y0 - 10,
                              plan.joint_names.front() + "..", d.cycle_time);
  for (std::size_t j = 0; j < plan.joint_names.size(); ++j) {
    const double top = y0 + j * (ph + gap);
    const double lo = plan.joint_lower[j], hi = plan.joint_upper[j];
    auto Y = [&](double q) { return top + ph * (hi - q) / (hi - lo); };
    auto X = [&](double t) { return x0 + W * t / T; };
    s += fmt::format("<rect x=\"{}\" y=\"{:.1f}\" width=\"{:.1f}\" height=\"{}\" fill=\"none\" stroke=\"#ccc\"/>\n",
                     x0, top, W, ph);
    for (double q : {lo, hi})
      s += fmt::format("<line x1=\"{}\" x2=\"{:.1f}\" y1=\"{:.1f}\" y2=\"{:.1f}\" stroke=\"#d33\"/>\n", x0, x0 + W, Y(q), Y(q));
    for (double q : {lo + plan.required_margin, hi - plan.required_margin})
      s += fmt::format("<line x1=\"{}\" x2=\"{:.1f}\" y1=\"{:.1f}\" y2=\"{:.1f}\" stroke=\"#e90\" stroke-dasharray=\"4,3\"/>\n",
                       x0, x0 + W, Y(q), Y(q));
    std::string pts;
    const std::size_t step = std::max<std::size_t>(1, d.trajectory.size() / 2000);
    for (std::size_t k = 0; k < d.trajectory.size(); k += step)
      pts += fmt::format("{:.1f},{:.1f} ", X(d.trajectory.t[k]), Y(d.trajectory.q[k][j]));
    pts += fmt::format("{:.1f},{:.1f}", X(d.trajectory.t.back()), Y(d.trajectory.q.back()[j]));
    s += fmt::format("<polyline points=\"{}\" fill=\"none\" stroke=\"#2a6fb0\" stroke-width=\"1.5\"/>\n", pts);
    for (const auto& del : d.deliveries)
      s += fmt::format("<circle cx=\"{:.1f}\" cy=\"{:.1f}\" r=\"2.5\" fill=\"{}\"/>\n", X(del.t_arrive),
                       Y(del.q[j]), del.rewind ? "#d33" : "#222");
    s += fmt::format("<text x=\"{:.1f}\" y=\"{:.1f}\" text-anchor=\"end\">J{} [{:.0f}, {:.0f}] deg</text>\n",
                     x0 - 4, top + ph / 2, j + 1, lo * 180 / M_PI, hi * 180 / M_PI);
  }
  return s;
}

}  // namespace

PlanFile toPlanFile(const Plan& plan) {
  const mesh::SlotDetection& det = plan.detection;
  const mesh::MandrelAxis& ax = det.axis;
  PlanFile f;
  f.source = plan.source;
  f.mandrel.point = ax.point + ax.h_min * ax.direction;
  f.mandrel.direction = ax.direction;
  f.mandrel.reference = ax.reference;
  f.mandrel.straight = ax.centre_u.empty();
  if (!f.mandrel.straight) {  // a bent mandrel: its centreline every ~5 mm
    const int n = std::max(2, static_cast<int>((ax.h_max - ax.h_min) / 0.005) + 1);
    for (int i = 0; i < n; ++i) {
      const double h = ax.h_min + (ax.h_max - ax.h_min) * i / (n - 1);
      f.mandrel.centreline.push_back(ax.point + h * ax.direction + ax.centreOffset(h));
    }
  }
  f.mandrel.length = ax.h_max - ax.h_min;
  double dmin = INFINITY, dmax = 0;
  for (double r : ax.r_outer) {
    dmin = std::min(dmin, 2 * r);
    dmax = std::max(dmax, 2 * r);
  }
  f.mandrel.outer_diameter_min = dmin;
  f.mandrel.outer_diameter_max = dmax;
  for (const auto& r : det.rings)
    f.rings.push_back({r.id, r.h_centre - ax.h_min, r.amplitude, r.depth, r.peaks, r.path_m});
  for (const auto& s : det.slots) f.slots.push_back({s.id, s.ring, s.kind, s.T_m_s, s.size});
  f.sequence = plan.sequence;
  if (plan.cross_check) {
    const CrossCheck& cc = *plan.cross_check;
    f.cross_check = PlanFile::CrossCheckSummary{cc.reference_name, cc.agrees(), cc.matched, cc.missing,
                                                cc.extra, cc.out_of_tolerance, cc.max_origin_error,
                                                cc.max_normal_error, cc.max_axis_error, cc.disagreements};
  }
  if (plan.delivery) {
    const DeliveryPlan& d = *plan.delivery;
    PlanFile::MandrelTrajectory mt;
    mt.cell = plan.cell_file;
    mt.joint_names = plan.joint_names;
    mt.required_margin = plan.required_margin;
    mt.cycle_time = d.cycle_time;
    mt.q_start = d.trajectory.q.front();
    mt.notes = d.notes;
    for (const auto& s : d.deliveries) {
      PlanFile::Delivery e;
      e.slot = s.slot;
      e.q = s.q;
      e.margins = s.margins;
      e.min_margin = s.margins.minCoeff();
      e.limiting_joint = plan.joint_names[s.limiting_joint];
      e.manipulability = s.manipulability;
      e.position_error = s.position_error;
      e.rotation_error = s.rotation_error;
      e.t_arrive = s.t_arrive;
      e.rewind = s.rewind;
      e.note = s.note;
      e.segment_t_offset = d.trajectory.t[s.segment_begin];
      for (std::size_t k = s.segment_begin; k <= s.segment_end; ++k) {
        e.segment_t.push_back(d.trajectory.t[k] - e.segment_t_offset);
        e.segment_q.push_back(d.trajectory.q[k]);
      }
      mt.deliveries.push_back(std::move(e));
    }
    f.mandrel_trajectory = std::move(mt);
  }
  f.warnings = det.warnings;
  return f;
}

std::string planFileToYaml(const PlanFile& f) {
  YAML::Emitter out;
  out.SetDoublePrecision(12);
  out << YAML::BeginMap;
  geom::emitHeader(out, "plan", 1);
  out << YAML::Key << "units" << YAML::Value << "SI (m, rad, s)";
  out << YAML::Key << "source" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "file" << YAML::Value << f.source.path;
  out << YAML::Key << "sha256" << YAML::Value << f.source.sha256;
  out << YAML::Key << "format" << YAML::Value << f.source.format;
  out << YAML::Key << "units" << YAML::Value << f.source.units;
  out << YAML::Key << "vertices" << YAML::Value << f.source.vertices;
  out << YAML::Key << "faces" << YAML::Value << f.source.faces;
  out << YAML::Key << "repairs" << YAML::Value << YAML::BeginSeq;
  for (const auto& r : f.source.repairs) out << r;
  out << YAML::EndSeq << YAML::EndMap;

  const PlanFile::Mandrel& ax = f.mandrel;
  out << YAML::Key << "mandrel" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "axis" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "point" << YAML::Value;
  emitVector(out, ax.point);
  out << YAML::Key << "direction" << YAML::Value;
  emitVector(out, ax.direction);
  out << YAML::Key << "reference" << YAML::Value;
  emitVector(out, ax.reference);
  out << YAML::EndMap;
  out << YAML::Key << "straight" << YAML::Value << ax.straight;
  if (!ax.straight) {
    out << YAML::Key << "centreline" << YAML::Value << YAML::Flow << YAML::BeginSeq;
    for (const auto& p : ax.centreline) emitVector(out, p);
    out << YAML::EndSeq;
  }
  out << YAML::Key << "length" << YAML::Value << ax.length;
  out << YAML::Key << "outer_diameter" << YAML::Value << YAML::Flow << YAML::BeginSeq
      << ax.outer_diameter_min << ax.outer_diameter_max << YAML::EndSeq;
  out << YAML::EndMap;

  out << YAML::Key << "rings" << YAML::Value << YAML::BeginSeq;
  for (const auto& r : f.rings) {
    out << YAML::BeginMap;
    out << YAML::Key << "id" << YAML::Value << r.id;
    out << YAML::Key << "h_centre" << YAML::Value << r.h_centre;
    out << YAML::Key << "amplitude" << YAML::Value << r.amplitude;
    out << YAML::Key << "peaks" << YAML::Value << r.peaks;
    out << YAML::Key << "groove_depth" << YAML::Value << r.groove_depth;
    out << YAML::Key << "groove_path_m" << YAML::Value << YAML::Flow << YAML::BeginSeq;
    for (const auto& p : r.groove_path_m) emitVector(out, p);
    out << YAML::EndSeq << YAML::EndMap;
  }
  out << YAML::EndSeq;

  out << YAML::Key << "slots" << YAML::Value << YAML::BeginSeq;
  for (const auto& s : f.slots) {
    out << YAML::Flow << YAML::BeginMap;
    out << YAML::Key << "id" << YAML::Value << s.id;
    out << YAML::Key << "ring" << YAML::Value << s.ring;
    out << YAML::Key << "kind" << YAML::Value << mesh::toString(s.kind);
    out << YAML::Key << "T_m_s" << YAML::Value;
    geom::emitPose(out, s.T_m_s);
    out << YAML::Key << "size" << YAML::Value;
    emitVector(out, s.size);
    out << YAML::EndMap;
  }
  out << YAML::EndSeq;
  out << YAML::Key << "sequence" << YAML::Value << YAML::Flow << f.sequence;

  if (f.cross_check) {
    const PlanFile::CrossCheckSummary& cc = *f.cross_check;
    out << YAML::Key << "cross_check" << YAML::Value << YAML::BeginMap;
    out << YAML::Key << "reference" << YAML::Value << cc.reference;
    out << YAML::Key << "agrees" << YAML::Value << cc.agrees;
    out << YAML::Key << "matched" << YAML::Value << cc.matched;
    out << YAML::Key << "missing" << YAML::Value << cc.missing;
    out << YAML::Key << "extra" << YAML::Value << cc.extra;
    out << YAML::Key << "out_of_tolerance" << YAML::Value << cc.out_of_tolerance;
    out << YAML::Key << "max_origin_error" << YAML::Value << cc.max_origin_error;
    out << YAML::Key << "max_normal_error" << YAML::Value << cc.max_normal_error;
    out << YAML::Key << "max_axis_error" << YAML::Value << cc.max_axis_error;
    out << YAML::Key << "disagreements" << YAML::Value << YAML::BeginSeq;
    for (const auto& d : cc.disagreements) out << d;
    out << YAML::EndSeq << YAML::EndMap;
  }
  if (f.mandrel_trajectory) {
    const PlanFile::MandrelTrajectory& mt = *f.mandrel_trajectory;
    out << YAML::Key << "mandrel_trajectory" << YAML::Value << YAML::BeginMap;
    out << YAML::Key << "robot" << YAML::Value << mt.robot;
    out << YAML::Key << "cell" << YAML::Value << mt.cell;
    out << YAML::Key << "joint_names" << YAML::Value << YAML::Flow << mt.joint_names;
    out << YAML::Key << "required_margin" << YAML::Value << mt.required_margin;
    out << YAML::Key << "cycle_time" << YAML::Value << mt.cycle_time;
    out << YAML::Key << "q_start" << YAML::Value;
    emitVector(out, mt.q_start);
    out << YAML::Key << "notes" << YAML::Value << YAML::BeginSeq;
    for (const auto& n : mt.notes) out << n;
    out << YAML::EndSeq;
    out << YAML::Key << "deliveries" << YAML::Value << YAML::BeginSeq;
    for (const auto& s : mt.deliveries) {
      out << YAML::BeginMap;
      out << YAML::Key << "slot" << YAML::Value << s.slot;
      out << YAML::Key << "q" << YAML::Value;
      emitVector(out, s.q);
      out << YAML::Key << "margins" << YAML::Value;
      emitVector(out, s.margins);
      out << YAML::Key << "min_margin" << YAML::Value << s.min_margin;
      out << YAML::Key << "limiting_joint" << YAML::Value << s.limiting_joint;
      out << YAML::Key << "manipulability" << YAML::Value << s.manipulability;
      out << YAML::Key << "residual" << YAML::Value << YAML::Flow << YAML::BeginSeq
          << s.position_error << s.rotation_error << YAML::EndSeq;
      out << YAML::Key << "t_arrive" << YAML::Value << s.t_arrive;
      out << YAML::Key << "rewind" << YAML::Value << s.rewind;
      if (!s.note.empty()) out << YAML::Key << "note" << YAML::Value << s.note;
      out << YAML::Key << "segment" << YAML::Value << YAML::BeginMap;
      out << YAML::Key << "t" << YAML::Value << YAML::Flow << YAML::BeginSeq;
      for (double t : s.segment_t) out << t;
      out << YAML::EndSeq;
      out << YAML::Key << "t_offset" << YAML::Value << s.segment_t_offset;
      out << YAML::Key << "q" << YAML::Value << YAML::BeginSeq;
      for (const auto& q : s.segment_q) emitVector(out, q);
      out << YAML::EndSeq << YAML::EndMap;
      out << YAML::EndMap;
    }
    out << YAML::EndSeq << YAML::EndMap;
  }
  out << YAML::Key << "warnings" << YAML::Value << YAML::BeginSeq;
  for (const auto& w : f.warnings) out << w;
  out << YAML::EndSeq;
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

std::string planToYaml(const Plan& plan) { return planFileToYaml(toPlanFile(plan)); }

namespace {

std::vector<std::string> readStrings(const YamlView& v) {
  std::vector<std::string> out;
  for (std::size_t i = 0; i < v.size(); ++i) out.push_back(v.at(i).asString());
  return out;
}

Eigen::Vector3d readUnit(const YamlView& v) {
  const Eigen::Vector3d u = v.asVector(3);
  if (std::abs(u.norm() - 1) > 1e-6) v.fail(fmt::format("expected a unit vector, norm is {:.9g}", u.norm()));
  return u;
}

std::size_t readCount(const YamlView& v) {
  const double x = v.asDouble(0, 1e12);
  if (x != std::floor(x)) v.fail("expected a whole number");
  return static_cast<std::size_t>(x);
}

PlanFile::MandrelTrajectory readTrajectory(const YamlView& v, const PlanFile& f) {
  v.allowKeys({"robot", "cell", "joint_names", "required_margin", "cycle_time", "q_start", "notes",
               "deliveries"});
  PlanFile::MandrelTrajectory mt;
  mt.robot = v["robot"].asString();
  if (mt.robot != "C") v["robot"].fail("expected robot C (the mandrel holder), found '" + mt.robot + "'");
  mt.cell = v["cell"].asString();
  mt.joint_names = readStrings(v["joint_names"]);
  const int dof = static_cast<int>(mt.joint_names.size());
  if (dof < 1) v["joint_names"].fail("expected the joint names of robot C");
  mt.required_margin = v["required_margin"].asDouble(0, M_PI);
  mt.cycle_time = v["cycle_time"].asDouble(0, 1e7);
  mt.q_start = v["q_start"].asVector(dof);
  mt.notes = readStrings(v["notes"]);
  const YamlView ds = v["deliveries"];
  if (ds.size() != f.sequence.size())
    ds.fail(fmt::format("expected one delivery per slot of the sequence ({}), found {}", f.sequence.size(),
                        ds.size()));
  double t_prev = 0;
  for (std::size_t i = 0; i < ds.size(); ++i) {
    const YamlView d = ds.at(i);
    d.allowKeys({"slot", "q", "margins", "min_margin", "limiting_joint", "manipulability", "residual",
                 "t_arrive", "rewind", "note", "segment"});
    PlanFile::Delivery e;
    e.slot = d["slot"].asInt(0, 1000000);
    if (e.slot != f.sequence[i])
      d["slot"].fail(fmt::format("delivery {} is for slot {}, but the sequence has slot {} there", i, e.slot,
                                 f.sequence[i]));
    e.q = d["q"].asVector(dof);
    e.margins = d["margins"].asVector(dof);
    e.min_margin = d["min_margin"].asDouble();
    if (std::abs(e.min_margin - e.margins.minCoeff()) > 1e-9)
      d["min_margin"].fail("is not the least of the margins");
    e.limiting_joint = d["limiting_joint"].asString();
    if (std::find(mt.joint_names.begin(), mt.joint_names.end(), e.limiting_joint) == mt.joint_names.end())
      d["limiting_joint"].fail("'" + e.limiting_joint + "' is not one of joint_names");
    e.manipulability = d["manipulability"].asDouble(0, 1e6);
    const Eigen::VectorXd res = d["residual"].asVector(2);
    if (res.minCoeff() < 0) d["residual"].fail("residuals must be >= 0");
    e.position_error = res[0];
    e.rotation_error = res[1];
    e.t_arrive = d["t_arrive"].asDouble(0, 1e7);
    if (e.t_arrive < t_prev) d["t_arrive"].fail("arrival times must not decrease along the sequence");
    t_prev = e.t_arrive;
    e.rewind = d["rewind"].asBool();
    e.note = d.get("note", std::string());
    const YamlView seg = d["segment"];
    seg.allowKeys({"t", "t_offset", "q"});
    const YamlView ts = seg["t"], qs = seg["q"];
    if (ts.size() < 1) ts.fail("expected at least one time stamp");
    if (qs.size() != ts.size())
      qs.fail(fmt::format("expected one configuration per time stamp ({}), found {}", ts.size(), qs.size()));
    e.segment_t_offset = seg["t_offset"].asDouble(0, 1e7);
    for (std::size_t k = 0; k < ts.size(); ++k) {
      e.segment_t.push_back(ts.at(k).asDouble(0, 1e7));
      if (k == 0 && e.segment_t[0] != 0) ts.at(0).fail("segment times start at 0 (relative to t_offset)");
      if (k > 0 && e.segment_t[k] <= e.segment_t[k - 1]) ts.at(k).fail("time stamps must increase");
      e.segment_q.push_back(qs.at(k).asVector(dof));
    }
    if (std::abs(e.segment_t_offset + e.segment_t.back() - e.t_arrive) > 1e-6)
      seg.fail(fmt::format("the segment ends at {:.9g} s, not at t_arrive {:.9g} s",
                           e.segment_t_offset + e.segment_t.back(), e.t_arrive));
    if ((e.segment_q.back() - e.q).cwiseAbs().maxCoeff() > 1e-9)
      qs.at(qs.size() - 1).fail("the segment does not end at the delivery's q");
    mt.deliveries.push_back(std::move(e));
  }
  return mt;
}

PlanFile readPlanView(const YamlView& top) {
  top.requireHeader("plan", 1);
  top.allowKeys({"units", "source", "mandrel", "rings", "slots", "sequence", "cross_check",
                 "mandrel_trajectory", "warnings"});
  PlanFile f;
  f.file = top.file();
  if (top.has("units") && top["units"].asString() != "SI (m, rad, s)")
    top["units"].fail("expected 'SI (m, rad, s)'");
  const YamlView src = top["source"];
  src.allowKeys({"file", "sha256", "format", "units", "vertices", "faces", "repairs"});
  f.source.path = src["file"].asString();
  f.source.sha256 = src["sha256"].asString();
  if (f.source.sha256.size() != 64 || f.source.sha256.find_first_not_of("0123456789abcdef") != std::string::npos)
    src["sha256"].fail("expected 64 lowercase hex digits");
  f.source.format = src["format"].asString();
  f.source.units = src["units"].asString();
  if (f.source.units != "mm" && f.source.units != "m") src["units"].fail("expected mm or m");
  f.source.vertices = readCount(src["vertices"]);
  f.source.faces = readCount(src["faces"]);
  f.source.repairs = readStrings(src["repairs"]);

  const YamlView man = top["mandrel"];
  man.allowKeys({"axis", "straight", "centreline", "length", "outer_diameter"});
  const YamlView ax = man["axis"];
  ax.allowKeys({"point", "direction", "reference"});
  f.mandrel.point = ax["point"].asVector(3);
  f.mandrel.direction = readUnit(ax["direction"]);
  f.mandrel.reference = readUnit(ax["reference"]);
  if (std::abs(f.mandrel.direction.dot(f.mandrel.reference)) > 1e-6)
    ax["reference"].fail("must be orthogonal to the axis direction");
  f.mandrel.straight = man["straight"].asBool();
  if (!f.mandrel.straight) {
    const YamlView cl = man["centreline"];
    if (cl.size() < 2) cl.fail("expected at least 2 centreline points");
    for (std::size_t i = 0; i < cl.size(); ++i) f.mandrel.centreline.push_back(cl.at(i).asVector(3));
  } else if (man.has("centreline")) {
    man["centreline"].fail("a straight mandrel has no centreline");
  }
  f.mandrel.length = man["length"].asDouble(1e-4, 10);
  const YamlView od = man["outer_diameter"];
  const Eigen::VectorXd d = od.asVector(2);
  if (d[0] <= 0 || d[1] < d[0]) od.fail("expected [min, max] with 0 < min <= max");
  f.mandrel.outer_diameter_min = d[0];
  f.mandrel.outer_diameter_max = d[1];

  const YamlView rings = top["rings"];
  for (std::size_t i = 0; i < rings.size(); ++i) {
    const YamlView r = rings.at(i);
    r.allowKeys({"id", "h_centre", "amplitude", "peaks", "groove_depth", "groove_path_m"});
    PlanFile::Ring ring;
    ring.id = r["id"].asInt(0, 100000);
    if (ring.id != static_cast<int>(i)) r["id"].fail(fmt::format("expected ring id {} (rings in order)", i));
    ring.h_centre = r["h_centre"].asDouble(-10, 10);
    ring.amplitude = r["amplitude"].asDouble(0, 10);
    ring.peaks = r["peaks"].asInt(0, 1000);
    ring.groove_depth = r["groove_depth"].asDouble(0, 1);
    const YamlView path = r["groove_path_m"];
    for (std::size_t k = 0; k < path.size(); ++k) ring.groove_path_m.push_back(path.at(k).asVector(3));
    f.rings.push_back(std::move(ring));
  }

  const YamlView slots = top["slots"];
  if (slots.size() < 1) slots.fail("expected at least one slot");
  for (std::size_t i = 0; i < slots.size(); ++i) {
    const YamlView s = slots.at(i);
    s.allowKeys({"id", "ring", "kind", "T_m_s", "size"});
    PlanFile::Slot slot;
    slot.id = s["id"].asInt(0, 1000000);
    if (slot.id != static_cast<int>(i)) s["id"].fail(fmt::format("expected slot id {} (slots by id)", i));
    slot.ring = s["ring"].asInt(-1, static_cast<int>(f.rings.size()) - 1);
    const std::string kind = s["kind"].asString();
    if (kind == mesh::toString(mesh::SlotKind::Peak)) slot.kind = mesh::SlotKind::Peak;
    else if (kind == mesh::toString(mesh::SlotKind::Mid)) slot.kind = mesh::SlotKind::Mid;
    else s["kind"].fail("expected peak or mid, found '" + kind + "'");
    slot.T_m_s = s["T_m_s"].asPose();
    slot.size = s["size"].asVector(2);
    if (slot.size.minCoeff() <= 0) s["size"].fail("slot sizes must be positive");
    f.slots.push_back(slot);
  }
  const YamlView seq = top["sequence"];
  std::vector<bool> seen(f.slots.size(), false);
  for (std::size_t i = 0; i < seq.size(); ++i) {
    const int id = seq.at(i).asInt(0, static_cast<int>(f.slots.size()) - 1);
    if (seen[id]) seq.at(i).fail(fmt::format("slot {} appears twice in the sequence", id));
    seen[id] = true;
    f.sequence.push_back(id);
  }
  if (f.sequence.empty()) seq.fail("expected at least one slot in the sequence");

  if (top.has("cross_check")) {
    const YamlView c = top["cross_check"];
    c.allowKeys({"reference", "agrees", "matched", "missing", "extra", "out_of_tolerance", "max_origin_error",
                 "max_normal_error", "max_axis_error", "disagreements"});
    PlanFile::CrossCheckSummary cc;
    cc.reference = c["reference"].asString();
    cc.agrees = c["agrees"].asBool();
    cc.matched = c["matched"].asInt(0, 1000000);
    cc.missing = c["missing"].asInt(0, 1000000);
    cc.extra = c["extra"].asInt(0, 1000000);
    cc.out_of_tolerance = c["out_of_tolerance"].asInt(0, 1000000);
    cc.max_origin_error = c["max_origin_error"].asDouble(0, 10);
    cc.max_normal_error = c["max_normal_error"].asDouble(0, M_PI);
    cc.max_axis_error = c["max_axis_error"].asDouble(0, M_PI);
    cc.disagreements = readStrings(c["disagreements"]);
    f.cross_check = std::move(cc);
  }
  if (top.has("mandrel_trajectory")) f.mandrel_trajectory = readTrajectory(top["mandrel_trajectory"], f);
  f.warnings = readStrings(top["warnings"]);
  return f;
}

}  // namespace

PlanFile readPlan(const std::string& path) { return readPlanView(YamlView(geom::loadYamlFile(path), path)); }

PlanFile parsePlan(const std::string& yaml_text, const std::string& name) {
  const YAML::Node n = geom::parseYamlText(yaml_text, name);
  return readPlanView(YamlView(n, name));
}

void printSlotTable(std::ostream& os, const Plan& plan) {
  const auto& det = plan.detection;
  os << fmt::format("{} slots in {} rings; mandrel length {:.2f} mm\n", det.slots.size(),
                    det.rings.size(), 1e3 * (det.axis.h_max - det.axis.h_min));
  os << fmt::format("{:>4} {:>4} {:>4}  {:>7} {:>7}  {:>28}  {:>22}  {:>11}\n", "seq", "ring",
                    "kind", "theta", "h", "origin x, y, z (mm)", "normal z", "size (mm)");
  for (int id : plan.sequence) {
    const auto& s = det.slots[id];
    const Eigen::Vector3d p = 1e3 * s.T_m_s.translation();
    const Eigen::Vector3d n = s.T_m_s.linear().col(2);
    os << fmt::format("{:>4} {:>4} {:>4}  {:>6.1f}° {:>7.2f}  {:>8.3f} {:>9.3f} {:>9.3f}  "
                      "{:>6.3f} {:>7.3f} {:>7.3f}  {:>5.2f}x{:<5.2f}\n",
                      s.id, s.ring, mesh::toString(s.kind), s.theta * 180 / M_PI,
                      1e3 * (s.h - det.axis.h_min), p.x(), p.y(), p.z(), n.x(), n.y(), n.z(),
                      1e3 * s.size.x(), 1e3 * s.size.y());
  }
}

void printDeliveryTable(std::ostream& os, const Plan& plan) {
  if (!plan.delivery) return;
  const DeliveryPlan& d = *plan.delivery;
  os << fmt::format("robot C presents each slot at the sewing pose (cell {}), required joint margin "
                    "{:.1f} deg:\n", plan.cell_file, plan.required_margin * 180 / M_PI);
  os << fmt::format("{:>4}  {:<52} {:>8} {:>14} {:>8} {:>8}\n", "slot", "q1..q7 (deg)", "margin",
                    "limiting", "manip.", "t (s)");
  for (const auto& s : d.deliveries) {
    std::string q;
    for (int j = 0; j < s.q.size(); ++j) q += fmt::format("{:7.1f}", s.q[j] * 180 / M_PI);
    os << fmt::format("{:>4}  {:<52} {:>7.1f}° {:>14} {:>8.4f} {:>8.2f}{}\n", s.slot, q,
                      s.margins.minCoeff() * 180 / M_PI, plan.joint_names[s.limiting_joint],
                      s.manipulability, s.t_arrive, s.rewind ? "  " + s.note : "");
  }
  os << fmt::format("mandrel motion: {:.2f} s for {} slots ({} IK solves, {} rewinds/re-orientations)\n",
                    d.cycle_time, d.deliveries.size(), d.ik_solves, d.notes.size());
}

std::string planToSvg(const Plan& plan) {
  const auto& det = plan.detection;
  const auto& ax = det.axis;
  const double sx = 3.0;                   // px per degree
  const double sy = 6.0;                   // px per mm
  const double len_mm = 1e3 * (ax.h_max - ax.h_min);
  const double W = 360 * sx, H = len_mm * sy, m = 50;
  const int n_joints = plan.delivery ? static_cast<int>(plan.joint_names.size()) : 0;
  auto X = [&](double theta) { return m + theta * 180 / M_PI * sx; };
  auto Y = [&](double h) { return m + 1e3 * (h - ax.h_min) * sy; };
  std::string s = fmt::format(
      "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{:.0f}\" height=\"{:.0f}\" "
      "font-family=\"sans-serif\" font-size=\"11\">\n",
      W + 2 * m, H + 2 * m + 20 + (n_joints > 0 ? 40 + n_joints * 130 : 0));
  s += fmt::format("<title>{} unrolled: theta (deg) across, h (mm) down</title>\n", plan.source.path);
  s += fmt::format("<rect x=\"{}\" y=\"{}\" width=\"{:.1f}\" height=\"{:.1f}\" fill=\"#f4f1ea\" "
                   "stroke=\"#444\"/>\n", m, m, W, H);
  s += fmt::format("<clipPath id=\"map\"><rect x=\"{}\" y=\"{}\" width=\"{:.1f}\" height=\"{:.1f}\"/></clipPath>\n",
                   m, m, W, H);
  for (int deg = 0; deg <= 360; deg += 30)
    s += fmt::format("<text x=\"{:.1f}\" y=\"{:.1f}\" text-anchor=\"middle\">{}°</text>\n",
                     X(deg * M_PI / 180), m - 8, deg);
  for (int mm = 0; mm <= static_cast<int>(len_mm); mm += 10)
    s += fmt::format("<text x=\"{:.1f}\" y=\"{:.1f}\" text-anchor=\"end\">{} mm</text>\n", m - 6,
                     Y(ax.h_min + mm * 1e-3) + 4, mm);
  for (const auto& r : det.rings) {
    std::string pts;
    double prev = -1;
    for (const auto& p : r.path_theta_h) {
      if (prev >= 0 && p.x() - prev > 0.2) {  // gap (a slot): break the line
        s += fmt::format("<polyline points=\"{}\" fill=\"none\" stroke=\"#2a6fb0\" stroke-width=\"2\"/>\n", pts);
        pts.clear();
      }
      pts += fmt::format("{:.1f},{:.1f} ", X(p.x()), Y(p.y()));
      prev = p.x();
    }
    s += fmt::format("<polyline points=\"{}\" fill=\"none\" stroke=\"#2a6fb0\" stroke-width=\"2\"/>\n", pts);
  }
  std::string seq;
  for (int id : plan.sequence) {
    const auto& sl = det.slots[id];
    const Eigen::Matrix3d R = sl.T_m_s.linear();
    const Eigen::Vector3d o = sl.T_m_s.translation();
    std::vector<Eigen::Vector2d> corners;  // (theta, h), continuous across theta = 0
    for (const auto& c : {Eigen::Vector2d(1, 1), Eigen::Vector2d(-1, 1), Eigen::Vector2d(-1, -1),
                          Eigen::Vector2d(1, -1)}) {
      const Eigen::Vector3d p = o + 0.5 * (c.x() * sl.size.x() * R.col(0) + c.y() * sl.size.y() * R.col(1));
      const mesh::Cylindrical cy = ax.toCylindrical(p);
      corners.emplace_back(sl.theta + std::remainder(cy.theta - sl.theta, 2 * M_PI), cy.h);
    }
    // A slot across theta = 0 is drawn at both edges of the map.
    for (double shift : {-2 * M_PI, 0.0, 2 * M_PI}) {
      bool visible = false;
      std::string poly;
      for (const auto& c : corners) {
        visible |= c.x() + shift >= 0 && c.x() + shift <= 2 * M_PI;
        poly += fmt::format("{:.1f},{:.1f} ", X(c.x() + shift), Y(c.y()));
      }
      if (visible)
        s += fmt::format("<polygon points=\"{}\" fill=\"{}\" stroke=\"#222\" clip-path=\"url(#map)\"/>\n", poly,
                         sl.kind == mesh::SlotKind::Peak ? "#e07b39" : "#8fbf5a");
    }
    s += fmt::format("<text x=\"{:.1f}\" y=\"{:.1f}\" text-anchor=\"middle\" font-weight=\"bold\">{}</text>\n",
                     X(sl.theta) + 12, Y(sl.h) - 4, sl.id);
    seq += fmt::format("{:.1f},{:.1f} ", X(sl.theta), Y(sl.h));
  }
  s += fmt::format("<polyline points=\"{}\" fill=\"none\" stroke=\"#999\" stroke-dasharray=\"3,3\"/>\n", seq);
  s += fmt::format("<text x=\"{}\" y=\"{:.1f}\">grooves (blue), peak slots (orange), mid slots "
                   "(green), sewing order numbered and dashed</text>\n", m, H + m + 20);
  if (plan.delivery && !plan.delivery->trajectory.t.empty()) s += jointPlots(plan, m + 90, H + 2 * m + 40, W - 90);
  s += "</svg>\n";
  return s;
}

}  // namespace stentsew::plan
