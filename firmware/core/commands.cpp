// The commands of the line protocol (firmware/PROTOCOL.md): parse, act, reply. Each handler
// returns kDone after writing its OK reply, or the refusal with its reason (the caller replies
// "ERR <code> <NAME> <CMD> <why>" and counts it in `errors`). A refused command changes nothing
// but a staged upload, which any refused upload command voids.
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "controller.h"

namespace fb {

struct Controller::Command {
  const char* name;
  bool needs_checksum;  // moving the stage or changing what is stored needs a *HH
  Outcome (Controller::*run)(Fields& f, char* out, size_t cap);
};

const Controller::Command Controller::kCommands[] = {
    {"HELLO", false, &Controller::cmd_hello},  {"STATUS", false, &Controller::cmd_status},
    {"STOP", false, &Controller::cmd_stop},    {"T", true, &Controller::cmd_target},
    {"HOME", true, &Controller::cmd_home},     {"IDLE", true, &Controller::cmd_idle},
    {"LIMITS", true, &Controller::cmd_limits}, {"UB", true, &Controller::cmd_ub},
    {"UC", true, &Controller::cmd_uc},         {"UE", true, &Controller::cmd_ue},
    {"US", true, &Controller::cmd_us},
    // over-the-air update (ota_session.h); OS only reads
    {"OB", true, &Controller::cmd_ota}, {"OC", true, &Controller::cmd_ota},
    {"OE", true, &Controller::cmd_ota}, {"OA", true, &Controller::cmd_ota},
    {"OR", true, &Controller::cmd_ota}, {"OV", true, &Controller::cmd_ota},
    {"OS", false, &Controller::cmd_ota},
};

void Controller::refused(Err e, const char* cmd, const char* why, char* out, size_t cap) {
  count(errors_);
  reply_err(out, cap, e, cmd, why);
}

void Controller::handle_line(const char* line, size_t n, char* out, size_t cap) {
  if (cap == 0) return;
  out[0] = '\0';
  switch (LineReader::check(line, n)) {
    case LineReader::Event::kTooLong:
      return refused(Err::kTooLong, "-", "line longer than the limit", out, cap);
    case LineReader::Event::kBadByte:
      return refused(Err::kArgs, "-", "non-printable byte", out, cap);
    case LineReader::Event::kEmpty:
      return;  // no reply, nothing changes: a host resynchronises with "\n"
    default:
      break;
  }
  char buf[kMaxLine];
  memcpy(buf, line, n);  // n < kMaxLine (checked above)
  buf[n] = '\0';
  while (n > 0 && (buf[n - 1] == '\r' || buf[n - 1] == ' ')) buf[--n] = '\0';
  execute(buf, out, cap);
}

void Controller::execute(char* buf, char* out, size_t cap) {
  Fields f;
  const Outcome split = split_line(buf, &f);
  if (!split.ok()) return refused(split.err, "-", split.why, out, cap);
  const char* c = f.argv[0];
  for (const Command& cmd : kCommands) {
    if (strcmp(c, cmd.name) != 0) continue;
    if (cmd.needs_checksum && !f.checked)
      return refused(Err::kChecksum, c, "this command needs a *HH checksum", out, cap);
    const Outcome o = (this->*cmd.run)(f, out, cap);
    if (!o.ok()) refused(o.err, c, o.why, out, cap);
    return;
  }
  refused(Err::kUnknown, c, "unknown command", out, cap);
}

Outcome Controller::cmd_hello(Fields& f, char* out, size_t cap) {
  uint32_t v = 0;  // an integer: "HELLO nan" once reached an undefined float→int cast
  if (f.argc != 2 || parse_whole(f.argv[1], &v) != Parsed::kOk)
    return refuse(Err::kArgs, "usage: HELLO <protocol version>");
  if (v != uint32_t(kProtocolVersion)) return refuse(Err::kVersion, "this board speaks protocol 1");
  // a new session: a staged upload is void, and the next T starts the frame count afresh
  store_.abort();
  ota_.cancel();  // and an image half received
  have_seq_ = false;
  reply_ok(out, cap, "HELLO %d flyingbelt %s maxtaps=%lu line=%lu chunk=%lu tick_us=%lu classes=%lu"
           " follower=quantised",  // the follower's quantised rule (follower.h), since 0.3.0
           kProtocolVersion, kFirmwareVersion, (unsigned long)kMaxTaps, (unsigned long)kMaxLine,
           (unsigned long)kMaxChunkTaps, (unsigned long)kTickMicros,
           (unsigned long)kMaxClasses);
  return kDone;
}

Outcome Controller::cmd_status(Fields&, char* out, size_t cap) {
  static const char* names[] = {"HOMING", "RUN", "IDLE", "STOPPED"};
  char strategy[160];  // classes= edges= class_taps= class_crc= (strategy_commands.cpp)
  format_strategy(store_, strategy, sizeof strategy);
  reply_ok(out, cap,
           "STATUS fw=%s proto=%d state=%s pos=%ld target=%ld taps=%lu crc=%08lx ts_us=%lu "
           "seq=%lu frames=%lu gaps=%lu errors=%lu idle_deg=%.3f idle_s=%.3f upload=%lu "
           "limited=%lu store=%s dropped=%lu turns=%ld %s",
           kFirmwareVersion, kProtocolVersion, names[int(state_)], long(stepper_->position()),
           long(lround(last_limited_)), (unsigned long)store_.size(),
           (unsigned long)store_.crc(), (unsigned long)store_.ts_us(), (unsigned long)last_seq_,
           (unsigned long)frames_, (unsigned long)gaps_, (unsigned long)errors_,
           double(idle_deg_), double(idle_delay_s_),
           (unsigned long)(store_.staging() ? store_.received() : 0),
           (unsigned long)follower_.limited, source_name(store_.source()),
           (unsigned long)dropped_, long(turns_), strategy);
  return kDone;
}

Outcome Controller::cmd_target(Fields& f, char* out, size_t cap) {
  uint32_t seq = 0;
  double deg = 0.0;
  if (f.argc != 3 || parse_whole(f.argv[1], &seq) != Parsed::kOk || !parse_real(f.argv[2], &deg))
    return refuse(Err::kArgs, "usage: T <seq> <deg>");
  if (!isfinite(deg) || fabs(deg) > 36000.0)  // NaN, ∞, absurd
    return refuse(Err::kRange, "deg must be finite and within +-36000");
  if (state_ == State::kHoming || (state_ == State::kStopped && !homed_))
    return refuse(Err::kBusy, "home first (HOME) or wait for homing");
  if (have_seq_ && seq != last_seq_ + 1) count(gaps_, seq > last_seq_ ? seq - last_seq_ - 1 : 1);
  have_seq_ = true;
  last_seq_ = seq;
  count(frames_);
  last_limited_ = limiter_.apply(deg, last_limited_, stepper_->position(), units_);
  since_target_s_ = 0.0f;
  state_ = State::kRun;
  reply_ok(out, cap, "T %lu", (unsigned long)seq);
  return kDone;
}

Outcome Controller::cmd_ub(Fields& f, char* out, size_t cap) {  // UB <n> <crc32 hex> [ts_us]
  store_.abort();  // a new UB, accepted or not, ends the upload in progress
  uint32_t n = 0, crc = 0, ts = kTickMicros;
  if (f.argc != 3 && f.argc != 4) return refuse(Err::kArgs, "usage: UB <n> <crc32 hex> [ts_us]");
  const Parsed pn = parse_whole(f.argv[1], &n);
  if (pn == Parsed::kBad) return refuse(Err::kArgs, "n must be a whole number of taps");
  if (pn == Parsed::kOverflow) return refuse(Err::kSize, "n must be 1..4096 taps");
  if (!parse_hex32(f.argv[2], &crc)) return refuse(Err::kArgs, "crc must be 1..8 hex digits");
  if (f.argc == 4) {
    const Parsed pt = parse_whole(f.argv[3], &ts);
    if (pt == Parsed::kBad) return refuse(Err::kArgs, "ts_us must be a whole number of us");
    if (pt == Parsed::kOverflow) ts = 0;  // refused as out of range just below
  }
  const Outcome o = store_.begin(n, crc, ts);
  if (!o.ok()) return o;
  reply_ok(out, cap, "UB %lu %08lx", (unsigned long)n, (unsigned long)crc);
  return kDone;
}

Outcome Controller::cmd_uc(Fields& f, char* out, size_t cap) {  // UC <index> <8 hex per tap>…
  uint32_t index = 0;
  const size_t len = f.argc == 3 ? strlen(f.argv[2]) : 0;
  if (f.argc != 3 || parse_whole(f.argv[1], &index) != Parsed::kOk || len % 8 != 0 ||
      len == 0 || len / 8 > kMaxChunkTaps) {
    store_.abort();
    return refuse(Err::kArgs, "usage: UC <index> <1..16 taps, 8 hex digits each>");
  }
  float taps[kMaxChunkTaps];
  for (size_t k = 0; k < len / 8; ++k) {
    char word[9];
    memcpy(word, f.argv[2] + 8 * k, 8);
    word[8] = '\0';
    uint32_t bits = 0;
    if (!parse_hex32(word, &bits)) {
      store_.abort();
      return refuse(Err::kArgs, "usage: UC <index> <1..16 taps, 8 hex digits each>");
    }
    memcpy(&taps[k], &bits, 4);  // the float32 with these bits
  }
  const Outcome o = store_.chunk(index, taps, len / 8);
  if (!o.ok()) return o;
  reply_ok(out, cap, "UC %lu %lu", (unsigned long)index, (unsigned long)store_.received());
  return kDone;
}

Outcome Controller::cmd_ue(Fields& f, char* out, size_t cap) {  // UE: verify and commit
  if (f.argc != 1) {
    store_.abort();
    return refuse(Err::kArgs, "UE takes no arguments; the upload is void");
  }
  const Outcome o = store_.commit(flash_);
  if (!o.ok()) return o;
  activate_shaper();
  reply_ok(out, cap, "UE %lu %08lx", (unsigned long)store_.size(), (unsigned long)store_.crc());
  return kDone;
}

Outcome Controller::cmd_home(Fields& f, char* out, size_t cap) {
  if (f.argc != 1) return refuse(Err::kArgs, "HOME takes no arguments");
  state_ = State::kHoming;
  homing_start_ = stepper_->position();
  reply_ok(out, cap, "HOME");
  return kDone;
}

Outcome Controller::cmd_stop(Fields&, char* out, size_t cap) {
  last_limited_ = stepper_->position();  // hold where the stage is now (tick() brakes)
  router_.reset(float(last_limited_));
  state_ = State::kStopped;
  reply_ok(out, cap, "STOP");
  return kDone;
}

Outcome Controller::cmd_idle(Fields& f, char* out, size_t cap) {  // IDLE <deg> <delay s>
  double deg = 0, delay = 0;
  if (f.argc != 3 || !parse_real(f.argv[1], &deg) || !parse_real(f.argv[2], &delay))
    return refuse(Err::kArgs, "usage: IDLE <deg> <delay_s>");
  if (!isfinite(deg) || fabs(deg) > 360.0)
    return refuse(Err::kRange, "deg must be within +-360");
  if (!isfinite(delay) || delay < 0 || delay > 86400.0)
    return refuse(Err::kRange, "delay_s must be 0..86400");
  idle_deg_ = float(deg), idle_delay_s_ = float(delay);
  reply_ok(out, cap, "IDLE %.3f %.3f", deg, delay);
  return kDone;
}

// LIMITS <min deg> <max deg> <speed deg/s> <accel deg/s²>
Outcome Controller::cmd_limits(Fields& f, char* out, size_t cap) {
  double lo = 0, hi = 0, v = 0, a = 0;
  if (f.argc != 5 || !parse_real(f.argv[1], &lo) || !parse_real(f.argv[2], &hi) ||
      !parse_real(f.argv[3], &v) || !parse_real(f.argv[4], &a))
    return refuse(Err::kArgs, "usage: LIMITS <min_deg> <max_deg> <speed_deg_s> <accel_deg_s2>");
  if (!(isfinite(lo) && isfinite(hi) && lo < hi))
    return refuse(Err::kRange, "min_deg must be below max_deg, both finite");
  if (!(isfinite(v) && v > 0 && v <= 3600))
    return refuse(Err::kRange, "speed must be 0..3600 deg/s");
  if (!(isfinite(a) && a > 0 && a <= 36000))
    return refuse(Err::kRange, "accel must be 0..36000 deg/s2");
  // the range is the stage's (from home); the limiter works in the re-based frame
  const double off = double(turns_) * units_.steps_per_rev();
  const double lo_s = units_.deg_to_steps(lo), hi_s = units_.deg_to_steps(hi);
  limiter_.min_steps = lo_s <= -Limiter::kUnlimited ? -Limiter::kUnlimited : lo_s - off;
  limiter_.max_steps = hi_s >= Limiter::kUnlimited ? Limiter::kUnlimited : hi_s - off;
  max_speed_deg_s_ = float(v), accel_deg_s2_ = float(a);
  reply_ok(out, cap, "LIMITS");
  return kDone;
}

}  // namespace fb
