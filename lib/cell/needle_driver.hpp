#pragma once
// A motorised needle driver: open, close, and the jaw state its encoder reports. Closing
// takes a short time; state() says when the jaws are closed.
#include "cell/fault.hpp"

namespace stentsew::cell {

enum class JawState { Open, Closing, Closed, Opening };

class NeedleDriver {
 public:
  virtual ~NeedleDriver() = default;
  virtual const std::string& name() const = 0;  // "A", "B"
  virtual Status open() = 0;
  virtual Status close() = 0;
  virtual Status state(JawState& out) = 0;
};

}  // namespace stentsew::cell
