// stand-in until fw-core lands: the byte-level entry of the serial-link contract (rule 1, 2),
// just enough for the board layer (firmware/flyingbelt, firmware/host) to build and be tested.
// fw-core's line_reader replaces this file whole.
#include <stdio.h>
#include <string.h>

#include "fb_core.h"

namespace fb {

size_t Controller::feed(char c, char* out, size_t cap) {
  if (c != '\n') {
    if (link_len_ < kMaxLine) link_line_[link_len_++] = c;
    else link_overflow_ = true;
    return 0;
  }
  const size_t n = link_len_;
  const bool overflow = link_overflow_;
  reset_link();
  if (overflow) {
    snprintf(out, cap, "ERR 2 TOO_LONG - line longer than the limit");
  } else {
    size_t k = 0;  // an empty line (only '\r' and spaces) gets no reply
    while (k < n && (link_line_[k] == '\r' || link_line_[k] == ' ')) ++k;
    if (k == n) return 0;
    handle_line(link_line_, n, out, cap);
    if (strncmp(out, "OK", 2) == 0 || strncmp(out, "ERR", 3) == 0) {
      const size_t m = strlen(out);
      if (m + 2 <= cap) out[m] = '\n', out[m + 1] = '\0';
      return strlen(out);
    }
    return 0;
  }
  const size_t m = strlen(out);
  snprintf(out + m, cap - m, "*%02X\n", xor_checksum(out, m));
  return strlen(out);
}

void Controller::reset_link() {
  link_len_ = 0;
  link_overflow_ = false;
}

}  // namespace fb
