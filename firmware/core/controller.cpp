// The controller: boot, the byte entry, the tick (see controller.h). Commands: commands.cpp.
#include "controller.h"

#include <math.h>
#include <string.h>

namespace fb {

Controller::Controller(Stepper* stepper, Flash* flash) : stepper_(stepper), flash_(flash) {}

void Controller::boot() {
  store_.load(flash_);
  if (store_.damaged()) count(errors_);  // once, at boot
  last_limited_ = stepper_->position();
  activate_shaper();
  follower_ = Follower();
  stepper_->run_speed(0.0f);
  state_ = State::kStopped;
}

void Controller::activate_shaper() {
  router_.set(store_.taps(), store_.class_sizes(), store_.classes(), store_.edges(),
              float(last_limited_));
}

size_t Controller::feed(char c, char* out, size_t cap) {
  const LineReader::Event e = reader_.push(c);
  if (e == LineReader::Event::kNone || e == LineReader::Event::kEmpty || cap < 2) return 0;
  if (e == LineReader::Event::kTooLong) {
    refused(Err::kTooLong, "-", "line longer than the limit", out, cap - 1);
  } else {
    handle_line(reader_.line(), reader_.size(), out, cap - 1);  // room for the '\n'
  }
  size_t n = strnlen(out, cap - 1);
  if (n == 0) return 0;
  out[n++] = '\n';
  out[n] = '\0';
  return n;
}

void Controller::reset_link() { reader_.reset(); }

void Controller::note_dropped(size_t n) { count(dropped_, n); }

void Controller::tick(float dt) {
  const float accel = to_steps(accel_deg_s2_);
  if (state_ == State::kHoming) tick_homing(dt, accel);
  else tick_motion(dt, accel);
  rebase();
}

void Controller::tick_homing(float dt, float accel) {
  // turn towards negative angles at the homing speed until the hall sensor fires
  const double goal = homing_start_ - 1.2 * units_.steps_per_rev();
  stepper_->run_speed(follower_.next(goal, stepper_->position(), goal, dt,
                                     to_steps(homing_deg_s_), accel));
  stepper_->run_for(dt);
  const double travel = fabs(double(homing_start_ - stepper_->position()));
  if (stepper_->hall()) {
    stepper_->set_position(0);  // and stand still: the homing speed is slow
    follower_ = Follower();  // at rest, no reference yet; limited counted from here: homing
                             // runs at its speed limit by design
    stepper_->run_speed(0.0f);
    homed_ = true;
    turns_ = 0;  // a new zero: the count of turns starts again
    last_limited_ = limiter_.apply(idle_deg_, 0.0, 0.0, units_);
    router_.reset(0.0f);
    last_shaped_ = 0.0f;
    state_ = State::kIdle;
  } else if (travel > 1.1 * units_.steps_per_rev()) {
    state_ = State::kStopped;  // a turn without the magnet: sensor fault (tick() brakes)
    count(errors_);
  }
}

void Controller::tick_motion(float dt, float accel) {
  if (state_ == State::kRun) {
    since_target_s_ += dt;  // idle return: no target for idle_delay_s → the idle pose
    if (since_target_s_ >= idle_delay_s_) {
      last_limited_ = limiter_.apply(idle_deg_, last_limited_, stepper_->position(), units_);
      state_ = State::kIdle;
    }
  }
  if (state_ == State::kRun || state_ == State::kIdle) {
    last_shaped_ = router_.step(float(last_limited_));  // y = Σ_k h_k * u_k [steps]
    stepper_->run_speed(follower_.next(lroundf(last_shaped_), stepper_->position(),
                                       lround(last_limited_), dt,
                                       to_steps(max_speed_deg_s_), accel,
                                       double(last_shaped_)));
  } else {
    stepper_->run_speed(follower_.brake(dt, accel));
  }
  stepper_->run_for(dt);  // x ← x + v·dt (the board steps on its own)
}

void Controller::rebase() {
  router_.level(float(units_.rev_steps()));  // every class within a turn (router.h)
  if (!limiter_.unlimited()) return;
  const int32_t rev = units_.rev_steps();
  const int32_t p = stepper_->position();
  if (p > -rev && p < rev) return;
  const int32_t k = p / rev;  // trunc(p/rev): C++ division rounds toward zero
  const int32_t d = k * rev;
  stepper_->set_position(p - d);        // p ← p − k·rev
  stepper_->run_speed(follower_.v);     // set_position stopped it: the same speed again
  last_limited_ -= double(d);           // s ← s − k·rev
  router_.shift(float(d));              // x_{k−i} ← x_{k−i} − k·rev (float32, class 0)
  last_shaped_ = last_shaped_ - float(d);
  follower_.shift(double(d));           // its last reference and target too
  homing_start_ -= d;
  turns_ += k;                          // the absolute position is p + turns·rev
}

}  // namespace fb
