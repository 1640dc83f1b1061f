// flyingbelt firmware core: portable C++17, no Arduino headers, no clock reads, no heap after
// init. The board layer (firmware/flyingbelt/*.ino or firmware/host/virtual_board.cpp) owns the
// hardware and calls Controller::tick(dt) at 100 Hz with the time that passed.
//
//   host line ──► Parser ──► Controller ──► Limiter ──► FIR shaper ──► Follower ──► Stepper
//                                 │                        ▲
//                                 └──► CoefficientStore ───┘ (staging → CRC → atomic commit)
#pragma once
#include <stddef.h>
#include <stdint.h>

namespace fb {

constexpr int kProtocolVersion = 1;
constexpr const char* kFirmwareVersion = "0.1.0";
constexpr size_t kMaxTaps = 4096;      // FIR length limit [taps] (RAM: 16 KiB ring + 16 KiB taps)
constexpr size_t kMaxLine = 200;       // longest accepted line, '\n' included [bytes]
constexpr size_t kMaxChunkTaps = 16;   // taps per upload chunk
constexpr float kTickSeconds = 0.01f;  // the 100 Hz update period [s]

uint32_t crc32(const uint8_t* data, size_t n, uint32_t crc = 0);  // zlib / IEEE 802.3
uint8_t xor_checksum(const char* s, size_t n);

// ---- units: degrees at the edge, steps inside --------------------------------------------
struct Units {
  int32_t motor_steps = 200;  // full steps per motor revolution
  int32_t microsteps = 10;    // driver micro-stepping
  int32_t gear = 5;           // stage gear ratio 1:gear
  double steps_per_rev() const { return double(motor_steps) * microsteps * gear; }
  double deg_to_steps(double deg) const { return deg * steps_per_rev() / 360.0; }
  double steps_to_deg(double steps) const { return steps * 360.0 / steps_per_rev(); }
};

// ---- the shortest-path limiter (§III) -----------------------------------------------------
// A target angle (any value, wraps every 360°) becomes the absolute step target nearest to the
// previous one (the shortest way round), clamped to the stage's range [min, max] steps.
struct Limiter {
  double min_steps = -1e12, max_steps = 1e12;
  double apply(double target_deg, double previous_steps, const Units& u) const;
};

// ---- the FIR input shaper: float32 ring buffer --------------------------------------------
class Fir {
 public:
  // y_k = Σ_i h_i x_{k−i}: newest sample times h[0] first, float32 products and sums in order
  // (no fused multiply-add: build with -ffp-contract=off), the same order as flyingbelt's
  // ShaperStream.step().
  float step(float x);
  void reset(float value);  // fill the history with value: a shaper at rest does not move
  void set_taps(const float* taps, size_t n, float value);
  size_t size() const { return n_; }
  const float* taps() const { return taps_; }

 private:
  float taps_[kMaxTaps] = {1.0f};
  float ring_[kMaxTaps] = {0.0f};
  size_t n_ = 1, head_ = 0;
};

// ---- persistent coefficients --------------------------------------------------------------
struct Flash {  // the board's non-volatile storage of one blob (NVS / a file)
  virtual ~Flash() = default;
  virtual size_t read(uint8_t* buf, size_t cap) = 0;       // bytes read, 0 if none
  virtual bool write(const uint8_t* buf, size_t n) = 0;    // atomic: all or nothing
};

enum class Err : int {
  kOk = 0, kChecksum = 1, kTooLong = 2, kUnknown = 3, kArgs = 4, kRange = 5,
  kUploadState = 6, kCrc = 7, kSize = 8, kFlash = 9, kBusy = 10, kVersion = 11,
};
const char* err_name(Err e);

class CoefficientStore {
 public:
  // Staging lives in RAM only: an upload cut anywhere, a corrupt chunk, a wrong CRC or a
  // restart before commit leaves the active set (and flash) untouched.
  Err begin(uint32_t n, uint32_t crc, uint32_t ts_us);
  Err chunk(uint32_t index, const float* taps, size_t k);
  Err commit(Flash* flash);  // verify count and CRC, write flash, then activate
  void abort() { staging_ = false; }
  bool load(Flash* flash);   // the active set from flash if valid, else the built-in default
  void load_default();
  const float* taps() const { return active_; }
  uint32_t size() const { return n_; }
  uint32_t crc() const { return crc_; }
  uint32_t ts_us() const { return ts_us_; }
  bool staging() const { return staging_; }
  uint32_t received() const { return received_; }

 private:
  float active_[kMaxTaps] = {1.0f};
  float stage_[kMaxTaps] = {0.0f};
  uint32_t n_ = 1, crc_ = 0, ts_us_ = 10000;
  uint32_t sn_ = 0, scrc_ = 0, sts_ = 0, received_ = 0;
  bool staging_ = false;
};

// ---- the motor, as the core sees it ------------------------------------------------------
// The core decides one speed per tick; the board steps at it (AccelStepper's setSpeed and
// runSpeed on the ESP32, a simulated stage on the host). All motion laws live in the core.
struct Stepper {
  virtual ~Stepper() = default;
  virtual int32_t position() const = 0;
  virtual void set_position(int32_t steps) = 0;  // also stops
  virtual void run_speed(float steps_s) = 0;     // step at this speed until told otherwise
  virtual void run_for(float dt) = 0;            // advance the motion by dt seconds (host)
  virtual bool hall() const = 0;                 // the homing sensor
};

// ---- following the shaped reference ------------------------------------------------------
// Tracking: the speed that reaches the target by the next tick, so the stage is the shaped
// reference delayed one tick and linearly interpolated — a linear operation that keeps the
// shaper's zeros (AccelStepper's moveTo instead lags a moving target by about v²/(2a), a
// distortion that re-excites the belt). Where tracking would break the speed or acceleration
// limit, or could not stop on ``rest`` (where the motion ends), the tick falls back to a
// trapezoid: accelerate towards the target, no faster than the discrete braking curve allows.
struct Follower {
  float v = 0.0f;         // this tick's speed [steps/s]
  uint32_t limited = 0;   // ticks that fell back to the trapezoid
  float next(double target, double position, double rest, float dt, float v_max, float accel);
  float brake(float dt, float accel);  // one tick of braking towards standstill
  static double braking_speed(double distance, float dt, float accel);
};

enum class State : int { kHoming = 0, kRun = 1, kIdle = 2, kStopped = 3 };

class Controller {
 public:
  Controller(Stepper* stepper, Flash* flash);
  void boot();  // load coefficients, start in kStopped (home before moving)
  // One line from the host (without '\n'); the reply (without '\n') goes into out.
  void handle_line(const char* line, size_t n, char* out, size_t cap);
  void tick(float dt);  // the 100 Hz update: idle timer, limiter → FIR → stepper
  State state() const { return state_; }
  const CoefficientStore& store() const { return store_; }
  int32_t target_steps() const { return int32_t(last_limited_); }
  float shaped_steps() const { return last_shaped_; }  // the FIR's latest output [steps]
  const Follower& follower() const { return follower_; }
  // ---- stand-in until fw-core lands (the serial-link contract's board-facing members) ----
  size_t feed(char c, char* out, size_t cap);  // one received byte; a finished line's reply
  void reset_link();                           // forget a half-received line
  void note_dropped(size_t n) { dropped_ += uint32_t(n); }
  int32_t turns() const { return 0; }

 private:
  Err cmd_target(char** argv, int argc, char* out, size_t cap);
  Err cmd_upload(char** argv, int argc, char* out, size_t cap);
  void status(char* out, size_t cap) const;
  void activate_shaper();

  Stepper* stepper_;
  Flash* flash_;
  CoefficientStore store_;
  Fir fir_;
  Units units_;
  Limiter limiter_;
  Follower follower_;
  State state_ = State::kStopped;
  double last_limited_ = 0.0;   // the limiter's output [steps], the FIR's input
  float last_shaped_ = 0.0f;    // the FIR's output [steps], the stepper's target
  float idle_deg_ = 0.0f, idle_delay_s_ = 30.0f, since_target_s_ = 0.0f;
  float max_speed_deg_s_ = 180.0f, accel_deg_s2_ = 720.0f, homing_deg_s_ = 30.0f;
  uint32_t last_seq_ = 0, gaps_ = 0, frames_ = 0, errors_ = 0;
  bool have_seq_ = false;
  bool homed_ = false;
  int32_t homing_start_ = 0;
  char link_line_[kMaxLine + 1] = {0};  // stand-in until fw-core lands
  size_t link_len_ = 0;
  bool link_overflow_ = false;
  uint32_t dropped_ = 0;
  int store_state_ = 0;  // 0 default, 1 flash, 2 corrupt
  float to_steps(float deg) const { return float(units_.deg_to_steps(deg)); }  // and per s, s²
};

}  // namespace fb
