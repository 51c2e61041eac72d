/*
 * test_section.c -- a line of the table computed alone (ct_section) equals the
 * same row or column of the full 2D slice, for ASM and Fresnel, float and
 * double, even and odd N, along x and along y; positions wrap with the tile.
 * Beams too (along x only the rows the line needs are drawn, and the sun's
 * disk is summed on them directly): overhead and oblique, with the disk and
 * without, down to 6 m, where the light of every row reaches the line.
 */
#include "caustab.h"
#include "check.h"

#include <stdlib.h>

static int run(size_t n, ct_precision prec, ct_propagator_kind kind, ct_sun sun, double *worst, double *wrap_err)
{
    ct_surface_params sp;
    ct_surface_params_default(&sp);
    sp.n = n;
    sp.rms_slope = 0.12;
    ct_surface *s;
    MUST(ct_surface_create(&sp, &s));
    double *h = malloc(n * n * sizeof *h), *full = malloc(n * n * sizeof *full), *row = malloc(n * sizeof *row);
    double *ref = malloc(n * sizeof *ref), *wrapped = malloc(n * sizeof *wrapped);
    void *buf = malloc(n * n * sizeof(double));
    MUST(ct_surface_heights(s, 0.2, h));
    ct_optics o = {.n = n, .tile = 1, .wavelength = 0.9 / (double)n, .ior = 1.333, .kind = kind,
                   .precision = prec, .effort = CT_FFT_ESTIMATE, .sun = sun};
    ct_propagator *p;
    ct_workspace *ws;
    MUST(ct_propagator_create(&o, &p));
    MUST(ct_workspace_create(p, &ws));
    MUST(ct_propagator_set_heights(p, h));
    const double depths[] = {0.05, 0.6, 2.0, 6.0};
    *worst = 0;
    *wrap_err = 0;
    for (int axis = 0; axis < 2; axis++) {
        size_t idx = n / 3 + 1;
        ct_section *ln, *lw;
        MUST(ct_section_create(p, axis ? 'y' : 'x', (double)idx / (double)n, &ln));
        MUST(ct_section_create(p, axis ? 'y' : 'x', (double)idx / (double)n - 3.0, &lw));  /* three tiles away */
        for (size_t d = 0; d < sizeof depths / sizeof *depths; d++) {
            MUST(ct_propagator_intensity(p, depths[d], ws, buf));
            for (size_t i = 0; i < n * n; i++) full[i] = prec == CT_FLOAT ? ((float *)buf)[i] : ((double *)buf)[i];
            for (size_t i = 0; i < n; i++) ref[i] = axis == 0 ? full[idx * n + i] : full[i * n + idx];
            MUST(ct_section_intensity(ln, depths[d], buf));
            for (size_t i = 0; i < n; i++) row[i] = prec == CT_FLOAT ? ((float *)buf)[i] : ((double *)buf)[i];
            MUST(ct_section_intensity(lw, depths[d], buf));
            for (size_t i = 0; i < n; i++) wrapped[i] = prec == CT_FLOAT ? ((float *)buf)[i] : ((double *)buf)[i];
            double e = rel_l2(row, ref, n), w = rel_l2(wrapped, row, n);
            if (!(e <= *worst)) *worst = e;
            if (!(w <= *wrap_err)) *wrap_err = w;
        }
        ct_section_destroy(ln);
        ct_section_destroy(lw);
    }
    ct_workspace_destroy(ws);
    ct_propagator_destroy(p);
    ct_surface_destroy(s);
    free(h), free(full), free(row), free(ref), free(wrapped), free(buf);
    return 0;
}

int main(void)
{
    const size_t sizes[] = {128, 127};
    const ct_sun point = {0}, disk = {.radius_deg = CT_SUN_RADIUS}, oblique = {.elevation_deg = 50, .azimuth_deg = 30,
                                                                             .radius_deg = CT_SUN_RADIUS};
    const struct { ct_propagator_kind kind; ct_sun sun; const char *light; } cases[] = {
        {CT_PROP_ASM, point, "point sun"}, {CT_PROP_FRESNEL, point, "point sun"}, {CT_PROP_BEAM, disk, "sun's disk"},
        {CT_PROP_BEAM, oblique, "sun's disk at 50 degrees"}, {CT_PROP_BEAM, point, "point sun"}};
    for (size_t si = 0; si < 2; si++)
        for (int prec = CT_FLOAT; prec <= CT_DOUBLE; prec++)
            for (size_t c = 0; c < sizeof cases / sizeof *cases; c++) {
                double worst, wrap;
                if (run(sizes[si], (ct_precision)prec, cases[c].kind, cases[c].sun, &worst, &wrap)) return 1;
                double tol = prec == CT_FLOAT ? (cases[c].kind == CT_PROP_BEAM ? 1e-6 : 1e-5) : 1e-11;
                char name[128];
                snprintf(name, sizeof name, "line equals the table row and column (N = %zu, %s, %s, %s)", sizes[si],
                         ct_name(CT_NAMES_PRECISION, prec), ct_name(CT_NAMES_PROPAGATOR, cases[c].kind), cases[c].light);
                CHECK(worst <= tol, name, "rel L2 %.3g > %.0e", worst, tol);
                printf("# %s: rel L2 %.3g; 3 tiles away: %.3g\n", name, worst, wrap);
                snprintf(name, sizeof name, "line position wraps with the tile (N = %zu, %s, %s, %s)", sizes[si],
                         ct_name(CT_NAMES_PRECISION, prec), ct_name(CT_NAMES_PROPAGATOR, cases[c].kind), cases[c].light);
                CHECK(wrap <= tol, name, "rel L2 %.3g", wrap);
            }
    CHECK_DONE();
}
