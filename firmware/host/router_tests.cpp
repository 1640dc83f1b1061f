// The move-aware router (router.h) and its upload (US), storage (FBS3) and STATUS fields.
// Truth: K = 1 against the single FIR (fir.h) bit for bit; K = 2 against two single FIRs fed the
// class inputs worked out by hand; re-basing against the same run without it, minus the turn.
// Run: fb_router_tests
#include <math.h>
#include <stdint.h>
#include <stdlib.h>

#include <string>
#include <vector>

#include "core_test.h"
#include "default_strategy.h"

static uint32_t bits(float v) {
  uint32_t b;
  memcpy(&b, &v, 4);
  return b;
}

static std::vector<float> random_taps(size_t n, unsigned seed) {  // ≥ 0, Σh = 1 (in double)
  srand(seed);
  std::vector<double> d(n);
  double sum = 0;
  for (auto& v : d) sum += (v = 0.05 + double(rand()) / RAND_MAX);
  std::vector<float> t(n);
  for (size_t i = 0; i < n; ++i) t[i] = float(d[i] / sum);
  return t;
}

// K = 1: the single FIR bit for bit, through steps, holds (the still-class shortcut) and shifts.
static void test_one_class_is_the_fir() {
  const auto taps = random_taps(97, 1);
  const uint32_t n = 97, none = 0;
  static fb::Fir fir;
  static fb::Router router;
  fir.set_taps(taps.data(), n, 250.0f);
  router.set(taps.data(), &n, 1, &none, 250.0f);
  srand(2);
  float x = 250.0f;
  size_t same = 0, total = 0;
  for (int k = 0; k < 3000; ++k) {
    if (rand() % 60 == 0) x = float(rand() % 20000 - 10000) + 0.37f;  // a jump, then a hold
    if (rand() % 400 == 0) x += float(rand() % 7) * 0.01f;
    if (k % 700 == 699) {  // re-basing a turn away
      fir.shift(10000.0f);
      router.shift(10000.0f);
      x -= 10000.0f;
    }
    same += bits(fir.step(x)) == bits(router.step(x));
    ++total;
  }
  CHECK(same == total);
  CHECK(router.classes() == 1 && router.size() == 97);
  printf("one class: %zu of %zu outputs bit-identical to the FIR\n", same, total);
}

// K = 2: each increment goes whole to its class; a new small target mid-move goes to class 0
// while class 1 is still moving; the output is the two FIRs' sum, bit for bit, and ends on the
// target.
static void test_two_classes_route_a_mid_move_target() {
  const auto t0 = random_taps(37, 3), t1 = random_taps(61, 4);
  std::vector<float> taps(t0);
  taps.insert(taps.end(), t1.begin(), t1.end());
  const uint32_t n[2] = {37, 61}, edges[1] = {500};
  static fb::Router router;
  static fb::Fir f0, f1;
  router.set(taps.data(), n, 2, edges, 100.0f);
  f0.set_taps(t0.data(), 37, 100.0f);
  f1.set_taps(t1.data(), 61, 0.0f);
  // targets: hold 100; +3000 at 10 (large: class 1); +200 at 30, mid-move (small: class 0);
  // −500 at 50 (on the edge: class 0); −4200 at 60 (large: class 1); then hold
  float u0 = 100.0f, u1 = 0.0f, x = 100.0f;
  size_t same = 0;
  float y = 0.0f;
  for (int k = 0; k < 400; ++k) {
    if (k == 10) x += 3000.0f, u1 += 3000.0f;
    if (k == 30) x += 200.0f, u0 += 200.0f;
    if (k == 50) x -= 500.0f, u0 -= 500.0f;
    if (k == 60) x -= 4200.0f, u1 -= 4200.0f;
    const float want = f0.step(u0) + f1.step(u1);
    y = router.step(x);
    same += bits(y) == bits(want);
  }
  CHECK(same == 400);
  CHECK(fabsf(router.level_of(0) - u0) == 0.0f && fabsf(router.level_of(1) - u1) == 0.0f);
  CHECK(fabsf(y - x) < 1e-3f);  // every class still for its length: the target
  printf("two classes: %zu of 400 outputs bit-identical to the two FIRs' sum\n", same);
}

// Re-basing with classes: shift() mid-move moves the output by exactly the turn (to float32
// rounding) in every later tick; level() keeps each class within a turn when large moves go one
// way and small ones come back (the target stays, the class levels would drift apart).
static void test_rebasing_and_levels() {
  const auto t0 = random_taps(23, 5), t1 = random_taps(41, 6);
  std::vector<float> taps(t0);
  taps.insert(taps.end(), t1.begin(), t1.end());
  const uint32_t n[2] = {23, 41}, edges[1] = {1000};
  static fb::Router a, b;
  a.set(taps.data(), n, 2, edges, 9000.0f);
  b.set(taps.data(), n, 2, edges, 9000.0f);
  double worst = 0.0;
  for (int k = 0; k < 200; ++k) {
    const float x = k < 5 ? 9000.0f : (k < 12 ? 12000.0f : 12150.0f);  // large, then small
    const float ya = a.step(x);
    const float yb = b.step(k >= 8 ? x - 10000.0f : x);
    if (k == 7) b.shift(10000.0f);  // after the tick, as the controller does
    if (k >= 8) worst = fmax(worst, fabs(double(yb) - (double(ya) - 10000.0)));
  }
  CHECK(worst < 1e-2);
  // large moves up (class 1) and small ones back (class 0): 400 cycles of +3000, 10 × −300
  static fb::Router r;
  r.set(taps.data(), n, 2, edges, 0.0f);
  float x = 0.0f, worst_level = 0.0f;
  double exact_y = 0.0, worst_y = 0.0;
  for (int cycle = 0; cycle < 400; ++cycle) {
    for (int j = 0; j < 11; ++j) {
      x += j == 0 ? 3000.0f : -300.0f;
      for (int t = 0; t < (j == 10 ? 60 : 1); ++t) {
        const float y = r.step(x);
        r.level(10000.0f);
        worst_level = fmaxf(worst_level, fmaxf(fabsf(r.level_of(0)), fabsf(r.level_of(1))));
        exact_y = y;
      }
    }
    worst_y = fmax(worst_y, fabs(exact_y - double(x)));  // all still: on the target
  }
  printf("levels: largest |u_k| %.0f steps over 400 cycles (1.2e6 steps routed up), worst "
         "|y - target| at rest %.2g steps\n", worst_level, worst_y);
  CHECK(worst_level < 2 * 10000.0f + 3000.0f);
  CHECK(worst_y < 1e-2);
}

// ---- the controller: US, STATUS, the store ---------------------------------------------------

static std::string us_line(uint32_t k, const std::vector<float>& taps, const uint32_t* n,
                           const uint32_t* edges, uint32_t crc, uint32_t ts = 10000) {
  std::string s = "US " + std::to_string(k);
  char hex[16];
  snprintf(hex, sizeof hex, " %08x", crc);
  s += hex + (" " + std::to_string(ts));
  for (uint32_t j = 0; j < k; ++j) s += " " + std::to_string(n[j]);
  for (uint32_t j = 0; j + 1 < k; ++j) s += " " + std::to_string(edges[j]);
  return s;
}

// US, every UC chunk (up to `cut`), then UE: the last reply.
static Reply upload_strategy(Board& b, const std::string& us, const std::vector<float>& taps,
                             size_t cut = SIZE_MAX) {
  Reply r = b.send(us);
  if (!is_ok(r, "US")) return r;
  for (size_t i = 0; i < taps.size() && i < cut; i += 16) {
    r = b.send("UC " + std::to_string(i) + " " + hex_taps(taps, i, 16));
    if (!is_ok(r, "UC")) return r;
  }
  return b.send("UE");
}

struct Two {  // a K = 2 set: 37 + 61 taps, the edge at 500 steps
  std::vector<float> t0 = random_taps(37, 7), t1 = random_taps(61, 8), all;
  uint32_t n[2] = {37, 61}, edges[1] = {500};
  Two() {
    all = t0;
    all.insert(all.end(), t1.begin(), t1.end());
  }
  std::string us() const { return us_line(2, all, n, edges, taps_crc(all)); }
};

static std::string hex8(uint32_t v) {
  char b[12];
  snprintf(b, sizeof b, "%08x", v);
  return b;
}

static void test_default_and_status_fields() {
  TestFlash flash;
  Board b(&flash);
  const Reply s = b.status();
  // the generated default: its classes, lengths, edges and CRCs as the header says
  std::string taps, crcs;
  for (uint32_t j = 0, off = 0; j < DEFAULT_STRATEGY_CLASSES; off += default_strategy_n[j], ++j) {
    taps += (j ? "," : "") + std::to_string(default_strategy_n[j]);
    crcs += (j ? "," : "") + hex8(fb::crc32(reinterpret_cast<const uint8_t*>(
                                                 default_strategy_taps + off),
                                             default_strategy_n[j] * 4));
  }
  CHECK(s.field("store") == "default");
  CHECK(s.field("classes") == std::to_string(DEFAULT_STRATEGY_CLASSES));
  CHECK(s.field("class_taps") == taps && s.field("class_crc") == crcs);
  CHECK(s.field("edges") == std::to_string(default_strategy_edges[0]));
  CHECK(s.field("taps") == std::to_string(DEFAULT_STRATEGY_TAPS));
  CHECK(b.ctl->router().classes() == DEFAULT_STRATEGY_CLASSES &&
        b.ctl->router().size() == DEFAULT_STRATEGY_TAPS);
  CHECK(s.raw.size() + 1 <= fb::kMaxReply);
  const Reply h = b.send("HELLO 1", false);
  CHECK(is_ok(h, "HELLO") && h.field("classes") == "3");
}

// Commit a K = 2 set, restart: the same set runs from flash (FBS3); a small move is shaped by
// class 0 alone and a large one by class 1 alone (each against its own single FIR).
static void test_upload_store_round_trip_and_routing() {
  const Two two;
  TestFlash flash;
  {
    Board b(&flash);
    const Reply r = upload_strategy(b, two.us(), two.all);
    CHECK(is_ok(r, "UE") && r.fields.size() == 2 && r.fields[0] == "98" &&
          r.fields[1] == hex8(taps_crc(two.all)));
  }
  CHECK(flash.data.size() == 32 + 98 * 4 + 4 && memcmp(flash.data.data(), "FBS3", 4) == 0);
  Board b(&flash);
  const Reply s = b.status();
  CHECK(s.field("store") == "flash" && s.field("classes") == "2" && s.field("edges") == "500");
  CHECK(s.field("class_taps") == "37,61");
  CHECK(s.field("class_crc") == hex8(taps_crc(two.t0)) + "," + hex8(taps_crc(two.t1)));
  CHECK(s.field("crc") == hex8(taps_crc(two.all)) && s.field("taps") == "98");
  CHECK(b.home());
  for (const double deg : {9.0, 90.0}) {  // 250 steps (class 0), then +2250 steps (class 1)
    static fb::Fir ref;
    const double from = b.ctl->shaped_steps();
    const auto& h = deg < 18.0 ? two.t0 : two.t1;
    ref.set_taps(h.data(), h.size(), 0.0f);
    char line[48];
    snprintf(line, sizeof line, "T %d %.4f", deg < 18.0 ? 1 : 2, deg);
    CHECK(is_ok(b.send(line), "T"));
    const double step = b.ctl->target_steps() - b.ctl->unwrapped(from);
    double worst = 0.0;
    for (int k = 0; k < 120; ++k) {
      b.ctl->tick(0.01f);
      const double want = from + double(ref.step(float(step)));
      worst = fmax(worst, fabs(double(b.ctl->shaped_steps()) - want));
    }
    CHECK(worst < 1e-3);
  }
  // a K = 1 upload still writes the FBS2 blob firmware 0.2 reads
  CHECK(upload(b, two.t1));
  CHECK(memcmp(flash.data.data(), "FBS2", 4) == 0 && flash.data.size() == 20 + 61 * 4 + 4);
  CHECK(b.status().field("classes") == "1" && b.status().field("edges") == "-");
}

// Bad input: a named ERR, and the running set and flash untouched.
static void test_refusals_leave_the_set() {
  const Two two;
  TestFlash flash;
  Board b(&flash);
  CHECK(is_ok(upload_strategy(b, two.us(), two.all), "UE"));
  const std::vector<uint8_t> stored = flash.data;
  const std::string before = b.status().field("class_crc");
  const uint32_t crc = taps_crc(two.all);
  std::vector<float> bad_sum(two.all);
  bad_sum[40] += 0.01f;  // class 2 (index 37..97) no longer sums to 1
  const uint32_t n3[3] = {10, 20, 30}, e_down[2] = {900, 500}, n_big[2] = {4000, 200};
  struct Case {
    std::string us;
    const std::vector<float>* taps;
    size_t cut;
    int code;
    const char* name;
    const char* cmd;
    const char* why;
  } cases[] = {
      {us_line(3, two.all, n3, e_down, crc), &two.all, SIZE_MAX, 5, "RANGE", "US",
       "edges must be increasing whole steps, 1..1000000"},
      {us_line(2, two.all, n_big, two.edges, crc), &two.all, SIZE_MAX, 8, "SIZE", "US",
       "the classes' taps exceed 4096 in all"},
      {"US 4 " + hex8(crc) + " 10000 1 1 1 1 5 6 7", &two.all, SIZE_MAX, 8, "SIZE", "US",
       "K must be 1..3 classes"},
      {"US 2 " + hex8(crc) + " 10000 37 61", &two.all, SIZE_MAX, 4, "ARGS", "US", nullptr},
      {us_line(2, two.all, two.n, two.edges, crc, 5000), &two.all, SIZE_MAX, 5, "RANGE", "US",
       "ts_us must be 10000 (the board's 10 ms tick)"},
      {us_line(2, two.all, two.n, two.edges, crc ^ 1), &two.all, SIZE_MAX, 7, "CRC", "UE",
       "the taps do not match the CRC given to UB"},
      {us_line(2, two.all, two.n, two.edges, crc), &two.all, 64, 6, "UPLOAD_STATE", "UE",
       "UE before all n taps arrived"},
      {us_line(2, bad_sum, two.n, two.edges, taps_crc(bad_sum)), &bad_sum, SIZE_MAX, 5, "RANGE",
       "UE", "class 2's taps do not sum to 1 (+-1e-3)"},
  };
  for (const Case& c : cases) {
    const Reply r = upload_strategy(b, c.us, *c.taps, c.cut);
    const bool named = is_err(r, c.code, c.name, c.cmd) && (c.why == nullptr || r.text == c.why);
    if (!named) fprintf(stderr, "  %s -> %s\n", c.us.c_str(), r.raw.c_str());
    CHECK(named);
    CHECK(flash.data == stored && b.status().field("class_crc") == before);
    CHECK(b.status().field("upload") == "0");  // the refused upload is void
  }
}

// The FBS3 blob: every truncation and every flipped bit is store=corrupt (counted once), never a
// set; a resealed blob with a bad layout too.
static void test_damaged_strategy_blobs() {
  const Two two;
  TestFlash flash;
  {
    Board b(&flash);
    CHECK(is_ok(upload_strategy(b, two.us(), two.all), "UE"));
  }
  const std::vector<uint8_t> good = flash.data;
  auto corrupt = [&]() {
    Board b(&flash);
    const Reply s = b.status();
    return s.field("store") == "corrupt" && s.field("errors") == "1" &&
           s.field("crc") == hex8(DEFAULT_STRATEGY_CRC32);
  };
  size_t truncated = 0, flipped = 0;
  for (size_t n = 0; n < good.size(); ++n) {
    flash.data.assign(good.begin(), good.begin() + long(n));
    truncated += corrupt();
  }
  CHECK(truncated == good.size());
  for (size_t bit = 0; bit < good.size() * 8; ++bit) {
    flash.data = good;
    flash.data[bit / 8] ^= uint8_t(1u << (bit % 8));
    flipped += corrupt();
  }
  CHECK(flipped == good.size() * 8);
  const uint32_t bad[] = {1, 4, 0};  // K = 1 or 4 in an FBS3 header, an edge of 0
  const size_t at[] = {8, 8, 28};
  for (int i = 0; i < 3; ++i) {
    flash.data = good;
    memcpy(flash.data.data() + at[i], &bad[i], 4);
    reseal(flash.data);
    CHECK(corrupt());
  }
  flash.data = good;
  Board b(&flash);
  CHECK(b.status().field("store") == "flash" && b.status().field("classes") == "2");
}

// A strategy committed onto a two-slot flash that does not write atomically, the write cut after
// every byte: the next boot runs the old set (one shaper) or, only if written whole, the new
// strategy — never a mixture — and a damaged slot counts once in errors.
static void test_power_cut_while_committing_a_strategy() {
  const Two two;
  const auto old_taps = random_taps(24, 9);
  size_t right = 0, cuts = 0;
  const size_t len = 32 + 98 * 4 + 4;
  for (size_t cut = 0; cut <= len; ++cut, ++cuts) {
    TestFlash a, b;
    a.other = &b;
    {
      Board x(&a);
      CHECK(upload(x, old_taps));  // slot A: one shaper
      b.cut_after = long(cut);
      const bool committed = is_ok(upload_strategy(x, two.us(), two.all), "UE");
      CHECK(committed == (cut == len));
      CHECK(x.status().field("classes") == (committed ? "2" : "1"));  // the running set
    }
    Board y(&a);
    const Reply s = y.status();
    const bool is_new = s.field("classes") == "2" && s.field("crc") == hex8(taps_crc(two.all));
    const bool is_old = s.field("classes") == "1" && s.field("crc") == hex8(taps_crc(old_taps));
    const bool counted = s.field("errors") == "1";  // slot B holds a cut blob (even 0 bytes)
    right += cut == len ? is_new && s.field("errors") == "0" : is_old && counted;
  }
  CHECK(right == cuts);
}

int main() {
  test_one_class_is_the_fir();
  test_two_classes_route_a_mid_move_target();
  test_rebasing_and_levels();
  test_default_and_status_fields();
  test_upload_store_round_trip_and_routing();
  test_refusals_leave_the_set();
  test_damaged_strategy_blobs();
  test_power_cut_while_committing_a_strategy();
  return test_summary();
}
