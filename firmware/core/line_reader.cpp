// Line framing (see line_reader.h).
#include "line_reader.h"

#include <stdint.h>

namespace fb {

LineReader::Event LineReader::check(const char* s, size_t n) {
  if (n >= kMaxLine) return Event::kTooLong;  // kMaxLine counts the '\n'
  while (n > 0 && (s[n - 1] == '\r' || s[n - 1] == ' ')) --n;
  bool blank = true;
  for (size_t i = 0; i < n; ++i) {
    const uint8_t c = uint8_t(s[i]);
    if (c < 0x20 || c > 0x7e) return Event::kBadByte;
    blank = blank && c == ' ';
  }
  return blank ? Event::kEmpty : Event::kLine;
}

LineReader::Event LineReader::push(char c) {
  if (done_) reset();  // the previous push ended a line: this byte starts the next
  if (c != '\n') {
    if (n_ < kMaxLine - 1) buf_[n_++] = c;
    else overflow_ = true;  // keep reading to the end of the line, then refuse it whole
    return Event::kNone;
  }
  done_ = true;
  if (overflow_) {
    n_ = 0;
    buf_[0] = '\0';
    return Event::kTooLong;
  }
  const Event e = check(buf_, n_);
  while (n_ > 0 && (buf_[n_ - 1] == '\r' || buf_[n_ - 1] == ' ')) --n_;
  buf_[n_] = '\0';
  return e;
}

}  // namespace fb
