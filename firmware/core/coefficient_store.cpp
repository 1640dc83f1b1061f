// Persistent shaper coefficients (see coefficient_store.h).
#include "coefficient_store.h"

#include <math.h>
#include <string.h>

#include "crc.h"
#include "default_strategy.h"

namespace fb {

namespace {

constexpr uint32_t kMagic3 = 0x33534246u;    // "FBS3": magic, gen, K, ts_us, crc, n[K], edges
constexpr uint32_t kMagic = 0x32534246u;     // "FBS2": magic, gen, n, ts_us, crc, taps, crc32
constexpr uint32_t kMagicOld = 0x31534246u;  // "FBS1": magic, n, ts_us, crc, taps, crc32
constexpr size_t kHeader = 20, kHeaderOld = 16;
constexpr size_t kHeader3Max = 20 + 4 * kMaxClasses + 4 * (kMaxClasses - 1);
constexpr size_t kMaxBlob = kHeader3Max + kMaxTaps * 4 + 4;
constexpr uint32_t kMaxEdgeSteps = 1000000;  // 100 turns: beyond any move
// One scratch blob for commit and load (one extra byte: a longer stored blob reads as longer).
uint8_t g_blob[kMaxBlob + 1];

uint32_t word(const uint8_t* p) {  // the blob's little-endian uint32 (ESP32 and hosts are LE)
  uint32_t w;
  memcpy(&w, p, 4);
  return w;
}

size_t header3(uint32_t k) { return 20 + 4 * size_t(k) + 4 * size_t(k - 1); }

struct Blob {  // what a stored blob says about itself, once its checks have passed
  bool valid = false;
  uint32_t gen = 0, n = 0, ts_us = 0, crc = 0, k = 1;
  uint32_t cn[kMaxClasses] = {}, edges[kMaxClasses - 1] = {};
  const uint8_t* taps = nullptr;
};

uint32_t taps_crc(const float* t, uint32_t n) {
  return crc32(reinterpret_cast<const uint8_t*>(t), size_t(n) * 4u);  // little-endian float32
}

// The taps a board may run: each finite and ≥ 0, Σh = 1 ± 1e-3 (a shaper at rest holds still).
Outcome check_taps(const float* t, uint32_t n) {
  double sum = 0.0;
  for (uint32_t i = 0; i < n; ++i) {
    if (!isfinite(t[i]) || t[i] < 0.0f)
      return refuse(Err::kRange, "a tap is negative or not finite");
    sum += t[i];
  }
  if (fabs(sum - 1.0) > 1e-3) return refuse(Err::kRange, "the taps do not sum to 1 (+-1e-3)");
  return kDone;
}

// Every class's taps (one after the other) a board may run.
Outcome check_classes(const float* t, uint32_t k, const uint32_t* cn) {
  static const char* const sums[kMaxClasses] = {
      "class 1's taps do not sum to 1 (+-1e-3)", "class 2's taps do not sum to 1 (+-1e-3)",
      "class 3's taps do not sum to 1 (+-1e-3)"};
  for (uint32_t j = 0, off = 0; j < k; off += cn[j], ++j) {
    const Outcome o = check_taps(t + off, cn[j]);
    if (!o.ok()) return k == 1 || strstr(o.why, "sum") == nullptr ? o : refuse(o.err, sums[j]);
  }
  return kDone;
}

// A strategy's layout: 1..kMaxClasses classes of ≥ 1 taps, ≤ kMaxTaps in all; edges whole
// steps, increasing, 1..kMaxEdgeSteps.
Outcome check_layout(uint32_t k, const uint32_t* cn, const uint32_t* edges, uint32_t* total) {
  if (k == 0 || k > kMaxClasses) return refuse(Err::kSize, "K must be 1..3 classes");
  uint64_t sum = 0;
  for (uint32_t j = 0; j < k; ++j) {
    if (cn[j] == 0) return refuse(Err::kSize, "every class needs 1..4096 taps");
    sum += cn[j];
  }
  if (sum > kMaxTaps) return refuse(Err::kSize, "the classes' taps exceed 4096 in all");
  for (uint32_t j = 0; j + 1 < k; ++j) {
    if (edges[j] == 0 || edges[j] > kMaxEdgeSteps || (j > 0 && edges[j] <= edges[j - 1]))
      return refuse(Err::kRange, "edges must be increasing whole steps, 1..1000000");
  }
  *total = uint32_t(sum);
  return kDone;
}

// The header fields of each format: K, n[], edges[] and where the taps start.
bool read_header(const uint8_t* b, size_t got, Blob* r, size_t* head) {
  const uint32_t magic = word(b);
  if (magic == kMagic3) {
    r->gen = word(b + 4), r->k = word(b + 8), r->ts_us = word(b + 12), r->crc = word(b + 16);
    if (r->k < 2 || r->k > kMaxClasses || got < header3(r->k) + 4) return false;
    for (uint32_t j = 0; j < r->k; ++j) r->cn[j] = word(b + 20 + 4 * j);
    for (uint32_t j = 0; j + 1 < r->k; ++j) r->edges[j] = word(b + 20 + 4 * r->k + 4 * j);
    *head = header3(r->k);
    return check_layout(r->k, r->cn, r->edges, &r->n).ok();
  }
  if (magic != kMagic && magic != kMagicOld) return false;
  *head = magic == kMagic ? kHeader : kHeaderOld;
  if (got < *head + 4) return false;
  const uint8_t* f = b + (magic == kMagic ? 8 : 4);  // n, ts_us, crc
  r->gen = magic == kMagic ? word(b + 4) : 0;
  r->n = word(f), r->ts_us = word(f + 4), r->crc = word(f + 8);
  r->k = 1, r->cn[0] = r->n;
  return r->n > 0 && r->n <= kMaxTaps;
}

// Every check a stored blob must pass to be run: its framing, length, CRC-32, this board's
// tick, the layout, and the taps themselves (their CRC, finite, ≥ 0, each class Σh = 1).
Blob decode(const uint8_t* b, size_t got, float* scratch) {
  Blob r;
  size_t head = 0;
  if (got < kHeaderOld + 4 || !read_header(b, got, &r, &head)) return Blob();
  const size_t body = head + size_t(r.n) * 4u;
  if (got != body + 4) return Blob();  // truncated, or trailing bytes
  if (word(b + body) != crc32(b, body) || r.ts_us != kTickMicros) return Blob();
  memcpy(scratch, b + head, size_t(r.n) * 4u);  // aligned floats for the checks
  if (taps_crc(scratch, r.n) != r.crc || !check_classes(scratch, r.k, r.cn).ok()) return Blob();
  r.taps = b + head;
  r.valid = true;
  return r;
}

// The blob of a set: FBS2 for one shaper (what firmware 0.2 reads), FBS3 for K > 1.
size_t encode(uint32_t gen, uint32_t k, const uint32_t* cn, const uint32_t* edges, uint32_t n,
              uint32_t ts, uint32_t crc, const float* taps) {
  size_t head = kHeader;
  if (k == 1) {
    const uint32_t h[5] = {kMagic, gen, n, ts, crc};
    memcpy(g_blob, h, kHeader);
  } else {
    const uint32_t h[5] = {kMagic3, gen, k, ts, crc};
    memcpy(g_blob, h, 20);
    memcpy(g_blob + 20, cn, 4 * size_t(k));
    memcpy(g_blob + 20 + 4 * size_t(k), edges, 4 * size_t(k - 1));
    head = header3(k);
  }
  memcpy(g_blob + head, taps, size_t(n) * 4u);
  const size_t body = head + size_t(n) * 4u;
  const uint32_t bc = crc32(g_blob, body);
  memcpy(g_blob + body, &bc, 4);
  return body + 4;
}

// serial-number arithmetic: a is newer than b, also across the wrap from 2^32 − 1 to 0
bool newer(uint32_t a, uint32_t b) { return int32_t(a - b) > 0; }

}  // namespace

const char* source_name(StoreSource s) {
  switch (s) {
    case StoreSource::kFlash: return "flash";
    case StoreSource::kCorrupt: return "corrupt";
    case StoreSource::kDefault: break;
  }
  return "default";
}

Outcome CoefficientStore::begin(uint32_t n, uint32_t crc, uint32_t ts_us) {
  staging_ = false;  // a refused UB voids an upload in progress too
  if (n == 0 || n > kMaxTaps) return refuse(Err::kSize, "n must be 1..4096 taps");
  return begin_strategy(1, &n, nullptr, crc, ts_us);
}

Outcome CoefficientStore::begin_strategy(uint32_t k, const uint32_t* n, const uint32_t* edges,
                                         uint32_t crc, uint32_t ts_us) {
  staging_ = false;  // a refused begin voids an upload in progress too
  uint32_t total = 0;
  const Outcome layout = check_layout(k, n, edges, &total);
  if (!layout.ok()) return layout;
  if (ts_us != kTickMicros)
    return refuse(Err::kRange, "ts_us must be 10000 (the board's 10 ms tick)");
  sk_ = k;
  for (uint32_t j = 0; j < k; ++j) scn_[j] = n[j];
  for (uint32_t j = 0; j + 1 < k; ++j) sedges_[j] = edges[j];
  sn_ = total, scrc_ = crc, sts_ = ts_us, received_ = 0, staging_ = true;
  return kDone;
}

Outcome CoefficientStore::chunk(uint32_t index, const float* taps, size_t k) {
  if (!staging_) return refuse(Err::kUploadState, "no upload in progress (UB first)");
  if (index != received_) {
    staging_ = false;  // out of order: the upload is void, the active set stays
    return refuse(Err::kUploadState, "chunk out of order; the upload is void");
  }
  if (k == 0 || k > kMaxChunkTaps || received_ + k > sn_) {
    staging_ = false;
    return refuse(Err::kUploadState, "more taps than UB announced; the upload is void");
  }
  for (size_t i = 0; i < k; ++i) {
    if (!isfinite(taps[i]) || taps[i] < 0.0f) {
      staging_ = false;
      return refuse(Err::kRange, "a tap is negative or not finite; the upload is void");
    }
    stage_[received_ + i] = taps[i];
  }
  received_ += uint32_t(k);
  return kDone;
}

Outcome CoefficientStore::commit(Flash* flash) {
  if (!staging_) return refuse(Err::kUploadState, "no upload in progress (UB first)");
  staging_ = false;
  if (received_ != sn_) return refuse(Err::kUploadState, "UE before all n taps arrived");
  if (taps_crc(stage_, sn_) != scrc_)
    return refuse(Err::kCrc, "the taps do not match the CRC given to UB");
  const Outcome taps_ok = check_classes(stage_, sk_, scn_);
  if (!taps_ok.ok()) return taps_ok;
  const uint32_t gen = gen_ + 1;
  const size_t len = encode(gen, sk_, scn_, sedges_, sn_, sts_, scrc_, stage_);
  // two slots: write the one NOT holding the active set, so a cut write cannot lose it
  Flash* spare = flash != nullptr ? flash->second() : nullptr;
  const int slot = spare != nullptr && slot_ == 0 ? 1 : 0;
  Flash* target = slot == 1 ? spare : flash;
  if (target != nullptr && !target->write(g_blob, len))
    return refuse(Err::kFlash, "the flash write failed; the old set stays active");
  gen_ = gen, slot_ = target != nullptr ? slot : -1;
  memcpy(active_, stage_, size_t(sn_) * 4u);  // only now does the active set change
  n_ = sn_, crc_ = scrc_, ts_us_ = sts_, k_ = sk_;
  for (uint32_t j = 0; j < kMaxClasses; ++j) cn_[j] = j < k_ ? scn_[j] : 0;
  for (uint32_t j = 0; j + 1 < kMaxClasses; ++j) edges_[j] = j + 1 < k_ ? sedges_[j] : 0;
  class_crcs();
  source_ = StoreSource::kFlash;
  return kDone;
}

void CoefficientStore::class_crcs() {  // once per set: STATUS must not stall the loop
  for (uint32_t j = 0, off = 0; j < kMaxClasses; off += cn_[j], ++j)
    ccrc_[j] = j < k_ ? taps_crc(active_ + off, cn_[j]) : 0;
}

void CoefficientStore::load_default() {
  n_ = DEFAULT_STRATEGY_TAPS;
  for (uint32_t i = 0; i < n_; ++i) active_[i] = default_strategy_taps[i];
  crc_ = taps_crc(active_, n_);
  ts_us_ = DEFAULT_STRATEGY_TS_US;
  k_ = DEFAULT_STRATEGY_CLASSES;
  for (uint32_t j = 0; j < kMaxClasses; ++j) cn_[j] = j < k_ ? default_strategy_n[j] : 0;
  for (uint32_t j = 0; j + 1 < kMaxClasses; ++j)
    edges_[j] = j + 1 < k_ ? default_strategy_edges[j] : 0;
  class_crcs();
}

// Read one slot into g_blob: its blob (checked) and whether anything is stored there.
// (scratch: staging's buffer, free while loading)
static Blob read_slot(Flash* f, bool* stored, float* scratch) {
  const size_t got = f != nullptr ? f->read(g_blob, sizeof g_blob) : 0;
  *stored = got > 0 || (f != nullptr && f->present());
  return decode(g_blob, got, scratch);
}

StoreSource CoefficientStore::load(Flash* flash) {
  staging_ = false, damaged_ = false, gen_ = 0, slot_ = -1;
  load_default();
  Flash* slots[2] = {flash, flash != nullptr ? flash->second() : nullptr};
  bool stored[2] = {false, false};
  Blob blob[2];
  for (int i = 0; i < 2; ++i) blob[i] = read_slot(slots[i], &stored[i], stage_);
  const int win = !blob[0].valid && !blob[1].valid ? -1
                  : !blob[1].valid                 ? 0
                  : !blob[0].valid                 ? 1
                  : newer(blob[1].gen, blob[0].gen) ? 1 : 0;
  damaged_ = (stored[0] && !blob[0].valid) || (stored[1] && !blob[1].valid);
  if (win < 0) {
    source_ = damaged_ ? StoreSource::kCorrupt : StoreSource::kDefault;
    return source_;
  }
  // g_blob holds the last slot read: read the winner again if it was the first of two
  const bool again = win == 0 && slots[1] != nullptr;
  const Blob b = again ? read_slot(slots[0], &stored[0], stage_) : blob[win];
  if (!b.valid) {  // the slot changed between two reads: treat as damage
    damaged_ = true;
    return source_ = StoreSource::kCorrupt;
  }
  memcpy(active_, b.taps, size_t(b.n) * 4u);
  n_ = b.n, crc_ = b.crc, ts_us_ = b.ts_us, gen_ = b.gen, slot_ = win, k_ = b.k;
  for (uint32_t j = 0; j < kMaxClasses; ++j) cn_[j] = j < k_ ? b.cn[j] : 0;
  for (uint32_t j = 0; j + 1 < kMaxClasses; ++j) edges_[j] = j + 1 < k_ ? b.edges[j] : 0;
  class_crcs();
  return source_ = StoreSource::kFlash;
}

}  // namespace fb
