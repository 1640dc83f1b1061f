// The ESP32's two app slots (ota_0, ota_1) for the core's OTA session, through ESP-IDF's
// esp_ota_* with app roll-back (fb::OtaSlots, firmware/core/ota_slots.h). On the host the same
// code runs over the stand-ins in firmware/host/arduino/ (simulated slots and boot loader).
//
// Needs a partition table with two OTA slots (the Arduino core's "min_spiffs": 2 × 1.875 MiB)
// and a boot loader built with CONFIG_BOOTLOADER_APP_ROLLBACK_ENABLE: a new image then boots
// as PENDING_VERIFY and the boot loader rolls it back at the next reset unless OV validated it.
// Without roll-back in the build, OR is refused (no image boots without a way back).
#pragma once
#include <esp_ota_ops.h>
#include <esp_system.h>
#include <sdkconfig.h>
#include <stdio.h>
#include <string.h>

#include "src/ota_slots.h"

// The Arduino core must not validate a new image at start (its default when roll-back is on):
// the coordinator does, with OV, once this firmware answers; a reset before that rolls back.
// (Here, not in the .ino: the Arduino builder's generated prototypes would lack the "C".)
extern "C" bool verifyRollbackLater() { return true; }

class EspOtaSlots : public fb::OtaSlots {
 public:
  int running() override { return index(esp_ota_get_running_partition()); }

  fb::OtaBoot boot_state() override {
    esp_ota_img_states_t st;
    const esp_partition_t* run = esp_ota_get_running_partition();
    if (esp_ota_get_state_partition(run, &st) == ESP_OK && st == ESP_OTA_IMG_PENDING_VERIFY)
      return fb::OtaBoot::kTrial;
    const esp_partition_t* bad = esp_ota_get_last_invalid_partition();
    return bad != nullptr && bad == esp_ota_get_next_update_partition(nullptr)
               ? fb::OtaBoot::kRolledBack
               : fb::OtaBoot::kValid;
  }

  bool version(int slot, char* out, size_t cap) override {
    const esp_partition_t* run = esp_ota_get_running_partition();
    const esp_partition_t* p = slot == index(run) ? run : esp_ota_get_next_update_partition(run);
    esp_app_desc_t d;
    if (p == nullptr || esp_ota_get_partition_description(p, &d) != ESP_OK) return false;
    d.version[sizeof d.version - 1] = '\0';
    snprintf(out, cap, "%s", d.version);
    return true;
  }

  size_t capacity() override {
    const esp_partition_t* p = esp_ota_get_next_update_partition(nullptr);
    return p == nullptr ? 0 : p->size;
  }

  const char* begin(size_t size) override {
    abort();
    target_ = esp_ota_get_next_update_partition(nullptr);
    if (target_ == nullptr) return "no OTA slot in this partition table";
    // sequential writes: each sector is erased as the image reaches it (~45 ms each), instead
    // of the whole slot at once (seconds, with the stage's loop standing still)
    (void)size;  // (bounded by capacity() in the core)
    if (const char* e = check("esp_ota_begin",
                              esp_ota_begin(target_, OTA_WITH_SEQUENTIAL_WRITES, &handle_)))
      return e;
    open_ = true;
    return nullptr;
  }

  const char* write(const uint8_t* data, size_t n) override {
    if (!open_) return "no write in progress";
    return check("esp_ota_write", esp_ota_write(handle_, data, n));
  }

  const char* finish() override {  // esp_ota_end verifies the image (its own SHA-256)
    if (!open_) return "no write in progress";
    open_ = false;
    return check("esp_ota_end", esp_ota_end(handle_));
  }

  void abort() override {
    if (open_) esp_ota_abort(handle_);
    open_ = false;
  }

  const char* set_boot() override {
#if !defined(CONFIG_BOOTLOADER_APP_ROLLBACK_ENABLE)
    return "this build's boot loader cannot roll back (CONFIG_BOOTLOADER_APP_ROLLBACK_ENABLE)";
#else
    const esp_partition_t* p = esp_ota_get_next_update_partition(nullptr);
    return check("esp_ota_set_boot_partition", esp_ota_set_boot_partition(p));
#endif
  }

  const char* validate() override {
    return check("esp_ota_mark_app_valid_cancel_rollback",
                 esp_ota_mark_app_valid_cancel_rollback());
  }

 private:
  static int index(const esp_partition_t* p) {
    return p != nullptr && p->subtype == ESP_PARTITION_SUBTYPE_APP_OTA_1 ? 1 : 0;
  }
  const char* check(const char* what, esp_err_t e) {
    if (e == ESP_OK) return nullptr;
    snprintf(why_, sizeof why_, "%s: %s", what, esp_err_to_name(e));
    return why_;
  }

  const esp_partition_t* target_ = nullptr;
  esp_ota_handle_t handle_ = 0;
  bool open_ = false;
  char why_[72] = {};
};
