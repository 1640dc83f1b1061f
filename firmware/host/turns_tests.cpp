// Months of turning: the limiter takes the shortest way round (from the last target, within a turn
// of the stage), and whole turns are re-based away, so step counts stay bounded and the float32 FIR keeps its precision however
// many turns accumulate. Run: fb_turns_tests
#include <math.h>
#include <stdint.h>
#include <stdlib.h>

#include <string>
#include <vector>

#include "core_test.h"

static const double kRev = 10000.0;  // steps per stage revolution (200 × 10 × 5)

// One target frame as a host sends it ("T <seq> <deg>", 4 decimals, checksummed), then a tick.
struct Streamer {
  Board& b;
  uint32_t seq = 0;
  bool ok = true;
  double max_abs = 0.0;  // the largest |step value| the core held (position, target, shaped)
  explicit Streamer(Board& board) : b(board) {}
  void frame(double deg) {
    char line[64], out[fb::kMaxReply];
    const int n = snprintf(line, sizeof line, "T %lu %.4f", (unsigned long)seq++, deg);
    const int m = snprintf(line + n, sizeof line - size_t(n), "*%02X",
                           fb::xor_checksum(line, size_t(n)));
    b.ctl->handle_line(line, size_t(n + m), out, sizeof out);
    ok = ok && strncmp(out, "OK T ", 5) == 0;
    tick();
  }
  void tick() {
    b.ctl->tick(0.01f);
    max_abs = fmax(max_abs, fabs(double(b.stepper.position())));
    max_abs = fmax(max_abs, fabs(double(b.ctl->target_steps())));
    max_abs = fmax(max_abs, fabs(double(b.ctl->shaped_steps())));
  }
  double abs_pos() const { return b.ctl->unwrapped(b.stepper.position()); }
};

static double wrap180(double deg) { return deg - 360.0 * floor(deg / 360.0 + 0.5); }

// rms of the shaped reference's second difference [steps] over `ticks` ticks at constant speed
// (a ramp, shaped, is a ramp: what is left is float32 rounding)
static double shaped_noise(Streamer& s, double& angle, double step_deg, int ticks) {
  double prev2 = 0, prev1 = 0, sum = 0;
  int n = 0;
  for (int k = 0; k < ticks; ++k) {
    angle += step_deg;
    s.frame(wrap180(angle));
    const double y = s.b.ctl->unwrapped(s.b.ctl->shaped_steps());
    if (k >= 2) {
      const double d2 = y - 2 * prev1 + prev2;
      sum += d2 * d2, ++n;
    }
    prev2 = prev1, prev1 = y;
  }
  return sqrt(sum / n);
}

// 7000 net turns at 60°/s with the default 474-tap shaper (the visitor circling for a day):
// the stage ends within a step of the target, every value the core holds stays within ±2 rev,
// and the shaped reference is as smooth after 7000 turns as after the first.
static void test_seven_thousand_turns() {
  TestFlash flash;
  Board b(&flash);
  CHECK(b.home());
  CHECK(is_ok(b.send("IDLE 0 86400"), "IDLE"));
  Streamer s(b);
  const double step = 0.6;  // degrees per 10 ms tick = 60°/s
  double angle = 0.0;
  for (int k = 0; k < 600; ++k) angle += step, s.frame(wrap180(angle));  // up to speed
  const double noise_first = shaped_noise(s, angle, step, 6000);
  const long total = long(7000 * 360 / step);
  for (long k = 0; long(angle / step + 0.5) < total - 6600; ++k) {  // frames at 10 Hz here
    angle += step;
    if (k % 10 == 0) s.frame(wrap180(angle));
    else s.tick();
  }
  for (int k = 0; k < 600; ++k) angle += step, s.frame(wrap180(angle));  // 100 Hz again
  const double noise_last = shaped_noise(s, angle, step, 6000);
  for (int k = 0; k < 1500; ++k) s.frame(wrap180(angle));  // hold the last target: settle
  const double goal = angle * kRev / 360.0;  // the absolute target [steps]
  const double err = fabs(s.abs_pos() - goal);
  printf("7000 turns: turns=%ld pos=%ld, final error %.3f steps, shaped-reference noise "
         "%.4f -> %.4f steps rms, largest |step value| %.0f, limited %lu\n",
         long(b.ctl->turns()), long(b.stepper.position()), err, noise_first, noise_last,
         s.max_abs, (unsigned long)b.ctl->follower().limited);
  CHECK(s.ok);
  CHECK(b.ctl->turns() >= 6999 && b.ctl->turns() <= 7000);
  CHECK(err < 1.0);
  CHECK(s.max_abs < 2 * kRev);
  CHECK(noise_last < 2.0 * noise_first + 0.01);
  CHECK(noise_last < 0.1);
  CHECK(b.ctl->follower().limited == 0);  // 60°/s, smooth: tracked exactly all along
  CHECK(b.status().field("turns") == std::to_string(b.ctl->turns()));
  CHECK(fabs(atof(b.status().field("pos").c_str())) < kRev);
}

// Random targets anywhere in ±180° at 100 Hz: each limited target is within a turn of the stage,
// and the stage does not wind up (the way round from the previous target alone walked 16 turns).
static void test_random_targets_do_not_wind_up() {
  TestFlash flash;
  Board b(&flash);
  CHECK(b.home());
  Streamer s(b);
  srand(11);
  double worst_gap = 0.0;
  for (int k = 0; k < 20000; ++k) {
    const double deg = -180.0 + 360.0 * double(rand()) / RAND_MAX;
    const double p = b.ctl->unwrapped(b.stepper.position());
    s.frame(deg);
    // the limiter never chose a step target more than a turn from where the stage was (both
    // unwrapped: the tick after the frame may have re-based a turn away)
    worst_gap = fmax(worst_gap, fabs(b.ctl->unwrapped(b.ctl->target_steps()) - p));
  }
  const double net = s.abs_pos() / kRev;
  printf("random targets: net %.3f turns, worst |target - stage| %.0f steps\n", net, worst_gap);
  CHECK(s.ok);
  CHECK(worst_gap <= kRev + 1);
  CHECK(fabs(net) < 1.0);
  CHECK(s.max_abs < 2 * kRev);
}

// A visitor circling the belt at 120°/s: the shaper (mean delay 2.34 s) lets the stage lag ~280°
// behind the target, more than half a turn. The stage still follows, never turning back, and
// ends on the visitor after 20 turns (the way round from the stage alone turns back above 77°/s).
static void test_fast_circling_is_followed() {
  TestFlash flash;
  Board b(&flash);
  CHECK(b.home());
  CHECK(is_ok(b.send("IDLE 0 86400"), "IDLE"));
  Streamer s(b);
  double angle = 0.0, prev = s.abs_pos(), worst_back = 0.0;
  for (int k = 0; k < 6000; ++k) {  // 60 s at 1.2° per 10 ms
    angle += 1.2;
    s.frame(wrap180(angle));
    worst_back = fmin(worst_back, s.abs_pos() - prev);
    prev = s.abs_pos();
  }
  for (int k = 0; k < 1000; ++k) s.frame(wrap180(angle));  // the visitor stops
  printf("circling at 120 deg/s: %.4f turns (20 asked), worst step back %.0f steps\n",
         s.abs_pos() / kRev, worst_back);
  CHECK(s.ok);
  CHECK(worst_back >= 0.0);
  CHECK(fabs(s.abs_pos() - 20.0 * kRev) < 1.0);
}

// Re-basing is invisible to the motion: the absolute position moves continuously across it, and
// it happens only while the range is unlimited.
static void test_rebase_is_continuous_and_only_unlimited() {
  TestFlash flash;
  Board b(&flash);
  CHECK(b.home());
  Streamer s(b);
  double angle = 0.0, prev = s.abs_pos(), worst_jump = 0.0;
  int rebases = 0, stalled = 0;
  int32_t turns = b.ctl->turns();
  for (int k = 0; k < 12000; ++k) {  // 20 turns backwards at 60°/s
    angle -= 0.6;
    s.frame(wrap180(angle));
    worst_jump = fmax(worst_jump, fabs(s.abs_pos() - prev));
    prev = s.abs_pos();
    rebases += b.ctl->turns() != turns;
    // the stepper keeps stepping between ticks at the follower's speed, re-based or not
    stalled += b.stepper.velocity() != double(b.ctl->follower().v);
    turns = b.ctl->turns();
  }
  CHECK(rebases == 19 || rebases == 20);  // once per turn, on a whole turn
  CHECK(stalled == 0);
  CHECK(b.ctl->turns() <= -19 && b.ctl->turns() >= -20);
  CHECK(worst_jump <= 60.0 / 360.0 * kRev * 0.01 + 1.0);  // one tick's travel at 60°/s
  CHECK(s.max_abs < 2 * kRev);
  // a limited range: no re-basing (the range keeps the count bounded)
  Board c(&flash);
  CHECK(c.home());
  CHECK(is_ok(c.send("LIMITS -1080 1080 180 720"), "LIMITS"));
  Streamer t(c);
  angle = 0.0;
  for (int k = 0; k < 6000; ++k) angle += 0.6, t.frame(wrap180(angle));  // 10 turns asked
  CHECK(c.ctl->turns() == 0);
  CHECK(c.ctl->target_steps() <= 3 * kRev && c.stepper.position() <= 3 * kRev + 1);
  CHECK(t.max_abs > kRev);  // it did go beyond a turn: re-basing would have fired
  // a range set after turns were re-based away is the stage's range from home: the stage
  // unwinds into it (3 turns back), and no re-basing happens any more
  Board d(&flash);
  CHECK(d.home());
  Streamer u(d);
  angle = 0.0;
  for (int k = 0; k < 1800; ++k) angle += 0.6, u.frame(wrap180(angle));  // 3 turns
  for (int k = 0; k < 600; ++k) u.frame(wrap180(angle));
  CHECK(d.ctl->turns() == 3);
  CHECK(is_ok(d.send("LIMITS -90 90 180 720"), "LIMITS"));
  for (int k = 0; k < 3000; ++k) u.frame(45.0);
  CHECK(fabs(u.abs_pos() - 1250.0) < 1.0);  // 45° from home, not 3 turns + 45°
  CHECK(d.ctl->turns() == 3);
  CHECK(fabs(d.ctl->unwrapped(d.ctl->target_steps()) - 1250.0) < 1.0);
  // and back to unlimited (LIMITS with the unlimited range): re-basing resumes
  CHECK(is_ok(d.send("LIMITS -1e12 1e12 180 720"), "LIMITS"));
  for (int k = 0; k < 300; ++k) u.frame(45.0);
  CHECK(d.ctl->turns() == 1 && d.stepper.position() == 1250 - 10000);  // trunc(-2.875) = -2
  CHECK(fabs(u.abs_pos() - 1250.0) < 1.0);
}

// The FIR's shift subtracts the same value from every sample of its history: with taps and
// inputs that float32 holds exactly, the output moves by exactly that value.
static void test_fir_shift() {
  static fb::Fir fir, moved;
  const std::vector<float> taps(4, 0.25f);
  fir.set_taps(taps.data(), taps.size(), 12000.0f);
  for (int k = 0; k < 30; ++k) fir.step(12000.0f + float(4 * k));
  moved = fir;
  moved.shift(10000.0f);
  for (int k = 30; k < 33; ++k) {
    const float a = fir.step(12000.0f + float(4 * k)), b = moved.step(2000.0f + float(4 * k));
    CHECK(a - 10000.0f == b);
  }
}

// A shaper that uses the whole acceleration limit (a trapezoid of taps: a 100° move speeds up at
// 0.99·a, cruises and slows down at 0.99·a), on moves that re-base a turn in their middle: the
// stage tracks the rounded shaped reference every tick although its rounding accelerates beyond
// a (the follower's quantised rule), and re-basing does not disturb it.
static void test_full_acceleration_across_turns() {
  std::vector<float> taps;
  const int n = 20, m = 50;  // Σ = n·(n + m) = 1400: 100° = 2777.8 steps → 1.98 steps/tick²
  for (int i = 1; i <= n; ++i) taps.push_back(float(i) / 1400.0f);
  for (int i = 0; i < m; ++i) taps.push_back(float(n) / 1400.0f);
  for (int i = n - 1; i >= 1; --i) taps.push_back(float(i) / 1400.0f);
  for (double start : {0.0, 7.0, 52.0, 93.0}) {  // where in a move the turn is re-based
    TestFlash flash;
    Board b(&flash);
    CHECK(upload(b, taps));
    CHECK(b.home());
    CHECK(is_ok(b.send("IDLE 0 86400"), "IDLE"));
    Streamer s(b);
    int off = 0, rebases = 0;
    double r1 = 0.0, r2 = 0.0, max_d2r = 0.0;
    int32_t turns = b.ctl->turns();
    for (int move = 0; move <= 18; ++move) {  // to the start, then 5 turns in 100° moves
      for (int k = 0; k < 200; ++k) {
        s.frame(wrap180(start + 100.0 * move));
        const double r = b.ctl->unwrapped(lroundf(b.ctl->shaped_steps()));
        off += move > 0 && s.abs_pos() != r;  // at the tick's end on the rounded reference
        max_d2r = fmax(max_d2r, fabs(r - 2.0 * r1 + r2));
        r2 = r1, r1 = r;
        rebases += b.ctl->turns() != turns;
        turns = b.ctl->turns();
      }
    }
    CHECK(max_d2r >= 3.0);  // the rounded reference accelerates beyond a·dt² = 2 steps/tick²
    CHECK(rebases == 5);
    CHECK(off == 0);
    CHECK(b.ctl->follower().limited == 0);
    CHECK(fabs(s.abs_pos() - (start + 1800.0) / 360.0 * kRev) < 1.0);
  }
}

int main() {
  test_fir_shift();
  test_rebase_is_continuous_and_only_unlimited();
  test_random_targets_do_not_wind_up();
  test_fast_circling_is_followed();
  test_seven_thousand_turns();
  test_full_acceleration_across_turns();
  return test_summary();
}
