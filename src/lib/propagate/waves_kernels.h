/*
 * waves_kernels.h -- the per-precision hot loops of the wave propagators,
 * included twice by waves.c: with REAL = float and FFTW(x) = fftwf_x,
 * and with REAL = double and FFTW(x) = fftw_x. KSUFFIX names the copies.
 *
 * One depth slice is: build the transfer function H row by row (overhead
 * only the quadrant |m|, |l| <= N/2 is computed: H depends on |kx|, |ky|;
 * for an oblique sun every row, as H depends on the signs), multiply the
 * stored spectrum by it and transform each row while it is in cache, then
 * transform the columns in strips and emit |psi|^2 from each strip. The
 * 1/N^2 of the unnormalized FFT pair is folded into H.
 */
#define KNAME_(a, b) a##_##b
#define KNAME(a, b) KNAME_(a, b)
#define K(name) KNAME(name, KSUFFIX)
/* Rows ahead that the column pass's gather prefetches: a strip's rows are
 * 2 ld REALs apart, too far for the hardware prefetcher. Measured at N =
 * 1024 (scripts/bench_slice, float asm, alternating runs): 1.27-1.34x the
 * bare transform without, 1.19-1.25x with 8 or 16; 512 and 2048 no worse. */
#ifndef PREFETCH_ROWS
#define PREFETCH_ROWS 8
#endif

/* sin and cos of 2 pi f for f in [-1/2, 1/2]: float, reduction to an
 * octant in double, then Taylor polynomials on [-pi/4, pi/4] to t^9 (error
 * < 1e-7); double: ct_sincos_cycles. Branch-free, so the loops over a row
 * vectorize. */
static inline void K(sincos_cycles)(double f, REAL *s_out, REAL *c_out)
{
#if KFLOAT
    double q = __builtin_rint(4.0 * f);
    REAL t = (REAL)(CT_TWO_PI * (f - 0.25 * q));
    REAL t2 = t * t;
    REAL s = t * (1.0f + t2 * (-1.0f / 6 + t2 * (1.0f / 120 + t2 * (-1.0f / 5040 + t2 * (1.0f / 362880)))));
    REAL c = 1.0f + t2 * (-0.5f + t2 * (1.0f / 24 + t2 * (-1.0f / 720 + t2 * (1.0f / 40320))));
    int qi = (int)q & 3;
    REAL so = (qi & 1) ? c : s, co = (qi & 1) ? s : c;
    *s_out = (qi & 2) ? -so : so;
    *c_out = ((qi + 1) & 2) ? -co : co;
#else
    ct_sincos_cycles(f, s_out, c_out);
#endif
}

/* Transfer function for quadrant row l at depth z into hq[0..nq-1]
 * (interleaved re, im), times scale. */
CT_INLINE void K(transfer_row)(const waves *p, size_t l, double z, REAL *hq)
{
    const double *rate = p->rate + l * p->nq, *decay = p->decay + l * p->nq;
    size_t pe = p->prop_end[l], nq = p->nq;
    REAL scale = (REAL)p->scale;
    for (size_t m = 0; m < pe; m++) {
        REAL s, c;
        K(sincos_cycles)(ct_frac_cycles(z * rate[m]), &s, &c);
        hq[2 * m] = c * scale;
        hq[2 * m + 1] = s * scale;
    }
    /* evanescent: exp(-z kappa) exp(-i k z); zero once it underflows, and
     * for z < 0, where it would grow without bound */
    double cut = KFLOAT ? 104.0 : 745.0;
    size_t m = pe;
    if (z >= 0 && m < nq) {
        double ev_cyc = ct_frac_cycles(-z * p->k / CT_TWO_PI);
        double ec = cos(CT_TWO_PI * ev_cyc) * p->scale, es = sin(CT_TWO_PI * ev_cyc) * p->scale;
        for (; m < nq && z * decay[m] < cut; m++) {
            double a = exp(-z * decay[m]);
            hq[2 * m] = (REAL)(a * ec);
            hq[2 * m + 1] = (REAL)(a * es);
        }
    }
    for (; m < nq; m++) hq[2 * m] = hq[2 * m + 1] = 0;
}

/* Oblique sun: the transfer function of the whole row l (0 .. N-1) into
 * hfull, from the full tables; the evanescent bins carry the dropped phase
 * exp(-i kz0 z) of the tilted carrier. */
CT_INLINE void K(transfer_full_row)(const waves *p, size_t l, double z, REAL *hfull)
{
    size_t n = p->n;
    const double *rate = p->rate + l * n, *decay = p->decay + l * n;
    REAL scale = (REAL)p->scale;
    double cut = KFLOAT ? 104.0 : 745.0, ev_cyc = ct_frac_cycles(-z * p->kz0 / CT_TWO_PI);
    double ec = cos(CT_TWO_PI * ev_cyc) * p->scale, es = sin(CT_TWO_PI * ev_cyc) * p->scale;
    for (size_t i = 0; i < n; i++) {
        if (decay[i] == 0) {
            REAL sn, c;
            K(sincos_cycles)(ct_frac_cycles(z * rate[i]), &sn, &c);
            hfull[2 * i] = c * scale;
            hfull[2 * i + 1] = sn * scale;
        } else if (z >= 0 && z * decay[i] < cut) {
            double a = exp(-z * decay[i]);
            hfull[2 * i] = (REAL)(a * ec);
            hfull[2 * i + 1] = (REAL)(a * es);
        } else {
            hfull[2 * i] = hfull[2 * i + 1] = 0;
        }
    }
}

/* W = S * H for row r of the spectrum, then its inverse FFT in cache. */
CT_INLINE void K(multiply_row)(const waves *p, size_t r, const REAL *restrict hfull, waves_scratch *ws)
{
    size_t n = p->n;
    const REAL *restrict s = (const REAL *)p->spectrum + 2 * r * n;
    REAL *restrict w = (REAL *)ws->work + 2 * r * p->ld;
    for (size_t i = 0; i < n; i++) {
        REAL a = s[2 * i], b = s[2 * i + 1];
        REAL c = hfull[2 * i], d = hfull[2 * i + 1];
        w[2 * i] = a * c - b * d;
        w[2 * i + 1] = a * d + b * c;
    }
    FFTW(execute_dft)((FFTW(plan))p->plan_row, (FFTW(complex) *)w, (FFTW(complex) *)w);
}

/* Row pass: for rows l and n-l, W = S * H (mirror columns use hq[n-i]),
 * then the inverse FFT of each row while it is in cache. */
CT_INLINE void K(row_pass)(const waves *p, size_t l, const REAL *hq, waves_scratch *ws)
{
    size_t n = p->n, nq = p->nq;
    REAL *restrict hfull = (REAL *)ws->hfull;
    for (size_t i = 0; i < nq; i++) {
        hfull[2 * i] = hq[2 * i];
        hfull[2 * i + 1] = hq[2 * i + 1];
    }
    for (size_t i = nq; i < n; i++) {
        hfull[2 * i] = hq[2 * (n - i)];
        hfull[2 * i + 1] = hq[2 * (n - i) + 1];
    }
    size_t rows[2] = {l, (n - l) % n};
    int count = (rows[1] == rows[0]) ? 1 : 2;
    for (int r = 0; r < count; r++) K(multiply_row)(p, rows[r], hfull, ws);
}

/* Column pass for columns [i0, i0 + width): gather the strip transposed
 * into the block buffer (column b of the workspace becomes row b, N long),
 * inverse FFT those rows (contiguous: measured 2x faster than FFTW's
 * strided batches, which it buffers through copies; rows are col_ld apart,
 * one cache line more than N, so the transposing writes do not all fall
 * in one cache set when N is a power of two), then emit |psi|^2
 * (out_real) or psi (out_field, doubles) from the buffer while it is in
 * cache; nothing is written back to the workspace. */
CT_INLINE void K(column_block)(const waves *p, size_t i0, size_t width, waves_scratch *ws,
                            REAL *out_real, double *out_field)
{
    size_t n = p->n, ld = p->ld, cl = p->col_ld;
    const REAL *restrict w = (const REAL *)ws->work;
    REAL *restrict buf = (REAL *)ws->block;
    for (size_t j = 0; j < n; j++) {
        const REAL *restrict src = w + 2 * (j * ld + i0);
        if (j + PREFETCH_ROWS < n)
            for (size_t c = 0; c < 2 * width * sizeof(REAL); c += 64)
                __builtin_prefetch((const char *)(src + 2 * PREFETCH_ROWS * ld) + c);
        for (size_t b = 0; b < width; b++) {
            buf[2 * (b * cl + j)] = src[2 * b];
            buf[2 * (b * cl + j) + 1] = src[2 * b + 1];
        }
    }
    void *plan = width == p->block ? p->plan_col : p->plan_col_rest;
    FFTW(execute_dft)((FFTW(plan))plan, (FFTW(complex) *)buf, (FFTW(complex) *)buf);
    for (size_t j = 0; j < n; j++) {
        if (out_real) {
            REAL *restrict o = out_real + j * n + i0;
            for (size_t b = 0; b < width; b++) {
                REAL re = buf[2 * (b * cl + j)], im = buf[2 * (b * cl + j) + 1];
                o[b] = re * re + im * im;
            }
        } else {
            double *o = out_field + 2 * (j * n + i0);
            for (size_t b = 0; b < width; b++) {
                o[2 * b] = (double)buf[2 * (b * cl + j)];
                o[2 * b + 1] = (double)buf[2 * (b * cl + j) + 1];
            }
        }
    }
}

/* psi(z) = IFFT2(S H): the 2D inverse transform as row transforms (with
 * the multiply fused in) then column transforms in strips (with |psi|^2
 * fused in), so the slice costs two passes over memory instead of four. */
CT_HOT static void K(propagate)(const waves *p, double z, waves_scratch *ws, REAL *out_real, double *out_field)
{
    REAL *hq = (REAL *)ws->hq;
    if (p->oblique) {
        for (size_t l = 0; l < p->n; l++) {
            K(transfer_full_row)(p, l, z, (REAL *)ws->hfull);
            K(multiply_row)(p, l, (REAL *)ws->hfull, ws);
        }
    } else {
        for (size_t l = 0; l < p->nq; l++) {
            K(transfer_row)(p, l, z, hq);
            K(row_pass)(p, l, hq, ws);
        }
    }
    for (size_t i0 = 0; i0 < p->n; i0 += p->block) {
        size_t width = p->n - i0 < p->block ? p->n - i0 : p->block;
        K(column_block)(p, i0, width, ws, out_real, out_field);
    }
}

static void K(intensity)(const waves *p, double z, waves_scratch *ws, void *out)
{
    K(propagate)(p, z, ws, (REAL *)out, NULL);
}

static void K(field)(const waves *p, double z, waves_scratch *ws, double *out)
{
    K(propagate)(p, z, ws, NULL, out);
}

/* One line of psi(z) without the 2D transform. Along x at y = Y:
 *   psi(x_i, Y) = sum_m e^{2 pi i m i / N} G(m),  G(m) = sum_l T(m, l) H(m, l),
 *   T(m, l) = S(m, l) e^{i ky(l) Y} (the twisted spectrum, made once);
 * along y at x = X the roles of m and l swap. H is even in each of kx, ky,
 * so T is folded once over the summed axis (T(l) + T(-l)): per depth that
 * leaves N (N/2 + 1) multiply-adds against the same transfer rows a full
 * slice uses, and one 1D inverse FFT of length N. */
CT_HOT static void K(line_intensity)(const waves *p, waves_line *ln, double z, void *out)
{
    size_t n = p->n, nq = p->nq;
    REAL *hq = (REAL *)ln->hq, *restrict g = (REAL *)ln->g;
    const REAL *tf = (const REAL *)ln->twisted;
    memset(g, 0, 2 * n * sizeof(REAL));
    for (size_t l = 0; l < nq; l++) {
        K(transfer_row)(p, l, z, hq);
        if (ln->axis == 0) {  /* folded rows l = 0 .. N/2, each N long: H at |m| */
            const REAL *restrict t = tf + 2 * l * n;
            for (size_t i = 0; i < nq; i++) {
                REAL a = t[2 * i], b = t[2 * i + 1], c = hq[2 * i], d = hq[2 * i + 1];
                g[2 * i] += a * c - b * d;
                g[2 * i + 1] += a * d + b * c;
            }
            for (size_t i = nq; i < n; i++) {
                REAL a = t[2 * i], b = t[2 * i + 1], c = hq[2 * (n - i)], d = hq[2 * (n - i) + 1];
                g[2 * i] += a * c - b * d;
                g[2 * i + 1] += a * d + b * c;
            }
        } else {  /* rows l and N - l, each folded to N/2 + 1 columns */
            size_t rows[2] = {l, (n - l) % n};
            for (int r = 0; r < (rows[1] == rows[0] ? 1 : 2); r++) {
                const REAL *restrict t = tf + 2 * rows[r] * nq;
                REAL re = 0, im = 0;
                for (size_t m = 0; m < nq; m++) {
                    REAL a = t[2 * m], b = t[2 * m + 1], c = hq[2 * m], d = hq[2 * m + 1];
                    re += a * c - b * d;
                    im += a * d + b * c;
                }
                g[2 * rows[r]] = re;
                g[2 * rows[r] + 1] = im;
            }
        }
    }
    FFTW(execute_dft)((FFTW(plan))ln->plan, (FFTW(complex) *)g, (FFTW(complex) *)g);
    for (size_t i = 0; i < n; i++) {
        REAL v = g[2 * i] * g[2 * i] + g[2 * i + 1] * g[2 * i + 1];
        if (KFLOAT) ((float *)out)[i] = (float)v;
        else ((double *)out)[i] = (double)v;
    }
}

/* The folded twisted spectrum: axis 0, rows l = 0 .. N/2 of
 * T(l) + T(N - l); axis 1, every row with columns m = 0 .. N/2 of
 * T(m) + T(N - m) (a bin that is its own mirror is taken once), where
 * T(k) = S e^{i k 2 pi u}, u = position / L, the factor of the summed
 * axis's signed wave number k: N of them, made once (the Nyquist bin of
 * an even N takes cos: its sign is ambiguous off the grid). */
static void K(line_twist)(const waves *p, waves_line *ln, double position)
{
    size_t n = p->n, nq = p->nq;
    const REAL *s = (const REAL *)p->spectrum;
    REAL *t = (REAL *)ln->twisted;
    double u = position / p->o.tile, *fc = ln->factors, *fs = ln->factors + n;
    for (size_t idx = 0; idx < n; idx++) {
        long k = idx <= n / 2 ? (long)idx : (long)idx - (long)n;
        ct_sincos_cycles(ct_frac_cycles((double)k * u), &fs[idx], &fc[idx]);
        if (n % 2 == 0 && idx == n / 2) fs[idx] = 0;
    }
    size_t rows = ln->axis == 0 ? nq : n, cols = ln->axis == 0 ? n : nq;
    for (size_t r = 0; r < rows; r++)
        for (size_t q = 0; q < cols; q++) {
            size_t self = ln->axis == 0 ? r : q, mirror = (n - self) % n;
            size_t b = r * n + q, bm = ln->axis == 0 ? mirror * n + q : r * n + mirror;
            double re = s[2 * b] * fc[self] - s[2 * b + 1] * fs[self];
            double im = s[2 * b] * fs[self] + s[2 * b + 1] * fc[self];
            if (mirror != self) {
                re += s[2 * bm] * fc[mirror] - s[2 * bm + 1] * fs[mirror];
                im += s[2 * bm] * fs[mirror] + s[2 * bm + 1] * fc[mirror];
            }
            t[2 * (r * cols + q)] = (REAL)re;
            t[2 * (r * cols + q) + 1] = (REAL)im;
        }
}

static ct_status K(line_plan)(const waves *p, waves_line *ln)
{
    ln->plan = FFTW(plan_dft_1d)((int)p->n, (FFTW(complex) *)ln->g, (FFTW(complex) *)ln->g, FFTW_BACKWARD,
                                 ct_fftw_flags(p->o.effort));
    if (!ln->plan) CT_FAIL(CT_EFFTW, "FFTW could not plan a line of %zu", p->n);
    return CT_OK;
}

static void K(line_unplan)(waves_line *ln)
{
    if (ln->plan) FFTW(destroy_plan)((FFTW(plan))ln->plan);
}

/* Stores psi0 (from heights, or given) and transforms it forward. */
CT_HOT static void K(load_heights)(waves *p, const double *h)
{
    REAL *s = (REAL *)p->spectrum;
    double cpm = ct_screen_cycles_per_meter(p->o.wavelength, p->screen_factor);
    for (size_t i = 0; i < p->n * p->n; i++) {
        double re, im;
        ct_screen_sample(h[i], cpm, &re, &im);
        s[2 * i] = (REAL)re;
        s[2 * i + 1] = (REAL)im;
    }
    FFTW(execute)((FFTW(plan))p->plan_fwd);
}

static void K(load_field)(waves *p, const double *psi0)
{
    REAL *s = (REAL *)p->spectrum;
    for (size_t i = 0; i < 2 * p->n * p->n; i++) s[i] = (REAL)psi0[i];
    FFTW(execute)((FFTW(plan))p->plan_fwd);
}

/* |S|^2 of row j of the spectrum into e (N values). */
static void K(row_energy)(const waves *p, size_t j, double *e)
{
    const REAL *s = (const REAL *)p->spectrum + 2 * j * p->n;
    for (size_t i = 0; i < p->n; i++) e[i] = (double)s[2 * i] * s[2 * i] + (double)s[2 * i + 1] * s[2 * i + 1];
}

static ct_status K(plan)(waves *p)
{
    int n = (int)p->n, b = (int)p->block, rest = (int)(p->n % p->block), cld = (int)p->col_ld;
    unsigned flags = ct_fftw_flags(p->o.effort);
    size_t elem = sizeof(FFTW(complex));
    p->spectrum = ct_alloc_big(p->n * p->n * elem);
    /* planning scratch (MEASURE overwrites it) */
    FFTW(complex) *row = ct_alloc_big(p->ld * elem), *blk = ct_alloc_big(p->col_ld * p->block * elem);
    ct_status st = (p->spectrum && row && blk) ? CT_OK : ct_fail(CT_ENOMEM, "propagator %d x %d: out of memory", n, n);
    if (st == CT_OK) {
        p->plan_fwd = FFTW(plan_dft_2d)(n, n, p->spectrum, p->spectrum, FFTW_FORWARD, flags);
        p->plan_row = FFTW(plan_dft_1d)(n, row, row, FFTW_BACKWARD, flags);
        /* the columns of a strip, each contiguous (the strip is gathered
         * transposed): FFTW buffers strided batches through copies, 2x slower */
        p->plan_col = FFTW(plan_many_dft)(1, &n, b, blk, NULL, 1, cld, blk, NULL, 1, cld, FFTW_BACKWARD, flags);
        if (rest)
            p->plan_col_rest = FFTW(plan_many_dft)(1, &n, rest, blk, NULL, 1, cld, blk, NULL, 1, cld,
                                                   FFTW_BACKWARD, flags);
        if (!p->plan_fwd || !p->plan_row || !p->plan_col || (rest && !p->plan_col_rest))
            st = ct_fail(CT_EFFTW, "FFTW could not plan a %d x %d transform", n, n);
    }
    ct_free_big(row);
    ct_free_big(blk);
    return st;
}

static void K(unplan)(waves *p)
{
    void *plans[] = {p->plan_fwd, p->plan_row, p->plan_col, p->plan_col_rest};
    for (size_t i = 0; i < sizeof plans / sizeof plans[0]; i++)
        if (plans[i]) FFTW(destroy_plan)((FFTW(plan))plans[i]);
    ct_free_big(p->spectrum);
}


static const struct kernels K(kernels) = {
    .element = sizeof(REAL),
    .intensity = K(intensity),
    .field = K(field),
    .load_heights = K(load_heights),
    .load_field = K(load_field),
    .row_energy = K(row_energy),
    .plan = K(plan),
    .unplan = K(unplan),
    .line_intensity = K(line_intensity),
    .line_twist = K(line_twist),
    .line_plan = K(line_plan),
    .line_unplan = K(line_unplan),
};

#undef K
#undef KNAME
#undef KNAME_
