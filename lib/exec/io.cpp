#include "exec/io.hpp"

#include <fcntl.h>
#include <fmt/core.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "geom/error.hpp"
#include "geom/yaml_io.hpp"

namespace stentsew::exec {

namespace {

using geom::YamlView;

void emitVec3(YAML::Emitter& out, const Eigen::Vector3d& v) {
  out << YAML::Flow << YAML::BeginSeq << v.x() << v.y() << v.z() << YAML::EndSeq;
}

std::string oneLine(std::string s) {
  std::replace(s.begin(), s.end(), '\n', ' ');
  return s;
}

void emitAttempt(YAML::Emitter& out, const AttemptRecord& r) {
  out << YAML::Flow << YAML::BeginMap;
  out << YAML::Key << "stitch" << YAML::Value << r.stitch;
  out << YAML::Key << "slot" << YAML::Value << r.slot;
  out << YAML::Key << "attempt" << YAML::Value << r.attempt;
  out << YAML::Key << "completed" << YAML::Value << r.completed;
  out << YAML::Key << "exec_failure" << YAML::Value << toString(r.failure);
  out << YAML::Key << "message" << YAML::Value << YAML::DoubleQuoted << oneLine(r.message);
  out << YAML::Key << "t_begin" << YAML::Value << r.t_begin;
  out << YAML::Key << "t_end" << YAML::Value << r.t_end;
  out << YAML::Key << "delivery_error" << YAML::Value << YAML::Flow << YAML::BeginSeq << r.delivery_position_error
      << r.delivery_rotation_error << YAML::EndSeq;
  out << YAML::Key << "grips" << YAML::Value << YAML::Flow << YAML::BeginSeq;
  for (const GripRecord& g : r.grips) {
    out << YAML::Flow << YAML::BeginMap;
    out << YAML::Key << "after_primitive" << YAML::Value << g.after_primitive;
    out << YAML::Key << "driver" << YAML::Value << std::string(1, g.driver);
    out << YAML::Key << "found" << YAML::Value << g.found;
    out << YAML::Key << "offset" << YAML::Value << YAML::Flow << YAML::BeginSeq << g.tx << g.rx << g.ry << g.rz
        << YAML::EndSeq;
    out << YAML::Key << "deviation" << YAML::Value << YAML::Flow << YAML::BeginSeq << g.deviation_position
        << g.deviation_rotation << YAML::EndSeq;
    out << YAML::Key << "score" << YAML::Value << g.score;
    out << YAML::EndMap;
  }
  out << YAML::EndSeq;
  out << YAML::Key << "servo_error" << YAML::Value << YAML::Flow << YAML::BeginSeq;
  for (double e : r.servo_position_error) out << e;
  out << YAML::EndSeq;
  out << YAML::Key << "tension" << YAML::Value << YAML::Flow << YAML::BeginSeq << r.tension_force << r.tension_travel
      << YAML::EndSeq;
  if (r.score) {
    const AttemptScore& s = *r.score;
    out << YAML::Key << "success" << YAML::Value << s.success;
    out << YAML::Key << "cause" << YAML::Value << s.cause;
    out << YAML::Key << "detail" << YAML::Value << YAML::DoubleQuoted << oneLine(s.detail);
    out << YAML::Key << "punctured" << YAML::Value << s.punctured;
    out << YAML::Key << "stitch_size" << YAML::Value << s.stitch_size;
    out << YAML::Key << "entry_s" << YAML::Value;
    emitVec3(out, s.entry_s);
    out << YAML::Key << "exit_s" << YAML::Value;
    emitVec3(out, s.exit_s);
    out << YAML::Key << "puncture_error" << YAML::Value << s.puncture_error;
    out << YAML::Key << "wire_clearance" << YAML::Value << (std::isfinite(s.wire_clearance) ? s.wire_clearance : -1.0);
    out << YAML::Key << "straddles" << YAML::Value << s.straddles;
    out << YAML::Key << "touches" << YAML::Value << s.touches;
    out << YAML::Key << "entangled" << YAML::Value << s.entangled;
  }
  out << YAML::EndMap;
}

Eigen::Vector3d vec3(const YamlView& v) {
  const Eigen::VectorXd x = v.asVector(3);
  return {x[0], x[1], x[2]};
}

AttemptRecord parseAttempt(const YamlView& v) {
  AttemptRecord r;
  r.stitch = v["stitch"].asInt(0, 1 << 30);
  r.slot = v["slot"].asInt(0, 1 << 30);
  r.attempt = v["attempt"].asInt(0, 1000);
  r.completed = v["completed"].asBool();
  const std::string f = v["exec_failure"].asString();
  const auto pf = parseExecFailure(f);
  if (!pf) v["exec_failure"].fail("unknown executor failure '" + f + "'");
  r.failure = *pf;
  r.message = v["message"].asString();
  r.t_begin = v["t_begin"].asDouble();
  r.t_end = v["t_end"].asDouble();
  const Eigen::VectorXd de = v["delivery_error"].asVector(2);
  r.delivery_position_error = de[0];
  r.delivery_rotation_error = de[1];
  const YamlView grips = v["grips"];
  for (std::size_t i = 0; i < grips.size(); ++i) {
    const YamlView g = grips.at(i);
    GripRecord gr;
    gr.after_primitive = g["after_primitive"].asInt(0, 5);
    const std::string d = g["driver"].asString();
    if (d != "A" && d != "B") g["driver"].fail("expected A or B");
    gr.driver = d[0];
    gr.found = g["found"].asBool();
    const Eigen::VectorXd o = g["offset"].asVector(4);
    gr.tx = o[0], gr.rx = o[1], gr.ry = o[2], gr.rz = o[3];
    const Eigen::VectorXd dv = g["deviation"].asVector(2);
    gr.deviation_position = dv[0], gr.deviation_rotation = dv[1];
    gr.score = g["score"].asDouble();
    r.grips.push_back(gr);
  }
  const Eigen::VectorXd se = v["servo_error"].asVector();
  r.servo_position_error.assign(se.data(), se.data() + se.size());
  const Eigen::VectorXd te = v["tension"].asVector(2);
  r.tension_force = te[0], r.tension_travel = te[1];
  if (v.has("success")) {
    AttemptScore s;
    s.success = v["success"].asBool();
    s.cause = v["cause"].asString();
    s.detail = v["detail"].asString();
    s.punctured = v["punctured"].asBool();
    s.stitch_size = v["stitch_size"].asDouble();
    s.entry_s = vec3(v["entry_s"]);
    s.exit_s = vec3(v["exit_s"]);
    s.puncture_error = v["puncture_error"].asDouble();
    s.wire_clearance = v["wire_clearance"].asDouble();
    s.straddles = v["straddles"].asBool();
    s.touches = v["touches"].asBool();
    s.entangled = v["entangled"].asBool();
    r.score = s;
  }
  return r;
}

void emitStitch(YAML::Emitter& out, const StitchOutcome& s) {
  out << YAML::Flow << YAML::BeginMap;
  out << YAML::Key << "stitch" << YAML::Value << s.stitch;
  out << YAML::Key << "slot" << YAML::Value << s.slot;
  out << YAML::Key << "result" << YAML::Value << toString(s.result);
  out << YAML::Key << "attempts" << YAML::Value << YAML::Flow << YAML::BeginSeq;
  for (const auto& a : s.attempts) emitAttempt(out, a);
  out << YAML::EndSeq << YAML::EndMap;
}

StitchOutcome parseStitch(const YamlView& v) {
  v.allowKeys({"stitch", "slot", "result", "attempts"});
  StitchOutcome s;
  s.stitch = v["stitch"].asInt(0, 1 << 30);
  s.slot = v["slot"].asInt(0, 1 << 30);
  const std::string r = v["result"].asString();
  const auto pr = parseStitchResult(r);
  if (!pr) v["result"].fail("unknown stitch result '" + r + "' (expected done, failed, skipped or aborted)");
  s.result = *pr;
  const YamlView a = v["attempts"];
  for (std::size_t i = 0; i < a.size(); ++i) s.attempts.push_back(parseAttempt(a.at(i)));
  if (s.attempts.empty()) a.fail("a finished stitch has at least one attempt");
  return s;
}

const char* kHeaderLine = "stentsew: journal/1";

std::string headerText(const JournalHeader& h) {
  YAML::Emitter out;
  out << YAML::Flow << YAML::BeginMap << YAML::Key << "file" << YAML::Value << YAML::DoubleQuoted << h.program_file
      << YAML::Key << "sha256" << YAML::Value << h.program_sha256 << YAML::EndMap;
  return std::string(kHeaderLine) + "\nprogram: " + out.c_str() + "\nstitches:\n";
}

}  // namespace

std::string stitchLine(const StitchOutcome& stitch) {
  YAML::Emitter out;
  out.SetDoublePrecision(9);
  emitStitch(out, stitch);
  return oneLine(out.c_str());
}

Journal readJournal(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "", "cannot read the journal");
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  Journal j;
  std::vector<std::string> lines;
  {
    std::size_t pos = 0;
    while (pos < text.size()) {
      const std::size_t nl = text.find('\n', pos);
      if (nl == std::string::npos) {
        j.warnings.push_back(fmt::format("{}: line {}: incomplete last line ignored (the run was killed while writing it)",
                                         path, lines.size() + 1));
        break;
      }
      lines.push_back(text.substr(pos, nl - pos));
      pos = nl + 1;
    }
  }
  if (lines.empty() || lines[0].rfind("stentsew:", 0) != 0)
    throw InputError(path, "line 1", "not a stentsew journal (expected 'stentsew: journal/1')");
  if (lines[0] != kHeaderLine) {
    // Let the shared header check produce its message (other kind, newer version).
    const YamlView top(geom::parseYamlText(lines[0], path), path);
    top.requireHeader("journal", 1);
  }
  if (lines.size() < 3 || lines[1].rfind("program: ", 0) != 0 || lines[2] != "stitches:")
    throw InputError(path, "lines 2-3", "expected 'program: {file, sha256}' and 'stitches:'");
  {
    const YamlView p(geom::parseYamlText(lines[1].substr(9), path), path, "program (line 2)");
    j.header.program_file = p["file"].asString();
    j.header.program_sha256 = p["sha256"].asString();
  }
  for (std::size_t i = 3; i < lines.size(); ++i) {
    const std::string where = fmt::format("line {}", i + 1);
    if (lines[i].rfind("- ", 0) != 0) throw InputError(path, where, "expected '- {stitch ...}'");
    try {
      const YamlView v(geom::parseYamlText(lines[i].substr(2), path), path, where);
      j.stitches.push_back(parseStitch(v));
    } catch (const InputError& e) {
      throw InputError(path, where, e.what());
    }
  }
  return j;
}

JournalWriter::JournalWriter(const std::string& path, const JournalHeader& header) : path_(path) {
  const bool exists = std::filesystem::exists(path);
  if (exists) {
    const Journal j = readJournal(path);
    if (j.header.program_sha256 != header.program_sha256)
      throw InputError(path, "program", fmt::format("the journal is of another program (sha256 {}, not {})",
                                                    j.header.program_sha256, header.program_sha256));
  }
  fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (fd_ < 0) throw InputError(path, "", std::string("cannot open the journal for writing: ") + std::strerror(errno));
  if (!exists) writeAll(headerText(header));
}

JournalWriter::~JournalWriter() {
  if (fd_ >= 0) ::close(fd_);
}

void JournalWriter::writeAll(const std::string& text) {
  std::size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::write(fd_, text.data() + done, text.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      throw InputError(path_, "", std::string("cannot write the journal: ") + std::strerror(errno));
    }
    done += static_cast<std::size_t>(n);
  }
  if (::fsync(fd_) != 0) throw InputError(path_, "", std::string("cannot sync the journal: ") + std::strerror(errno));
}

void JournalWriter::append(const StitchOutcome& stitch) { writeAll("- " + stitchLine(stitch) + "\n"); }

// ---------------------------------------------------------------------------- report

ReportTotals reportTotals(const std::vector<StitchOutcome>& stitches) {
  ReportTotals t;
  std::map<std::string, int> causes;
  double sum = 0, sum2 = 0, pe = 0;
  int npe = 0;
  for (const StitchOutcome& s : stitches) {
    ++t.stitches;
    t.stitches_done += s.result == StitchOutcome::Result::Done;
    for (const AttemptRecord& a : s.attempts) {
      ++t.attempts;
      const bool ok = a.success();
      t.successes += ok;
      if (a.score) {
        ++t.scored;
        if (!a.score->success) ++causes[a.score->cause];
        if (a.score->success) {
          sum += a.score->stitch_size;
          sum2 += a.score->stitch_size * a.score->stitch_size;
          ++t.size_count;
        }
        if (a.score->punctured) pe += a.score->puncture_error, ++npe;
      } else if (!ok) {
        ++causes[std::string("executor: ") + toString(a.failure)];
      }
    }
  }
  t.success_rate = t.attempts ? static_cast<double>(t.successes) / t.attempts : 0;
  if (t.size_count) {
    t.size_mean = sum / t.size_count;
    t.size_variance = t.size_count > 1 ? (sum2 - t.size_count * t.size_mean * t.size_mean) / (t.size_count - 1) : 0;
    t.size_variance = std::max(0.0, t.size_variance);
    t.size_sd = std::sqrt(t.size_variance);
  }
  t.puncture_error_mean = npe ? pe / npe : 0;
  const char* order[] = {"needle handling", "stitch-stent missing", "needle-stent touching", "needle-thread entangling"};
  for (const char* c : order) {
    t.causes.emplace_back(c, causes.count(c) ? causes[c] : 0);
    causes.erase(c);
  }
  for (const auto& [c, n] : causes) t.causes.emplace_back(c, n);
  return t;
}

std::string reportYaml(const ReportInfo& info, const std::vector<StitchOutcome>& stitches) {
  const ReportTotals t = reportTotals(stitches);
  YAML::Emitter out;
  out.SetDoublePrecision(9);
  out << YAML::BeginMap;
  geom::emitHeader(out, "report", 1);
  out << YAML::Key << "units" << YAML::Value << "m, rad, s, N; points in the slot frame s_i";
  out << YAML::Key << "program" << YAML::Value << YAML::Flow << YAML::BeginMap << YAML::Key << "file" << YAML::Value
      << info.program_file << YAML::Key << "sha256" << YAML::Value << info.program_sha256 << YAML::EndMap;
  out << YAML::Key << "cell" << YAML::Value << info.cell_file;
  out << YAML::Key << "mode" << YAML::Value << info.mode;
  out << YAML::Key << "seed" << YAML::Value << info.seed;
  if (!info.noise_file.empty()) out << YAML::Key << "noise" << YAML::Value << info.noise_file;
  out << YAML::Key << "status" << YAML::Value << info.status;
  if (!info.message.empty()) out << YAML::Key << "message" << YAML::Value << info.message;
  out << YAML::Key << "totals" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "stitches" << YAML::Value << t.stitches;
  out << YAML::Key << "stitches_done" << YAML::Value << t.stitches_done;
  out << YAML::Key << "attempts" << YAML::Value << t.attempts;
  out << YAML::Key << "scored" << YAML::Value << t.scored;
  out << YAML::Key << "successes" << YAML::Value << t.successes;
  out << YAML::Key << "success_rate" << YAML::Value << t.success_rate;
  out << YAML::Key << "failures" << YAML::Value << YAML::BeginMap;
  for (const auto& [c, n] : t.causes) out << YAML::Key << c << YAML::Value << n;
  out << YAML::EndMap;
  out << YAML::Key << "stitch_size" << YAML::Value << YAML::Flow << YAML::BeginMap << YAML::Key << "count"
      << YAML::Value << t.size_count << YAML::Key << "mean" << YAML::Value << t.size_mean << YAML::Key << "variance"
      << YAML::Value << t.size_variance << YAML::Key << "sd" << YAML::Value << t.size_sd << YAML::EndMap;
  if (info.demonstrated_stitch_size > 0)
    out << YAML::Key << "demonstrated_stitch_size" << YAML::Value << info.demonstrated_stitch_size;
  out << YAML::Key << "puncture_error_mean" << YAML::Value << t.puncture_error_mean;
  out << YAML::EndMap;
  out << YAML::Key << "attempts" << YAML::Value << YAML::BeginSeq;
  for (const StitchOutcome& s : stitches)
    for (const AttemptRecord& a : s.attempts) {
      emitAttempt(out, a);
    }
  out << YAML::EndSeq;
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

std::string reportCsv(const std::vector<StitchOutcome>& stitches) {
  std::string csv =
      "stitch,slot,attempt,success,cause,exec_failure,stitch_size,entry_x,entry_y,exit_x,exit_y,puncture_error,"
      "wire_clearance,delivery_error,t_begin,t_end\n";
  for (const StitchOutcome& s : stitches)
    for (const AttemptRecord& a : s.attempts) {
      const AttemptScore sc = a.score.value_or(AttemptScore{});
      csv += fmt::format("{},{},{},{},{},{},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},{:.4f},{:.4f}\n",
                         a.stitch, a.slot, a.attempt, a.success() ? 1 : 0,
                         a.score ? sc.cause : std::string(a.completed ? "none" : "unscored"), toString(a.failure),
                         sc.stitch_size, sc.entry_s.x(), sc.entry_s.y(), sc.exit_s.x(), sc.exit_s.y(),
                         sc.puncture_error, sc.wire_clearance, a.delivery_position_error, a.t_begin, a.t_end);
    }
  return csv;
}

std::string stitchSizesSvg(const ReportInfo& info, const std::vector<StitchOutcome>& stitches) {
  std::vector<const AttemptRecord*> all;
  for (const auto& s : stitches)
    for (const auto& a : s.attempts) all.push_back(&a);
  const double W = 720, H = 360, L = 60, R = 20, T = 40, B = 50;
  double ymax = 6e-3;
  for (const auto* a : all)
    if (a->score) ymax = std::max(ymax, 1.1 * a->score->stitch_size);
  const double n = std::max<std::size_t>(all.size(), 1);
  auto X = [&](double i) { return L + (W - L - R) * (i + 0.5) / n; };
  auto Y = [&](double v) { return H - B - (H - T - B) * v / ymax; };
  std::string svg = fmt::format(
      "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{}\" height=\"{}\" font-family=\"sans-serif\" "
      "font-size=\"12\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n",
      W, H);
  svg += fmt::format("<text x=\"{}\" y=\"20\" text-anchor=\"middle\">Stitch size per attempt ({}, mode {}, seed {})</text>\n",
                     W / 2, info.program_file, info.mode, info.seed);
  svg += fmt::format("<line x1=\"{0}\" y1=\"{1}\" x2=\"{2}\" y2=\"{1}\" stroke=\"black\"/>\n", L, H - B, W - R);
  svg += fmt::format("<line x1=\"{0}\" y1=\"{1}\" x2=\"{0}\" y2=\"{2}\" stroke=\"black\"/>\n", L, H - B, T);
  for (double mm = 0; mm <= ymax * 1e3 + 1e-9; mm += 1) {
    svg += fmt::format("<line x1=\"{0}\" y1=\"{2}\" x2=\"{1}\" y2=\"{2}\" stroke=\"#ddd\"/>\n", L, W - R, Y(mm * 1e-3));
    svg += fmt::format("<text x=\"{}\" y=\"{}\" text-anchor=\"end\">{:.0f}</text>\n", L - 6, Y(mm * 1e-3) + 4, mm);
  }
  svg += fmt::format("<text x=\"16\" y=\"{}\" transform=\"rotate(-90 16 {})\" text-anchor=\"middle\">stitch size (mm)</text>\n",
                     (H - B + T) / 2, (H - B + T) / 2);
  svg += fmt::format("<text x=\"{}\" y=\"{}\" text-anchor=\"middle\">attempt (in sewing order)</text>\n", (L + W - R) / 2,
                     H - 12);
  if (info.demonstrated_stitch_size > 0)
    svg += fmt::format("<line x1=\"{0}\" y1=\"{2}\" x2=\"{1}\" y2=\"{2}\" stroke=\"#2a7\" stroke-dasharray=\"6 4\"/>"
                       "<text x=\"{1}\" y=\"{3}\" text-anchor=\"end\" fill=\"#2a7\">demonstrated {4:.2f} mm</text>\n",
                       L, W - R, Y(info.demonstrated_stitch_size), Y(info.demonstrated_stitch_size) - 4,
                       1e3 * info.demonstrated_stitch_size);
  for (std::size_t i = 0; i < all.size(); ++i) {
    const AttemptRecord& a = *all[i];
    const double v = a.score ? a.score->stitch_size : 0;
    if (a.success())
      svg += fmt::format("<circle cx=\"{:.1f}\" cy=\"{:.1f}\" r=\"4\" fill=\"#1f77b4\"><title>stitch {} slot {} attempt {}: "
                         "{:.2f} mm</title></circle>\n",
                         X(i), Y(v), a.stitch, a.slot, a.attempt, 1e3 * v);
    else
      svg += fmt::format("<g stroke=\"#d62728\" stroke-width=\"2\"><line x1=\"{0:.1f}\" y1=\"{1:.1f}\" x2=\"{2:.1f}\" "
                         "y2=\"{3:.1f}\"/><line x1=\"{0:.1f}\" y1=\"{3:.1f}\" x2=\"{2:.1f}\" y2=\"{1:.1f}\"/><title>stitch {4} "
                         "slot {5} attempt {6}: failed ({7})</title></g>\n",
                         X(i) - 4, Y(v) - 4, X(i) + 4, Y(v) + 4, a.stitch, a.slot, a.attempt,
                         a.score ? a.score->cause : toString(a.failure));
  }
  svg += fmt::format("<circle cx=\"{}\" cy=\"{}\" r=\"4\" fill=\"#1f77b4\"/><text x=\"{}\" y=\"{}\">success</text>\n",
                     W - 170, T + 4, W - 160, T + 8);
  svg += fmt::format("<g stroke=\"#d62728\" stroke-width=\"2\"><line x1=\"{0}\" y1=\"{1}\" x2=\"{2}\" y2=\"{3}\"/><line "
                     "x1=\"{0}\" y1=\"{3}\" x2=\"{2}\" y2=\"{1}\"/></g><text x=\"{4}\" y=\"{5}\">failed</text>\n",
                     W - 94, T, W - 86, T + 8, W - 80, T + 8);
  svg += "</svg>\n";
  return svg;
}

}  // namespace stentsew::exec
