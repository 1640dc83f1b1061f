// The strategy upload (US) and STATUS's strategy fields (firmware/PROTOCOL.md, "Strategies").
//
//   US <K> <crc32 hex> <ts_us> <n_1> … <n_K> <edge_1> … <edge_K−1>
//
// begins a staged upload of K shaper classes (router.h): the same UC chunks (all classes' taps,
// class 1 first) and UE as a single shaper's upload, CRC-32 over all taps; the edges are whole
// steps, increasing. UB n crc ts is the same upload with K = 1.
#include <stdio.h>
#include <string.h>

#include "controller.h"

namespace fb {

Outcome Controller::cmd_us(Fields& f, char* out, size_t cap) {
  store_.abort();  // a new US, accepted or not, ends the upload in progress
  static const char* kUsage = "usage: US <K> <crc32 hex> <ts_us> <n_1..n_K> <edge_1..edge_K-1>";
  uint32_t k = 0, crc = 0, ts = 0;
  if (f.argc < 4) return refuse(Err::kArgs, kUsage);
  const Parsed pk = parse_whole(f.argv[1], &k);
  if (pk == Parsed::kBad) return refuse(Err::kArgs, kUsage);
  if (pk == Parsed::kOverflow || k == 0 || k > kMaxClasses)
    return refuse(Err::kSize, "K must be 1..3 classes");
  if (f.argc != int(3 + 2 * k)) return refuse(Err::kArgs, kUsage);
  if (!parse_hex32(f.argv[2], &crc)) return refuse(Err::kArgs, "crc must be 1..8 hex digits");
  const Parsed pt = parse_whole(f.argv[3], &ts);
  if (pt == Parsed::kBad) return refuse(Err::kArgs, "ts_us must be a whole number of us");
  if (pt == Parsed::kOverflow) ts = 0;  // refused as out of range by the store
  uint32_t n[kMaxClasses] = {}, edges[kMaxClasses - 1] = {};
  for (uint32_t j = 0; j < k; ++j) {
    const Parsed p = parse_whole(f.argv[4 + j], &n[j]);
    if (p == Parsed::kBad) return refuse(Err::kArgs, "n must be a whole number of taps");
    if (p == Parsed::kOverflow) return refuse(Err::kSize, "the classes' taps exceed 4096 in all");
  }
  for (uint32_t j = 0; j + 1 < k; ++j) {
    const Parsed p = parse_whole(f.argv[4 + k + j], &edges[j]);
    if (p == Parsed::kBad) return refuse(Err::kArgs, "an edge must be a whole number of steps");
    if (p == Parsed::kOverflow) edges[j] = UINT32_MAX;  // refused as out of range
  }
  const Outcome o = store_.begin_strategy(k, n, edges, crc, ts);
  if (!o.ok()) return o;
  reply_ok(out, cap, "US %lu %lu %08lx", (unsigned long)k, (unsigned long)store_.staged_size(),
           (unsigned long)crc);
  return kDone;
}

// "v1,v2,…" of k values into out (at most cap bytes); "-" when k = 0.
static size_t join(char* out, size_t cap, const uint32_t* v, uint32_t k, bool hex) {
  size_t n = 0;
  if (k == 0) return size_t(snprintf(out, cap, "-"));
  for (uint32_t j = 0; j < k && n < cap; ++j)
    n += size_t(snprintf(out + n, cap - n, hex ? "%s%08lx" : "%s%lu", j ? "," : "",
                         (unsigned long)v[j]));
  return n;
}

void format_strategy(const CoefficientStore& store, char* out, size_t cap) {
  const uint32_t k = store.classes();
  uint32_t crcs[kMaxClasses] = {};
  for (uint32_t j = 0; j < k; ++j) crcs[j] = store.class_crc(j);
  char edges[40], taps[40], crc[40];
  join(edges, sizeof edges, store.edges(), k - 1, false);
  join(taps, sizeof taps, store.class_sizes(), k, false);
  join(crc, sizeof crc, crcs, k, true);
  snprintf(out, cap, "classes=%lu edges=%s class_taps=%s class_crc=%s", (unsigned long)k, edges,
           taps, crc);
}

}  // namespace fb
