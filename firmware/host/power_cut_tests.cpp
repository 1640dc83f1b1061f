// Power cuts and damaged stores, through the sketch's own flash path (NvsFlash → Preferences →
// a file written the careful way) and its STATUS (ctest).
//
// 1. A power cut at every event of a commit (every byte written, every sync, close, rename,
//    folder sync), the disk then coming back in each way a file system may leave it
//    (sim_disk.h): the board boots with the old set or the new one, every time; with the new
//    one whenever the commit had been acknowledged.
// 2. Two writers that skip a step (in place; no sync before the rename) lose sets under the
//    same cuts: the model can see what it is meant to see.
// 3. A store damaged any other way (empty, truncated, zeroed, a flipped bit, a byte too many)
//    boots the built-in default and says so: store=corrupt, errors=1, never a valid set.
#include <stdlib.h>
#include <sys/stat.h>
#include <unistd.h>

#include <functional>
#include <vector>

#include "flyingbelt.ino"
#include "sim_disk.h"
#include "sketch_harness.h"

using fb::host::SimDisk;
using harness::ask;

static const std::string kPath = "/board/belt.flash";

static std::vector<float> taps_of(size_t n, float skew) {  // ≥ 0, Σ = 1
  std::vector<float> t(n);
  double sum = 0.0;
  for (size_t i = 0; i < n; ++i) sum += t[i] = 1.0f + skew * float(i % 7);
  for (float& x : t) x = float(x / sum);
  return t;
}

static std::string crc_hex(const std::vector<float>& t) {
  char b[16];
  snprintf(b, sizeof b, "%08x",
           fb::crc32(reinterpret_cast<const uint8_t*>(t.data()), t.size() * 4));
  return b;
}

// UB and every UC (staged in RAM); UE is sent by the caller
static bool stage_upload(const std::vector<float>& t) {
  if (ask("UB " + std::to_string(t.size()) + " " + crc_hex(t)).rfind("OK UB", 0) != 0)
    return false;
  for (size_t i = 0; i < t.size(); i += 16) {
    std::string hex;
    char b[9];
    for (size_t k = i; k < i + 16 && k < t.size(); ++k) {
      uint32_t bits;
      memcpy(&bits, &t[k], 4);
      snprintf(b, sizeof b, "%08x", bits);
      hex += b;
    }
    if (ask("UC " + std::to_string(i) + " " + hex).rfind("OK UC", 0) != 0) return false;
  }
  return true;
}

struct Sweep {
  int cuts = 0, boots = 0, lost = 0;
};

// Boot after a cut in each way the disk may come back; count the boots with neither set, or
// with the old one after the new one was acknowledged.
static void boot_variants(const SimDisk& disk, bool acked, const std::string& old_crc,
                          const std::string& new_crc, Sweep* s) {
  for (int v = 0; v < SimDisk::kVariants; ++v) {
    SimDisk after = disk.after_cut(v);
    host_board::set_flash(kPath, &after);
    harness::power_on();
    auto st = harness::status_fields();
    ++s->boots;
    const bool ok = st["store"] == "flash" && st["errors"] == "0" &&
                    (st["crc"] == new_crc || (!acked && st["crc"] == old_crc));
    s->lost += !ok;
  }
}

// A disk holding set a, committed long ago (everything on the medium)
static SimDisk disk_with(const std::vector<float>& a) {
  SimDisk disk;
  host_board::set_flash(kPath, &disk);
  harness::power_on();
  CHECK(stage_upload(a) && ask("UE").rfind("OK UE", 0) == 0);
  disk.sync_all();
  return disk;
}

static void test_power_cuts() {
  const auto a = taps_of(64, 0.3f), b = taps_of(100, 0.7f);
  const SimDisk base = disk_with(a);
  long commit_events = 0;
  std::vector<uint8_t> blob_b;
  {  // one commit without a cut: how many events it has, and the blob it writes
    SimDisk d = base;
    host_board::set_flash(kPath, &d);
    harness::power_on();
    CHECK(stage_upload(b));
    const long before = d.events;
    CHECK(ask("UE").rfind("OK UE", 0) == 0);
    commit_events = d.events - before;
    CHECK(d.read(kPath, &blob_b));
  }
  Sweep careful;
  for (long k = 0; k <= commit_events; ++k) {
    SimDisk d = base;
    host_board::set_flash(kPath, &d);
    harness::power_on();
    CHECK(stage_upload(b));
    d.budget = k;  // the power goes after k more events
    const bool acked = ask("UE").rfind("OK UE", 0) == 0;
    CHECK(acked == (k == commit_events));
    ++careful.cuts;
    boot_variants(d, acked, crc_hex(a), crc_hex(b), &careful);
  }
  printf("power cuts: %d cut points tried (every event of a %ld-event commit of a %zu-byte "
         "set), %d boots, %d with neither the old nor the new set\n",
         careful.cuts, commit_events, blob_b.size(), careful.boots, careful.lost);
  CHECK(careful.cuts == commit_events + 1 && careful.cuts > int(blob_b.size()));
  CHECK(careful.lost == 0);

  // Controls: writers that skip a step, under the same cuts, must lose sets.
  const std::function<void(SimDisk&)> in_place = [&](SimDisk& d) {
    const int fd = d.create(kPath);
    d.write(fd, blob_b.data(), blob_b.size()) && d.close(fd);
  };
  const std::function<void(SimDisk&)> no_sync = [&](SimDisk& d) {
    const int fd = d.create(kPath + ".tmp");
    d.write(fd, blob_b.data(), blob_b.size()) && d.close(fd) && d.rename(kPath + ".tmp", kPath) &&
        d.sync_dir("/board");
  };
  for (const auto* writer : {&in_place, &no_sync}) {
    Sweep s;
    for (long k = 0; k <= long(blob_b.size()) + 8; ++k) {
      SimDisk d = base;
      d.budget = k;
      (*writer)(d);
      ++s.cuts;
      boot_variants(d, false, crc_hex(a), crc_hex(b), &s);
    }
    printf("power cuts, control (%s): %d of %d boots lost both sets\n",
           writer == &in_place ? "written in place" : "no sync before the rename", s.lost,
           s.boots);
    CHECK(s.lost > 0);
  }
}

static void test_damaged_store() {
  // real files (tmpfs when there is one: 1600 rewrites of a file on ext4 wait for the disk)
  struct stat shm{};
  char dir[64];
  snprintf(dir, sizeof dir, "%s/fb_power_cut_XXXXXX", stat("/dev/shm", &shm) == 0 ? "/dev/shm" : "/tmp");
  CHECK(mkdtemp(dir) != nullptr);
  const std::string path = std::string(dir) + "/belt.flash";
  host_board::set_flash(path);
  harness::power_on();
  auto st = harness::status_fields();
  CHECK(st["store"] == "default" && st["errors"] == "0");  // nothing stored
  const std::string builtin = st["crc"];
  const auto a = taps_of(40, 0.5f);
  CHECK(stage_upload(a) && ask("UE").rfind("OK UE", 0) == 0);
  st = harness::status_fields();
  CHECK(st["store"] == "flash" && st["crc"] == crc_hex(a));
  std::vector<uint8_t> good;
  CHECK(fb::host::posix_files().read(path, &good));
  harness::power_on();
  st = harness::status_fields();
  CHECK(st["store"] == "flash" && st["crc"] == crc_hex(a) && st["errors"] == "0");

  std::vector<std::vector<uint8_t>> damaged = {{}, std::vector<uint8_t>(good.size(), 0)};
  for (size_t n = 1; n < good.size(); ++n) damaged.emplace_back(good.begin(), good.begin() + long(n));
  for (size_t bit = 0; bit < good.size() * 8; ++bit) {
    damaged.push_back(good);
    damaged.back()[bit / 8] ^= uint8_t(1u << (bit % 8));
  }
  damaged.push_back(good);
  damaged.back().push_back(0);
  int reported = 0;
  for (const auto& bytes : damaged) {
    FILE* f = fopen(path.c_str(), "wb");
    if (!bytes.empty()) fwrite(bytes.data(), 1, bytes.size(), f);
    fclose(f);
    harness::power_on();
    st = harness::status_fields();
    reported += st["store"] == "corrupt" && st["errors"] == "1" && st["crc"] == builtin;
  }
  printf("damaged stores: %d of %zu reported as store=corrupt (empty, zeroed, %zu truncations, "
         "%zu flipped bits, one byte too many)\n",
         reported, damaged.size(), good.size() - 1, good.size() * 8);
  CHECK(reported == int(damaged.size()));
  unlink(path.c_str());
  unlink((path + ".tmp").c_str());
  rmdir(dir);
}

int main() {
  test_power_cuts();
  test_damaged_store();
  return harness::finish("power_cut");
}
