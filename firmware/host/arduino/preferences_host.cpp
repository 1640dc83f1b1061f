// Preferences on the host: each key a file replaced atomically (durable_file.h), or RAM.
// Return values follow arduino-esp32's Preferences.cpp: putBytes returns 0 for a zero length,
// getBytes returns 0 when the buffer is too small, getBytesLength 0 for a missing key.
#include <map>
#include <vector>

#include "Preferences.h"
#include "host_board.h"

namespace {

std::string g_path;
fb::host::Files* g_files = &fb::host::posix_files();
std::map<std::string, std::vector<uint8_t>> g_ram;  // no --flash: lost at exit

std::string file_of(const char* key) {
  return std::string(key) == "shaper" ? g_path : g_path + "." + key;
}

bool load(const char* key, std::vector<uint8_t>* out) {
  if (g_path.empty()) {
    const auto it = g_ram.find(key);
    if (it == g_ram.end()) return false;
    *out = it->second;
    return true;
  }
  return g_files->read(file_of(key), out);
}

}  // namespace

namespace host_board {
void set_flash(const std::string& path, fb::host::Files* files) {
  g_path = path;
  g_files = files;
  g_ram.clear();
}
}  // namespace host_board

Preferences::Preferences() : _handle(0), _started(false), _readOnly(false) {}
Preferences::~Preferences() { end(); }

bool Preferences::begin(const char* name, bool readOnly, const char*) {
  if (_started || name == NULL) return false;
  _readOnly = readOnly;
  _started = true;
  return true;
}
void Preferences::end() { _started = false; }

bool Preferences::clear() { return false; }  // not used by the sketch

bool Preferences::remove(const char* key) {
  if (!_started || !key || _readOnly) return false;
  if (g_path.empty()) return g_ram.erase(key) > 0;
  return g_files->remove(file_of(key));
}

size_t Preferences::putBytes(const char* key, const void* value, size_t len) {
  if (!_started || !key || !value || !len || _readOnly) return 0;
  const uint8_t* p = static_cast<const uint8_t*>(value);
  if (g_path.empty()) {
    g_ram[key].assign(p, p + len);
    return len;
  }
  return fb::host::atomic_replace(*g_files, file_of(key), p, len) ? len : 0;
}

bool Preferences::isKey(const char* key) {
  std::vector<uint8_t> v;
  return _started && key && load(key, &v);
}

size_t Preferences::getBytesLength(const char* key) {
  std::vector<uint8_t> v;
  return _started && key && load(key, &v) ? v.size() : 0;
}

size_t Preferences::getBytes(const char* key, void* buf, size_t maxLen) {
  std::vector<uint8_t> v;
  if (!_started || !key || !load(key, &v)) return 0;
  if (v.empty() || !buf || !maxLen) return v.size();
  if (v.size() > maxLen) return 0;  // "not enough space in buffer"
  memcpy(buf, v.data(), v.size());
  return v.size();
}
