/*
 * stats.c -- a table's statistics by depth and channel: the collector, the
 * slice and time statistics' sums, ct_focus's arrays, its first focus, and
 * its JSON and CSV (stats.h; caustab/io.h).
 */
#include "io/stats.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* ------------------------------------------------------------ the collector */

void ct_collector_free(struct ct_collector *c)
{
    if (c->fwd) fftw_destroy_plan(c->fwd);
    if (c->inv) fftw_destroy_plan(c->inv);
    fftw_free(c->real), fftw_free(c->spec), free(c->gain);
    memset(c, 0, sizeof *c);
}

/* The part of pixel (i, j) (offset from the centre) inside a disk of
 * radius r [pixels], by 8 x 8 points. */
static double pixel_in_disk(long i, long j, double r)
{
    int inside = 0;
    for (int a = 0; a < 8; a++)
        for (int b = 0; b < 8; b++) {
            double x = (double)i + (a + 0.5) / 8 - 0.5, y = (double)j + (b + 0.5) / 8 - 0.5;
            inside += x * x + y * y <= r * r;
        }
    return inside / 64.0;
}

ct_status ct_collector_make(struct ct_collector *c, size_t n, double radius)
{
    memset(c, 0, sizeof *c);
    c->n = n, c->nh = n / 2 + 1;
    c->real = fftw_malloc(n * n * sizeof *c->real);
    c->spec = fftw_malloc(n * c->nh * sizeof *c->spec);
    c->gain = malloc(n * c->nh * sizeof *c->gain);
    if (!c->real || !c->spec || !c->gain) return ct_collector_free(c), ct_fail(CT_ENOMEM, "collector: out of memory");
    c->fwd = fftw_plan_dft_r2c_2d((int)n, (int)n, c->real, c->spec, FFTW_ESTIMATE);
    c->inv = fftw_plan_dft_c2r_2d((int)n, (int)n, c->spec, c->real, FFTW_ESTIMATE);
    if (!c->fwd || !c->inv)
        return ct_collector_free(c), ct_fail(CT_EFFTW, "collector: FFTW could not plan %zu x %zu", n, n);
    memset(c->real, 0, n * n * sizeof *c->real);
    long reach = (long)ceil(radius + 0.5), ln = (long)n;
    double total = 0;
    for (long j = -reach; j <= reach; j++)
        for (long i = -reach; i <= reach; i++) {
            double w = pixel_in_disk(i, j, radius);
            c->real[(size_t)(((j % ln) + ln) % ln) * n + (size_t)(((i % ln) + ln) % ln)] += w;
            total += w;
        }
    fftw_execute(c->fwd);
    for (size_t b = 0; b < n * c->nh; b++) c->gain[b] = c->spec[b][0] / (total * (double)(n * n));
    return CT_OK;
}

void ct_collector_apply(struct ct_collector *c, double *plane)
{
    if (!c->n) return;
    memcpy(c->real, plane, c->n * c->n * sizeof *plane);
    fftw_execute_dft_r2c(c->fwd, c->real, c->spec);
    for (size_t b = 0; b < c->n * c->nh; b++) c->spec[b][0] *= c->gain[b], c->spec[b][1] *= c->gain[b];
    fftw_execute_dft_c2r(c->inv, c->spec, c->real);
    memcpy(plane, c->real, c->n * c->n * sizeof *plane);
}

/* ------------------------------------------------------------ the sums */

void ct_spatial_init(struct ct_spatial *s) { *s = (struct ct_spatial){.max = -INFINITY}; }

void ct_spatial_add(struct ct_spatial *s, const double *v, size_t per)
{
    double s1 = 0, sq = 0, mx = s->max;
    for (size_t i = 0; i < per; i++) s1 += v[i], sq += v[i] * v[i], mx = v[i] > mx ? v[i] : mx;
    double mean = s1 / (double)per, a = 0, b = 0;
    for (size_t i = 0; i < per; i++) a += v[i] > 1.5 * mean, b += v[i] > 2 * mean;
    s->s1 += s1, s->sq += sq, s->over15 += a, s->over2 += b, s->max = mx, s->values += (double)per;
}

void ct_spatial_store(const struct ct_spatial *s, ct_focus *f, size_t at)
{
    double mean = s->values > 0 ? s->s1 / s->values : 0;
    f->mean[at] = mean, f->max[at] = s->max;
    f->scintillation[at] = mean != 0 ? (s->sq / s->values) / (mean * mean) - 1 : 0;
    f->cv[at] = sqrt(fmax(0, f->scintillation[at]));
    f->above_1_5[at] = s->values > 0 ? s->over15 / s->values : 0;
    f->above_2[at] = s->values > 0 ? s->over2 / s->values : 0;
}

/* The mean of v / m^2 over the samples with m > 0, from each sample's sum
 * and sum of squares over the frames. */
static double time_scintillation(const double *sum, const double *sq, size_t per, size_t frames)
{
    double si = 0, lit = 0;
    for (size_t i = 0; i < per; i++) {
        double m = sum[i] / (double)frames, v = sq[i] / (double)frames - m * m;
        if (m > 0) si += fmax(0, v) / (m * m), lit++;
    }
    return lit > 0 ? si / lit : 0;
}

void ct_time_add(struct ct_temporal *t, const double *sum, const double *v, double *prev, double *first, size_t per,
                 size_t f, size_t frames, int cyclic)
{
    double a = 0, b = 0, up = 0;
    int last = f + 1 == frames && cyclic;
    for (size_t i = 0; i < per; i++) {
        double m = sum[i] / (double)frames, hi = 1.5 * m;
        a += v[i] > hi, b += v[i] > 2 * m;
        up += f > 0 && prev[i] <= hi && v[i] > hi;
        up += last && v[i] <= hi && first[i] > hi;
        if (f == 0) first[i] = v[i];
        prev[i] = v[i];
    }
    t->over15 += a, t->over2 += b, t->ups += up;
}

void ct_time_store(const struct ct_temporal *t, const double *sum, const double *sq, size_t per, ct_focus *f,
                   size_t at)
{
    double values = (double)per * (double)f->frames;
    double seconds = f->frame_interval * (double)(f->cyclic ? f->frames : f->frames - 1);
    f->time_scintillation[at] = time_scintillation(sum, sq, per, f->frames);
    f->time_cv[at] = sqrt(f->time_scintillation[at]);
    f->time_above_1_5[at] = t->over15 / values, f->time_above_2[at] = t->over2 / values;
    f->flashes[at] = seconds > 0 ? t->ups / ((double)per * seconds) : NAN;
}

int ct_frames_span_loop(double loop, double frame_interval, size_t frames)
{
    return loop > 0 && fabs(loop - frame_interval * (double)frames) <= 1e-9 * loop;
}

/* ------------------------------------------------------------ ct_focus */

/* Its per-depth arrays in the order the CSV and JSON give them; timed:
 * an animation's only. */
static const struct {
    const char *key;
    size_t offset;
    int timed;
} columns[] = {
#define COLUMN(key, field, timed) {key, offsetof(ct_focus, field), timed}
    COLUMN("mean", mean, 0), COLUMN("max", max, 0), COLUMN("scintillation", scintillation, 0),
    COLUMN("cv", cv, 0), COLUMN("above_1_5", above_1_5, 0), COLUMN("above_2", above_2, 0),
    COLUMN("time_scintillation", time_scintillation, 1), COLUMN("time_cv", time_cv, 1),
    COLUMN("time_above_1_5", time_above_1_5, 1), COLUMN("time_above_2", time_above_2, 1),
    COLUMN("flashes_per_s", flashes, 1),
#undef COLUMN
};
#define COLUMNS (sizeof columns / sizeof *columns)

static double **array_of(ct_focus *f, size_t k) { return (double **)((char *)f + columns[k].offset); }
static const double *values_of(const ct_focus *f, size_t k)
{
    return *(double *const *)((const char *)f + columns[k].offset);
}
static int shown(const ct_focus *f, size_t k) { return !columns[k].timed || f->frames > 1; }

ct_status ct_focus_alloc(ct_focus *f, int timed)
{
    size_t n = f->count * f->channels + 1;
    int ok = (f->depth = calloc(f->count + 1, sizeof(double))) != NULL;
    for (size_t k = 0; k < COLUMNS; k++)
        if (timed || !columns[k].timed) ok &= (*array_of(f, k) = calloc(n, sizeof(double))) != NULL;
    return ok ? CT_OK : ct_fail(CT_ENOMEM, "focus: out of memory");
}

void ct_focus_free(ct_focus *f)
{
    free(f->depth);
    for (size_t k = 0; k < COLUMNS; k++) free(*array_of(f, k));
    memset(f, 0, sizeof *f);
}

/* The vertex of the parabola through (x0, y0), (x1, y1), (x2, y2), x0 < x1 < x2;
 * x1 if the three are collinear. */
static double vertex(double x0, double y0, double x1, double y1, double x2, double y2, double *top)
{
    double d0 = (y1 - y0) / (x1 - x0), d1 = (y2 - y1) / (x2 - x1), c = (d1 - d0) / (x2 - x0);
    if (!(c < 0)) return *top = y1, x1;
    double b = d0 - c * (x0 + x1), x = -b / (2 * c);  /* y = c x^2 + b x + a */
    *top = y1 + (x - x1) * (b + c * (x + x1));
    return x;
}

void ct_focus_find(ct_focus *f)
{
    size_t ch = f->channels;
    f->first_focus = f->first_focus_s2 = NAN;
    size_t bright = 0;
    for (size_t d = 1; d < f->count; d++)
        if (f->max[d * ch] > f->max[bright * ch]) bright = d;
    f->brightest = f->count ? f->depth[bright] : NAN;
    for (size_t d = 1; d + 1 < f->count; d++) {
        const double *z = f->depth, *s = f->scintillation;
        if (!(s[d * ch] > s[(d - 1) * ch] && s[d * ch] >= s[(d + 1) * ch])) continue;
        f->first_focus = vertex(z[d - 1], s[(d - 1) * ch], z[d], s[d * ch], z[d + 1], s[(d + 1) * ch], &f->first_focus_s2);
        return;
    }
}

/* ------------------------------------------------------------ its text */

static void put_number(FILE *out, const char *fmt, double v)
{
    if (isfinite(v)) fprintf(out, fmt, v);
    else fputs("null", out);
}

/* A statistic of depth d: a number, or an array a channel. */
static void put_stat(FILE *out, const ct_focus *f, const char *key, const double *v, size_t d)
{
    fprintf(out, ", \"%s\": %s", key, f->channels > 1 ? "[" : "");
    for (size_t c = 0; c < f->channels; c++) {
        if (c) fputs(", ", out);
        put_number(out, "%.9g", v[d * f->channels + c]);
    }
    if (f->channels > 1) fputs("]", out);
}

ct_status ct_focus_write_json(const ct_focus *f, const char *file, FILE *out)
{
    fputs("{\"file\": \"", out);
    for (const char *p = file ? file : ""; *p; p++) fprintf(out, *p == '"' || *p == '\\' ? "\\%c" : "%c", *p);
    fprintf(out, "\", \"frames\": %zu, \"channels\": %zu, \"depths_known\": %s", f->frames, f->channels,
            f->depths_known ? "true" : "false");
    fputs(", \"first_focus_m\": ", out);
    put_number(out, "%.9g", f->first_focus);
    fputs(", \"first_focus_scintillation\": ", out);
    put_number(out, "%.9g", f->first_focus_s2);
    if (f->frames > 1) {
        fputs(", \"frame_interval_s\": ", out);
        put_number(out, "%.17g", f->frame_interval > 0 ? f->frame_interval : NAN);
        fprintf(out, ", \"cyclic\": %s", f->cyclic ? "true" : "false");
    }
    fputs(", \"brightest_m\": ", out);
    put_number(out, "%.9g", f->brightest);
    fputs(", \"rows\": [", out);
    for (size_t d = 0; d < f->count; d++) {
        fprintf(out, "%s{\"depth_m\": %.9g", d ? ", " : "", f->depth[d]);
        for (size_t k = 0; k < COLUMNS; k++)
            if (shown(f, k) && values_of(f, k)) put_stat(out, f, columns[k].key, values_of(f, k), d);
        fputs("}", out);
    }
    fprintf(out, "], \"aperture_m\": %.9g}\n", f->aperture);
    return ferror(out) ? ct_fail(CT_EIO, "focus: the JSON could not be written") : CT_OK;
}

ct_status ct_focus_write_csv(const ct_focus *f, FILE *out)
{
    fputs(f->depths_known ? "depth_m" : "depth_index", out);
    for (size_t k = 0; k < COLUMNS; k++)
        if (shown(f, k)) fprintf(out, ",%s", columns[k].key);
    fputs(f->channels > 1 ? ",channel\n" : "\n", out);
    for (size_t d = 0; d < f->count; d++)
        for (size_t c = 0; c < f->channels; c++) {
            fprintf(out, "%.9g", f->depth[d]);
            for (size_t k = 0; k < COLUMNS; k++)
                if (shown(f, k)) fprintf(out, ",%.9g", values_of(f, k) ? values_of(f, k)[d * f->channels + c] : NAN);
            if (f->channels > 1) fprintf(out, ",%zu", c);
            fputs("\n", out);
        }
    return ferror(out) ? ct_fail(CT_EIO, "focus: the CSV could not be written") : CT_OK;
}
