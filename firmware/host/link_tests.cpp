// The serial link through Controller::feed, byte by byte as a board receives it: framing and
// resynchronisation, the HELLO session, Ts and size checks with named reasons, the STATUS
// fields, the dropped-bytes counter. Run: fb_link_tests
#include <stdint.h>

#include <string>
#include <vector>

#include "core_test.h"

static std::vector<std::string> lines_of(const std::string& replies) {
  std::vector<std::string> v;
  size_t from = 0;
  for (size_t i = 0; i < replies.size(); ++i)
    if (replies[i] == '\n') v.push_back(replies.substr(from, i - from)), from = i + 1;
  CHECK(from == replies.size());  // every reply ends in '\n'
  return v;
}

static long errors_of(Board& b) { return atol(b.status().field("errors").c_str()); }

// Noise, a NUL, an overlong line, a half line: the host's "\n" ends it (one refusal at most,
// which the host discards), and the next HELLO is answered.
static void test_resync() {
  TestFlash flash;
  const std::string junk[] = {std::string("\x13\xfe!", 3), std::string(1, '\0'),
                              std::string("STAT\0US", 7), std::string(450, 'x'), "T 1 1",
                              "HELLO 1\rHELLO 1"};
  for (const std::string& noise : junk) {
    Board b(&flash);
    const auto refusal = lines_of(b.feed(noise));  // no '\n' yet: nothing to answer
    CHECK(refusal.empty());
    const auto r = lines_of(b.feed("\n"));
    CHECK(r.size() == 1);
    if (r.size() == 1) {
      const Reply e = parse_reply(r[0]);
      const bool too_long = noise.size() >= fb::kMaxLine;
      CHECK(too_long ? is_err(e, 2, "TOO_LONG", "-") : !e.ok && e.checksum_ok);
    }
    const auto hello = lines_of(b.feed("HELLO 1\n"));
    CHECK(hello.size() == 1 && is_ok(parse_reply(hello.empty() ? "" : hello[0]), "HELLO"));
  }
  // a client that died mid-line: the board's reset_link() forgets the half line
  Board b(&flash);
  CHECK(b.feed("UB 474 7eb2").empty());
  b.ctl->reset_link();
  const auto r = lines_of(b.feed("HELLO 1\n"));
  CHECK(r.size() == 1 && is_ok(parse_reply(r.empty() ? "" : r[0]), "HELLO"));
  // without it, the half line and the HELLO are one line, refused
  CHECK(b.feed("UB 474 7eb2").empty());
  const auto joined = lines_of(b.feed("HELLO 1\n"));
  CHECK(joined.size() == 1 && !parse_reply(joined.empty() ? "" : joined[0]).ok);
}

// An overlong line is refused once, at its newline, and counted once.
static void test_too_long_once() {
  TestFlash flash;
  Board b(&flash);
  const long before = errors_of(b);
  const auto r = lines_of(b.feed(std::string(1000, 'A') + "\n"));
  CHECK(r.size() == 1 && is_err(parse_reply(r.empty() ? "" : r[0]), 2, "TOO_LONG", "-"));
  CHECK(errors_of(b) == before + 1);
  // 199 bytes before the '\n' (200 with it) is the longest line accepted
  std::string longest = "STATUS" + std::string(193, ' ');
  CHECK(longest.size() == fb::kMaxLine - 1);
  CHECK(is_ok(b.send(longest, false), "STATUS"));
  CHECK(is_err(b.send(longest + "x", false), 2, "TOO_LONG", "-"));
}

// An empty line gets no reply and changes nothing (not even the error count).
static void test_empty_line_is_silent() {
  TestFlash flash;
  Board b(&flash);
  const std::string before = b.status().raw;
  for (const char* blank : {"\n", "\r\n", "   \r\n", " \r \r\n", "\n\n\n"})
    CHECK(b.feed(blank).empty());
  CHECK(b.status().raw == before);
  CHECK(errors_of(b) == 0);
  // but a control byte in a line is refused, and counted
  const auto r = lines_of(b.feed("\t\n"));
  CHECK(r.size() == 1 && is_err(parse_reply(r.empty() ? "" : r[0]), 4, "ARGS", "-"));
  CHECK(errors_of(b) == 1);
}

// The reply through feed is handle_line's, checksummed, plus '\n'.
static void test_feed_reply_form() {
  TestFlash flash;
  Board b(&flash);
  const std::string line = with_checksum("IDLE 12.5 3");
  char out[512];
  b.ctl->handle_line(line.data(), line.size(), out, sizeof out);
  const std::string direct = out;
  const std::string fed = b.feed(line + "\r\n");
  CHECK(fed == direct + "\n");
  CHECK(direct == with_checksum("OK IDLE 12.500 3.000"));
}

// HELLO starts a session: its reply names the tick; a staged upload is void; the next T never
// counts a gap, whatever its seq.
static void test_hello_session() {
  TestFlash flash;
  Board b(&flash);
  const Reply h = b.send("HELLO 1", false);
  char want[160];
  snprintf(want, sizeof want,
           "OK HELLO 1 flyingbelt %s maxtaps=4096 line=200 chunk=16 tick_us=10000 classes=3 "
           "follower=quantised",
           fb::kFirmwareVersion);
  CHECK(is_ok(h, "HELLO") && h.raw == with_checksum(want));
  // staging voided
  const uint32_t crc = b.ctl->store().crc();
  std::vector<float> taps(32, 1.0f / 32);
  char ub[64];
  snprintf(ub, sizeof ub, "UB 32 %08x", taps_crc(taps));
  CHECK(is_ok(b.send(ub), "UB") && is_ok(b.send("UC 0 " + hex_taps(taps, 0, 16)), "UC"));
  CHECK(b.status().field("upload") == "16");
  CHECK(is_ok(b.send("HELLO 1", false), "HELLO"));
  CHECK(b.status().field("upload") == "0");
  CHECK(is_err(b.send("UC 16 " + hex_taps(taps, 16, 16)), 6, "UPLOAD_STATE", "UC"));
  CHECK(is_err(b.send("UE"), 6, "UPLOAD_STATE", "UE"));
  CHECK(b.ctl->store().crc() == crc);
  // frame counter: a restarted stream after HELLO is no gap; without HELLO it is one
  CHECK(b.home());
  for (const char* t : {"T 0 1", "T 1 2", "T 2 3"}) CHECK(is_ok(b.send(t), "T"));
  CHECK(is_ok(b.send("HELLO 1", false), "HELLO"));
  for (const char* t : {"T 0 1", "T 1 2"}) CHECK(is_ok(b.send(t), "T"));
  CHECK(b.status().field("gaps") == "0" && b.status().field("frames") == "5");
  CHECK(is_ok(b.send("HELLO 1", false), "HELLO"));
  CHECK(is_ok(b.send("T 77 2"), "T"));  // any seq right after HELLO
  CHECK(b.status().field("gaps") == "0");
  CHECK(is_ok(b.send("T 0 1"), "T"));  // a restart without HELLO counts
  CHECK(b.status().field("gaps") == "1");
  CHECK(is_ok(b.send("T 5 1"), "T"));  // 1..4 missing
  CHECK(b.status().field("gaps") == "5");
  // a refused HELLO is no new session
  CHECK(is_err(b.send("HELLO 2", false), 11, "VERSION", "HELLO"));
  CHECK(is_ok(b.send("T 0 1"), "T"));
  CHECK(b.status().field("gaps") == "6");
}

// A shaper for another sample time, or of an impossible size, is refused with its own reason;
// nothing is staged.
static void test_upload_checks_named() {
  TestFlash flash;
  Board b(&flash);
  const char* ts_why = "ts_us must be 10000 (the board's 10 ms tick)";
  for (const char* ts : {"5000", "0", "1000", "10001", "5000000000", "99999999999999999999"}) {
    const Reply r = b.send(std::string("UB 16 0000abcd ") + ts);
    CHECK(is_err(r, 5, "RANGE", "UB") && r.text == ts_why);
  }
  CHECK(b.status().field("upload") == "0");
  CHECK(is_ok(b.send("UB 16 0000abcd 10000"), "UB"));
  CHECK(is_ok(b.send("UB 16 0000abcd"), "UB"));  // no ts_us: 10000
  struct Case { const char* line; int code; const char* name; const char* why; };
  const Case cases[] = {
      {"UB 1.9 0000abcd", 4, "ARGS", "n must be a whole number of taps"},
      {"UB +16 0000abcd", 4, "ARGS", "n must be a whole number of taps"},
      {"UB 1e3 0000abcd", 4, "ARGS", "n must be a whole number of taps"},
      {"UB 0 0000abcd", 8, "SIZE", "n must be 1..4096 taps"},
      {"UB 4097 0000abcd", 8, "SIZE", "n must be 1..4096 taps"},
      {"UB 99999999999 0000abcd", 8, "SIZE", "n must be 1..4096 taps"},
      {"UB 16 0x12", 4, "ARGS", "crc must be 1..8 hex digits"},
      {"UB 16 123456789", 4, "ARGS", "crc must be 1..8 hex digits"},
      {"UB 16 0000abcd 0.01", 4, "ARGS", "ts_us must be a whole number of us"},
      {"UB 16", 4, "ARGS", "usage: UB <n> <crc32 hex> [ts_us]"},
      {"UC 0 3f80000", 4, "ARGS", "usage: UC <index> <1..16 taps, 8 hex digits each>"},
      {"UC 0 3f80000g", 4, "ARGS", "usage: UC <index> <1..16 taps, 8 hex digits each>"},
      {"UC 0 3f800000", 6, "UPLOAD_STATE", "no upload in progress (UB first)"},
      {"UE", 6, "UPLOAD_STATE", "no upload in progress (UB first)"},
      {"T 1 5", 10, "BUSY", "home first (HOME) or wait for homing"},
      {"IDLE 400 1", 5, "RANGE", "deg must be within +-360"},
      {"IDLE 10 -1", 5, "RANGE", "delay_s must be 0..86400"},
      {"LIMITS 10 -10 100 100", 5, "RANGE", "min_deg must be below max_deg, both finite"},
      {"LIMITS -10 10 0 100", 5, "RANGE", "speed must be 0..3600 deg/s"},
      {"LIMITS -10 10 100 1e6", 5, "RANGE", "accel must be 0..36000 deg/s2"},
      {"HELLO", 4, "ARGS", "usage: HELLO <protocol version>"},
  };
  for (const Case& c : cases) {
    const Reply r = b.send(c.line);
    std::string cmd(c.line);
    cmd = cmd.substr(0, cmd.find(' '));
    const bool good = is_err(r, c.code, c.name, cmd.c_str()) && r.text == c.why;
    if (!good) fprintf(stderr, "  %s -> %s\n", c.line, r.raw.c_str());
    CHECK(good);
  }
  CHECK(b.status().field("ts_us") == "10000");
  CHECK(b.status().field("upload") == "0");
  const long errs = errors_of(b);
  CHECK(errs == 6 + long(sizeof cases / sizeof cases[0]));  // every refusal counted
}

// STATUS: the fields after `limited`, in order; `dropped` counts what the board could not send.
static void test_status_fields_and_dropped() {
  TestFlash flash;
  Board b(&flash);
  const Reply s = b.status();
  CHECK(is_ok(s, "STATUS") && s.fields.size() >= 3);
  const size_t n = s.fields.size();
  const size_t m = n - 4;  // then the strategy's four fields (router_tests.cpp)
  CHECK(n >= 8 && s.fields[m - 4].rfind("limited=", 0) == 0);
  CHECK(s.fields[m - 3] == "store=default" && s.fields[m - 2] == "dropped=0" &&
        s.fields[m - 1] == "turns=0" && s.fields[m].rfind("classes=", 0) == 0);
  b.ctl->note_dropped(100);
  b.ctl->note_dropped(23);
  CHECK(b.status().field("dropped") == "123");
  b.ctl->note_dropped(SIZE_MAX);  // saturates, never wraps to a small number
  CHECK(b.status().field("dropped") == "4294967295");
  b.ctl->note_dropped(5);
  CHECK(b.status().field("dropped") == "4294967295");
  CHECK(b.status().raw.size() + 1 <= fb::kMaxReply);
}

int main() {
  test_resync();
  test_too_long_once();
  test_empty_line_is_silent();
  test_feed_reply_form();
  test_hello_session();
  test_upload_checks_named();
  test_status_fields_and_dropped();
  return test_summary();
}
