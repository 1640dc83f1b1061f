// "Flash" for the host: one file, written atomically (temporary file + rename).
#pragma once
#include <stdio.h>

#include <string>

#include "fb_core.h"

namespace fb {

class FileFlash : public Flash {
 public:
  explicit FileFlash(std::string path) : path_(std::move(path)) {}
  size_t read(uint8_t* buf, size_t cap) override {
    FILE* f = fopen(path_.c_str(), "rb");
    if (f == nullptr) return 0;
    const size_t n = fread(buf, 1, cap, f);
    fclose(f);
    return n;
  }
  bool write(const uint8_t* buf, size_t n) override {
    if (path_.empty()) return true;  // no file: RAM only
    const std::string tmp = path_ + ".tmp";
    FILE* f = fopen(tmp.c_str(), "wb");
    if (f == nullptr) return false;
    const bool ok = (n == 0 || fwrite(buf, 1, n, f) == n) && fflush(f) == 0;
    fclose(f);
    return ok && rename(tmp.c_str(), path_.c_str()) == 0;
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
