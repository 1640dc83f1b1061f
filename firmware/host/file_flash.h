// "Flash" for the host core tests: a file (FileFlash) or RAM with a fault switch (RamFlash).
#pragma once
#include <string.h>

#include <string>
#include <vector>

#include "durable_file.h"

#include "fb_core.h"

namespace fb {

// A Flash as one file, replaced atomically and durably (durable_file.h: temp file, fsync,
// rename, folder fsync). read() returns 0 only when there is no file: a file that exists but
// cannot be read whole (empty, too large) is handed on as one byte the core reports corrupt.
class FileFlash : public Flash {
 public:
  explicit FileFlash(std::string path) : path_(std::move(path)) {}
  size_t read(uint8_t* buf, size_t cap) override {
    std::vector<uint8_t> v;
    if (path_.empty() || !host::posix_files().read(path_, &v)) return 0;
    if (v.empty() || v.size() > cap) return buf[0] = 0, 1;
    memcpy(buf, v.data(), v.size());
    return v.size();
  }
  bool write(const uint8_t* buf, size_t n) override {
    if (path_.empty()) return true;  // no file: RAM only
    return host::atomic_replace(host::posix_files(), path_, buf, n);
  }

 private:
  std::string path_;
};

class RamFlash : public Flash {
 public:
  size_t read(uint8_t* buf, size_t cap) override {
    const size_t n = size_ < cap ? size_ : cap;
    for (size_t i = 0; i < n; ++i) buf[i] = data_[i];
    return n;
  }
  bool write(const uint8_t* buf, size_t n) override {
    if (fail_next) return fail_next = false, false;
    if (n > sizeof data_) return false;
    for (size_t i = 0; i < n; ++i) data_[i] = buf[i];
    size_ = n;
    return true;
  }
  bool fail_next = false;

 private:
  uint8_t data_[20000] = {0};
  size_t size_ = 0;
};

}  // namespace fb
