// Persistent shaper coefficients: an upload is staged in RAM and becomes active only whole.
// A set is a strategy of K ≤ kMaxClasses shaper classes (router.h): their taps one after the
// other (Σ n_k ≤ kMaxTaps) and the K − 1 edges between them [whole steps]; K = 1 is one shaper.
//
//   UB n crc ts            ──► staging (RAM) ◄── UC chunks, in order (all classes' taps)
//   US K crc ts n_1..n_K e_1..e_K−1   │ UE: all taps, CRC-32 matches, each class's taps ≥ 0
//                                     ▼     and Σh_k = 1 ± 1e-3
//               flash.write(blob) ──ok──► active set        (a failed write: the old set stays)
//
//   K = 1: "FBS2", gen, n, ts_us, crc(taps), taps[n] (float32 LE), crc32(everything before)
//   K > 1: "FBS3", gen, K, ts_us, crc(taps), n[K], edges[K−1], taps[Σn], crc32(...)
//          (a blob "FBS1", n, ts_us, crc, taps, crc32 of firmware 0.1 still loads, as K = 1)
//
// An upload cut anywhere, a corrupt chunk, a wrong CRC or a restart before UE leaves the active
// set (and flash) untouched. At boot, load() says where the active set came from:
//   kFlash   a valid set was read (or one was committed since),
//   kDefault nothing was stored: the built-in default runs,
//   kCorrupt something was stored but is not a valid set for this board (zero-length,
//            truncated, zeroed, a flipped bit, trailing bytes, another tick): the default runs.
// Any damage is caught by the blob's length and CRC-32 (and the taps' own CRC), never taken for
// a valid set, and damaged() says so (the controller counts it in `errors`).
//
// One slot or two. The board flashes write atomically (NVS, the host's file flash): a power cut
// during UE leaves the old or the new blob. A flash that cannot (Flash::second() gives a second,
// independent slot) gets two slots and a generation counter:
//
//   slot A: gen 7 (active)      UE writes gen 8 into B, the slot NOT holding the active set
//   slot B: gen 6 / damaged     boot loads the valid slot with the newer gen (serial arithmetic)
//
// so a write cut after any byte damages only the slot being written: the old set survives.
#pragma once
#include <stddef.h>
#include <stdint.h>

#include "board.h"
#include "constants.h"
#include "errors.h"
#include "router.h"

namespace fb {

enum class StoreSource : int { kDefault = 0, kFlash = 1, kCorrupt = 2 };
const char* source_name(StoreSource s);  // "default", "flash", "corrupt"

class CoefficientStore {
 public:
  Outcome begin(uint32_t n, uint32_t crc, uint32_t ts_us);  // one shaper (K = 1)
  // K classes of n[0..K−1] taps, K − 1 edges [steps]: checked here, the taps at commit
  Outcome begin_strategy(uint32_t k, const uint32_t* n, const uint32_t* edges, uint32_t crc,
                         uint32_t ts_us);
  Outcome chunk(uint32_t index, const float* taps, size_t k);
  Outcome commit(Flash* flash);  // verify count, CRC and taps, write flash, then activate
  void abort() { staging_ = false; }
  StoreSource load(Flash* flash);  // the active set from flash if valid, else the default
  void load_default();
  const float* taps() const { return active_; }
  uint32_t size() const { return n_; }  // Σ n_k: every class's taps
  uint32_t classes() const { return k_; }
  const uint32_t* class_sizes() const { return cn_; }
  const uint32_t* edges() const { return edges_; }  // [steps], classes() − 1 of them
  uint32_t class_crc(uint32_t k) const { return k < k_ ? ccrc_[k] : 0; }  // of its taps
  uint32_t staged_size() const { return sn_; }  // taps the upload in progress announced
  uint32_t crc() const { return crc_; }
  uint32_t ts_us() const { return ts_us_; }
  StoreSource source() const { return source_; }
  bool damaged() const { return damaged_; }  // load() found a stored blob that is not valid
  bool staging() const { return staging_; }
  uint32_t received() const { return received_; }

 private:
  float active_[kMaxTaps] = {1.0f};
  float stage_[kMaxTaps] = {0.0f};
  uint32_t n_ = 1, crc_ = 0, ts_us_ = kTickMicros;
  uint32_t k_ = 1, cn_[kMaxClasses] = {1}, edges_[kMaxClasses - 1] = {};
  uint32_t ccrc_[kMaxClasses] = {};  // each class's CRC-32, computed once per set
  void class_crcs();
  uint32_t sn_ = 0, scrc_ = 0, sts_ = 0, received_ = 0;
  uint32_t sk_ = 1, scn_[kMaxClasses] = {}, sedges_[kMaxClasses - 1] = {};
  bool staging_ = false, damaged_ = false;
  StoreSource source_ = StoreSource::kDefault;
  uint32_t gen_ = 0;  // the active set's generation (0: none stored)
  int slot_ = -1;     // the slot holding the active set (−1: none)
};

}  // namespace fb
