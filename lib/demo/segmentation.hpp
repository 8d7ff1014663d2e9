#pragma once
// Segmentation of a stitch cycle into the five motion primitives of the paper's Table I
// by the needle drivers' jaw events (debounced):
//
//   primitive  steps (Fig. 4)  driver A  driver B  needle   starts when
//   1          a, b            closed    open      with A   the cycle starts (sample 0)
//   2          c               closed    closed    with A   B closes
//   3          d, e            open      closed    with B   A opens
//   4          f               closed    closed    with B   A closes
//   5          a               closed    open      with A   B opens; ends with the cycle
//
// One trial holds one cycle: P5 ends at the trial's last sample. Debouncing: a change of a
// jaw's state counts only when the new state persists for at least debounce_s (from the
// first sample of the new state to the first sample of the next change, or the end of the
// trial); shorter flips are glitches and are removed. The event time is the first sample
// of the persisting new state.
#include <array>
#include <cstddef>
#include <string>
#include <vector>

#include "demo/demonstration.hpp"

namespace stentsew::demo {

struct Segment {
  int primitive = 0;                    // 1..5
  std::size_t begin = 0, end = 0;       // samples [begin, end)
};

struct SegmentationOptions {
  double debounce_s = 0.15;   // s
  std::size_t min_samples = 3;  // a primitive with fewer samples counts as missing
  // Holder samples may disagree with Table I within this time of a segment boundary
  // (the handover instant is not sharper than the jaw events). s.
  double holder_tolerance_s = 0.15;
};

struct SegmentationResult {
  bool ok = false;
  std::string message;           // when !ok: what is wrong
  std::size_t sample = 0;        // when !ok: the first offending sample (CSV line sample + 2)
  std::vector<Segment> segments; // the five primitives in order when ok
};

// Table I's statuses of a primitive (1..5).
struct PrimitiveStatus {
  bool jaw_A = false, jaw_B = false;  // true = closed
  char holder = 'A';
};
PrimitiveStatus tableStatus(int primitive);

// The debounced state sequence (see the header comment). Precondition: t and state of
// equal length, t strictly increasing.
std::vector<bool> debounce(const std::vector<double>& t, const std::vector<bool>& state,
                           double debounce_s);

// Debounces both jaws, finds the four events in the order B closes, A opens, A closes,
// B opens, and checks the initial state and the holder column against Table I.
// A wrong initial state, an event out of order, a missing or too-short primitive, an extra
// event or a holder inconsistent with the table is reported in the result (ok = false).
SegmentationResult segmentTrial(const Trial& trial, const SegmentationOptions& options);

}  // namespace stentsew::demo
