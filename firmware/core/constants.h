// The firmware's fixed sizes and versions: every buffer in the core is sized from these, so no
// input can make the core allocate or run longer than they allow.
#pragma once
#include <stddef.h>
#include <stdint.h>

namespace fb {

constexpr int kProtocolVersion = 1;
constexpr const char* kFirmwareVersion = "0.3.0";
constexpr size_t kMaxTaps = 4096;      // FIR length limit [taps] (RAM: 16 KiB ring + 16 KiB taps)
constexpr size_t kMaxLine = 200;       // longest accepted line, '\n' included [bytes]
constexpr size_t kMaxChunkTaps = 16;   // taps per upload chunk
constexpr int kMaxFields = 24;         // fields per line
constexpr size_t kMaxReply = 512;      // the longest reply, '\n' included [bytes] (STATUS ≤ 390)
constexpr uint32_t kTickMicros = 10000;  // the 100 Hz update period [µs]: shapers must match it
constexpr float kTickSeconds = 0.01f;    // the same period [s]

}  // namespace fb
