// The coefficient store at boot: what it loads and what STATUS says. A damaged store (zero-length,
// truncated, zeroed, any one flipped bit, trailing bytes, a set for another tick, a write cut after
// any byte) is reported as store=corrupt and counted once in errors, never taken for a valid set;
// nothing stored is store=default; a valid set is store=flash. Run: fb_store_tests
#include <stdint.h>

#include <string>
#include <vector>

#include "core_test.h"
#include "default_strategy.h"

struct Boot {
  std::string store, errors;
  uint32_t crc;
  uint32_t taps;
};

static Boot boot(TestFlash& flash) {
  Board b(&flash);
  const Reply s = b.status();
  b.status();  // asking twice counts nothing more
  const Reply again = b.status();
  CHECK(again.field("errors") == s.field("errors"));
  return Boot{s.field("store"), s.field("errors"), b.ctl->store().crc(), b.ctl->store().size()};
}

static bool is_corrupt(const Boot& r) {
  return r.store == "corrupt" && r.errors == "1" && r.crc == DEFAULT_STRATEGY_CRC32 &&
         r.taps == DEFAULT_STRATEGY_TAPS;
}

static std::vector<float> ramp_taps(size_t n) {  // a valid, asymmetric set: Σh = 1
  std::vector<float> t(n);
  double sum = 0.0;
  for (size_t i = 0; i < n; ++i) sum += double(i + 1);
  for (size_t i = 0; i < n; ++i) t[i] = float(double(i + 1) / sum);
  return t;
}

static void test_nothing_stored_and_valid() {
  TestFlash flash;
  const Boot empty = boot(flash);
  CHECK(empty.store == "default" && empty.errors == "0" && empty.crc == DEFAULT_STRATEGY_CRC32);
  const auto taps = ramp_taps(40);
  {
    Board b(&flash);
    CHECK(upload(b, taps));
    CHECK(b.status().field("store") == "flash");  // committed since boot
  }
  const Boot ok = boot(flash);
  CHECK(ok.store == "flash" && ok.errors == "0" && ok.crc == taps_crc(taps) && ok.taps == 40);
}

static void test_damaged_blobs() {
  TestFlash flash;
  const auto taps = ramp_taps(40);
  {
    Board b(&flash);
    CHECK(upload(b, taps));
  }
  const std::vector<uint8_t> good = flash.data;
  CHECK(good.size() == 20 + 40 * 4 + 4);  // "FBS2", gen, n, ts_us, crc, taps, crc32
  flash.data.clear();  // zero-length, but stored
  CHECK(is_corrupt(boot(flash)));
  size_t truncated = 0, flipped = 0;
  for (size_t n = 1; n < good.size(); ++n) {  // every truncation
    flash.data.assign(good.begin(), good.begin() + long(n));
    truncated += is_corrupt(boot(flash));
  }
  CHECK(truncated == good.size() - 1);
  flash.data.assign(good.size(), 0);  // zeroed
  CHECK(is_corrupt(boot(flash)));
  flash.data.assign(good.size(), 0xff);  // erased NOR flash
  CHECK(is_corrupt(boot(flash)));
  for (size_t bit = 0; bit < good.size() * 8; ++bit) {  // every single flipped bit
    flash.data = good;
    flash.data[bit / 8] ^= uint8_t(1u << (bit % 8));
    flipped += is_corrupt(boot(flash));
  }
  CHECK(flipped == good.size() * 8);
  flash.data = good;
  flash.data.push_back(0);  // a trailing byte
  CHECK(is_corrupt(boot(flash)));
  // a whole, self-consistent blob for another tick (5 ms): not runnable here
  flash.data = good;
  const uint32_t ts = 5000;
  memcpy(flash.data.data() + 12, &ts, 4);
  reseal(flash.data);
  CHECK(is_corrupt(boot(flash)));
  // a resealed blob whose taps do not sum to 1 (a bug upstream, not damage): not run either
  flash.data = good;
  const float tap = 0.5f;
  memcpy(flash.data.data() + 20, &tap, 4);
  reseal(flash.data);
  CHECK(is_corrupt(boot(flash)));
  // and back: the intact blob loads again, and a commit after a corrupt boot is store=flash
  flash.data = good;
  const Boot ok = boot(flash);
  CHECK(ok.store == "flash" && ok.crc == taps_crc(taps));
  flash.data.assign(good.begin(), good.begin() + 20);
  Board b(&flash);
  CHECK(b.status().field("store") == "corrupt");
  const auto other = ramp_taps(24);
  CHECK(upload(b, other));
  CHECK(b.status().field("store") == "flash" && b.status().field("errors") == "1");
  const Boot after = boot(flash);
  CHECK(after.store == "flash" && after.errors == "0" && after.crc == taps_crc(other));
}

// The largest set (4096 taps) is stored and loaded whole; one byte more is damage.
static void test_largest_set() {
  TestFlash flash;
  const std::vector<float> taps(fb::kMaxTaps, 1.0f / float(fb::kMaxTaps));
  {
    Board b(&flash);
    CHECK(upload(b, taps));
  }
  const Boot ok = boot(flash);
  CHECK(ok.store == "flash" && ok.taps == fb::kMaxTaps && ok.crc == taps_crc(taps));
  flash.data.push_back(0x5a);
  CHECK(is_corrupt(boot(flash)));
}

// Power cut after every byte of a commit, on a flash that does NOT write atomically (the blob
// truncated to what was written, or written in place over the old one): the next boot loads the
// new set only if the whole blob was written, the old one only if its bytes are all still there,
// and otherwise reports store=corrupt — never a mixture as valid. (On the board's atomic flashes
// the old set survives: see core_tests.)
static void test_power_cut_every_byte() {
  const auto old_taps = ramp_taps(40), new_taps = ramp_taps(33);
  for (bool in_place : {false, true}) {
    TestFlash flash;
    {
      Board b(&flash);
      CHECK(upload(b, old_taps));
    }
    const std::vector<uint8_t> old_blob = flash.data;
    const size_t n_new = 20 + 33 * 4 + 4;
    size_t good = 0, corrupt = 0;
    for (size_t cut = 0; cut <= n_new; ++cut) {
      flash.data = old_blob;
      flash.in_place = in_place;
      flash.cut_after = long(cut);
      {
        Board b(&flash);
        const bool committed = upload(b, new_taps);
        CHECK(committed == (cut == n_new));
        // the running board keeps the old set when the write did not complete
        CHECK(b.ctl->store().crc() == (committed ? taps_crc(new_taps) : taps_crc(old_taps)));
      }
      // what the flash now holds decides: exactly the new blob, exactly the old one (a cut in
      // place before the first differing byte), or damage — which must be reported
      const bool holds_old = flash.data == old_blob;
      const Boot r = boot(flash);
      const bool right = cut == n_new ? r.store == "flash" && r.crc == taps_crc(new_taps)
                         : holds_old  ? r.store == "flash" && r.crc == taps_crc(old_taps)
                                      : is_corrupt(r);
      good += right && (cut == n_new || holds_old || r.errors == "1");
      corrupt += !holds_old && cut != n_new;
    }
    CHECK(good == n_new + 1);
    CHECK(corrupt >= n_new - 5);  // all but the cuts inside the unchanged magic "FBS2"
  }
}

// Two slots (a flash that does not write atomically offers a second one): a power cut after
// any byte of a commit, truncating or in place, leaves the old set loadable 100 % of the time,
// and the complete write loads the new one. Commits alternate between the slots.
static void test_two_slots_power_cut_every_byte() {
  const auto set1 = ramp_taps(40), set2 = ramp_taps(29), set3 = ramp_taps(33);
  for (bool in_place : {false, true}) {
    TestFlash a, b;
    a.other = &b;
    {
      Board x(&a);
      CHECK(upload(x, set1));  // slot A, gen 1
      CHECK(!a.data.empty() && b.data.empty());
      CHECK(upload(x, set2));  // slot B, gen 2: A still holds set 1
    }
    CHECK(!b.data.empty());
    const std::vector<uint8_t> a0 = a.data, b0 = b.data;
    const size_t n3 = 20 + 33 * 4 + 4;
    size_t old_kept = 0, new_loaded = 0, damage_counted = 0;
    for (size_t cut = 0; cut <= n3; ++cut) {
      a.data = a0, b.data = b0;
      a.in_place = b.in_place = in_place;
      a.cut_after = long(cut);  // set 3 goes to slot A, the one not holding the active set 2
      {
        Board x(&a);
        CHECK(x.ctl->store().crc() == taps_crc(set2));
        CHECK(upload(x, set3) == (cut == n3));
      }
      CHECK(b.data == b0);  // the active set's slot was never written
      a.cut_after = -1;
      const Boot r = boot(a);
      if (cut == n3) {
        new_loaded += r.store == "flash" && r.crc == taps_crc(set3) && r.errors == "0";
      } else {
        old_kept += r.store == "flash" && r.crc == taps_crc(set2);
        // a damaged spare slot is counted once; an untouched one (a cut inside the unchanged
        // magic, in place) is not
        damage_counted += r.errors == (a.data == a0 ? "0" : "1");
      }
    }
    CHECK(old_kept == n3 && new_loaded == 1 && damage_counted == n3);
    // and the next commit goes to slot B again
    const std::vector<uint8_t> a3 = a.data;
    {
      Board x(&a);
      CHECK(upload(x, set1));
    }
    CHECK(a.data == a3 && b.data != b0);
    CHECK(boot(a).crc == taps_crc(set1));
  }
}

// The generation counter survives its wrap (2^32 − 1 → 0); both slots damaged is corrupt; a
// set stored by the previous firmware ("FBS1", no generation) still loads.
static void test_two_slots_generations_and_old_format() {
  const auto set1 = ramp_taps(40), set2 = ramp_taps(29);
  TestFlash a, b;
  a.other = &b;
  {
    Board x(&a);
    CHECK(upload(x, set1) && upload(x, set2));
  }
  CHECK(a.data.size() == 20 + 40 * 4 + 4 && b.data.size() == 20 + 29 * 4 + 4);
  if (a.data.size() < 40 || b.data.size() < 40) return;  // (nothing to patch)
  const uint32_t top = 0xFFFFFFFFu, zero = 0;
  memcpy(a.data.data() + 4, &top, 4);   // set 1 at gen 2^32 − 1
  memcpy(b.data.data() + 4, &zero, 4);  // set 2 at gen 0: the newer one
  reseal(a.data), reseal(b.data);
  CHECK(boot(a).crc == taps_crc(set2));
  memcpy(b.data.data() + 4, &top, 4);  // and the other way round: set 1 (A) at 0 is newer
  memcpy(a.data.data() + 4, &zero, 4);
  reseal(a.data), reseal(b.data);
  CHECK(boot(a).crc == taps_crc(set1));
  const uint32_t five = 5;  // equal generations (never written so): slot A
  memcpy(a.data.data() + 4, &five, 4), memcpy(b.data.data() + 4, &five, 4);
  reseal(a.data), reseal(b.data);
  CHECK(boot(a).crc == taps_crc(set1));
  const std::vector<uint8_t> keep_a = a.data;
  a.data[30] ^= 4, b.data[30] ^= 4;  // both damaged
  CHECK(is_corrupt(boot(a)));
  // the previous firmware's blob: "FBS1", n, ts_us, crc, taps, crc32
  TestFlash old;
  std::vector<uint8_t> v1(keep_a.begin(), keep_a.end());
  v1.erase(v1.begin() + 4, v1.begin() + 8);  // drop the generation
  const uint32_t magic1 = 0x31534246u;
  memcpy(v1.data(), &magic1, 4);
  reseal(v1);
  old.data = v1, old.stored = true;
  const Boot r = boot(old);
  CHECK(r.store == "flash" && r.errors == "0" && r.crc == taps_crc(set1) && r.taps == 40);
}

int main() {
  test_nothing_stored_and_valid();
  test_damaged_blobs();
  test_largest_set();
  test_power_cut_every_byte();
  test_two_slots_power_cut_every_byte();
  test_two_slots_generations_and_old_format();
  return test_summary();
}
