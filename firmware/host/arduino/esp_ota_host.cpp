// The esp_ota_ops.h stand-in over files (see ota_board.h): ESP-IDF's rules where the sketch
// depends on them — the running slot is never written, no update while a trial runs, the first
// byte of an image is 0xE9, esp_ota_end and esp_ota_set_boot_partition verify the image — and a
// boot loader with app roll-back. Simplified: an image is verified by its header magic, its
// descriptor's magic and its appended SHA-256 (ESP-IDF also checks segments and a checksum).
#include <stdio.h>
#include <string.h>

#include <map>

#include "crc.h"
#include "esp_ota_ops.h"
#include "esp_system.h"
#include "ota_board.h"
#include "sha256.h"
#include "sim_disk.h"

namespace {

constexpr uint32_t kSlotBytes = 0x1E0000;  // "min_spiffs": two 1.875 MiB app slots
constexpr size_t kDescAt = 32;             // image header (24) + first segment header (8)
constexpr size_t kMinImage = kDescAt + sizeof(esp_app_desc_t) + fb::kSha256Bytes;

esp_partition_t make_part(int k) {
  esp_partition_t p{};
  p.type = ESP_PARTITION_TYPE_APP;
  p.subtype = k == 0 ? ESP_PARTITION_SUBTYPE_APP_OTA_0 : ESP_PARTITION_SUBTYPE_APP_OTA_1;
  p.address = k == 0 ? 0x10000 : 0x1F0000;
  p.size = kSlotBytes;
  p.erase_size = 4096;
  snprintf(p.label, sizeof p.label, "app%d", k);
  return p;
}
const esp_partition_t kParts[2] = {make_part(0), make_part(1)};

struct Record {  // otadata, as stored
  char magic[4];
  uint32_t boot;
  uint32_t state[2];
  uint32_t crc;
};

struct Ota {
  std::string prefix;
  fb::host::Files* files = nullptr;
  fb::host::SimDisk ram;  // no prefix: the slots live in RAM
  int running = 0;
  int fd = -1;            // the write in progress (its slot is the other one)
  esp_ota_handle_t handle = 0, next_handle = 0;
  size_t written = 0;
  std::function<void()> restart;
};
Ota g;

fb::host::Files& fs() { return g.files != nullptr ? *g.files : g.ram; }
std::string path(const char* leaf) { return (g.prefix.empty() ? "/ram/ota" : g.prefix) + leaf; }
std::string slot_path(int k) { return path(k == 0 ? ".ota_0" : ".ota_1"); }

int index_of(const esp_partition_t* p) {
  if (p == &kParts[0]) return 0;
  if (p == &kParts[1]) return 1;
  return -1;
}

uint32_t record_crc(const Record& r) {
  return fb::crc32(reinterpret_cast<const uint8_t*>(&r), offsetof(Record, crc));
}

Record load() {
  Record r{{'F', 'B', 'O', 'D'}, 0, {ESP_OTA_IMG_UNDEFINED, ESP_OTA_IMG_UNDEFINED}, 0};
  std::vector<uint8_t> b;
  Record got{};
  if (!fs().read(path(".otadata"), &b) || b.size() != sizeof got) return r;  // erased: ota_0
  memcpy(&got, b.data(), sizeof got);
  if (memcmp(got.magic, "FBOD", 4) != 0 || got.crc != record_crc(got) || got.boot > 1) return r;
  return got;
}

bool save(Record r) {
  r.crc = record_crc(r);
  return fb::host::atomic_replace(fs(), path(".otadata"), reinterpret_cast<uint8_t*>(&r),
                                  sizeof r);
}

bool read_slot(int k, std::vector<uint8_t>* out) { return fs().read(slot_path(k), out); }

bool desc_of(const std::vector<uint8_t>& img, esp_app_desc_t* d) {
  if (img.size() < kDescAt + sizeof *d) return false;
  memcpy(d, img.data() + kDescAt, sizeof *d);
  return d->magic_word == ESP_APP_DESC_MAGIC_WORD;
}

bool verify(const std::vector<uint8_t>& img) {
  esp_app_desc_t d;
  if (img.size() < kMinImage || img[0] != ESP_IMAGE_HEADER_MAGIC || !desc_of(img, &d))
    return false;
  const size_t body = img.size() - fb::kSha256Bytes;
  uint8_t h[fb::kSha256Bytes];
  fb::Sha256 sha;
  sha.update(img.data(), body);
  sha.finish(h);
  return memcmp(h, img.data() + body, sizeof h) == 0;
}

void close_write() {
  if (g.fd >= 0) fs().close(g.fd);
  g.fd = -1;
  g.handle = 0;
}

}  // namespace

// ---- the board's side (ota_board.h) --------------------------------------------------------
namespace host_board {

void set_ota(const std::string& prefix, fb::host::Files* files) {
  close_write();
  g.prefix = prefix;
  g.files = prefix.empty() ? nullptr : files;
  if (prefix.empty()) g.ram = fb::host::SimDisk();
  g.running = 0;
}

void set_restart_hook(std::function<void()> hook) { g.restart = std::move(hook); }

std::vector<uint8_t> make_image(const std::string& version, const std::string& project,
                                const std::vector<uint8_t>& body) {
  std::vector<uint8_t> img(kDescAt, 0);
  img[0] = ESP_IMAGE_HEADER_MAGIC;
  img[1] = 1;   // one segment
  img[23] = 1;  // hash_appended
  const uint32_t len = uint32_t(sizeof(esp_app_desc_t) + body.size());
  memcpy(&img[28], &len, 4);
  esp_app_desc_t d{};
  d.magic_word = ESP_APP_DESC_MAGIC_WORD;
  snprintf(d.version, sizeof d.version, "%s", version.c_str());
  snprintf(d.project_name, sizeof d.project_name, "%s", project.c_str());
  const uint8_t* p = reinterpret_cast<const uint8_t*>(&d);
  img.insert(img.end(), p, p + sizeof d);
  img.insert(img.end(), body.begin(), body.end());
  uint8_t h[fb::kSha256Bytes];
  fb::Sha256 sha;
  sha.update(img.data(), img.size());
  sha.finish(h);
  img.insert(img.end(), h, h + sizeof h);
  return img;
}

void install_factory(const std::string& version) {
  std::vector<uint8_t> b;
  if (fs().read(slot_path(0), &b) || fs().read(slot_path(1), &b) ||
      fs().read(path(".otadata"), &b))
    return;
  const auto img = make_image(version, "flyingbelt", std::vector<uint8_t>(256, 0));
  fb::host::atomic_replace(fs(), slot_path(0), img.data(), img.size());
}

bool image_ok(int k) {
  std::vector<uint8_t> img;
  return read_slot(k, &img) && verify(img);
}

std::string project_of(int k) {
  std::vector<uint8_t> img;
  esp_app_desc_t d;
  if (!read_slot(k, &img) || !desc_of(img, &d)) return "";
  d.project_name[sizeof d.project_name - 1] = '\0';
  return d.project_name;
}

uint32_t ota_state(int k) { return load().state[k]; }

int boot() {
  close_write();
  Record r = load();
  int k = int(r.boot);
  if (r.state[k] == ESP_OTA_IMG_NEW) {  // its first boot: the trial
    r.state[k] = ESP_OTA_IMG_PENDING_VERIFY;
    save(r);
  } else if (r.state[k] == ESP_OTA_IMG_PENDING_VERIFY) {  // the trial was not validated
    r.state[k] = ESP_OTA_IMG_ABORTED;
    r.boot = uint32_t(1 - k);
    save(r);
    k = 1 - k;
  }
  if (!image_ok(k)) {
    if (r.state[k] == ESP_OTA_IMG_PENDING_VERIFY) {
      r.state[k] = ESP_OTA_IMG_ABORTED;
      save(r);
    }
    k = 1 - k;
    if (!image_ok(k)) return -1;
  }
  g.running = k;
  return k;
}

}  // namespace host_board

// ---- ESP-IDF -----------------------------------------------------------------------------------
extern "C" {

const char* esp_err_to_name(esp_err_t code) {
  static const std::map<esp_err_t, const char*> names = {
      {ESP_OK, "ESP_OK"},
      {ESP_FAIL, "ESP_FAIL"},
      {ESP_ERR_NO_MEM, "ESP_ERR_NO_MEM"},
      {ESP_ERR_INVALID_ARG, "ESP_ERR_INVALID_ARG"},
      {ESP_ERR_INVALID_STATE, "ESP_ERR_INVALID_STATE"},
      {ESP_ERR_INVALID_SIZE, "ESP_ERR_INVALID_SIZE"},
      {ESP_ERR_NOT_FOUND, "ESP_ERR_NOT_FOUND"},
      {ESP_ERR_OTA_PARTITION_CONFLICT, "ESP_ERR_OTA_PARTITION_CONFLICT"},
      {ESP_ERR_OTA_SELECT_INFO_INVALID, "ESP_ERR_OTA_SELECT_INFO_INVALID"},
      {ESP_ERR_OTA_VALIDATE_FAILED, "ESP_ERR_OTA_VALIDATE_FAILED"},
      {ESP_ERR_OTA_SMALL_SEC_VER, "ESP_ERR_OTA_SMALL_SEC_VER"},
      {ESP_ERR_OTA_ROLLBACK_FAILED, "ESP_ERR_OTA_ROLLBACK_FAILED"},
      {ESP_ERR_OTA_ROLLBACK_INVALID_STATE, "ESP_ERR_OTA_ROLLBACK_INVALID_STATE"},
  };
  const auto it = names.find(code);
  return it == names.end() ? "UNKNOWN ERROR" : it->second;
}

const esp_partition_t* esp_ota_get_running_partition(void) { return &kParts[g.running]; }
const esp_partition_t* esp_ota_get_boot_partition(void) { return &kParts[load().boot]; }
const esp_partition_t* esp_ota_get_next_update_partition(const esp_partition_t* start_from) {
  const int k = index_of(start_from != nullptr ? start_from : &kParts[g.running]);
  return k < 0 ? nullptr : &kParts[1 - k];
}

esp_err_t esp_ota_begin(const esp_partition_t* partition, size_t image_size,
                        esp_ota_handle_t* out_handle) {
  const int k = index_of(partition);
  if (k < 0 || out_handle == nullptr) return ESP_ERR_INVALID_ARG;
  if (k == g.running) return ESP_ERR_OTA_PARTITION_CONFLICT;
  if (load().state[g.running] == ESP_OTA_IMG_PENDING_VERIFY)
    return ESP_ERR_OTA_ROLLBACK_INVALID_STATE;
  if (image_size != OTA_SIZE_UNKNOWN && image_size != OTA_WITH_SEQUENTIAL_WRITES &&
      image_size > partition->size)
    return ESP_ERR_INVALID_SIZE;
  close_write();
  g.fd = fs().create(slot_path(k));  // the erase: the slot holds nothing from here on
  if (g.fd < 0) return ESP_FAIL;
  g.written = 0;
  g.handle = ++g.next_handle;
  *out_handle = g.handle;
  return ESP_OK;
}

esp_err_t esp_ota_write(esp_ota_handle_t handle, const void* data, size_t size) {
  if (handle == 0 || handle != g.handle || data == nullptr) return ESP_ERR_INVALID_ARG;
  const uint8_t* p = static_cast<const uint8_t*>(data);
  if (g.written == 0 && size > 0 && p[0] != ESP_IMAGE_HEADER_MAGIC)
    return ESP_ERR_OTA_VALIDATE_FAILED;
  if (g.written + size > kSlotBytes) return ESP_ERR_INVALID_SIZE;
  if (!fs().write(g.fd, p, size)) return ESP_FAIL;
  g.written += size;
  return ESP_OK;
}

esp_err_t esp_ota_end(esp_ota_handle_t handle) {
  if (handle == 0 || handle != g.handle) return ESP_ERR_NOT_FOUND;
  const int k = 1 - g.running;
  const bool synced = fs().sync(g.fd);
  close_write();
  if (!synced) return ESP_FAIL;
  return host_board::image_ok(k) ? ESP_OK : ESP_ERR_OTA_VALIDATE_FAILED;
}

esp_err_t esp_ota_abort(esp_ota_handle_t handle) {
  if (handle == 0 || handle != g.handle) return ESP_ERR_NOT_FOUND;
  close_write();
  return ESP_OK;
}

esp_err_t esp_ota_set_boot_partition(const esp_partition_t* partition) {
  const int k = index_of(partition);
  if (k < 0) return ESP_ERR_INVALID_ARG;
  if (!host_board::image_ok(k)) return ESP_ERR_OTA_VALIDATE_FAILED;
  Record r = load();
  r.boot = uint32_t(k);
  r.state[k] = k == g.running ? ESP_OTA_IMG_VALID : ESP_OTA_IMG_NEW;
  return save(r) ? ESP_OK : ESP_FAIL;
}

esp_err_t esp_ota_get_partition_description(const esp_partition_t* partition,
                                            esp_app_desc_t* app_desc) {
  const int k = index_of(partition);
  if (k < 0 || app_desc == nullptr) return ESP_ERR_INVALID_ARG;
  std::vector<uint8_t> img;
  if (!read_slot(k, &img) || !desc_of(img, app_desc)) return ESP_ERR_NOT_FOUND;
  return ESP_OK;
}

esp_err_t esp_ota_mark_app_valid_cancel_rollback(void) {
  Record r = load();
  if (r.state[g.running] == ESP_OTA_IMG_VALID) return ESP_OK;
  r.state[g.running] = ESP_OTA_IMG_VALID;
  r.boot = uint32_t(g.running);
  return save(r) ? ESP_OK : ESP_FAIL;
}

const esp_partition_t* esp_ota_get_last_invalid_partition(void) {
  const Record r = load();
  for (int k = 0; k < 2; ++k)
    if (r.state[k] == ESP_OTA_IMG_INVALID || r.state[k] == ESP_OTA_IMG_ABORTED) return &kParts[k];
  return nullptr;
}

esp_err_t esp_ota_get_state_partition(const esp_partition_t* partition,
                                      esp_ota_img_states_t* ota_state) {
  const int k = index_of(partition);
  if (k < 0 || ota_state == nullptr) return ESP_ERR_INVALID_ARG;
  *ota_state = esp_ota_img_states_t(load().state[k]);
  return ESP_OK;
}

void esp_restart(void) {
  if (g.restart) g.restart();
  throw host_board::Restart{};
}

}  // extern "C"
