#include "exec/attempt.hpp"

namespace stentsew::exec {

namespace {
constexpr ExecFailure kFailures[] = {
    ExecFailure::None,         ExecFailure::DeliveryNotConverged, ExecFailure::TrackingLost,
    ExecFailure::NeedleNotFound, ExecFailure::NeedleOffGrip,      ExecFailure::ServoNotConverged,
    ExecFailure::Unreachable,  ExecFailure::TensionOutOfRange,    ExecFailure::DriverFault,
    ExecFailure::Interrupted};
constexpr StitchOutcome::Result kResults[] = {StitchOutcome::Result::Done, StitchOutcome::Result::Failed,
                                              StitchOutcome::Result::Skipped, StitchOutcome::Result::Aborted};
}  // namespace

const char* toString(ExecFailure f) {
  switch (f) {
    case ExecFailure::None: return "none";
    case ExecFailure::DeliveryNotConverged: return "delivery not converged";
    case ExecFailure::TrackingLost: return "tracking lost";
    case ExecFailure::NeedleNotFound: return "needle not found";
    case ExecFailure::NeedleOffGrip: return "needle off grip";
    case ExecFailure::ServoNotConverged: return "servo not converged";
    case ExecFailure::Unreachable: return "unreachable";
    case ExecFailure::TensionOutOfRange: return "tension out of range";
    case ExecFailure::DriverFault: return "driver fault";
    case ExecFailure::Interrupted: return "interrupted";
  }
  return "?";
}

std::optional<ExecFailure> parseExecFailure(const std::string& s) {
  for (ExecFailure f : kFailures)
    if (s == toString(f)) return f;
  return std::nullopt;
}

const char* toString(StitchOutcome::Result r) {
  switch (r) {
    case StitchOutcome::Result::Done: return "done";
    case StitchOutcome::Result::Failed: return "failed";
    case StitchOutcome::Result::Skipped: return "skipped";
    case StitchOutcome::Result::Aborted: return "aborted";
  }
  return "?";
}

std::optional<StitchOutcome::Result> parseStitchResult(const std::string& s) {
  for (auto r : kResults)
    if (s == toString(r)) return r;
  return std::nullopt;
}

}  // namespace stentsew::exec
