/* progress.h — a progress line on stderr for work that takes more than a second.
 *
 * Nothing is shown during the first second. After that, on a terminal one
 * line is redrawn in place with '\r' (at most ~10 times a second):
 *     render [###########.........]  58%  3.1 s elapsed, ETA 2.2 s
 * When the stream is not a terminal (a log file, CI), a plain line is printed
 * at most every ~5 s. sgrt_progress_finish prints the final line with the
 * total time and a newline, only if anything was shown. All state is in the
 * struct; one thread at a time may use a given progress. Every function
 * accepts NULL (a failed start) and then does nothing. */
#ifndef SGRT_HOST_UTIL_PROGRESS_H
#define SGRT_HOST_UTIL_PROGRESS_H

#include <stdint.h>
#include <stdio.h>

/** One progress line; opaque. */
typedef struct sgrt_progress sgrt_progress;

/** Start timing `total` units of work labelled `label` (copied; may be NULL),
 *  reporting on stderr. NULL when out of memory (then the other calls no-op). */
sgrt_progress *sgrt_progress_start(const char *label, uint64_t total);

/** Same on another stream with another initial quiet time (tests: delay 0). */
sgrt_progress *sgrt_progress_start_on(FILE *stream, const char *label, uint64_t total,
                                      double delay_seconds);

/** Record that `done` of `total` units are finished (clamped to total); draws
 *  when due. Cheap enough to call per tile. */
void sgrt_progress_update(sgrt_progress *progress, uint64_t done);

/** Print the final line (if anything was shown) and free the progress. */
void sgrt_progress_finish(sgrt_progress *progress);

#endif
