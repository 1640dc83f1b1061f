#!/usr/bin/env bash
# Break the firmware core on purpose, one change at a time, and print which ctest catches each
# (not run in CI; a change no test catches is a gap). Each file is restored from a copy.
# One mutation per line: name#file#original text#mutated text.
#   firmware/host/core_mutations.sh [build dir, default build/host]
set -uo pipefail
cd "$(dirname "$0")/../.."
build=${1:-build/host}
cmake -S firmware/host -B "$build" -DCMAKE_BUILD_TYPE=Release >/dev/null
C=firmware/core
mutations=(
  "T accepted without a checksum#$C/commands.cpp#{\"T\", true, &Controller::cmd_target}#{\"T\", false, &Controller::cmd_target}"
  "tracking skips its acceleration check#$C/follower.cpp#if (within_speed && within_accel && can_stop)#if (within_speed && can_stop)"
  "no re-basing#$C/controller.cpp#  if (!limiter_.unlimited()) return;#  return;"
  "re-basing also with a limited range#$C/controller.cpp#  if (!limiter_.unlimited()) return;#  if (false) return;"
  "re-basing forgets the stepper's speed#$C/controller.cpp#  stepper_->run_speed(follower_.v);     // set_position#  // mutated"
  "FIR history not shifted#$C/fir.cpp#ring_[i] = ring_[i] - d;#ring_[i] = ring_[i];"
  "limiter from the previous target#$C/commands.cpp#limiter_.apply(deg, stepper_->position(), units_)#limiter_.apply(deg, last_limited_, units_)"
  "LIMITS ignores the re-based turns#$C/commands.cpp#  const double off = double(turns_) * units_.steps_per_rev();#  const double off = 0.0;"
  "HELLO keeps the staged upload#$C/commands.cpp#  store_.abort();#  (void)0;"
  "HELLO keeps the frame count#$C/commands.cpp#  have_seq_ = false;#  (void)0;"
  "Ts not checked#$C/coefficient_store.cpp#  if (ts_us != kTickMicros)#  if (ts_us == 0)"
  "whole numbers parsed leniently#$C/protocol.cpp#    if (*s < '0' || *s > '9') return Parsed::kBad;#    if (*s < '0' || *s > '9') break;"
  "a blank line is a line#$C/line_reader.cpp#  return blank ? Event::kEmpty : Event::kLine;#  return Event::kLine;"
  "overflow not remembered#$C/line_reader.cpp#    else overflow_ = true;#    else {}"
  "reset_link does nothing#$C/controller.cpp#void Controller::reset_link() { reader_.reset(); }#void Controller::reset_link() {}"
  "dropped wraps#$C/controller.cpp#void Controller::note_dropped(size_t n) { count(dropped_, n); }#void Controller::note_dropped(size_t n) { dropped_ += uint32_t(n); }"
  "corrupt store reported as default#$C/coefficient_store.cpp#    source_ = damaged_ ? StoreSource::kCorrupt : StoreSource::kDefault;#    source_ = StoreSource::kDefault;"
  "damage not counted#$C/controller.cpp#  if (store_.damaged()) count(errors_);#  (void)0;"
  "zero-length store is default#$C/coefficient_store.cpp#  *stored = got > 0 || (f != nullptr && f->present());#  *stored = got > 0;"
  "trailing bytes accepted#$C/coefficient_store.cpp#  if (got != body + 4) return r;#  if (got < body + 4) return r;"
  "stored Ts not checked#$C/coefficient_store.cpp#crc32(b, body) || r.ts_us != kTickMicros#crc32(b, body)"
  "UE accepts an incomplete upload#$C/coefficient_store.cpp#  if (received_ != sn_) return refuse(Err::kUploadState, \"UE before all n taps arrived\");#"
  "two slots: always slot A#$C/coefficient_store.cpp#  const int slot = spare != nullptr && slot_ == 0 ? 1 : 0;#  const int slot = 0;"
  "generations compared without wrap#$C/coefficient_store.cpp#return int32_t(a - b) > 0;#return a > b;"
  "OTA: SHA-256 not compared#$C/ota_session.cpp#  if (memcmp(got, expected_, sizeof got) != 0) {#  if (false) {"
  "OTA: bootable before the check#$C/ota_session.cpp#  uint8_t got[kSha256Bytes];\n  sha_.finish(got);#  slots_->set_boot();\n  uint8_t got[kSha256Bytes];\n  sha_.finish(got);"
  "OTA: a gap accepted#$C/ota_session.cpp#  if (offset != received_) {#  if (offset > received_ + 64) {"
  "OTA: OB during a trial#$C/ota_session.cpp#  if (slots_->boot_state() == OtaBoot::kTrial) return kTrialRunning;  // its#  if (false) return kTrialRunning;  // its"
  "OTA: SHA-256 with a wrong rotation#$C/sha256_portable.cpp#rotr(w[t - 15], 7)#rotr(w[t - 15], 8)"
)
for m in "${mutations[@]}"; do
  IFS='#' read -r name file old new <<<"$m"
  cp "$file" "$file.orig"
  if ! python3 - "$file" "$old" "$new" <<'PY'
import sys
p, o, n = (a.replace("\\n", "\n") for a in sys.argv[1:4])
s = open(p).read()
if o not in s:
    sys.exit(1)
open(p, "w").write(s.replace(o, n, 1))
PY
  then
    printf '%-42s  PATTERN NOT FOUND\n' "$name"; rm -f "$file.orig"; continue
  fi
  if cmake --build "$build" -j 2 >/dev/null 2>&1; then
    caught=$(cd "$build" && ctest 2>&1 | sed -nE 's/.*Test +#[0-9]+: ([a-z_]+) .*(Failed|SEGFAULT|Exception).*/\1/p' | sort -u | tr '\n' ' ')
  else
    caught="(does not build)"
  fi
  printf '%-42s  caught by: %s\n' "$name" "${caught:-NOTHING}"
  mv "$file.orig" "$file"
  touch "$file"  # newer than the mutated build, so the next build compiles it again
done
cmake --build "$build" -j 2 >/dev/null 2>&1
