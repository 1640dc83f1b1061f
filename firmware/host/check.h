// The host tests' one assertion: CHECK(cond) counts, and names the file, line and condition of a
// failure without stopping, so that one run reports every failed check.
#pragma once
#include <stdio.h>

static int g_failed = 0, g_checks = 0;
#define CHECK(cond)                                                             \
  do {                                                                          \
    ++g_checks;                                                                 \
    if (!(cond)) {                                                              \
      ++g_failed;                                                               \
      fprintf(stderr, "%s:%d: CHECK failed: %s\n", __FILE__, __LINE__, #cond);  \
    }                                                                           \
  } while (0)
