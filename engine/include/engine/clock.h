// Clock: the engine's only view of time, injected so that tests can swap it.
//
// Contract: NowSeconds() is monotonic and only differences are meaningful. SteadyClock() is the
// process's steady clock; engine results never depend on it except for reported timings.
#pragma once

namespace furrow {

class Clock {
 public:
  virtual ~Clock() = default;
  virtual double NowSeconds() const = 0;
};

const Clock& SteadyClock();

}  // namespace furrow
