// Persistent shaper coefficients (see coefficient_store.h).
#include "coefficient_store.h"

#include <math.h>
#include <string.h>

#include "crc.h"
#include "default_shaper.h"

namespace fb {

namespace {

struct BlobHeader { uint32_t magic, n, ts_us, crc; };
constexpr uint32_t kMagic = 0x31534246u;  // "FBS1"
constexpr size_t kMaxBlob = sizeof(BlobHeader) + kMaxTaps * 4 + 4;
// One scratch blob for commit and load (one extra byte: a longer stored blob reads as longer).
uint8_t g_blob[kMaxBlob + 1];

uint32_t taps_crc(const float* t, uint32_t n) {
  return crc32(reinterpret_cast<const uint8_t*>(t), size_t(n) * 4u);  // little-endian float32
}

// The taps a board may run: each finite and ≥ 0, Σh = 1 ± 1e-3 (a shaper at rest holds still).
Outcome check_taps(const float* t, uint32_t n) {
  double sum = 0.0;
  for (uint32_t i = 0; i < n; ++i) {
    if (!isfinite(t[i]) || t[i] < 0.0f) return refuse(Err::kRange, "a tap is negative or not finite");
    sum += t[i];
  }
  if (fabs(sum - 1.0) > 1e-3) return refuse(Err::kRange, "the taps do not sum to 1 (+-1e-3)");
  return kDone;
}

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
  if (ts_us != kTickMicros)
    return refuse(Err::kRange, "ts_us must be 10000 (the board's 10 ms tick)");
  sn_ = n, scrc_ = crc, sts_ = ts_us, received_ = 0, staging_ = true;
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
  const Outcome taps_ok = check_taps(stage_, sn_);
  if (!taps_ok.ok()) return taps_ok;
  const BlobHeader h{kMagic, sn_, sts_, scrc_};
  memcpy(g_blob, &h, sizeof h);
  memcpy(g_blob + sizeof h, stage_, size_t(sn_) * 4u);
  const size_t body = sizeof h + size_t(sn_) * 4u;
  const uint32_t bc = crc32(g_blob, body);
  memcpy(g_blob + body, &bc, 4);
  if (flash != nullptr && !flash->write(g_blob, body + 4))
    return refuse(Err::kFlash, "the flash write failed; the old set stays active");
  memcpy(active_, stage_, size_t(sn_) * 4u);  // only now does the active set change
  n_ = sn_, crc_ = scrc_, ts_us_ = sts_;
  source_ = StoreSource::kFlash;
  return kDone;
}

void CoefficientStore::load_default() {
  n_ = DEFAULT_SHAPER_TAPS;
  for (uint32_t i = 0; i < n_; ++i) active_[i] = default_shaper_taps[i];
  crc_ = taps_crc(active_, n_);
  ts_us_ = DEFAULT_SHAPER_TS_US;
}

StoreSource CoefficientStore::load(Flash* flash) {
  staging_ = false;
  load_default();
  const size_t got = flash != nullptr ? flash->read(g_blob, sizeof g_blob) : 0;
  if (got == 0) {  // nothing stored, or an empty blob (a write cut before its first byte)
    source_ = flash != nullptr && flash->present() ? StoreSource::kCorrupt : StoreSource::kDefault;
    return source_;
  }
  source_ = StoreSource::kCorrupt;  // until every check below has passed
  BlobHeader h{};
  if (got < sizeof h + 4) return source_;
  memcpy(&h, g_blob, sizeof h);
  if (h.magic != kMagic || h.n == 0 || h.n > kMaxTaps) return source_;
  const size_t body = sizeof h + size_t(h.n) * 4u;
  uint32_t bc = 0;
  if (got != body + 4) return source_;  // truncated, or trailing bytes
  memcpy(&bc, g_blob + body, 4);
  if (bc != crc32(g_blob, body) || h.ts_us != kTickMicros) return source_;
  static_assert(sizeof(float) == 4, "float32 taps");
  memcpy(stage_, g_blob + sizeof h, size_t(h.n) * 4u);  // staging is free: load voids it
  if (taps_crc(stage_, h.n) != h.crc || !check_taps(stage_, h.n).ok()) return source_;
  memcpy(active_, stage_, size_t(h.n) * 4u);
  n_ = h.n, crc_ = h.crc, ts_us_ = h.ts_us;
  return source_ = StoreSource::kFlash;
}

}  // namespace fb
