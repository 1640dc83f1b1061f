// What the core's tests share: CHECK, a board harness that talks through Controller::feed
// (bytes in, replies out, every reply's checksum verified), and a flash whose contents a test
// can damage or cut mid-write.
#pragma once
#include <stdio.h>
#include <string.h>

#include <string>
#include <vector>

#include "fb_core.h"
#include "sim_stepper.h"

#include "check.h"

static inline int test_summary() {
  printf("%d passed, %d failed\n", g_checks - g_failed, g_failed);
  return g_failed == 0 ? 0 : 1;
}

static inline std::string with_checksum(const std::string& s) {
  char buf[8];
  snprintf(buf, sizeof buf, "*%02X", fb::xor_checksum(s.data(), s.size()));
  return s + buf;
}

// A reply, parsed the way the host parses it: "OK <CMD> …*HH" / "ERR <code> <NAME> <CMD> …*HH".
struct Reply {
  bool checksum_ok = false, ok = false;
  int code = -1;
  std::string name, cmd, text, raw;
  std::vector<std::string> fields;  // after the command
  std::string field(const std::string& key) const {  // "key=value" → value, or "?"
    for (const auto& f : fields)
      if (f.compare(0, key.size() + 1, key + "=") == 0) return f.substr(key.size() + 1);
    return "?";
  }
};

static inline Reply parse_reply(const std::string& raw) {
  Reply r;
  r.raw = raw;
  const size_t star = raw.rfind('*');
  if (star == std::string::npos || star + 3 != raw.size()) return r;
  unsigned hh = 0;
  if (sscanf(raw.c_str() + star + 1, "%2x", &hh) != 1) return r;
  r.checksum_ok = hh == fb::xor_checksum(raw.data(), star);
  std::vector<std::string> tok;
  std::string body = raw.substr(0, star), cur;
  for (char c : body + " ") {
    if (c == ' ') {
      if (!cur.empty()) tok.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  if (tok.size() >= 2 && tok[0] == "OK") {
    r.ok = true, r.cmd = tok[1];
    r.fields.assign(tok.begin() + 2, tok.end());
  } else if (tok.size() >= 4 && tok[0] == "ERR") {
    r.code = atoi(tok[1].c_str()), r.name = tok[2], r.cmd = tok[3];
    r.fields.assign(tok.begin() + 4, tok.end());
    for (size_t i = 4; i < tok.size(); ++i) r.text += (i > 4 ? " " : "") + tok[i];
  }
  return r;
}

// The whole code token, the name and the command, and a valid checksum: "ERR 10 BUSY" is not
// "ERR 1".
static inline bool is_err(const Reply& r, int code, const char* name, const char* cmd) {
  return r.checksum_ok && !r.ok && r.code == code && r.name == name && r.cmd == cmd &&
         r.name == fb::err_name(fb::Err(code));
}
static inline bool is_ok(const Reply& r, const char* cmd) {
  return r.checksum_ok && r.ok && r.cmd == cmd;
}

// A flash with a visible blob: stored or not, damage it, cut the next write after k bytes.
class TestFlash : public fb::Flash {
 public:
  std::vector<uint8_t> data;
  bool stored = false;
  long cut_after = -1;   // ≥ 0: the next write stops after this many bytes (a power cut)
  bool in_place = false;  // a cut write leaves the old tail (else the blob is truncated)
  bool fail_next = false;  // the next write fails whole (an atomic flash refusing it)
  size_t read(uint8_t* buf, size_t cap) override {
    const size_t n = data.size() < cap ? data.size() : cap;
    if (n > 0) memcpy(buf, data.data(), n);
    return n;
  }
  bool write(const uint8_t* buf, size_t n) override {
    if (fail_next) return fail_next = false, false;
    stored = true;
    if (cut_after >= 0 && size_t(cut_after) < n) {
      std::vector<uint8_t> old = data;
      data.assign(buf, buf + cut_after);
      if (in_place && old.size() > size_t(cut_after))
        data.insert(data.end(), old.begin() + cut_after, old.end());
      cut_after = -1;
      return false;
    }
    data.assign(buf, buf + n);
    return true;
  }
  bool present() override { return stored; }
  TestFlash* other = nullptr;  // a second slot: the store then keeps two
  fb::Flash* second() override { return other; }
};

// A blob's trailing CRC-32 recomputed after a test changed its bytes on purpose.
static inline void reseal(std::vector<uint8_t>& blob) {
  const uint32_t bc = fb::crc32(blob.data(), blob.size() - 4);
  memcpy(blob.data() + blob.size() - 4, &bc, 4);
}

// A controller on a simulated stage, spoken to through Controller::feed as a board would.
struct Board {
  fb::SimStepper stepper;
  fb::Flash* flash;
  fb::Controller* ctl;
  explicit Board(fb::Flash* f) : flash(f), ctl(new fb::Controller(&stepper, f)) { ctl->boot(); }
  ~Board() { delete ctl; }
  Board(const Board&) = delete;
  Board& operator=(const Board&) = delete;
  // bytes in, every reply byte out
  std::string feed(const std::string& bytes) {
    std::string replies;
    char out[fb::kMaxReply + 128];
    for (char c : bytes) {
      const size_t n = ctl->feed(c, out, sizeof out);
      if (n > 0) replies.append(out, n);
    }
    return replies;
  }
  // one line (checksummed unless told otherwise) → its one reply, without the '\n'
  Reply send(const std::string& line, bool checksum = true) {
    std::string r = feed((checksum ? with_checksum(line) : line) + "\n");
    if (!r.empty() && r.back() == '\n') r.pop_back();
    return parse_reply(r);
  }
  Reply status() { return send("STATUS", false); }
  bool home() {
    if (!is_ok(send("HOME"), "HOME")) return false;
    for (int k = 0; k < 6000 && ctl->state() == fb::State::kHoming; ++k) ctl->tick(0.01f);
    return ctl->state() == fb::State::kIdle;
  }
};

static inline std::string hex_taps(const std::vector<float>& t, size_t from, size_t k) {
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

static inline uint32_t taps_crc(const std::vector<float>& taps) {
  return fb::crc32(reinterpret_cast<const uint8_t*>(taps.data()), taps.size() * 4);
}

// UB, the UC chunks up to (not including) chunk index `cut`, then UE; true if all were OK.
static inline bool upload(Board& b, const std::vector<float>& taps, size_t cut = SIZE_MAX) {
  char cmd[64];
  snprintf(cmd, sizeof cmd, "UB %zu %08x", taps.size(), taps_crc(taps));
  if (!is_ok(b.send(cmd), "UB")) return false;
  for (size_t i = 0; i < taps.size(); i += 16) {
    if (i >= cut) return false;
    if (!is_ok(b.send("UC " + std::to_string(i) + " " + hex_taps(taps, i, 16)), "UC"))
      return false;
  }
  return is_ok(b.send("UE"), "UE");
}
