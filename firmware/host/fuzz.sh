#!/usr/bin/env bash
# Build the libFuzzer targets (clang, ASan + UBSan) and fuzz for SECONDS in all (default 60):
# two thirds on the protocol parser and the coefficient store (fuzz_protocol), one third on the
# sketch's own loop() fed arbitrary bytes (fuzz_sketch) and its WiFi transport fed arbitrary MQTT
# messages (fuzz_mqtt), each from its committed seed corpus.
set -euo pipefail
cd "$(dirname "$0")"
seconds=${1:-60}
out=../../build/fuzz
mkdir -p "$out/corpus" "$out/corpus_sketch"
flags=(-std=c++17 -O1 -g -ffp-contract=off -fsanitize=fuzzer,address,undefined
       -fno-sanitize-recover=undefined -I../core -I. -Iarduino)
clang++ "${flags[@]}" fuzz_protocol.cpp ../core/*.cpp durable_file.cpp -o "$out/fuzz_protocol"
clang++ "${flags[@]}" -I../flyingbelt fuzz_sketch.cpp ../flyingbelt/src/*.cpp durable_file.cpp \
  arduino/clock_and_pins.cpp arduino/hardware_serial.cpp arduino/accelstepper_host.cpp \
  arduino/preferences_host.cpp arduino/esp_ota_host.cpp \
  -o "$out/fuzz_sketch"
run() {  # target seconds corpus...
  "$out/$1" -max_total_time="$2" -max_len=4096 -print_final_stats=1 -artifact_prefix="$out/" \
    "${@:3}" 2>&1 | tail -n 12
}
# the WiFi transport's message handling (FB_WIFI=1): a sixth of the time, from the sketch's third
clang++ "${flags[@]}" -DFB_WIFI=1 -I../flyingbelt -Iwifi_secrets fuzz_mqtt.cpp \
  ../flyingbelt/src/*.cpp durable_file.cpp arduino/clock_and_pins.cpp arduino/hardware_serial.cpp \
  arduino/accelstepper_host.cpp arduino/preferences_host.cpp arduino/esp_ota_host.cpp \
  arduino/wifi_host.cpp -o "$out/fuzz_mqtt"
mkdir -p "$out/corpus_mqtt"
run fuzz_protocol $((seconds * 2 / 3)) "$out/corpus" fuzz_corpus
run fuzz_sketch $((seconds / 6)) "$out/corpus_sketch" fuzz_corpus
run fuzz_mqtt $((seconds - seconds * 2 / 3 - seconds / 6)) "$out/corpus_mqtt" fuzz_corpus
