// Unit tests of the firmware core (ctest): checksums, limiter, FIR vectors, store, commands,
// idle return, follower, STOP. Run: fb_core_tests <data/vectors folder>
// (link_tests.cpp: framing and sessions; store_tests.cpp: damaged flash; turns_tests.cpp:
// months of turning.)
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <string>
#include <vector>

#include "core_test.h"
#include "default_strategy.h"

static void test_crc() {
  const char* s = "123456789";
  CHECK(fb::crc32(reinterpret_cast<const uint8_t*>(s), 9) == 0xCBF43926u);
}

static void test_limiter() {
  fb::Units u;  // 10000 steps per stage revolution
  fb::Limiter lim;
  auto deg = [&](double d) { return u.deg_to_steps(d); };
  const double at179 = lim.apply(179.0, 0.0, 0.0, u);
  const double next = lim.apply(-179.0, at179, 0.0, u);
  CHECK(fabs(u.steps_to_deg(next - at179) - 2.0) < 1e-9);   // 2°, not 358° back
  CHECK(fabs(lim.apply(10.0, deg(720.0), deg(720.0), u) - deg(730.0)) < 1e-6);
  // circling: the stage lags 210° behind the last target; the next target continues the way
  // round from the target (410°), not back towards the stage (50°)
  CHECK(fabs(lim.apply(50.0, deg(400.0), deg(190.0), u) - deg(410.0)) < 1e-6);
  // wound up: the way round from the target (510°) is more than a turn from the stage (0°),
  // so it is taken from the stage
  CHECK(fabs(lim.apply(150.0, deg(500.0), 0.0, u) - deg(150.0)) < 1e-6);
  CHECK(fabs(lim.apply(150.0, deg(500.0), deg(151.0), u) - deg(510.0)) < 1e-6);  // 359°: kept
  lim.min_steps = deg(-180.0), lim.max_steps = deg(180.0);
  // at 170°, the shortest way to −170° crosses 180°: out of range, so it goes the long way
  CHECK(fabs(u.steps_to_deg(lim.apply(-170.0, deg(170.0), deg(170.0), u)) + 170.0) < 1e-9);
}

static std::vector<uint32_t> read_hex_block(FILE* f, const char* name) {
  char word[64];
  size_t n = 0;
  std::vector<uint32_t> v;
  if (fscanf(f, "%63s %zu", word, &n) != 2 || strcmp(word, name) != 0) return v;
  for (size_t i = 0; i < n; ++i) {
    unsigned x;
    if (fscanf(f, "%x", &x) != 1) return {};
    v.push_back(x);
  }
  return v;
}

static std::vector<float> as_floats(const std::vector<uint32_t>& bits) {
  std::vector<float> f(bits.size());
  memcpy(f.data(), bits.data(), bits.size() * 4);
  return f;
}

static void test_fir_vectors(const std::string& dir) {
  FILE* f = fopen((dir + "/fir_paper.txt").c_str(), "r");
  CHECK(f != nullptr);
  if (f == nullptr) return;
  const auto taps = as_floats(read_hex_block(f, "taps"));
  const auto initial = as_floats(read_hex_block(f, "initial"));
  const auto in = as_floats(read_hex_block(f, "inputs"));
  const auto expect = read_hex_block(f, "outputs");
  fclose(f);
  CHECK(!taps.empty() && in.size() == expect.size() && initial.size() == 1);
  static fb::Fir fir;
  fir.set_taps(taps.data(), taps.size(), initial[0]);
  size_t exact = 0;
  for (size_t k = 0; k < in.size(); ++k) {
    const float y = fir.step(in[k]);
    uint32_t bits;
    memcpy(&bits, &y, 4);
    exact += bits == expect[k];
  }
  CHECK(exact == in.size());  // bit-identical to flyingbelt's ShaperStream
  printf("fir vectors: %zu of %zu outputs bit-identical\n", exact, in.size());
}

static void test_store_faults() {
  TestFlash flash;
  Board b(&flash);
  const uint32_t crc0 = b.ctl->store().crc();  // the built-in default
  CHECK(crc0 == DEFAULT_STRATEGY_CRC32);
  std::vector<float> taps(40, 1.0f / 40);
  CHECK(upload(b, taps));
  const uint32_t crc1 = b.ctl->store().crc();
  CHECK(crc1 == taps_crc(taps) && crc1 != crc0 && b.ctl->store().size() == 40);
  // a cut upload: UE before all taps arrived is refused as incomplete, and voids the upload
  std::vector<float> other(32, 1.0f / 32);
  CHECK(!upload(b, other, 16));
  CHECK(b.status().field("upload") == "16");
  CHECK(is_err(b.send("UE"), 6, "UPLOAD_STATE", "UE"));
  CHECK(b.status().field("upload") == "0");
  CHECK(b.ctl->store().crc() == crc1);
  // a wrong CRC
  CHECK(is_ok(b.send("UB 32 deadbeef"), "UB"));
  CHECK(is_ok(b.send("UC 0 " + hex_taps(other, 0, 16)), "UC"));
  CHECK(is_ok(b.send("UC 16 " + hex_taps(other, 16, 16)), "UC"));
  CHECK(is_err(b.send("UE"), 7, "CRC", "UE"));
  CHECK(b.ctl->store().crc() == crc1);
  CHECK(is_ok(b.send("UB 32 00000000"), "UB"));
  CHECK(is_err(b.send("UC 16 " + hex_taps(other, 0, 16)), 6, "UPLOAD_STATE", "UC"));  // order
  CHECK(is_ok(b.send("UB 2 00000000"), "UB"));
  CHECK(is_err(b.send("UC 0 7fc00000"), 5, "RANGE", "UC"));  // a NaN tap
  CHECK(is_err(b.send("UB 5000 00000000"), 8, "SIZE", "UB"));  // above kMaxTaps
  // taps that do not sum to 1, with a matching CRC
  std::vector<float> half(16, 0.5f / 16);
  char ub[64];
  snprintf(ub, sizeof ub, "UB 16 %08x", taps_crc(half));
  CHECK(is_ok(b.send(ub), "UB") && is_ok(b.send("UC 0 " + hex_taps(half, 0, 16)), "UC"));
  const Reply sum = b.send("UE");
  CHECK(is_err(sum, 5, "RANGE", "UE") && sum.text.find("sum to 1") != std::string::npos);
  flash.fail_next = true;  // the flash write fails: nothing activates
  CHECK(!upload(b, other));
  CHECK(b.ctl->store().crc() == crc1);
  CHECK(b.status().field("store") == "flash");
  // a restart (a new controller on the same flash) keeps the committed set
  Board again(&flash);
  CHECK(again.ctl->store().crc() == crc1 && again.ctl->store().size() == 40);
  CHECK(again.status().field("store") == "flash" && again.status().field("errors") == "0");
}

// The commands that move the stage or change what is stored need a checksum (the whole code
// token is compared: "ERR 10 BUSY" is not "ERR 1 CHECKSUM"), before and after homing.
static void test_checksum_required() {
  TestFlash flash;
  Board b(&flash);
  CHECK(is_err(b.send("T 1 10", false), 1, "CHECKSUM", "T"));
  CHECK(is_err(b.send("T 1 10*00", false), 1, "CHECKSUM", "-"));  // a wrong one
  CHECK(is_err(b.send("T 1 10"), 10, "BUSY", "T"));  // checksummed, but not homed yet
  CHECK(b.home());
  const int32_t before = b.ctl->target_steps();
  const uint32_t frames = b.ctl->frames();
  CHECK(is_err(b.send("T 1 90", false), 1, "CHECKSUM", "T"));
  CHECK(b.ctl->target_steps() == before && b.ctl->frames() == frames);  // nothing moved
  CHECK(b.ctl->state() == fb::State::kIdle);
  for (const char* line : {"HOME", "IDLE 10 5", "LIMITS -90 90 100 500", "UB 16 00000000",
                           "UC 0 3f800000", "UE"}) {
    std::string cmd(line);
    cmd = cmd.substr(0, cmd.find(' '));
    CHECK(is_err(b.send(line, false), 1, "CHECKSUM", cmd.c_str()));
  }
  CHECK(b.ctl->state() == fb::State::kIdle);  // HOME without a checksum did not start homing
  CHECK(is_ok(b.send("T 1 90"), "T"));
  CHECK(b.ctl->target_steps() == 2500);
}

static void test_protocol_faults() {
  TestFlash flash;
  Board b(&flash);
  const Reply hello = b.send("HELLO 1", false);
  CHECK(is_ok(hello, "HELLO") && !hello.fields.empty() && hello.fields[0] == "1");
  CHECK(is_err(b.send("HELLO 2", false), 11, "VERSION", "HELLO"));
  CHECK(is_err(b.send("HELLO nan", false), 4, "ARGS", "HELLO"));  // found by the fuzzer (UB)
  CHECK(is_err(b.send("HELLO 1e99", false), 4, "ARGS", "HELLO"));
  CHECK(is_err(b.send("HELLO 1.0", false), 4, "ARGS", "HELLO"));
  CHECK(is_err(b.send("FLY 1"), 3, "UNKNOWN", "FLY"));
  CHECK(b.home());
  CHECK(is_ok(b.send("T 1 10"), "T"));
  const int32_t held = b.ctl->target_steps();
  CHECK(held == 277);  // 10° of 10000 steps per revolution (277.8), truncated
  for (const char* bad : {"T 2 nan", "T 2 inf", "T 2 -inf", "T 2 1e9"})
    CHECK(is_err(b.send(bad), 5, "RANGE", "T"));
  for (const char* bad : {"T 2 ten", "T x 1", "T 2 0x10", "T -2 1", "T 2", "T 2 1 3", "T 2 1e"})
    CHECK(is_err(b.send(bad), 4, "ARGS", "T"));
  CHECK(b.ctl->target_steps() == held);  // the motor holds its last valid target
  std::string big(300, 'A');
  char out[512];
  b.ctl->handle_line(big.data(), big.size(), out, sizeof out);
  CHECK(is_err(parse_reply(out), 2, "TOO_LONG", "-"));
  srand(7);
  int replies = 0, blank = 0;
  for (int k = 0; k < 2000; ++k) {  // random bytes never crash and never move the target
    char junk[80];
    const size_t n = size_t(rand() % 79);
    for (size_t i = 0; i < n; ++i) junk[i] = char(rand() % 256);
    b.ctl->handle_line(junk, n, out, sizeof out);
    if (fb::LineReader::check(junk, n) == fb::LineReader::Event::kEmpty) {
      ++blank;
      CHECK(out[0] == '\0');  // no reply to a blank line
    } else {
      ++replies;
      const Reply r = parse_reply(out);
      CHECK(r.checksum_ok && (r.ok || r.code > 0));
    }
  }
  CHECK(blank > 0 && replies > 1900);
  CHECK(b.ctl->target_steps() == held);
  CHECK(is_ok(b.send("T 3 20"), "T"));  // and the link still works
  CHECK(b.status().field("gaps") == "1");
}

static void test_idle_return() {
  TestFlash flash;
  Board b(&flash);
  CHECK(b.home());
  CHECK(is_ok(b.send("IDLE 45 2"), "IDLE"));
  CHECK(is_ok(b.send("T 1 90"), "T"));
  for (int k = 0; k < 150; ++k) b.ctl->tick(0.01f);
  CHECK(b.ctl->state() == fb::State::kRun);
  for (int k = 0; k < 100; ++k) b.ctl->tick(0.01f);
  CHECK(b.ctl->state() == fb::State::kIdle);
  CHECK(b.ctl->target_steps() == 1250);  // 45° of 10000 steps per revolution
}

// The follower on its own: a smooth reference within the limits is tracked exactly one tick
// late; a step becomes a trapezoid within the limits, with no overshoot, ending at rest.
static void test_follower() {
  const float dt = 0.01f, vmax = 5000.0f, acc = 20000.0f;
  fb::Follower f;
  double x = 0.0;
  bool exact = true;
  for (int k = 0; k < 300; ++k) {  // 0.5 rad/s-ish sine-ramp, peak speed 1600 steps/s
    const double r = 800.0 * (k * dt) - 800.0 / 6.0 * sin(6.0 * k * dt);
    x += f.next(r, x, 1e9, dt, vmax, acc) * dt;
    exact = exact && fabs(x - r) < 1e-3;  // at the reference of the tick before (float v)
  }
  CHECK(exact);
  CHECK(f.limited == 0);

  fb::Follower g;
  x = 0.0;
  float v_prev = 0.0f, max_dv = 0.0f, max_v = 0.0f;
  double max_x = 0.0;
  int moving = 0;
  for (int k = 0; k < 400; ++k) {
    const float v = g.next(5000.0, x, 5000.0, dt, vmax, acc);
    max_dv = fmaxf(max_dv, fabsf(v - v_prev));
    max_v = fmaxf(max_v, fabsf(v));
    v_prev = v;
    x += v * dt;
    max_x = fmax(max_x, x);
    if (fabs(x - 5000.0) > 0.5 || v != 0.0f) moving = k + 1;
  }
  CHECK(max_v <= vmax);
  CHECK(max_dv <= acc * dt * 1.0001f);
  CHECK(max_x - 5000.0 < 1.0);  // no overshoot beyond a step
  CHECK(fabs(x - 5000.0) < 1e-6 && v_prev == 0.0f);
  // the trapezoid's closed form: D/vmax + vmax/a = 1.25 s, within a few ticks
  CHECK(abs(moving - 125) <= 3);
  CHECK(g.limited > 0);
}

// The tracking branch keeps the acceleration limit: a reference whose tracking speed would
// change by more than a·dt in one tick falls back (counted in `limited`, |Δv| ≤ a·dt) even
// though its speed is within v_max and it could stop; one accelerating at 0.99·a is tracked
// exactly, every tick.
static void test_follower_tracking_accel() {
  const float dt = 0.01f, vmax = 50000.0f, acc = 20000.0f;  // a·dt = 200 steps/s per tick
  fb::Follower f;
  const float v = f.next(5.0, 0.0, 1e9, dt, vmax, acc);  // tracking would need 500 steps/s
  CHECK(f.limited == 1);
  CHECK(fabsf(v) <= acc * dt * 1.000001f && v > 0.0f);
  fb::Follower g;  // from rest, x(t) = a't²/2 sampled per tick: Δv = a'·dt per tick
  const double a1 = 0.99 * acc;
  double x = 0.0, worst = 0.0;
  float v_prev = 0.0f, max_dv = 0.0f;
  for (int k = 1; k <= 200; ++k) {
    const double r = 0.5 * a1 * (k * dt) * (k * dt);
    const float vk = g.next(r, x, 1e12, dt, vmax, acc);
    max_dv = fmaxf(max_dv, fabsf(vk - v_prev));
    v_prev = vk;
    x += double(vk) * dt;
    worst = fmax(worst, fabs(x - r));
  }
  CHECK(g.limited == 0);
  CHECK(worst < 1e-3);  // at the reference by the next tick, to float32 speed rounding
  CHECK(max_dv > 0.98f * acc * dt && max_dv <= acc * dt);  // close to, never above, the limit
  fb::Follower h;  // the same at 1.05·a: beyond the limit, so it cannot track every tick
  x = 0.0;
  for (int k = 1; k <= 50; ++k) {
    const double r = 0.5 * 1.05 * acc * (k * dt) * (k * dt);
    x += double(h.next(r, x, 1e12, dt, vmax, acc)) * dt;
  }
  CHECK(h.limited > 0);
}

// A smooth reference from rest at x0 [steps]: accelerating at f·a for 20 ticks, cruising for
// 30, slowing at f·a to rest, holding for 30; the motion starts `phase` of a tick after a tick,
// so its samples are not whole steps and their rounding is not a·dt²-regular.
static std::vector<double> ramp_reference(double x0, double f, double a_dt2, double phase) {
  const double a = f * a_dt2, t1 = 20.0, t2 = 30.0, v = a * t1;  // [steps, ticks]
  auto q = [&](double t) {  // the continuous motion, t [ticks] after its start
    if (t <= 0.0) return 0.0;
    if (t <= t1) return 0.5 * a * t * t;
    if (t <= t1 + t2) return 0.5 * a * t1 * t1 + v * (t - t1);
    const double u = fmin(t - t1 - t2, t1);
    return 0.5 * a * t1 * t1 + v * t2 + v * u - 0.5 * a * u * u;
  };
  std::vector<double> s;
  for (int k = 0; k <= 100; ++k) s.push_back(x0 + q(k - phase));
  return s;
}

struct FollowRun {
  uint32_t limited = 0;
  bool on_target = true;    // at each tick's end the stage is on that tick's rounded target
  double off_smooth = 0.0;  // the largest |stage − smooth reference| at the tick ends [steps]
  double max_dinc = 0.0;    // the largest change of the stage's steps per tick
  double max_d2r = 0.0;     // the largest |second difference| of the rounded reference
  double excess = 0.0;      // the largest |inc_j − inc_i| − a·dt²·(j − i) over ticks i < j
};

// The follower on `s` (the smooth value passed or not), as the stage would run it: x ← x + v·dt,
// whole-step positions. With rev > 0 the positions are re-based by whole "turns" of rev steps
// as the controller does (the reference, the stage and the follower's memory shift together).
static FollowRun follow_reference(const std::vector<double>& s, bool pass_smooth,
                                  double rev = 0.0) {
  const float dt = 0.01f, vmax = 5000.0f, acc = 20000.0f;
  fb::Follower f;
  FollowRun out;
  const double a_dt2 = double(acc) * dt * dt;
  double x = double(lround(s[0])), shift = 0.0, inc_prev = 0.0;
  std::vector<double> incs;
  const double rest = double(lround(s.back()));
  for (size_t k = 0; k < s.size(); ++k) {
    const double sk = s[k] - shift, r = double(lround(s[k])) - shift;
    const double p = floor(x + 0.5);
    const double v = f.next(r, p, rest - shift, dt, vmax, acc, pass_smooth ? sk : NAN);
    x += double(v) * dt;
    const double p_end = floor(x + 0.5);
    out.on_target = out.on_target && p_end == r;
    out.off_smooth = fmax(out.off_smooth, fabs(p_end - sk));
    if (k > 0) out.max_dinc = fmax(out.max_dinc, fabs((p_end - p) - inc_prev));
    inc_prev = p_end - p;
    incs.push_back(inc_prev);
    for (size_t i = 0; i < k; ++i)
      out.excess = fmax(out.excess, fabs(incs[k] - incs[i]) - a_dt2 * double(k - i));
    if (k >= 2) out.max_d2r = fmax(out.max_d2r, fabs(double(lround(s[k])) -
                                   2.0 * double(lround(s[k - 1])) + double(lround(s[k - 2]))));
    if (rev > 0 && fabs(p_end) >= rev) {  // re-base as Controller::rebase, whole turns away
      const double d = rev * trunc(p_end / rev);
      x -= d, shift += d;
      f.shift(d);
    }
  }
  out.limited = f.limited;
  return out;
}

// Whole-step rounding is quantisation, not acceleration: a smooth reference at exactly the
// acceleration limit has rounded second differences above a·dt², so without the smooth value
// the follower falls back; with it, it tracks every tick, each tick's end on that tick's
// rounded target (within half a step of the smooth one), its step rate changing by at most
// a·dt² + 2 steps per tick. At 1.05·a it still falls back. Re-basing whole turns changes nothing.
static void test_follower_quantised() {
  const float dt = 0.01f, acc = 20000.0f;
  const double a_dt2 = double(acc) * dt * dt;  // 2 steps per tick² (720°/s² at 10 ms)
  const double phases[] = {0.3, 0.55, 0.77, 0.13, 0.6, 0.91, 0.45};
  int i = 0;
  for (double x0 : {0.0, 0.13, 0.37, 0.5, 0.71, -0.29, 1234.9}) {
    const double phase = phases[i++];
    const std::vector<double> s = ramp_reference(x0, 1.0, a_dt2, phase);
    const FollowRun q = follow_reference(s, true);
    CHECK(q.max_d2r > a_dt2 + 0.5);  // the rounding really exceeds the limit somewhere
    CHECK(q.limited == 0);
    CHECK(q.on_target);
    CHECK(q.off_smooth <= 0.5 + 1e-9);
    CHECK(q.max_dinc <= a_dt2 + 2.0 + 1e-9);
    CHECK(follow_reference(s, false).limited > 0);  // the smooth value unknown: falls back
    const FollowRun t = follow_reference(s, true, 37.0);  // re-based every 37 steps
    CHECK(t.limited == 0 && t.on_target && t.max_dinc == q.max_dinc);
    CHECK(q.excess <= 2.0 + 1e-9);  // rounding does not accumulate: a·dt² per tick, ±2 steps
    CHECK(follow_reference(ramp_reference(x0, 1.05, a_dt2, phase), true).limited > 0);
    const FollowRun fast = follow_reference(ramp_reference(x0, 1.2, a_dt2, phase), true);
    CHECK(fast.limited > 0 && fast.excess <= 2.0 + 1e-9);  // beyond a: the limit holds
  }
  // whatever the smooth value says, the stage's step rate changes by at most a·dt² + 2 steps
  // per tick: at 10 steps per tick on its (rounded) target, a still smooth value cannot stop it
  fb::Follower f;
  double p = 0.0;
  for (int k = 1; k <= 5; ++k) {  // tracked exactly: 2, 4, 6, 8, 10 steps per tick
    const double r = p + 2.0 * k;
    f.next(r, p, 1e9, dt, 5000.0f, acc, k >= 4 ? 7.0 : NAN);
    p = r;
  }
  CHECK(f.limited == 0);
  const float v = f.next(p, p, 1e9, dt, 5000.0f, acc, 7.0);  // smooth: at rest since 2 ticks
  CHECK(f.limited == 1 && fabsf(v - 1000.0f) <= acc * dt * 1.0001f);
}

// STOP in the middle of a move brakes at the acceleration limit to a standstill.
static void test_stop_brakes() {
  TestFlash flash;
  Board b(&flash);
  CHECK(b.home());
  CHECK(is_ok(b.send("LIMITS -720 720 180 720"), "LIMITS"));
  CHECK(is_ok(b.send("T 1 170"), "T"));
  for (int k = 0; k < 150; ++k) b.ctl->tick(0.01f);
  CHECK(b.stepper.velocity() > 100.0);  // moving
  CHECK(is_ok(b.send("STOP", false), "STOP"));
  double v_prev = b.stepper.velocity();
  bool smooth = true;
  for (int k = 0; k < 200; ++k) {
    b.ctl->tick(0.01f);
    const double v = b.stepper.velocity();
    smooth = smooth && fabs(v - v_prev) <= 200.0 * 1.0001 && fabs(v) <= fabs(v_prev);
    v_prev = v;
  }
  CHECK(smooth);  // 720°/s² = 20000 steps/s²: at most 200 steps/s less per tick
  CHECK(v_prev == 0.0);
  const int32_t held = b.stepper.position();
  for (int k = 0; k < 100; ++k) b.ctl->tick(0.01f);
  CHECK(b.stepper.position() == held);
}

int main(int argc, char** argv) {
  const std::string dir = argc > 1 ? argv[1] : "data/vectors";
  test_crc();
  test_limiter();
  test_fir_vectors(dir);
  test_store_faults();
  test_checksum_required();
  test_protocol_faults();
  test_idle_return();
  test_follower();
  test_follower_tracking_accel();
  test_follower_quantised();
  test_stop_brakes();
  return test_summary();
}
