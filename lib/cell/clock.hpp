#pragma once
// The cell's time base, in seconds on a monotonic clock. The executor paces its control
// loop with sleepUntil(); a simulated cell advances its simulation there, a real cell
// sleeps. Every timestamp a driver reports is on this clock.
namespace stentsew::cell {

class Clock {
 public:
  virtual ~Clock() = default;
  virtual double now() const = 0;           // s
  virtual void sleepUntil(double t) = 0;    // returns at once when t <= now()
};

}  // namespace stentsew::cell
