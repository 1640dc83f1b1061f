// Line framing: received bytes → complete lines, one byte at a time, no allocation.
//
//   byte ──► '\n'? ──no──► room? ──yes──► append          (no room: the line overflows)
//              │
//              └─yes─► overflowed ─────────────► kTooLong  (ERR 2, once, at its '\n')
//                      strip trailing ' ' '\r'
//                      a control / non-ASCII byte ► kBadByte (ERR 4, at its '\n')
//                      nothing but spaces ────────► kEmpty   (no reply: resynchronisation)
//                      else ──────────────────────► kLine
//
// A host that opens the port sends "\n" first: whatever half line or noise the board holds
// ends there (and its reply, if any, is discarded by the host). reset() forgets a half line
// (a board that sees a new connection calls it).
#pragma once
#include <stddef.h>

#include "constants.h"

namespace fb {

class LineReader {
 public:
  enum class Event : int { kNone, kLine, kEmpty, kTooLong, kBadByte };
  // One received byte; at '\n' the event of the line it ends (line() holds it until the next
  // push), else kNone.
  Event push(char c);
  void reset() { n_ = 0, overflow_ = false, done_ = false; }
  const char* line() const { return buf_; }  // NUL-terminated, trailing ' '/'\r' removed
  size_t size() const { return n_; }
  // The event of a whole line (without its '\n'): the same rules for a line given at once.
  static Event check(const char* s, size_t n);

 private:
  char buf_[kMaxLine];  // up to kMaxLine − 1 bytes and a NUL
  size_t n_ = 0;
  bool overflow_ = false, done_ = false;
};

}  // namespace fb
