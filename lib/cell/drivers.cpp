#include "cell/drivers.hpp"

#include <stdexcept>
#include <string>

namespace stentsew::cell {

const char* toString(FaultKind kind) {
  switch (kind) {
    case FaultKind::None: return "none";
    case FaultKind::Timeout: return "timeout";
    case FaultKind::Refused: return "refused";
    case FaultKind::LostFrame: return "lost frame";
    case FaultKind::Communication: return "communication";
    case FaultKind::ProtectiveStop: return "protective stop";
  }
  return "unknown";
}

std::size_t Drivers::index(char name, std::size_t n) {
  const std::size_t i = static_cast<std::size_t>(name - 'A');
  if (name < 'A' || i >= n) throw std::invalid_argument(std::string("no such device: ") + name);
  return i;
}

}  // namespace stentsew::cell
