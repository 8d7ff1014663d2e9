#include "demo/segmentation.hpp"

#include <fmt/core.h>

#include <stdexcept>

namespace stentsew::demo {

PrimitiveStatus tableStatus(int primitive) {
  switch (primitive) {
    case 1: return {true, false, 'A'};
    case 2: return {true, true, 'A'};
    case 3: return {false, true, 'B'};
    case 4: return {true, true, 'B'};
    case 5: return {true, false, 'A'};
    default: throw std::invalid_argument("tableStatus: primitive must be 1..5");
  }
}

std::vector<bool> debounce(const std::vector<double>& t, const std::vector<bool>& state,
                           double debounce_s) {
  const std::size_t n = state.size();
  if (t.size() != n) throw std::invalid_argument("debounce: t and state differ in length");
  std::vector<bool> out(n);
  if (n == 0) return out;
  const double dt_end = n > 1 ? (t[n - 1] - t[0]) / double(n - 1) : 0.0;
  // Runs of equal raw state: [begin, end). A run lasts from its first sample to the first
  // sample of the next run (the last run to one sample period past the end).
  struct Run { std::size_t begin, end; bool state; double duration; };
  std::vector<Run> runs;
  for (std::size_t i = 0; i < n;) {
    std::size_t j = i + 1;
    while (j < n && state[j] == state[i]) ++j;
    const double d = (j < n ? t[j] : t[n - 1] + dt_end) - t[i];
    runs.push_back({i, j, state[i], d});
    i = j;
  }
  // The initial state is that of the first run long enough to count (the raw first state
  // when none is).
  const double eps = 1e-9;  // time stamps are sums of frame periods
  bool current = state[0];
  for (const Run& r : runs)
    if (r.duration >= debounce_s - eps) { current = r.state; break; }
  for (const Run& r : runs) {
    if (r.state != current && r.duration >= debounce_s - eps) current = r.state;
    for (std::size_t i = r.begin; i < r.end; ++i) out[i] = current;
  }
  return out;
}

namespace {

struct Event {
  std::size_t sample;
  char jaw;     // 'A' or 'B'
  bool closes;
};

std::string describe(const Event& e) {
  return fmt::format("{} {}", e.jaw, e.closes ? "closes" : "opens");
}

SegmentationResult failure(std::size_t sample, std::string message) {
  SegmentationResult r;
  r.ok = false;
  r.sample = sample;
  r.message = std::move(message);
  return r;
}

}  // namespace

SegmentationResult segmentTrial(const Trial& trial, const SegmentationOptions& options) {
  const std::size_t n = trial.size();
  if (trial.jaw_A.size() != n || trial.jaw_B.size() != n || trial.holder.size() != n)
    throw std::invalid_argument("segmentTrial: trial columns differ in length");
  if (n == 0) return failure(0, "no samples");
  const std::vector<bool> A = debounce(trial.t, trial.jaw_A, options.debounce_s);
  const std::vector<bool> B = debounce(trial.t, trial.jaw_B, options.debounce_s);

  const PrimitiveStatus first = tableStatus(1);
  if (A[0] != first.jaw_A || B[0] != first.jaw_B)
    return failure(0, fmt::format("the cycle must start as primitive 1 (A closed, B open), "
                                  "found A {}, B {}",
                                  A[0] ? "closed" : "open", B[0] ? "closed" : "open"));

  std::vector<Event> events;
  for (std::size_t i = 1; i < n; ++i) {
    if (A[i] != A[i - 1]) events.push_back({i, 'A', A[i]});
    if (B[i] != B[i - 1]) events.push_back({i, 'B', B[i]});
  }
  const Event expected[4] = {{0, 'B', true}, {0, 'A', false}, {0, 'A', true}, {0, 'B', false}};
  std::vector<std::size_t> starts{0};
  for (std::size_t k = 0; k < events.size(); ++k) {
    const Event& e = events[k];
    if (k >= 4)
      return failure(e.sample, fmt::format("{} after the end of the cycle (primitive 5 ends "
                                           "with the trial)", describe(e)));
    if (e.jaw != expected[k].jaw || e.closes != expected[k].closes)
      return failure(e.sample, fmt::format("{} during primitive {}: expected {} (Table I)",
                                           describe(e), k + 1, describe(expected[k])));
    if (e.sample == starts.back())
      return failure(e.sample, fmt::format("primitive {} is missing: {} at the same sample "
                                           "as the previous event", k + 1, describe(e)));
    starts.push_back(e.sample);
  }
  if (events.size() < 4)
    return failure(n - 1, fmt::format("primitive {} is missing: the trial ends before {}",
                                      events.size() + 2, describe(expected[events.size()])));
  starts.push_back(n);

  SegmentationResult r;
  for (int p = 1; p <= 5; ++p) {
    const Segment s{p, starts[p - 1], starts[p]};
    if (s.end - s.begin < options.min_samples)
      return failure(s.begin, fmt::format("primitive {} is missing: only {} samples (at least "
                                          "{} needed)", p, s.end - s.begin, options.min_samples));
    r.segments.push_back(s);
  }
  // Holder consistency, allowing a tolerance around the handovers.
  for (const Segment& s : r.segments) {
    const char want = tableStatus(s.primitive).holder;
    for (std::size_t i = s.begin; i < s.end; ++i) {
      const char h = trial.holder[i];
      if (h == want) continue;
      const double tol = options.holder_tolerance_s + 1e-9;
      const bool near_start = s.begin > 0 && trial.t[i] - trial.t[s.begin] <= tol;
      const bool near_end = s.end < n && trial.t[s.end] - trial.t[i] <= tol;
      if ((near_start || near_end) && (h == 'A' || h == 'B')) continue;
      return failure(i, fmt::format("holder {} during primitive {}: Table I has the needle with {}",
                                    h, s.primitive, want));
    }
  }
  r.ok = true;
  return r;
}

}  // namespace stentsew::demo
