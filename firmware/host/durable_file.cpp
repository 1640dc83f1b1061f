#include "durable_file.h"

#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <sys/stat.h>
#include <unistd.h>

namespace fb::host {

namespace {

std::string folder_of(const std::string& path) {
  const size_t slash = path.rfind('/');
  return slash == std::string::npos ? "." : (slash == 0 ? "/" : path.substr(0, slash));
}

class PosixFiles : public Files {
 public:
  int create(const std::string& path) override {
    return ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  }
  bool write(int fd, const uint8_t* data, size_t n) override {
    while (n > 0) {
      const ssize_t w = ::write(fd, data, n);
      if (w < 0 && errno == EINTR) continue;
      if (w <= 0) return false;
      data += w, n -= size_t(w);
    }
    return true;
  }
  bool sync(int fd) override { return ::fsync(fd) == 0; }
  bool close(int fd) override { return ::close(fd) == 0; }
  bool rename(const std::string& from, const std::string& to) override {
    return ::rename(from.c_str(), to.c_str()) == 0;
  }
  bool sync_dir(const std::string& dir) override {
    const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (fd < 0) return false;
    const bool ok = ::fsync(fd) == 0;
    ::close(fd);
    return ok;
  }
  bool remove(const std::string& path) override {
    return ::unlink(path.c_str()) == 0 || errno == ENOENT;
  }
  bool read(const std::string& path, std::vector<uint8_t>* out) override {
    out->clear();
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) return false;
    uint8_t buf[4096];
    for (;;) {
      const ssize_t r = ::read(fd, buf, sizeof buf);
      if (r < 0 && errno == EINTR) continue;
      if (r <= 0) break;
      out->insert(out->end(), buf, buf + r);
    }
    ::close(fd);
    return true;
  }
};

}  // namespace

Files& posix_files() {
  static PosixFiles files;
  return files;
}

bool atomic_replace(Files& fs, const std::string& path, const uint8_t* data, size_t n) {
  const std::string tmp = path + ".tmp";
  const int fd = fs.create(tmp);
  if (fd < 0) return false;
  bool ok = fs.write(fd, data, n) && fs.sync(fd);  // 1. the new bytes are on the medium
  ok = fs.close(fd) && ok;
  if (!ok) return fs.remove(tmp), false;
  if (!fs.rename(tmp, path)) return fs.remove(tmp), false;  // 2. one atomic switch
  return fs.sync_dir(folder_of(path));                       // 3. the switch is on the medium
}

}  // namespace fb::host
