// A simulated stage for the host: it steps at the speed the core sets (AccelStepper's setSpeed
// and runSpeed on the board), counts whole steps, and has a hall sensor at a fixed angle.
#pragma once
#include <math.h>

#include "board.h"

namespace fb {

class SimStepper : public Stepper {
 public:
  explicit SimStepper(double steps_per_rev = 10000.0, double hall_steps = 1234.0)
      : rev_(steps_per_rev), hall_(hall_steps) {}
  int32_t position() const override { return int32_t(floor(pos_ + 0.5)); }
  void set_position(int32_t steps) override {
    offset_ += pos_ - steps;  // the magnet stays where it is in the world
    pos_ = steps;
    v_ = 0.0;
  }
  void run_speed(float steps_s) override { v_ = steps_s; }
  void run_for(float dt) override { pos_ += v_ * double(dt); }  // x ← x + v·dt
  bool hall() const override {
    const double world = pos_ + offset_;
    const double a = fmod(fmod(world - hall_, rev_) + rev_, rev_);
    return a < rev_ / 360.0 || a > rev_ - rev_ / 360.0;  // within ±1° of the magnet
  }
  double velocity() const { return v_; }

 private:
  double rev_, hall_, offset_ = 0.0;
  double pos_ = 0.0, v_ = 0.0;
};

}  // namespace fb
