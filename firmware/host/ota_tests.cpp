// Over-the-air update through the sketch's own path (OtaSession → EspOtaSlots → the esp_ota_*
// stand-ins → slot files and otadata on a disk that loses power, sim_disk.h), ctest:
//
// 1. SHA-256 against the NIST examples (FIPS 180-2 appendix B), streamed in odd pieces.
// 2. An update: OB, OC…, OE, OR (the sketch restarts), a trial boot, OV, permanent; a trial
//    not validated rolls back at the next power-on; the lines refuse what they must (bad hex,
//    a gap, a chunk beyond the size, a repeat of the last chunk is answered unchanged).
// 3. A corrupted image (one bit of one chunk) is refused by its SHA-256 and nothing can boot it.
// 4. A power cut at every event of an update (every byte into the slot, every step of every
//    otadata write, during OR's restart and OV), the disk coming back in each way a file
//    system may leave it: the board always boots a whole image, the old one or — only once
//    the trial was validated — the new one; power-cycled again without OV it runs the old one.
#include <functional>
#include <vector>

#include "flyingbelt.ino"
#include "ota_board.h"
#include "sim_disk.h"
#include "sketch_harness.h"

using fb::host::SimDisk;

static const std::string kPrefix = "/board/belt.flash";
static const char* kOld = "1.0.0";
static const char* kNew = "2.0.0";

// ---- SHA-256 -------------------------------------------------------------------------------
static std::string sha_hex(const std::string& s, size_t piece) {
  fb::Sha256 h;
  for (size_t i = 0; i < s.size(); i += piece)
    h.update(reinterpret_cast<const uint8_t*>(s.data()) + i, std::min(piece, s.size() - i));
  uint8_t d[fb::kSha256Bytes];
  h.finish(d);
  char hex[65];
  fb::sha256_hex(d, hex);
  return hex;
}

static void test_sha256() {
  const std::string million(1000000, 'a');
  struct { std::string msg, digest; } nist[] = {
      {"abc", "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad"},
      {"", "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855"},
      {"abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq",
       "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1"},
      {million, "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0"},
  };
  for (const auto& v : nist)
    for (size_t piece : {size_t(1), size_t(63), size_t(64), size_t(65), size_t(1000)})
      if (piece == 1 && v.msg.size() > 1000) continue;
      else CHECK(sha_hex(v.msg, piece) == v.digest);
}

// ---- driving the sketch ------------------------------------------------------------------
static std::string hex_of(const uint8_t* p, size_t n) {
  static const char k[] = "0123456789abcdef";
  std::string s;
  for (size_t i = 0; i < n; ++i) s += k[p[i] >> 4], s += k[p[i] & 15];
  return s;
}

static std::string sha_of(const std::vector<uint8_t>& b) {
  return sha_hex(std::string(b.begin(), b.end()), 4096);
}

// Power on: the boot loader picks the slot, then the sketch starts afresh (RAM lost).
static int power_on() {
  const int slot = host_board::boot();
  ota_slots.~EspOtaSlots();
  new (&ota_slots) EspOtaSlots();
  harness::power_on();
  return slot;
}

// One line to the board and its reply; an OR's restart boots again (restarted = true).
static bool restarted = false;
static std::string send(const std::string& line) {
  harness::take_output();
  restarted = false;
  try {
    harness::put(harness::with_checksum(line) + "\n");
  } catch (const host_board::Restart&) {
    const std::string reply = harness::take_output();
    restarted = true;
    power_on();
    return reply;
  }
  return harness::take_output();
}

static bool ok(const std::string& reply, const char* cmd) {
  return reply.rfind(std::string("OK ") + cmd, 0) == 0;
}

static std::vector<std::string> ota_lines(const std::vector<uint8_t>& img, const std::string& v,
                                          const std::string& sha) {
  std::vector<std::string> out = {"OB " + std::to_string(img.size()) + " " + sha + " " + v};
  for (size_t off = 0; off < img.size(); off += 64)
    out.push_back("OC " + std::to_string(off) + " " +
                  hex_of(img.data() + off, std::min<size_t>(64, img.size() - off)));
  out.push_back("OE");
  return out;
}

static std::vector<uint8_t> image(const char* version, size_t body = 300) {
  std::vector<uint8_t> b(body);
  for (size_t i = 0; i < body; ++i) b[i] = uint8_t(i * 7 + 3);
  return host_board::make_image(version, "flyingbelt", b);
}

static std::map<std::string, std::string> os_fields() {
  std::istringstream in(send("OS"));
  std::string okw, cmd, slot, version, boot;
  in >> okw >> cmd >> slot >> version >> boot;
  return {{"slot", slot}, {"version", version}, {"boot", boot}};
}

// A board flashed long ago with kOld in ota_0 (all on the medium).
static SimDisk factory_disk() {
  SimDisk disk;
  host_board::set_flash(kPrefix, &disk);
  host_board::set_ota(kPrefix, &disk);
  const auto img = image(kOld);
  fb::host::atomic_replace(disk, kPrefix + ".ota_0", img.data(), img.size());
  disk.sync_all();
  return disk;
}

static bool send_all(const std::vector<std::string>& lines) {
  for (const auto& l : lines)
    if (!ok(send(l), l.substr(0, 2).c_str())) return false;
  return true;
}

static std::vector<uint8_t> slot_bytes(SimDisk& disk, int k) {
  std::vector<uint8_t> b;
  disk.read(kPrefix + (k == 0 ? ".ota_0" : ".ota_1"), &b);
  return b;
}

static void test_update_and_roll_back() {
  SimDisk disk = factory_disk();
  CHECK(power_on() == 0);
  const auto running = slot_bytes(disk, 0);
  CHECK(os_fields()["version"] == kOld && os_fields()["boot"] == "valid");
  const auto img = image(kNew);
  CHECK(send_all(ota_lines(img, kNew, sha_of(img))));
  CHECK(host_board::ota_state(1) == ESP_OTA_IMG_UNDEFINED);  // OE alone makes nothing bootable
  CHECK(slot_bytes(disk, 0) == running && slot_bytes(disk, 1) == img);  // only the other slot
  CHECK(ok(send("HOME"), "HOME") && controller.state() == fb::State::kHoming);
  CHECK(send("OR").rfind("ERR 10 BUSY OR the stage is moving", 0) == 0 && !restarted);
  CHECK(ok(send("STOP"), "STOP"));
  harness::run_for_us(300000);  // it brakes to a stand
  const std::string r = send("OR");
  CHECK(ok(r, "OR 1 2.0.0") && restarted);
  CHECK(os_fields()["version"] == kNew && os_fields()["boot"] == "trial");
  CHECK(send("OB 10 " + sha_of(img) + " 3.0.0").rfind("ERR 27 OTA_STATE OB", 0) == 0);
  CHECK(send("OA").rfind("ERR 27 OTA_STATE OA", 0) == 0);  // its fallback is the other slot
  CHECK(ok(send("OV"), "OV 1"));
  CHECK(send("OV").rfind("ERR 27 OTA_STATE OV", 0) == 0);
  CHECK(power_on() == 1 && os_fields()["version"] == kNew && os_fields()["boot"] == "valid");

  // the next update goes into ota_0; its trial is not validated: the power-on rolls back
  const auto img3 = image("3.0.0", 500);
  CHECK(send_all(ota_lines(img3, "3.0.0", sha_of(img3))));
  CHECK(ok(send("OR"), "OR 0 3.0.0") && os_fields()["boot"] == "trial");
  CHECK(power_on() == 1);
  auto os = os_fields();
  CHECK(os["version"] == kNew && os["boot"] == "rolled_back" && os["slot"] == "1");
  CHECK(power_on() == 1 && os_fields()["version"] == kNew);
}

static void test_refusals() {
  SimDisk disk = factory_disk();
  power_on();
  const auto img = image(kNew);
  const std::string sha = sha_of(img);
  auto lines = ota_lines(img, kNew, sha);
  CHECK(send(lines[1]).rfind("ERR 27 OTA_STATE OC", 0) == 0);  // no OB
  CHECK(send("OE").rfind("ERR 27 OTA_STATE OE", 0) == 0);
  CHECK(send("OR").rfind("ERR 27 OTA_STATE OR", 0) == 0);
  CHECK(send("OB 10 " + sha.substr(1) + " 2.0").rfind("ERR 4 ARGS OB", 0) == 0);
  std::string upper = sha;
  upper[0] = 'A';
  CHECK(send("OB 10 " + upper + " 2.0").rfind("ERR 4 ARGS OB", 0) == 0);
  CHECK(send("OB 10 " + sha + " 12345678901234567").rfind("ERR 4 ARGS OB", 0) == 0);
  CHECK(send("OB 0 " + sha + " 2.0").rfind("ERR 5 RANGE OB", 0) == 0);
  CHECK(send("OB 1966081 " + sha + " 2.0").rfind("ERR 5 RANGE OB", 0) == 0);
  CHECK(ok(send(lines[0]), "OB"));
  CHECK(ok(send(lines[1]), "OC 0 64"));
  CHECK(ok(send(lines[1]), "OC 0 64"));  // the last chunk again: answered, not written twice
  CHECK(send("OC 64 zz").rfind("ERR 4 ARGS OC", 0) == 0);
  CHECK(send("OC 64 abc").rfind("ERR 4 ARGS OC", 0) == 0);
  CHECK(send("OC 64 " + std::string(130, 'a')).rfind("ERR 4 ARGS OC", 0) == 0);
  CHECK(send(lines[3]).rfind("ERR 27 OTA_STATE OC chunk out of order: expected offset 64", 0) == 0);
  CHECK(send("OE").rfind("ERR 27 OTA_STATE OE the image is not complete (64 of", 0) == 0);
  CHECK(send(lines[2]).rfind("OK OC 64 128", 0) == 0);  // refusals changed nothing
  for (size_t k = 3; k + 1 < lines.size(); ++k) CHECK(ok(send(lines[k]), "OC"));
  CHECK(send("OC " + std::to_string(img.size()) + " 00").rfind("ERR 27 OTA_STATE OC chunk beyond", 0) == 0);
  CHECK(ok(send("OE"), "OE 1"));
  CHECK(ok(send("OA"), "OA") && send("OR").rfind("ERR 27 OTA_STATE OR", 0) == 0);
  CHECK(send("OB 10 " + sha + " 2.0").rfind("ERR 1 CHECKSUM", 0) != 0);  // with its *HH

  // not a firmware: the first byte of an ESP32 image is 0xE9
  std::vector<uint8_t> junk(200, 0x42);
  auto jl = ota_lines(junk, "9.9.9", sha_of(junk));
  CHECK(ok(send(jl[0]), "OB"));
  CHECK(send(jl[1]).rfind("ERR 9 FLASH OC writing the inactive slot failed; the update is void: "
                          "esp_ota_write: ESP_ERR_OTA_VALIDATE_FAILED", 0) == 0);
  CHECK(send(jl[2]).rfind("ERR 27 OTA_STATE OC no OB", 0) == 0);
  // an image whose own version is not the announced one
  auto other = ota_lines(img, "2.0.1", sha);
  CHECK(send_all({other.begin(), other.end() - 1}));
  CHECK(send("OE").rfind("ERR 5 RANGE OE the image is version 2.0.0, OB announced 2.0.1", 0) == 0);
  CHECK(send("OR").rfind("ERR 27", 0) == 0);
  // HELLO (a new session on the link) voids an update half received
  CHECK(ok(send(lines[0]), "OB") && ok(send(lines[1]), "OC"));
  CHECK(ok(harness::ask("HELLO 1", false), "HELLO"));
  CHECK(send(lines[2]).rfind("ERR 27 OTA_STATE OC no OB", 0) == 0);
  CHECK(power_on() == 0 && os_fields()["version"] == kOld);
}

static void test_corrupted_image() {
  SimDisk disk = factory_disk();
  power_on();
  const auto img = image(kNew);
  int refused = 0, tried = 0;
  for (size_t bit = 8; bit < img.size() * 8; bit += 97) {  // one bit (not of the magic 0xE9)
    auto bad = img;
    bad[bit / 8] ^= uint8_t(1u << (bit % 8));
    auto lines = ota_lines(bad, kNew, sha_of(img));  // the digest of the true image
    ++tried;
    for (size_t k = 0; k + 1 < lines.size(); ++k) send(lines[k]);
    const std::string r = send("OE");
    refused += r.rfind("ERR 26 SHA OE", 0) == 0 && send("OR").rfind("ERR 27", 0) == 0 &&
               host_board::ota_state(1) == ESP_OTA_IMG_UNDEFINED;
  }
  printf("corrupted images: %d of %d refused by their SHA-256 at OE\n", refused, tried);
  CHECK(refused == tried && tried > 20);
  CHECK(slot_bytes(disk, 0) == image(kOld));  // the running slot untouched throughout
  CHECK(power_on() == 0 && os_fields()["version"] == kOld);
}

// A validated image damaged afterwards (a flipped bit, a truncation, erased) never runs: the
// boot loader verifies the slot and boots the other one.
static void test_damaged_slot() {
  int fell_back = 0, tried = 0;
  const auto img = image(kNew);
  for (size_t n : {size_t(0), size_t(1), img.size() / 2, img.size() - 1, img.size(),
                   img.size() + 1}) {
    SimDisk disk = factory_disk();
    power_on();
    CHECK(send_all(ota_lines(img, kNew, sha_of(img))) && ok(send("OR"), "OR") && ok(send("OV"), "OV"));
    std::vector<uint8_t> b(img.begin(), img.begin() + long(std::min(n, img.size())));
    if (n == img.size()) b[n / 3] ^= 0x10;  // a flipped bit
    if (n > img.size()) b.push_back(0);     // a byte too many
    fb::host::atomic_replace(disk, kPrefix + ".ota_1", b.data(), b.size());
    ++tried;
    fell_back += power_on() == 0 && os_fields()["version"] == kOld;
  }
  printf("damaged slots: %d of %d boots ran the other slot\n", fell_back, tried);
  CHECK(fell_back == tried);
}

// The whole update, the power gone after `budget` disk events; what was acknowledged.
struct Run {
  bool or_acked = false, ov_acked = false;
};
static Run update_with_cut(SimDisk& disk, const std::vector<std::string>& lines, long budget) {
  Run run;
  disk.budget = budget;
  for (const auto& l : lines)
    if (!ok(send(l), l.substr(0, 2).c_str())) return run;
  run.or_acked = ok(send("OR"), "OR");
  if (!run.or_acked || !restarted) return run;
  run.ov_acked = ok(send("OV"), "OV");
  return run;
}

static void test_power_cuts() {
  const SimDisk base = factory_disk();
  const auto img = image(kNew, 200);
  const auto lines = ota_lines(img, kNew, sha_of(img));
  long events = 0;
  {
    SimDisk d = base;
    host_board::set_ota(kPrefix, &d);
    power_on();
    const long before = d.events;
    const Run r = update_with_cut(d, lines, -1);
    CHECK(r.ov_acked);
    events = d.events - before;
  }
  int cuts = 0, boots = 0, unbootable = 0, wrong = 0, stuck = 0;
  for (long k = 0; k <= events; ++k) {
    SimDisk d = base;
    host_board::set_flash(kPrefix, &d);
    host_board::set_ota(kPrefix, &d);
    power_on();
    const Run r = update_with_cut(d, lines, k);
    ++cuts;
    for (int v = 0; v < SimDisk::kVariants; ++v) {
      SimDisk after = d.after_cut(v);
      host_board::set_flash(kPrefix, &after);
      host_board::set_ota(kPrefix, &after);
      for (int cycle = 0; cycle < 2; ++cycle) {  // power on, and once more without OV
        ++boots;
        const int slot = power_on();
        if (slot < 0 || !host_board::image_ok(slot)) {
          ++unbootable;
          break;
        }
        auto os = os_fields();
        wrong += os["version"] != kOld && os["version"] != kNew;
        wrong += r.ov_acked && os["version"] != kNew;  // validated: it stays
        // a trial is never booted twice: not validated, the second power-on rolls it back (a
        // cut in OV's own otadata write may have validated it: then it stays, valid)
        stuck += cycle == 1 && (os["boot"] == "trial" || (os["version"] == kNew &&
                                                           os["boot"] != "valid"));
      }
    }
  }
  printf("OTA power cuts: %d cut points (every event of a %ld-event update of a %zu-byte image), "
         "%d boots: %d unbootable, %d with a wrong image, %d not rolled back\n",
         cuts, events, img.size(), boots, unbootable, wrong, stuck);
  CHECK(cuts == events + 1 && events > long(img.size()));
  CHECK(unbootable == 0 && wrong == 0 && stuck == 0);
}

int main() {
  test_sha256();
  test_update_and_roll_back();
  test_refusals();
  test_corrupted_image();
  test_damaged_slot();
  test_power_cuts();
  return harness::finish("ota");
}
