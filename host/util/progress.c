/* progress.c — the progress line of progress.h. */
#define _POSIX_C_SOURCE 200809L
#include "util/clock.h"
#include "util/progress.h"
#include "util/fault.h"

#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#define PROGRESS_BAR_WIDTH 20
#define PROGRESS_DELAY_S 1.0        /* quiet time before the first line */
#define PROGRESS_TTY_INTERVAL_S 0.1 /* ~10 redraws a second on a terminal */
#define PROGRESS_LOG_INTERVAL_S 5.0 /* one line per ~5 s otherwise */

struct sgrt_progress {
    FILE *out;
    char label[64];
    uint64_t total, done;
    double start, last_draw; /* seconds on the monotonic clock */
    double delay;
    int tty;        /* redraw in place with '\r' */
    int shown;      /* something was printed */
    int last_len;   /* length of the last in-place line, to blank leftovers */
};

sgrt_progress *sgrt_progress_start_on(FILE *stream, const char *label, uint64_t total,
                                      double delay_seconds)
{
    sgrt_progress *p = sgrt_fault_calloc(1, sizeof *p);
    if (!p)
        return NULL;
    p->out = stream ? stream : stderr;
    snprintf(p->label, sizeof p->label, "%s", label ? label : "");
    p->total = total;
    p->delay = delay_seconds > 0.0 ? delay_seconds : 0.0;
    p->tty = isatty(fileno(p->out));
    p->start = sgrt_clock_seconds();
    return p;
}

sgrt_progress *sgrt_progress_start(const char *label, uint64_t total)
{
    return sgrt_progress_start_on(stderr, label, total, PROGRESS_DELAY_S);
}

/** Print one line for the current state; final adds the total time. */
static void draw(sgrt_progress *p, double now, int final)
{
    double frac = p->done >= p->total ? 1.0 : (double)p->done / (double)p->total;
    int filled = (int)(frac * PROGRESS_BAR_WIDTH);
    char bar[PROGRESS_BAR_WIDTH + 1];
    for (int i = 0; i < PROGRESS_BAR_WIDTH; i++)
        bar[i] = i < filled ? '#' : '.';
    bar[PROGRESS_BAR_WIDTH] = '\0';
    double elapsed = now - p->start;

    char tail[96];
    if (final && p->done >= p->total)
        snprintf(tail, sizeof tail, "done in %.1f s", elapsed);
    else if (final)
        snprintf(tail, sizeof tail, "stopped after %.1f s", elapsed);
    else if (p->done == 0)
        snprintf(tail, sizeof tail, "%.1f s elapsed, ETA ?", elapsed);
    else
        snprintf(tail, sizeof tail, "%.1f s elapsed, ETA %.1f s", elapsed,
                 elapsed * (1.0 - frac) / frac);

    char line[256];
    int len = snprintf(line, sizeof line, "%s%s[%s] %3d%%  %s", p->label, p->label[0] ? " " : "",
                       bar, (int)(frac * 100.0), tail);
    if (len < 0)
        return;
    if (len >= (int)sizeof line)
        len = (int)sizeof line - 1;
    if (p->tty) {
        int pad = p->last_len > len ? p->last_len - len : 0;
        fprintf(p->out, "\r%s%*s%s", line, pad, "", final ? "\n" : "");
        p->last_len = len;
    } else {
        fprintf(p->out, "%s\n", line);
    }
    fflush(p->out);
    p->shown = 1;
    p->last_draw = now;
}

void sgrt_progress_update(sgrt_progress *p, uint64_t done)
{
    if (!p)
        return;
    p->done = done < p->total ? done : p->total;
    double now = sgrt_clock_seconds();
    if (now - p->start < p->delay)
        return;
    double interval = p->tty ? PROGRESS_TTY_INTERVAL_S : PROGRESS_LOG_INTERVAL_S;
    if (p->shown && now - p->last_draw < interval)
        return;
    draw(p, now, 0);
}

void sgrt_progress_finish(sgrt_progress *p)
{
    if (!p)
        return;
    if (p->shown)
        draw(p, sgrt_clock_seconds(), 1);
    free(p);
}
