// The simulated ESP32's two app slots behind the esp_ota_ops.h stand-in (esp_ota_host.cpp),
// and its boot loader: what the virtual board and the host tests use, as the board's ROM and
// boot loader would. Not part of the ESP-IDF API; the sketch never includes it.
//
//   <prefix>.ota_0, <prefix>.ota_1   the slots (an image: ESP32 image header 0xE9, the
//                                    esp_app_desc_t at byte 32, the program, its SHA-256)
//   <prefix>.otadata                 {boot slot, each slot's state, CRC-32}, replaced
//                                    atomically (durable_file.h): a cut leaves old or new
//
// boot(), at power-on and after esp_restart(): the slot set to boot is tried; a NEW image
// becomes PENDING_VERIFY (its trial), a PENDING_VERIFY one (a trial that was not validated)
// becomes ABORTED and the other slot boots; an image that does not verify (header, appended
// SHA-256) never runs when the other slot's does.
#pragma once
#include <stdint.h>

#include <functional>
#include <string>
#include <vector>

#include "durable_file.h"

namespace host_board {

struct Restart {};  // esp_restart() without a hook: a test catches it, then boots again

// The slots' files ("" : RAM, lost at exit). Forgets a write in progress and the running slot.
void set_ota(const std::string& prefix, fb::host::Files* files = &fb::host::posix_files());
void set_restart_hook(std::function<void()> hook);  // must not return (exec, longjmp, throw)

// A simulated firmware image (tests/…, flyingbelt.fleet.ota.make_image build the same bytes).
std::vector<uint8_t> make_image(const std::string& version, const std::string& project,
                                const std::vector<uint8_t>& body);
// USB flashing: when no slot and no otadata exist, the factory image goes into ota_0.
void install_factory(const std::string& version);
int boot();                              // the boot loader: the slot that runs, −1 if none can
bool image_ok(int slot);                 // header, descriptor and appended SHA-256
std::string project_of(int slot);        // esp_app_desc_t.project_name ("" if none)
uint32_t ota_state(int slot);            // esp_ota_img_states_t as otadata has it

}  // namespace host_board
