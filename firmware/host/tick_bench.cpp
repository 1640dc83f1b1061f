// Cost of the shaper's tick: run under callgrind for instructions, or plainly for ns.
//   fb_tick_bench <taps> <ticks>            the single FIR (fir.h) of that length
//   fb_tick_bench <n1,n2,..> <ticks> [worst|held]   the router (router.h) with these classes (edges
//                                           1000, 5000 steps): every tick a new target, small
//                                           and large alternately (every class recomputes: the
//                                           worst case), then targets held 6 s each (typical)
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <vector>

#include "fb_core.h"
#include "file_flash.h"
#include "sim_stepper.h"

static double now_ns() {
  timespec t{};
  clock_gettime(CLOCK_MONOTONIC, &t);
  return double(t.tv_sec) * 1e9 + double(t.tv_nsec);
}

static int bench_router(const char* spec, int ticks, const char* only) {
  std::vector<uint32_t> n;
  for (const char* p = spec; *p; p = strchr(p, ',') ? strchr(p, ',') + 1 : p + strlen(p))
    n.push_back(uint32_t(atoi(p)));
  std::vector<float> taps;
  for (uint32_t nk : n)
    for (uint32_t i = 0; i < nk; ++i) taps.push_back(1.0f / float(nk));
  const uint32_t edges[2] = {1000, 5000};
  static fb::Router router;
  router.set(taps.data(), n.data(), uint32_t(n.size()), edges, 0.0f);
  volatile float sink = 0.0f;
  double a = now_ns();
  const int worst_ticks = strcmp(only, "held") == 0 ? 0 : ticks;
  const int held_ticks = strcmp(only, "worst") == 0 ? 0 : ticks;
  static const float kSteps[4] = {500.0f, 3000.0f, -500.0f, -3000.0f};  // small, large, ...
  float x = 0.0f;
  for (int k = 0; k < worst_ticks; ++k) sink = sink + router.step(x += kSteps[k % 4]);
  const double worst = (now_ns() - a) / (worst_ticks > 0 ? worst_ticks : 1);
  a = now_ns();
  for (int k = 0; k < held_ticks; ++k) sink = sink + router.step(float((k / 600) % 2 ? 3000 : 200));
  const double held = (now_ns() - a) / (held_ticks > 0 ? held_ticks : 1);
  printf("classes=%zu taps=%zu ticks=%d ns_per_tick=%.1f ns_per_tick_held=%.1f ram_bytes=%zu\n",
         n.size(), router.size(), ticks, worst, held, sizeof(fb::Router));
  return 0;
}

int main(int argc, char** argv) {
  const int ticks = argc > 2 ? atoi(argv[2]) : 1000;
  if (argc > 1 && strchr(argv[1], ',') != nullptr)
    return bench_router(argv[1], ticks, argc > 3 ? argv[3] : "both");
  const size_t n = argc > 1 ? size_t(atoi(argv[1])) : 474;
  static fb::Fir fir;
  std::vector<float> taps(n, 1.0f / float(n));
  fir.set_taps(taps.data(), n, 0.0f);
  const double a = now_ns();
  volatile float sink = 0.0f;
  for (int k = 0; k < ticks; ++k) sink = sink + fir.step(float(k));
  const double ns = (now_ns() - a) / ticks;
  printf("taps=%zu ticks=%d ns_per_tick=%.1f ram_bytes=%zu\n", n, ticks, ns, sizeof(fb::Fir));
  return 0;
}
