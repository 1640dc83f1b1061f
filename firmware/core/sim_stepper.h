// A simulated stepper for the host: AccelStepper-style trapezoidal motion towards the target
// (maximum speed and acceleration), integer step positions, and a hall sensor at a fixed angle.
#pragma once
#include <math.h>

#include "fb_core.h"

namespace fb {

class SimStepper : public Stepper {
 public:
  explicit SimStepper(double steps_per_rev = 10000.0, double hall_steps = 1234.0)
      : rev_(steps_per_rev), hall_(hall_steps) {}
  void move_to(int32_t steps) override { target_ = steps; }
  int32_t position() const override { return int32_t(lround(pos_)); }
  void set_position(int32_t steps) override {
    offset_ += pos_ - steps;  // the magnet stays where it is in the world
    pos_ = steps;
    v_ = 0.0;
  }
  void set_limits(float max_steps_s, float accel_steps_s2) override {
    vmax_ = max_steps_s, acc_ = accel_steps_s2;
  }
  void run_for(float dt) override {
    const int sub = 20;  // substeps of the trapezoid per call
    const double h = double(dt) / sub;
    for (int i = 0; i < sub; ++i) {
      const double d = target_ - pos_;
      // v → towards the speed that can still stop at the target: v* = sign(d)·√(2 a |d|)
      const double v_stop = (d > 0 ? 1.0 : -1.0) * sqrt(2.0 * acc_ * fabs(d));
      double v_want = fabs(v_stop) < vmax_ ? v_stop : (d > 0 ? vmax_ : -vmax_);
      if (fabs(d) < 0.5) v_want = 0.0;
      const double dv = v_want - v_;
      const double max_dv = acc_ * h;
      v_ += dv > max_dv ? max_dv : (dv < -max_dv ? -max_dv : dv);
      pos_ += v_ * h;  // x ← x + v·h
      if (fabs(target_ - pos_) < 0.5 && fabs(v_) < acc_ * h * 2) pos_ = target_, v_ = 0.0;
    }
  }
  bool hall() const override {
    const double world = pos_ + offset_;
    const double a = fmod(fmod(world - hall_, rev_) + rev_, rev_);
    return a < rev_ / 360.0 || a > rev_ - rev_ / 360.0;  // within ±1° of the magnet
  }
  double velocity() const { return v_; }

 private:
  double rev_, hall_, offset_ = 0.0;
  double pos_ = 0.0, v_ = 0.0;
  double vmax_ = 5000.0, acc_ = 20000.0;
  int32_t target_ = 0;
};

}  // namespace fb
