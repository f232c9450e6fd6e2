#pragma once
// Programming-error checks: a failed check is a bug in swarmsight, not bad
// input, so it aborts with the location and message. Bad runtime data must be
// dropped and counted instead (see runtime/drop_counter.hpp).
#include <cstdio>
#include <cstdlib>

#define SWARMSIGHT_CHECK(cond, msg)                                                     \
  do {                                                                                  \
    if (!(cond)) {                                                                      \
      std::fprintf(stderr, "swarmsight: check failed at %s:%d: %s (%s)\n", __FILE__, \
                   __LINE__, #cond, msg);                                               \
      std::abort();                                                                     \
    }                                                                                   \
  } while (0)
