// A disk that loses power (tests only). Files as durable_file.h sees them, in RAM, with what
// the medium holds kept apart from what the OS has been told: a file's bytes reach the medium
// at sync(), a folder's entries (create, rename, remove) at sync_dir(). Every primitive, and
// every byte written, is one event; after `budget` events the power is gone (all later calls
// fail). after_cut() is the disk when power returns, in one of several ways a real file
// system may have left it: the folder as last synced or as last changed, each file's bytes as
// last synced, as last written, or half-way in between.
#pragma once
#include <map>
#include <string>
#include <vector>

#include "durable_file.h"

namespace fb::host {

class SimDisk : public Files {
 public:
  enum class Bytes { kSynced, kWritten, kHalf };
  static constexpr int kVariants = 6;  // {folder synced, changed} × {synced, written, half}

  long budget = -1;  // events left before the cut; -1: never
  long events = 0;   // events so far

  bool powered() const { return !dead_; }

  int create(const std::string& path) override {
    if (!event()) return -1;
    auto it = dir_.find(path);
    int id;
    if (it == dir_.end()) {
      id = int(files_.size());
      files_.push_back({});
      dir_[path] = id;
    } else {
      id = it->second;
      files_[size_t(id)].written.clear();  // O_TRUNC
    }
    fds_[next_fd_] = id;
    return next_fd_++;
  }
  bool write(int fd, const uint8_t* data, size_t n) override {
    auto it = fds_.find(fd);
    if (it == fds_.end()) return false;
    for (size_t i = 0; i < n; ++i) {
      if (!event()) return false;
      files_[size_t(it->second)].written.push_back(data[i]);
    }
    return true;
  }
  bool sync(int fd) override {
    auto it = fds_.find(fd);
    if (it == fds_.end() || !event()) return false;
    files_[size_t(it->second)].synced = files_[size_t(it->second)].written;
    return true;
  }
  bool close(int fd) override { return fds_.erase(fd) > 0 && event(); }
  bool rename(const std::string& from, const std::string& to) override {
    auto it = dir_.find(from);
    if (it == dir_.end() || !event()) return false;
    dir_[to] = it->second;
    dir_.erase(from);
    return true;
  }
  bool sync_dir(const std::string&) override {
    if (!event()) return false;
    synced_dir_ = dir_;
    return true;
  }
  bool remove(const std::string& path) override {
    if (!event()) return false;
    dir_.erase(path);
    return true;
  }
  bool read(const std::string& path, std::vector<uint8_t>* out) override {
    auto it = dir_.find(path);
    if (it == dir_.end()) return false;
    *out = files_[size_t(it->second)].written;
    return true;
  }

  void sync_all() {  // everything on the medium (a long time passes)
    for (auto& f : files_) f.synced = f.written;
    synced_dir_ = dir_;
  }

  // The disk after the power came back, variant 0..kVariants-1.
  SimDisk after_cut(int variant) const {
    const bool dir_changed = variant / 3 == 1;
    const Bytes b = Bytes(variant % 3);
    SimDisk d;
    for (const auto& [path, id] : dir_changed ? dir_ : synced_dir_) {
      const File& f = files_[size_t(id)];
      std::vector<uint8_t> v = b == Bytes::kWritten ? f.written : f.synced;
      if (b == Bytes::kHalf && f.written.size() > f.synced.size() &&
          std::equal(f.synced.begin(), f.synced.end(), f.written.begin()))
        v.assign(f.written.begin(), f.written.begin() + long((f.synced.size() + f.written.size()) / 2));
      d.dir_[path] = int(d.files_.size());
      d.files_.push_back({v, v});
    }
    d.synced_dir_ = d.dir_;
    return d;
  }

 private:
  struct File {
    std::vector<uint8_t> written, synced;
  };
  bool event() {
    if (dead_) return false;
    if (budget == 0) return dead_ = true, false;
    if (budget > 0) --budget;
    ++events;
    return true;
  }
  std::vector<File> files_;
  std::map<std::string, int> dir_, synced_dir_;
  std::map<int, int> fds_;
  int next_fd_ = 3;
  bool dead_ = false;
};

}  // namespace fb::host
