// flyingbelt firmware core (see fb_core.h). Every discrete-time update says its equation.
#include "fb_core.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "default_shaper.h"

namespace fb {

uint32_t crc32(const uint8_t* data, size_t n, uint32_t crc) {
  crc = ~crc;  // reflected IEEE polynomial 0xEDB88320, as zlib.crc32
  for (size_t i = 0; i < n; ++i) {
    crc ^= data[i];
    for (int k = 0; k < 8; ++k) crc = (crc >> 1) ^ (0xEDB88320u & (0u - (crc & 1u)));
  }
  return ~crc;
}

uint8_t xor_checksum(const char* s, size_t n) {
  uint8_t x = 0;
  for (size_t i = 0; i < n; ++i) x ^= uint8_t(s[i]);
  return x;
}

const char* err_name(Err e) {
  switch (e) {
    case Err::kOk: return "OK";
    case Err::kChecksum: return "CHECKSUM";
    case Err::kTooLong: return "TOO_LONG";
    case Err::kUnknown: return "UNKNOWN";
    case Err::kArgs: return "ARGS";
    case Err::kRange: return "RANGE";
    case Err::kUploadState: return "UPLOAD_STATE";
    case Err::kCrc: return "CRC";
    case Err::kSize: return "SIZE";
    case Err::kFlash: return "FLASH";
    case Err::kBusy: return "BUSY";
    case Err::kVersion: return "VERSION";
  }
  return "?";
}

// ---- limiter ------------------------------------------------------------------------------
double Limiter::apply(double target_deg, double previous_steps, const Units& u) const {
  const double rev = u.steps_per_rev();
  const double raw = u.deg_to_steps(target_deg);
  // s = raw + k·rev with k chosen so that |s − previous| ≤ rev/2 (the shortest way round)
  const double k = floor((previous_steps - raw) / rev + 0.5);
  double s = raw + k * rev;
  if (s > max_steps) s -= rev * ceil((s - max_steps) / rev);  // the other way round fits
  if (s < min_steps) s += rev * ceil((min_steps - s) / rev);
  if (s > max_steps) s = max_steps;                           // range narrower than a turn
  if (s < min_steps) s = min_steps;
  return s;
}

// ---- FIR ----------------------------------------------------------------------------------
float Fir::step(float x) {
  head_ = (head_ + 1) % n_;  // newest sample at head_
  ring_[head_] = x;
  float acc = 0.0f;          // y_k = Σ_{i=0}^{n−1} h_i · x_{k−i}, summed from i = 0 up
  size_t j = head_;
  for (size_t i = 0; i < n_; ++i) {
    const float p = taps_[i] * ring_[j];
    acc = acc + p;
    j = j > 0 ? j - 1 : n_ - 1;
  }
  return acc;
}

void Fir::reset(float value) {
  for (size_t i = 0; i < n_; ++i) ring_[i] = value;
  head_ = 0;
}

void Fir::set_taps(const float* taps, size_t n, float value) {
  n_ = n == 0 ? 1 : (n > kMaxTaps ? kMaxTaps : n);
  for (size_t i = 0; i < n_; ++i) taps_[i] = taps[i];
  reset(value);
}

// ---- coefficient store --------------------------------------------------------------------
static uint32_t taps_crc(const float* t, uint32_t n) {
  return crc32(reinterpret_cast<const uint8_t*>(t), size_t(n) * 4u);  // little-endian float32
}

Err CoefficientStore::begin(uint32_t n, uint32_t crc, uint32_t ts_us) {
  if (n == 0 || n > kMaxTaps) return Err::kSize;
  if (ts_us == 0) return Err::kArgs;
  sn_ = n, scrc_ = crc, sts_ = ts_us, received_ = 0, staging_ = true;
  return Err::kOk;
}

Err CoefficientStore::chunk(uint32_t index, const float* taps, size_t k) {
  if (!staging_) return Err::kUploadState;
  if (index != received_ || k == 0 || k > kMaxChunkTaps || received_ + k > sn_) {
    staging_ = false;  // out of order or too many: the upload is void, the active set stays
    return Err::kUploadState;
  }
  for (size_t i = 0; i < k; ++i) {
    if (!isfinite(taps[i]) || taps[i] < 0.0f) {
      staging_ = false;
      return Err::kRange;
    }
    stage_[received_ + i] = taps[i];
  }
  received_ += uint32_t(k);
  return Err::kOk;
}

struct BlobHeader { uint32_t magic, n, ts_us, crc; };
constexpr uint32_t kMagic = 0x31534246u;  // "FBS1"

Err CoefficientStore::commit(Flash* flash) {
  if (!staging_) return Err::kUploadState;
  staging_ = false;
  if (received_ != sn_) return Err::kUploadState;
  if (taps_crc(stage_, sn_) != scrc_) return Err::kCrc;
  double sum = 0.0;
  for (uint32_t i = 0; i < sn_; ++i) sum += stage_[i];
  if (fabs(sum - 1.0) > 1e-3) return Err::kRange;
  static uint8_t blob[sizeof(BlobHeader) + kMaxTaps * 4 + 4];
  const BlobHeader h{kMagic, sn_, sts_, scrc_};
  memcpy(blob, &h, sizeof h);
  memcpy(blob + sizeof h, stage_, size_t(sn_) * 4u);
  const size_t body = sizeof h + size_t(sn_) * 4u;
  const uint32_t bc = crc32(blob, body);
  memcpy(blob + body, &bc, 4);
  if (flash != nullptr && !flash->write(blob, body + 4)) return Err::kFlash;
  memcpy(active_, stage_, size_t(sn_) * 4u);  // only now does the active set change
  n_ = sn_, crc_ = scrc_, ts_us_ = sts_;
  return Err::kOk;
}

void CoefficientStore::load_default() {
  n_ = DEFAULT_SHAPER_TAPS;
  for (uint32_t i = 0; i < n_; ++i) active_[i] = default_shaper_taps[i];
  crc_ = taps_crc(active_, n_);
  ts_us_ = DEFAULT_SHAPER_TS_US;
}

bool CoefficientStore::load(Flash* flash) {
  static uint8_t blob[sizeof(BlobHeader) + kMaxTaps * 4 + 4];
  const size_t got = flash != nullptr ? flash->read(blob, sizeof blob) : 0;
  BlobHeader h{};
  if (got >= sizeof h + 4) memcpy(&h, blob, sizeof h);
  const size_t body = sizeof h + size_t(h.n) * 4u;
  uint32_t bc = 0;
  const bool ok = got >= sizeof h + 4 && h.magic == kMagic && h.n >= 1 && h.n <= kMaxTaps &&
                  got == body + 4 && (memcpy(&bc, blob + body, 4), bc == crc32(blob, body));
  if (!ok) {
    load_default();
    return false;
  }
  memcpy(active_, blob + sizeof h, size_t(h.n) * 4u);
  n_ = h.n, crc_ = h.crc, ts_us_ = h.ts_us;
  return taps_crc(active_, n_) == crc_ || (load_default(), false);
}

// ---- controller ---------------------------------------------------------------------------
Controller::Controller(Stepper* stepper, Flash* flash) : stepper_(stepper), flash_(flash) {}

void Controller::boot() {
  uint8_t probe = 0;  // stand-in until fw-core lands: did the flash hold anything at all?
  const bool stored = flash_ != nullptr && flash_->read(&probe, 1) > 0;
  store_state_ = store_.load(flash_) ? 1 : (stored ? 2 : 0);
  if (store_state_ == 2) ++errors_;
  last_limited_ = stepper_->position();
  activate_shaper();
  follower_ = Follower();
  stepper_->run_speed(0.0f);
  state_ = State::kStopped;
}

void Controller::activate_shaper() {
  fir_.set_taps(store_.taps(), store_.size(), float(last_limited_));
}

static bool parse_double(const char* s, double* v) {
  char* end = nullptr;
  *v = strtod(s, &end);
  return end != s && *end == '\0';
}

static bool parse_u32(const char* s, uint32_t* v, int base = 10) {
  char* end = nullptr;
  if (*s == '-' || *s == '+') return false;
  const unsigned long x = strtoul(s, &end, base);
  if (end == s || *end != '\0' || x > 0xFFFFFFFFul) return false;
  *v = uint32_t(x);
  return true;
}

static void finish(char* out, size_t cap) {  // append "*HH", the reply's checksum
  const size_t n = strlen(out);
  if (n + 4 < cap) snprintf(out + n, cap - n, "*%02X", xor_checksum(out, n));
}

static void reply_err(char* out, size_t cap, Err e, const char* cmd, const char* why) {
  snprintf(out, cap, "ERR %d %s %s %s", int(e), err_name(e), cmd, why);
  finish(out, cap);
}

void Controller::status(char* out, size_t cap) const {
  static const char* names[] = {"HOMING", "RUN", "IDLE", "STOPPED"};
  snprintf(out, cap,
           "OK STATUS fw=%s proto=%d state=%s pos=%ld target=%ld taps=%lu crc=%08lx ts_us=%lu "
           "seq=%lu frames=%lu gaps=%lu errors=%lu idle_deg=%.3f idle_s=%.3f upload=%lu limited=%lu store=%s dropped=%lu turns=0",
           kFirmwareVersion, kProtocolVersion, names[int(state_)], long(stepper_->position()),
           long(lround(last_limited_)), (unsigned long)store_.size(),
           (unsigned long)store_.crc(), (unsigned long)store_.ts_us(), (unsigned long)last_seq_,
           (unsigned long)frames_, (unsigned long)gaps_, (unsigned long)errors_,
           double(idle_deg_), double(idle_delay_s_),
           (unsigned long)(store_.staging() ? store_.received() : 0),
           (unsigned long)follower_.limited,
           store_state_ == 1 ? "flash" : (store_state_ == 2 ? "corrupt" : "default"),
           (unsigned long)dropped_);
  finish(out, cap);
}

Err Controller::cmd_target(char** argv, int argc, char* out, size_t cap) {
  uint32_t seq = 0;
  double deg = 0.0;
  if (argc != 3 || !parse_u32(argv[1], &seq) || !parse_double(argv[2], &deg)) return Err::kArgs;
  if (!isfinite(deg) || fabs(deg) > 36000.0) return Err::kRange;  // NaN, ∞, absurd
  if (state_ == State::kHoming) return Err::kBusy;
  if (state_ == State::kStopped && !homed_) return Err::kBusy;
  if (have_seq_ && seq != last_seq_ + 1) gaps_ += seq > last_seq_ ? seq - last_seq_ - 1 : 1;
  have_seq_ = true;
  last_seq_ = seq;
  ++frames_;
  last_limited_ = limiter_.apply(deg, last_limited_, units_);
  since_target_s_ = 0.0f;
  state_ = State::kRun;
  snprintf(out, cap, "OK T %lu", (unsigned long)seq);
  finish(out, cap);
  return Err::kOk;
}

static int hexval(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

Err Controller::cmd_upload(char** argv, int argc, char* out, size_t cap) {
  const char* c = argv[0];
  if (strcmp(c, "UB") == 0) {  // UB <n> <crc32 hex> [ts_us]
    uint32_t n = 0, crc = 0, ts = 10000;
    if ((argc != 3 && argc != 4) || !parse_u32(argv[1], &n) || !parse_u32(argv[2], &crc, 16) ||
        (argc == 4 && !parse_u32(argv[3], &ts)))
      return Err::kArgs;
    const Err e = store_.begin(n, crc, ts);
    if (e != Err::kOk) return e;
    snprintf(out, cap, "OK UB %lu %08lx", (unsigned long)n, (unsigned long)crc);
  } else if (strcmp(c, "UC") == 0) {  // UC <index> <8 hex digits per tap>…
    uint32_t index = 0;
    if (argc != 3 || !parse_u32(argv[1], &index)) return (store_.abort(), Err::kArgs);
    const size_t len = strlen(argv[2]);
    if (len % 8 != 0 || len == 0 || len / 8 > kMaxChunkTaps) return (store_.abort(), Err::kArgs);
    float taps[kMaxChunkTaps];
    for (size_t k = 0; k < len / 8; ++k) {
      uint32_t bits = 0;
      for (size_t d = 0; d < 8; ++d) {
        const int v = hexval(argv[2][8 * k + d]);
        if (v < 0) return (store_.abort(), Err::kArgs);
        bits = (bits << 4) | uint32_t(v);
      }
      memcpy(&taps[k], &bits, 4);
    }
    const Err e = store_.chunk(index, taps, len / 8);
    if (e != Err::kOk) return e;
    snprintf(out, cap, "OK UC %lu %lu", (unsigned long)index, (unsigned long)store_.received());
  } else {  // UE: verify and commit
    if (argc != 1) return (store_.abort(), Err::kArgs);
    const Err e = store_.commit(flash_);
    if (e != Err::kOk) return e;
    activate_shaper();
    store_state_ = 1;  // stand-in until fw-core lands
    snprintf(out, cap, "OK UE %lu %08lx", (unsigned long)store_.size(),
             (unsigned long)store_.crc());
  }
  finish(out, cap);
  return Err::kOk;
}

void Controller::handle_line(const char* line, size_t n, char* out, size_t cap) {
  char buf[kMaxLine + 1];
  if (n >= kMaxLine) {
    ++errors_;
    return reply_err(out, cap, Err::kTooLong, "-", "line longer than the limit");
  }
  memcpy(buf, line, n);
  buf[n] = '\0';
  while (n > 0 && (buf[n - 1] == '\r' || buf[n - 1] == ' ')) buf[--n] = '\0';
  for (size_t i = 0; i < n; ++i) {
    if (uint8_t(buf[i]) < 0x20 || uint8_t(buf[i]) > 0x7e) {
      ++errors_;
      return reply_err(out, cap, Err::kArgs, "-", "non-printable byte");
    }
  }
  bool checked = false;
  char* star = strrchr(buf, '*');
  if (star != nullptr) {
    const int hi = hexval(star[1]), lo = hi >= 0 ? hexval(star[2]) : -1;
    if (hi < 0 || lo < 0 || star[3] != '\0' ||
        xor_checksum(buf, size_t(star - buf)) != uint8_t(hi * 16 + lo)) {
      ++errors_;
      return reply_err(out, cap, Err::kChecksum, "-", "checksum mismatch");
    }
    *star = '\0';
    checked = true;
  }
  char* argv[24];
  int argc = 0;
  for (char* tok = strtok(buf, " "); tok != nullptr; tok = strtok(nullptr, " ")) {
    if (argc == 24) {
      ++errors_;
      return reply_err(out, cap, Err::kArgs, "-", "too many fields");
    }
    argv[argc++] = tok;
  }
  if (argc == 0) {
    ++errors_;
    return reply_err(out, cap, Err::kArgs, "-", "empty line");
  }
  const char* c = argv[0];
  const bool safe = strcmp(c, "HELLO") == 0 || strcmp(c, "STATUS") == 0 || strcmp(c, "STOP") == 0;
  if (!safe && !checked) {
    ++errors_;
    return reply_err(out, cap, Err::kChecksum, c, "this command needs a *HH checksum");
  }
  Err e = Err::kOk;
  if (strcmp(c, "HELLO") == 0) {
    uint32_t v = 0;  // an integer: "HELLO nan" once reached an undefined float→int cast
    if (argc != 2 || !parse_u32(argv[1], &v)) {
      e = Err::kArgs;
    } else if (v != uint32_t(kProtocolVersion)) {
      e = Err::kVersion;
    } else {
      snprintf(out, cap, "OK HELLO %d flyingbelt %s maxtaps=%lu line=%lu chunk=%lu",
               kProtocolVersion, kFirmwareVersion, (unsigned long)kMaxTaps,
               (unsigned long)kMaxLine, (unsigned long)kMaxChunkTaps);
      finish(out, cap);
    }
  } else if (strcmp(c, "STATUS") == 0) {
    status(out, cap);
  } else if (strcmp(c, "T") == 0) {
    e = cmd_target(argv, argc, out, cap);
  } else if (strcmp(c, "UB") == 0 || strcmp(c, "UC") == 0 || strcmp(c, "UE") == 0) {
    e = cmd_upload(argv, argc, out, cap);
  } else if (strcmp(c, "HOME") == 0) {
    if (argc != 1) {
      e = Err::kArgs;
    } else {
      state_ = State::kHoming;
      homing_start_ = stepper_->position();
      snprintf(out, cap, "OK HOME");
      finish(out, cap);
    }
  } else if (strcmp(c, "STOP") == 0) {
    last_limited_ = stepper_->position();  // hold where the stage is now (tick() brakes)
    fir_.reset(float(last_limited_));
    state_ = State::kStopped;
    snprintf(out, cap, "OK STOP");
    finish(out, cap);
  } else if (strcmp(c, "IDLE") == 0) {  // IDLE <deg> <delay s>
    double deg = 0, delay = 0;
    if (argc != 3 || !parse_double(argv[1], &deg) || !parse_double(argv[2], &delay)) {
      e = Err::kArgs;
    } else if (!isfinite(deg) || fabs(deg) > 360.0 || !isfinite(delay) || delay < 0 ||
               delay > 86400.0) {
      e = Err::kRange;
    } else {
      idle_deg_ = float(deg), idle_delay_s_ = float(delay);
      snprintf(out, cap, "OK IDLE %.3f %.3f", deg, delay);
      finish(out, cap);
    }
  } else if (strcmp(c, "LIMITS") == 0) {  // LIMITS <min deg> <max deg> <speed deg/s> <acc>
    double lo = 0, hi = 0, v = 0, a = 0;
    if (argc != 5 || !parse_double(argv[1], &lo) || !parse_double(argv[2], &hi) ||
        !parse_double(argv[3], &v) || !parse_double(argv[4], &a)) {
      e = Err::kArgs;
    } else if (!(isfinite(lo) && isfinite(hi) && lo < hi && isfinite(v) && v > 0 &&
                 v <= 3600 && isfinite(a) && a > 0 && a <= 36000)) {
      e = Err::kRange;
    } else {
      limiter_.min_steps = units_.deg_to_steps(lo);
      limiter_.max_steps = units_.deg_to_steps(hi);
      max_speed_deg_s_ = float(v), accel_deg_s2_ = float(a);
      snprintf(out, cap, "OK LIMITS");
      finish(out, cap);
    }
  } else {
    e = Err::kUnknown;
  }
  if (e != Err::kOk) {
    ++errors_;
    reply_err(out, cap, e, c, e == Err::kBusy ? "home first (HOME) or wait for homing"
                                              : "rejected; nothing changed");
  }
}

void Controller::tick(float dt) {
  const float accel = to_steps(accel_deg_s2_);
  if (state_ == State::kHoming) {
    // turn towards negative angles at the homing speed until the hall sensor fires
    const double goal = homing_start_ - 1.2 * units_.steps_per_rev();
    stepper_->run_speed(follower_.next(goal, stepper_->position(), goal, dt,
                                       to_steps(homing_deg_s_), accel));
    stepper_->run_for(dt);
    const double travel = fabs(double(homing_start_ - stepper_->position()));
    if (stepper_->hall()) {
      stepper_->set_position(0);  // and stand still: the homing speed is slow
      follower_.v = 0.0f;
      follower_.limited = 0;  // counted from here: homing runs at its speed limit by design
      stepper_->run_speed(0.0f);
      homed_ = true;
      last_limited_ = limiter_.apply(idle_deg_, 0.0, units_);
      fir_.reset(0.0f);
      state_ = State::kIdle;
    } else if (travel > 1.1 * units_.steps_per_rev()) {
      state_ = State::kStopped;  // a turn without the magnet: sensor fault (tick() brakes)
      ++errors_;
    }
    return;
  }
  if (state_ == State::kRun) {
    since_target_s_ += dt;  // idle return: no target for idle_delay_s → the idle pose
    if (since_target_s_ >= idle_delay_s_) {
      last_limited_ = limiter_.apply(idle_deg_, last_limited_, units_);
      state_ = State::kIdle;
    }
  }
  if (state_ == State::kRun || state_ == State::kIdle) {
    last_shaped_ = fir_.step(float(last_limited_));  // shaped position [steps]
    stepper_->run_speed(follower_.next(lroundf(last_shaped_), stepper_->position(),
                                       lround(last_limited_), dt,
                                       to_steps(max_speed_deg_s_), accel));
  } else {
    stepper_->run_speed(follower_.brake(dt, accel));
  }
  stepper_->run_for(dt);
}

// ---- follower -----------------------------------------------------------------------------
double Follower::braking_speed(double distance, float dt, float accel) {
  // the largest v that stops within ``distance`` losing accel·dt per tick: v²/2a + v·dt/2 = d
  const double h = 0.5 * double(accel) * dt;
  return -h + sqrt(h * h + 2.0 * double(accel) * fabs(distance));
}

float Follower::next(double target, double position, double rest, float dt, float v_max,
                     float accel) {
  if (!(dt > 0.0f)) return v;  // no time passed: keep the speed
  const double e = target - position;
  const double v_track = e / dt;
  const double dv_max = double(accel) * dt;
  const bool can_stop = fabs(v_track) <= braking_speed(rest - target, dt, accel) + dv_max;
  if (fabs(v_track) <= v_max && fabs(v_track - v) <= dv_max * (1 + 1e-6) && can_stop) {
    v = float(v_track);
    return v;
  }
  ++limited;
  double want = braking_speed(e, dt, accel);
  want = want < v_max ? want : v_max;
  want = e >= 0 ? want : -want;
  const double dv = want - v;
  v = float(v + (dv > dv_max ? dv_max : (dv < -dv_max ? -dv_max : dv)));
  return v;
}

float Follower::brake(float dt, float accel) {
  const float dv = accel * dt;
  v = fabsf(v) <= dv ? 0.0f : (v > 0 ? v - dv : v + dv);
  return v;
}

}  // namespace fb
