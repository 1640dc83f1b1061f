// Unit tests of the firmware core (ctest). Run: fb_core_tests <data/vectors folder>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <string>
#include <vector>

#include "fb_core.h"
#include "file_flash.h"
#include "sim_stepper.h"

static int g_failed = 0, g_checks = 0;
#define CHECK(cond)                                                      \
  do {                                                                   \
    ++g_checks;                                                          \
    if (!(cond)) {                                                       \
      ++g_failed;                                                        \
      fprintf(stderr, "%s:%d: CHECK failed: %s\n", __FILE__, __LINE__, #cond); \
    }                                                                    \
  } while (0)

static std::string with_checksum(const std::string& s) {
  char buf[8];
  snprintf(buf, sizeof buf, "*%02X", fb::xor_checksum(s.data(), s.size()));
  return s + buf;
}

struct Board {
  fb::SimStepper stepper;
  fb::RamFlash* flash;
  fb::Controller* ctl;
  char out[512];
  explicit Board(fb::RamFlash* f) : flash(f), ctl(new fb::Controller(&stepper, f)) { ctl->boot(); }
  ~Board() { delete ctl; }
  std::string send(const std::string& line, bool checksum = true) {
    const std::string l = checksum ? with_checksum(line) : line;
    ctl->handle_line(l.data(), l.size(), out, sizeof out);
    return out;
  }
};

static std::string hex_taps(const std::vector<float>& t, size_t from, size_t k) {
  std::string s;
  char b[9];
  for (size_t i = from; i < from + k && i < t.size(); ++i) {
    uint32_t bits;
    memcpy(&bits, &t[i], 4);
    snprintf(b, sizeof b, "%08x", bits);
    s += b;
  }
  return s;
}

static bool upload(Board& b, const std::vector<float>& taps, size_t cut = SIZE_MAX) {
  const uint32_t crc = fb::crc32(reinterpret_cast<const uint8_t*>(taps.data()), taps.size() * 4);
  char cmd[64];
  snprintf(cmd, sizeof cmd, "UB %zu %08x", taps.size(), crc);
  if (b.send(cmd).rfind("OK", 0) != 0) return false;
  for (size_t i = 0; i < taps.size(); i += 16) {
    if (i >= cut) return false;
    if (b.send("UC " + std::to_string(i) + " " + hex_taps(taps, i, 16)).rfind("OK", 0) != 0)
      return false;
  }
  return b.send("UE").rfind("OK UE", 0) == 0;
}

static void test_crc() {
  const char* s = "123456789";
  CHECK(fb::crc32(reinterpret_cast<const uint8_t*>(s), 9) == 0xCBF43926u);
}

static void test_limiter() {
  fb::Units u;  // 10000 steps per stage revolution
  fb::Limiter lim;
  const double at179 = lim.apply(179.0, 0.0, u);
  const double next = lim.apply(-179.0, at179, u);
  CHECK(fabs(u.steps_to_deg(next - at179) - 2.0) < 1e-9);   // 2°, not 358° back
  CHECK(fabs(lim.apply(10.0, u.deg_to_steps(720.0), u) - u.deg_to_steps(730.0)) < 1e-6);
  lim.min_steps = u.deg_to_steps(-180.0), lim.max_steps = u.deg_to_steps(180.0);
  // at 170°, the shortest way to −170° crosses 180°: out of range, so it goes the long way
  CHECK(fabs(u.steps_to_deg(lim.apply(-170.0, u.deg_to_steps(170.0), u)) + 170.0) < 1e-9);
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
  fb::RamFlash flash;
  Board b(&flash);
  const uint32_t crc0 = b.ctl->store().crc();  // the built-in default
  std::vector<float> taps(40, 1.0f / 40);
  CHECK(upload(b, taps));
  const uint32_t crc1 = b.ctl->store().crc();
  CHECK(crc1 != crc0 && b.ctl->store().size() == 40);
  // a cut upload, a corrupt chunk, a wrong CRC: the active set stays
  std::vector<float> other(32, 1.0f / 32);
  CHECK(!upload(b, other, 16));
  CHECK(b.send("UE").rfind("ERR 7", 0) == 0 || b.send("UE").rfind("ERR 6", 0) == 0);
  CHECK(b.ctl->store().crc() == crc1);
  CHECK(b.send("UB 32 deadbeef").rfind("OK", 0) == 0);
  CHECK(b.send("UC 0 " + hex_taps(other, 0, 16)).rfind("OK", 0) == 0);
  CHECK(b.send("UC 16 " + hex_taps(other, 16, 16)).rfind("OK", 0) == 0);
  CHECK(b.send("UE").rfind("ERR 7 CRC", 0) == 0);
  CHECK(b.ctl->store().crc() == crc1);
  CHECK(b.send("UB 32 00000000").rfind("OK", 0) == 0);
  CHECK(b.send("UC 16 " + hex_taps(other, 0, 16)).rfind("ERR 6", 0) == 0);  // out of order
  CHECK(b.send("UB 2 00000000").rfind("OK", 0) == 0);
  CHECK(b.send("UC 0 7fc00000").rfind("ERR 5", 0) == 0);  // a NaN tap
  CHECK(b.send("UB 5000 00000000").rfind("ERR 8", 0) == 0);  // above kMaxTaps
  flash.fail_next = true;
  CHECK(!upload(b, other));  // the flash write fails: nothing activates
  CHECK(b.ctl->store().crc() == crc1);
  // a restart (a new controller on the same flash) keeps the committed set
  Board again(&flash);
  CHECK(again.ctl->store().crc() == crc1 && again.ctl->store().size() == 40);
}

static void test_protocol_faults() {
  fb::RamFlash flash;
  Board b(&flash);
  CHECK(b.send("HELLO 1", false).rfind("OK HELLO 1", 0) == 0);
  CHECK(b.send("HELLO 2", false).rfind("ERR 11", 0) == 0);
  CHECK(b.send("HELLO nan", false).rfind("ERR 4", 0) == 0);  // found by the fuzzer (UB)
  CHECK(b.send("HELLO 1e99", false).rfind("ERR 4", 0) == 0);
  CHECK(b.send("T 1 10", false).rfind("ERR 1", 0) == 0);  // moving needs a checksum
  CHECK(b.send("T 1 10*00", false).rfind("ERR 1", 0) == 0);
  CHECK(b.send("T 1 10").rfind("ERR 10", 0) == 0);  // not homed yet
  CHECK(b.send("HOME").rfind("OK HOME", 0) == 0);
  for (int k = 0; k < 6000 && b.ctl->state() == fb::State::kHoming; ++k) b.ctl->tick(0.01f);
  CHECK(b.ctl->state() == fb::State::kIdle);
  CHECK(b.send("T 1 10").rfind("OK T 1", 0) == 0);
  const int32_t held = b.ctl->target_steps();
  for (const char* bad : {"T 2 nan", "T 2 inf", "T 2 -inf", "T 2 1e9", "T 2 ten", "T x 1"})
    CHECK(b.send(bad).rfind("ERR", 0) == 0);
  CHECK(b.ctl->target_steps() == held);  // the motor holds its last valid target
  std::string big(300, 'A');
  b.ctl->handle_line(big.data(), big.size(), b.out, sizeof b.out);
  CHECK(strncmp(b.out, "ERR 2", 5) == 0);
  srand(7);
  for (int k = 0; k < 2000; ++k) {  // random bytes never crash and never move the target
    char junk[80];
    const size_t n = size_t(rand() % 79);
    for (size_t i = 0; i < n; ++i) junk[i] = char(rand() % 256);
    b.ctl->handle_line(junk, n, b.out, sizeof b.out);
    CHECK(strncmp(b.out, "ERR", 3) == 0 || strncmp(b.out, "OK", 2) == 0);
  }
  CHECK(b.ctl->target_steps() == held);
  CHECK(b.send("T 3 20").rfind("OK T 3", 0) == 0);  // and the link still works
  CHECK(b.send("STATUS", false).find("gaps=1") != std::string::npos);
}

static void test_idle_return() {
  fb::RamFlash flash;
  Board b(&flash);
  b.send("HOME");
  for (int k = 0; k < 6000 && b.ctl->state() == fb::State::kHoming; ++k) b.ctl->tick(0.01f);
  CHECK(b.send("IDLE 45 2").rfind("OK IDLE", 0) == 0);
  CHECK(b.send("T 1 90").rfind("OK", 0) == 0);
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

// STOP in the middle of a move brakes at the acceleration limit to a standstill.
static void test_stop_brakes() {
  fb::RamFlash flash;
  Board b(&flash);
  b.send("HOME");
  for (int k = 0; k < 6000 && b.ctl->state() == fb::State::kHoming; ++k) b.ctl->tick(0.01f);
  CHECK(b.ctl->state() == fb::State::kIdle);
  CHECK(b.send("LIMITS -720 720 180 720").rfind("OK", 0) == 0);
  CHECK(b.send("T 1 170").rfind("OK", 0) == 0);
  for (int k = 0; k < 150; ++k) b.ctl->tick(0.01f);
  CHECK(b.stepper.velocity() > 100.0);  // moving
  CHECK(b.send("STOP", false).rfind("OK STOP", 0) == 0);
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
  test_protocol_faults();
  test_idle_return();
  test_follower();
  test_stop_brakes();
  printf("%d passed, %d failed\n", g_checks - g_failed, g_failed);
  return g_failed == 0 ? 0 : 1;
}
