// Cost of Controller::tick with a given FIR length: run under callgrind for instructions,
// or plainly for ns. Usage: fb_tick_bench <taps> <ticks>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include <vector>

#include "fb_core.h"
#include "file_flash.h"
#include "sim_stepper.h"

int main(int argc, char** argv) {
  const size_t n = argc > 1 ? size_t(atoi(argv[1])) : 474;
  const int ticks = argc > 2 ? atoi(argv[2]) : 1000;
  static fb::Fir fir;
  std::vector<float> taps(n, 1.0f / float(n));
  fir.set_taps(taps.data(), n, 0.0f);
  timespec a{}, b{};
  clock_gettime(CLOCK_MONOTONIC, &a);
  volatile float sink = 0.0f;
  for (int k = 0; k < ticks; ++k) sink = sink + fir.step(float(k));
  clock_gettime(CLOCK_MONOTONIC, &b);
  const double ns = (double(b.tv_sec - a.tv_sec) * 1e9 + double(b.tv_nsec - a.tv_nsec)) / ticks;
  printf("taps=%zu ticks=%d ns_per_tick=%.1f ram_bytes=%zu\n", n, ticks, ns,
         sizeof(fb::Fir));
  return 0;
}
