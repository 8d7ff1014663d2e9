#pragma once
// What a driver reports when a command or a reading fails. Drivers never throw for
// expected hardware trouble (a timeout, a refused command, a dropped frame): they return
// a Status, and the executor decides (retry, recover, abort).
#include <string>

namespace stentsew::cell {

enum class FaultKind {
  None,
  Timeout,          // no answer (state, frame, reading) within the driver's deadline
  Refused,          // the device rejected the command (out of limits, not ready, busy)
  LostFrame,        // the camera dropped one or more frames (sequence gap)
  Communication,    // the link to the device failed
  ProtectiveStop,   // the device stopped itself (collision, force or limit monitoring)
};

const char* toString(FaultKind kind);

struct Status {
  FaultKind fault = FaultKind::None;
  std::string device;   // e.g. "arm A", "needle driver B", "camera"
  std::string message;  // human-readable detail from the driver
  bool ok() const { return fault == FaultKind::None; }
  static Status success() { return {}; }
  static Status failure(FaultKind kind, std::string device, std::string message) {
    return {kind, std::move(device), std::move(message)};
  }
};

}  // namespace stentsew::cell
