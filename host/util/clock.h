/* clock.h — the one monotonic clock of the host code (build, load, compile
 * and progress times). */
#ifndef SGRT_HOST_UTIL_CLOCK_H
#define SGRT_HOST_UTIL_CLOCK_H

/** Seconds on CLOCK_MONOTONIC (an arbitrary origin: use differences). */
double sgrt_clock_seconds(void);

#endif
