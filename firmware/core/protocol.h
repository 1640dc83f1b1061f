// The line protocol's words: a checked line split into fields, strict number parsing, replies.
//
//   "UB 474 7eb21245 10000*3A"  ──split──►  argv = {"UB", "474", "7eb21245", "10000"}, checked
//                                             │ *HH = XOR of every byte before '*'
//   reply: "OK UB 474 7eb21245" + "*HH"    or  "ERR <code> <NAME> <CMD> <why>" + "*HH"
//
// Numbers are parsed strictly: a whole number is decimal digits only ("1.9", "+1", "0x10",
// " 1", "1e3" are not whole numbers), a CRC is 1..8 hex digits, a real number is
// [-+]digits[.digits][e[-+]digits] or nan/inf (so that NaN and ∞ are refused as out of range).
#pragma once
#include <stddef.h>
#include <stdint.h>

#include "constants.h"
#include "errors.h"

namespace fb {

struct Fields {
  char* argv[kMaxFields];
  int argc = 0;
  bool checked = false;  // the line carried a valid *HH
};

// Split buf (a NUL-terminated line, modified in place) into fields after verifying its *HH.
Outcome split_line(char* buf, Fields* f);

enum class Parsed : int { kOk, kBad, kOverflow };
Parsed parse_whole(const char* s, uint32_t* v);  // decimal digits only, ≤ 4294967295
bool parse_hex32(const char* s, uint32_t* v);    // 1..8 hex digits
bool parse_real(const char* s, double* v);       // see above; NaN/∞ parse (then range-check)
int hex_digit(char c);                           // 0..15, −1 if not a hex digit

// Replies: format into out (at most cap bytes with the NUL), then append "*HH".
void reply_ok(char* out, size_t cap, const char* fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;
void reply_err(char* out, size_t cap, Err e, const char* cmd, const char* why);

}  // namespace fb
