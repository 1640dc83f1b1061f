// Files on the host, written the way a careful embedded store writes them: the new content goes
// to a temporary file, which is synced, renamed over the old one, and the folder synced, so a
// power cut at any moment leaves the old content or the new, whole. Files is the set of
// primitives; PosixFiles calls the OS, SimDisk (sim_disk.h) simulates power cuts for tests.
#pragma once
#include <stddef.h>
#include <stdint.h>

#include <string>
#include <vector>

namespace fb::host {

struct Files {
  virtual ~Files() = default;
  virtual int create(const std::string& path) = 0;  // open for writing, empty; -1 on failure
  virtual bool write(int fd, const uint8_t* data, size_t n) = 0;  // all n bytes or false
  virtual bool sync(int fd) = 0;                     // the file's bytes are on the medium
  virtual bool close(int fd) = 0;
  virtual bool rename(const std::string& from, const std::string& to) = 0;  // atomic replace
  virtual bool sync_dir(const std::string& dir) = 0;  // the folder's entries are on the medium
  virtual bool remove(const std::string& path) = 0;
  virtual bool read(const std::string& path, std::vector<uint8_t>* out) = 0;  // false: absent
};

Files& posix_files();

// Replace the content of path with data[0..n): temp file, sync, rename, sync the folder.
bool atomic_replace(Files& fs, const std::string& path, const uint8_t* data, size_t n);

}  // namespace fb::host
