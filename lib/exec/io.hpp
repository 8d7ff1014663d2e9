#pragma once
// The run journal and the run report.
//
// Journal (`stentsew: journal/1`), append-only, written while the cell runs:
//   stentsew: journal/1
//   program: {file: A.program.yaml, sha256: <hex>}
//   stitches:
//   - {stitch: 0, slot: 3, result: done, attempts: [{...}, ...]}      one line per finished stitch
// Each stitch line is written whole and flushed to the disk (fsync) before the next stitch
// starts, so a killed run loses at most the stitch it was sewing. A last line without its
// newline (the process died while writing it) is ignored on reading, with a warning; any
// other malformed line is an error naming the file and line.
//
// Report (`stentsew: report/1`): the run's settings, totals (attempts, successes, success
// rate, per failure cause, stitch size mean / variance / sd) and one entry per stitch
// attempt (success, cause, stitch_size in m, entry/exit points in the slot frame, puncture
// error, timings, what the executor saw). Plus `report.csv` (one row per attempt) and
// `stitch_sizes.svg` (stitch size per attempt, failed ones marked, as the paper's
// Figs. 9-10). Units: m, rad, s, N.
#include <iosfwd>
#include <string>
#include <vector>

#include "exec/attempt.hpp"

namespace stentsew::exec {

struct JournalHeader {
  std::string program_file, program_sha256;
};

struct Journal {
  JournalHeader header;
  std::vector<StitchOutcome> stitches;
  std::vector<std::string> warnings;
};

// Throws InputError(file, line, problem) for a missing file, another kind or version, or a
// malformed line.
Journal readJournal(const std::string& path);

// Appends to a journal; creates it with its header when it does not exist. Throws
// InputError when the file cannot be written, or exists with another program's header.
class JournalWriter {
 public:
  JournalWriter(const std::string& path, const JournalHeader& header);
  ~JournalWriter();
  JournalWriter(const JournalWriter&) = delete;
  JournalWriter& operator=(const JournalWriter&) = delete;
  void append(const StitchOutcome& stitch);  // one line, flushed and synced

 private:
  void writeAll(const std::string& text);
  std::string path_;
  int fd_ = -1;
};

// One stitch as the single journal line (without the leading "- " and the newline).
std::string stitchLine(const StitchOutcome& stitch);

struct ReportInfo {
  std::string program_file, program_sha256, cell_file, mode, noise_file;
  unsigned seed = 0;
  bool completed = true;
  std::string status, message;  // run status: completed / aborted / interrupted
  double demonstrated_stitch_size = 0;  // m, 0 when unknown
};

struct ReportTotals {
  int attempts = 0, scored = 0, successes = 0;
  double success_rate = 0;
  std::vector<std::pair<std::string, int>> causes;  // failure cause -> count, in the paper's order
  int stitches = 0, stitches_done = 0;
  double size_mean = 0, size_variance = 0, size_sd = 0;  // m (m^2), over scored successful attempts
  int size_count = 0;
  double puncture_error_mean = 0;  // m, over scored punctures
};
ReportTotals reportTotals(const std::vector<StitchOutcome>& stitches);

std::string reportYaml(const ReportInfo& info, const std::vector<StitchOutcome>& stitches);
std::string reportCsv(const std::vector<StitchOutcome>& stitches);
std::string stitchSizesSvg(const ReportInfo& info, const std::vector<StitchOutcome>& stitches);

}  // namespace stentsew::exec
