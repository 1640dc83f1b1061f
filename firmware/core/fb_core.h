// flyingbelt firmware core: portable C++17, no Arduino headers, no clock reads, no heap. The
// board layer (firmware/flyingbelt/*.ino, the virtual board) owns the hardware, feeds received
// bytes to Controller::feed and calls Controller::tick(dt) at 100 Hz with the time that passed.
//
//   bytes ─► LineReader ─► commands ─► Controller ─► Limiter ─► Fir ─► Follower ─► Stepper
//                                          │                     ▲
//                                          └─► CoefficientStore ─┘ (staging → CRC → commit)
//
// One concept per file (this header only gathers them):
//   constants.h  sizes, versions, the tick     crc.h           CRC-32, line XOR
//   units.h      degrees ↔ steps               errors.h        codes and reasons
//   limiter.h    the shortest way round        fir.h           the float32 shaper
//   router.h     K shaper classes, increments routed by size (the controller runs it)
//   follower.h   one speed per tick            board.h         Stepper and Flash interfaces
//   coefficient_store.h  staging, commit, load (flash / default / corrupt)
//   line_reader.h        bytes → lines         protocol.h      fields, numbers, replies
//   controller.h         states, tick, re-basing (commands.cpp: the commands)
//   ota_session.h  OTA lines → ota_slots.h (two slots, roll-back)   sha256.h  the image digest
//
// NOTE for the board layer: the sketch must compile every firmware/core/*.cpp (make
// firmware/flyingbelt/src a link to ../core, or link each file); its includes are relative to
// this folder.
#pragma once
#include "board.h"
#include "coefficient_store.h"
#include "constants.h"
#include "controller.h"
#include "crc.h"
#include "errors.h"
#include "fir.h"
#include "follower.h"
#include "limiter.h"
#include "line_reader.h"
#include "ota_session.h"
#include "ota_slots.h"
#include "protocol.h"
#include "router.h"
#include "sha256.h"
#include "units.h"
