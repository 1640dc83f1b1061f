// Host stand-in for ESP-IDF's esp_system.h: esp_restart(). On the host the board behind it
// (host_board.h) restarts the sketch: the virtual board re-executes itself on the same serial
// port (RAM lost, flash kept), a test catches host_board::Restart.
#pragma once

#ifdef __cplusplus
extern "C" {
#endif
void esp_restart(void) __attribute__((noreturn));
#ifdef __cplusplus
}
#endif
