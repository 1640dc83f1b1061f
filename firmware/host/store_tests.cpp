// The coefficient store at boot: what it loads and what STATUS says. A damaged store (zero-length,
// truncated, zeroed, any one flipped bit, trailing bytes, a set for another tick, a write cut after
// any byte) is reported as store=corrupt and counted once in errors, never taken for a valid set;
// nothing stored is store=default; a valid set is store=flash. Run: fb_store_tests
#include <stdint.h>

#include <string>
#include <vector>

#include "core_test.h"
#include "default_shaper.h"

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
  return r.store == "corrupt" && r.errors == "1" && r.crc == DEFAULT_SHAPER_CRC32 &&
         r.taps == DEFAULT_SHAPER_TAPS;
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
  CHECK(empty.store == "default" && empty.errors == "0" && empty.crc == DEFAULT_SHAPER_CRC32);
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
  CHECK(good.size() == 16 + 40 * 4 + 4);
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
  memcpy(flash.data.data() + 8, &ts, 4);
  const uint32_t bc = fb::crc32(flash.data.data(), flash.data.size() - 4);
  memcpy(flash.data.data() + flash.data.size() - 4, &bc, 4);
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
    const size_t n_new = 16 + 33 * 4 + 4;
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
    CHECK(corrupt >= n_new - 5);  // all but the cuts inside the unchanged magic "FBS1"
  }
}

int main() {
  test_nothing_stored_and_valid();
  test_damaged_blobs();
  test_largest_set();
  test_power_cut_every_byte();
  return test_summary();
}
