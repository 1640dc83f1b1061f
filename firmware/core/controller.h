// The controller: the state machine the board layer drives with bytes and ticks.
//
//   bytes ──feed()──► LineReader ──► commands (commands.cpp) ──► reply ("OK …*HH\n")
//                                         │ T: target
//   tick(dt) @100 Hz:   Limiter ──► FIR shaper ──► Follower ──► Stepper ──► re-base
//                          ▲                                        │ p (whole steps)
//                          └──────────── shortest way from p ◄──────┘
//
//   states:  STOPPED ──HOME──► HOMING ──hall──► IDLE ◄──idle delay── RUN ◄──T── IDLE
//                ▲                │ 1.1 turns without the magnet        │
//                └────────────────┴──────────────── STOP ◄──────────────┘
//
// Re-basing (bounded step counts over months of turning): at the end of every tick, if the range
// is unlimited and |p| ≥ rev, k = trunc(p/rev) whole turns are subtracted from the stepper's
// position (set_position(p − k·rev), then run_speed(v) again), the limited target, every sample
// of the FIR's history (float32), the last shaped output, and added to `turns`. So every step
// value stays within ±2 rev and the float32 FIR stays as precise after 7000 turns as after one.
// The absolute position is p + turns·rev (STATUS reports pos, target and turns).
//
// No heap, no clock reads: the board passes the time (tick(dt)); each tick does a bounded amount
// of work (one FIR step, and at most one re-base: one pass over the FIR's history).
//
// The board layer is a thin loop (the ESP32 sketch and the virtual board alike):
//   on a new connection:   ctl.reset_link();
//   for each received byte: n = ctl.feed(c, out, sizeof out);   // out: kMaxReply bytes
//                           if (n) { sent = write what fits, never wait;
//                                    ctl.note_dropped(n - sent); }
//   every 10 ms:           ctl.tick(dt);   // the time that passed [s]
//   a trace in absolute steps: ctl.unwrapped(ctl.target_steps()), ctl.unwrapped(shaped_steps()),
//                           ctl.unwrapped(stepper.position()), ctl.turns()
#pragma once
#include <stddef.h>
#include <stdint.h>

#include "board.h"
#include "coefficient_store.h"
#include "constants.h"
#include "errors.h"
#include "fir.h"
#include "router.h"
#include "follower.h"
#include "limiter.h"
#include "line_reader.h"
#include "ota_session.h"
#include "protocol.h"
#include "units.h"

namespace fb {

// Counters saturate at 2^32 − 1 instead of wrapping to a reassuring 0.
inline void count(uint32_t& c, uint64_t by = 1) {
  c = by >= uint64_t(UINT32_MAX - c) ? UINT32_MAX : uint32_t(c + by);
}

// STATUS's strategy fields: "classes=K edges=e1,… class_taps=n1,… class_crc=c1,…"
void format_strategy(const CoefficientStore& store, char* out, size_t cap);

enum class State : int { kHoming = 0, kRun = 1, kIdle = 2, kStopped = 3 };

class Controller {
 public:
  Controller(Stepper* stepper, Flash* flash);
  void boot();  // load coefficients (a corrupt store counts in errors), start in kStopped
  // One received byte. When it ends a line, the reply (checksummed, ending in '\n') is written
  // to out (cap ≥ kMaxReply) and its length returned; otherwise (and for an empty line) 0.
  size_t feed(char c, char* out, size_t cap);
  void reset_link();  // forget a half-received line (a new connection)
  // Reply bytes the board layer could not send (the host was not reading): counted, reported.
  void note_dropped(size_t n);
  // One whole line (without '\n'); the reply (without '\n') goes into out, "" for an empty one.
  void handle_line(const char* line, size_t n, char* out, size_t cap);
  void tick(float dt);  // the 100 Hz update: homing, idle timer, limiter → FIR → stepper

  State state() const { return state_; }
  const CoefficientStore& store() const { return store_; }
  int32_t target_steps() const { return int32_t(last_limited_); }  // within ±2 rev
  float shaped_steps() const { return last_shaped_; }  // the FIR's latest output [steps]
  const Router& router() const { return router_; }
  int32_t turns() const { return turns_; }  // whole turns re-based away
  double unwrapped(double steps) const { return steps + double(turns_) * units_.steps_per_rev(); }
  const Units& units() const { return units_; }
  const Follower& follower() const { return follower_; }
  uint32_t errors() const { return errors_; }
  uint32_t gaps() const { return gaps_; }
  uint32_t frames() const { return frames_; }
  uint32_t dropped() const { return dropped_; }
  // Over-the-air update (ota_session.h): without slots the OTA lines are refused.
  void attach_ota(OtaSlots* slots) { ota_.attach(slots); }
  bool restart_requested() const { return ota_.restart_requested(); }  // after OR's reply
  // The stage stands still: STOPPED or IDLE, no speed, the shaper settled (ota_commands.cpp).
  bool at_rest() const;

 private:
  struct Command;
  static const Command kCommands[];
  void execute(char* buf, char* out, size_t cap);
  Outcome cmd_hello(Fields& f, char* out, size_t cap);
  Outcome cmd_status(Fields& f, char* out, size_t cap);
  Outcome cmd_target(Fields& f, char* out, size_t cap);
  Outcome cmd_ub(Fields& f, char* out, size_t cap);
  Outcome cmd_uc(Fields& f, char* out, size_t cap);
  Outcome cmd_ue(Fields& f, char* out, size_t cap);
  Outcome cmd_us(Fields& f, char* out, size_t cap);  // a strategy upload (router.h)
  Outcome cmd_home(Fields& f, char* out, size_t cap);
  Outcome cmd_stop(Fields& f, char* out, size_t cap);
  Outcome cmd_idle(Fields& f, char* out, size_t cap);
  Outcome cmd_limits(Fields& f, char* out, size_t cap);
  Outcome cmd_ota(Fields& f, char* out, size_t cap);  // ota_commands.cpp
  void refused(Err e, const char* cmd, const char* why, char* out, size_t cap);
  void tick_homing(float dt, float accel);
  void tick_motion(float dt, float accel);
  void rebase();
  void activate_shaper();
  float to_steps(float deg) const { return float(units_.deg_to_steps(deg)); }  // and per s, s²

  Stepper* stepper_;
  Flash* flash_;
  CoefficientStore store_;
  Router router_;  // the shaper classes (K = 1: the single FIR)
  Units units_;
  Limiter limiter_;
  Follower follower_;
  LineReader reader_;
  OtaSession ota_;
  State state_ = State::kStopped;
  double last_limited_ = 0.0;   // the limiter's output [steps], the FIR's input
  float last_shaped_ = 0.0f;    // the FIR's output [steps], the stepper's target
  float idle_deg_ = 0.0f, idle_delay_s_ = 30.0f, since_target_s_ = 0.0f;
  float max_speed_deg_s_ = 180.0f, accel_deg_s2_ = 720.0f, homing_deg_s_ = 30.0f;
  uint32_t last_seq_ = 0, gaps_ = 0, frames_ = 0, errors_ = 0, dropped_ = 0;
  int32_t turns_ = 0;
  bool have_seq_ = false;
  bool homed_ = false;
  int32_t homing_start_ = 0;
};

}  // namespace fb
