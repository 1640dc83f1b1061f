// The line protocol's words (see protocol.h).
#include "protocol.h"

#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "crc.h"

namespace fb {

int hex_digit(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

Outcome split_line(char* buf, Fields* f) {
  f->argc = 0;
  f->checked = false;
  char* star = strrchr(buf, '*');
  if (star != nullptr) {
    const int hi = hex_digit(star[1]), lo = hi >= 0 ? hex_digit(star[2]) : -1;
    if (hi < 0 || lo < 0 || star[3] != '\0' ||
        xor_checksum(buf, size_t(star - buf)) != uint8_t(hi * 16 + lo))
      return refuse(Err::kChecksum, "checksum mismatch");
    *star = '\0';
    f->checked = true;
  }
  for (char* s = buf; *s != '\0';) {  // fields separated by one or more spaces
    while (*s == ' ') *s++ = '\0';
    if (*s == '\0') break;
    if (f->argc == kMaxFields) return refuse(Err::kArgs, "too many fields");
    f->argv[f->argc++] = s;
    while (*s != '\0' && *s != ' ') ++s;
  }
  if (f->argc == 0) return refuse(Err::kArgs, "nothing before the checksum");
  return kDone;
}

Parsed parse_whole(const char* s, uint32_t* v) {
  if (*s == '\0') return Parsed::kBad;
  uint64_t x = 0;
  bool overflow = false;
  for (; *s != '\0'; ++s) {
    if (*s < '0' || *s > '9') return Parsed::kBad;
    x = x * 10u + uint64_t(*s - '0');  // x ← 10x + digit, stopped from growing past 2^32
    if (x > 0xFFFFFFFFull) overflow = true, x = 0xFFFFFFFFull + 1;
  }
  if (overflow) return Parsed::kOverflow;
  *v = uint32_t(x);
  return Parsed::kOk;
}

bool parse_hex32(const char* s, uint32_t* v) {
  const size_t n = strlen(s);
  if (n == 0 || n > 8) return false;
  uint32_t x = 0;
  for (size_t i = 0; i < n; ++i) {
    const int d = hex_digit(s[i]);
    if (d < 0) return false;
    x = (x << 4) | uint32_t(d);
  }
  *v = x;
  return true;
}

static bool is_digit(char c) { return c >= '0' && c <= '9'; }

static bool word_is(const char* s, const char* w) {  // case-insensitive, whole
  for (; *w != '\0'; ++s, ++w)
    if ((*s | 0x20) != *w) return false;
  return *s == '\0';
}

bool parse_real(const char* s, double* v) {
  const char* p = s;
  if (*p == '-' || *p == '+') ++p;
  if (word_is(p, "nan") || word_is(p, "inf") || word_is(p, "infinity")) {
    *v = strtod(s, nullptr);
    return true;
  }
  size_t digits = 0;
  while (is_digit(*p)) ++p, ++digits;
  if (*p == '.') {
    ++p;
    while (is_digit(*p)) ++p, ++digits;
  }
  if (digits == 0) return false;
  if (*p == 'e' || *p == 'E') {
    ++p;
    if (*p == '-' || *p == '+') ++p;
    if (!is_digit(*p)) return false;
    while (is_digit(*p)) ++p;
  }
  if (*p != '\0') return false;
  *v = strtod(s, nullptr);
  return true;
}

static void finish(char* out, size_t cap) {  // append "*HH", the reply's checksum
  const size_t n = strnlen(out, cap);
  if (n + 4 < cap) snprintf(out + n, cap - n, "*%02X", xor_checksum(out, n));
}

void reply_ok(char* out, size_t cap, const char* fmt, ...) {
  if (cap < 4) return;
  memcpy(out, "OK ", 4);
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(out + 3, cap - 3, fmt, ap);
  va_end(ap);
  finish(out, cap);
}

void reply_err(char* out, size_t cap, Err e, const char* cmd, const char* why) {
  snprintf(out, cap, "ERR %d %s %s %s", int(e), err_name(e), cmd, why);
  finish(out, cap);
}

}  // namespace fb
