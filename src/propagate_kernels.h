/*
 * propagate_kernels.h -- the per-precision hot loops of the propagator,
 * included twice by propagate.c: with REAL = float and FFTW(x) = fftwf_x,
 * and with REAL = double and FFTW(x) = fftw_x. KSUFFIX names the copies.
 *
 * One depth slice is: build the transfer function H row by row (only the
 * quadrant |m|, |l| <= N/2 is computed: H depends on |kx|, |ky|), multiply
 * the stored spectrum by it into the workspace, one inverse FFT in place,
 * then |psi|^2. The 1/N^2 of the unnormalized FFT pair is folded into H.
 */
#define KNAME_(a, b) a##_##b
#define KNAME(a, b) KNAME_(a, b)
#define K(name) KNAME(name, KSUFFIX)

/* sin and cos of 2 pi f for f in [-1/2, 1/2]: octant reduction, then
 * Taylor polynomials on [-pi/4, pi/4] (float: error < 1e-7; double: libm). */
static inline void K(sincos_cycles)(double f, REAL *s_out, REAL *c_out)
{
#if KFLOAT
    double q = __builtin_rint(4.0 * f);
    float t = (float)(CT_TWO_PI * (f - 0.25 * q));
    float t2 = t * t;
    float s = t * (1.0f + t2 * (-1.0f / 6 + t2 * (1.0f / 120 + t2 * (-1.0f / 5040 + t2 * (1.0f / 362880)))));
    float c = 1.0f + t2 * (-0.5f + t2 * (1.0f / 24 + t2 * (-1.0f / 720 + t2 * (1.0f / 40320))));
    int qi = (int)q & 3;
    float so = (qi & 1) ? c : s, co = (qi & 1) ? s : c;
    *s_out = (qi & 2) ? -so : so;
    *c_out = ((qi + 1) & 2) ? -co : co;
#else
    *s_out = __builtin_sin(CT_TWO_PI * f);
    *c_out = __builtin_cos(CT_TWO_PI * f);
#endif
}

/* Transfer function for quadrant row l at depth z into hq[0..nq-1]
 * (interleaved re, im), times scale. */
static void K(transfer_row)(const ct_propagator *p, size_t l, double z, REAL *hq)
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
    if (z >= 0) {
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

/* out = spec * H for rows l and n-l (mirror columns use hq[n-i]). */
static void K(apply_rows)(const ct_propagator *p, size_t l, const REAL *hq,
                          REAL *restrict hfull, REAL *restrict work)
{
    size_t n = p->n, nq = p->nq;
    for (size_t i = 0; i < nq; i++) {
        hfull[2 * i] = hq[2 * i];
        hfull[2 * i + 1] = hq[2 * i + 1];
    }
    for (size_t i = nq; i < n; i++) {
        hfull[2 * i] = hq[2 * (n - i)];
        hfull[2 * i + 1] = hq[2 * (n - i) + 1];
    }
    const REAL *spec = (const REAL *)p->spectrum;
    size_t rows[2] = {l, (n - l) % n};
    int count = (rows[1] == rows[0]) ? 1 : 2;
    for (int r = 0; r < count; r++) {
        const REAL *restrict s = spec + 2 * rows[r] * n;
        REAL *restrict w = work + 2 * rows[r] * n;
        for (size_t i = 0; i < n; i++) {
            REAL a = s[2 * i], b = s[2 * i + 1];
            REAL c = hfull[2 * i], d = hfull[2 * i + 1];
            w[2 * i] = a * c - b * d;
            w[2 * i + 1] = a * d + b * c;
        }
    }
}

/* psi(z) into the workspace buffer. */
static void K(propagate)(const ct_propagator *p, double z, ct_workspace *ws)
{
    REAL *work = (REAL *)ws->work, *hq = (REAL *)ws->hq, *hfull = (REAL *)ws->hfull;
    for (size_t l = 0; l < p->nq; l++) {
        K(transfer_row)(p, l, z, hq);
        K(apply_rows)(p, l, hq, hfull, work);
    }
    FFTW(execute_dft)((FFTW(plan))p->plan_inv, (FFTW(complex) *)work, (FFTW(complex) *)work);
}

static void K(intensity)(const ct_propagator *p, double z, ct_workspace *ws, void *out)
{
    K(propagate)(p, z, ws);
    const REAL *restrict w = (const REAL *)ws->work;
    REAL *restrict o = (REAL *)out;
    size_t nn = p->n * p->n;
    for (size_t i = 0; i < nn; i++) o[i] = w[2 * i] * w[2 * i] + w[2 * i + 1] * w[2 * i + 1];
}

static void K(field)(const ct_propagator *p, double z, ct_workspace *ws, double *out)
{
    K(propagate)(p, z, ws);
    const REAL *w = (const REAL *)ws->work;
    for (size_t i = 0; i < 2 * p->n * p->n; i++) out[i] = (double)w[i];
}

/* Stores psi0 (from heights, or given) and transforms it forward. */
static void K(load_heights)(ct_propagator *p, const double *h)
{
    REAL *s = (REAL *)p->spectrum;
    double cpm = ct_screen_cycles_per_meter(p->o.wavelength, p->o.ior);
    for (size_t i = 0; i < p->n * p->n; i++) {
        double re, im;
        ct_screen_sample(h[i], cpm, &re, &im);
        s[2 * i] = (REAL)re;
        s[2 * i + 1] = (REAL)im;
    }
    FFTW(execute)((FFTW(plan))p->plan_fwd);
}

static void K(load_field)(ct_propagator *p, const double *psi0)
{
    REAL *s = (REAL *)p->spectrum;
    for (size_t i = 0; i < 2 * p->n * p->n; i++) s[i] = (REAL)psi0[i];
    FFTW(execute)((FFTW(plan))p->plan_fwd);
}

static double K(bin_energy)(const ct_propagator *p, size_t b)
{
    const REAL *s = (const REAL *)p->spectrum;
    return (double)s[2 * b] * s[2 * b] + (double)s[2 * b + 1] * s[2 * b + 1];
}

static ct_status K(plan)(ct_propagator *p)
{
    static const unsigned efforts[] = {FFTW_ESTIMATE, FFTW_MEASURE, FFTW_PATIENT};
    int n = (int)p->n;
    size_t bytes = p->n * p->n * sizeof(FFTW(complex));
    p->spectrum = FFTW(malloc)(bytes);
    FFTW(complex) *tmp = FFTW(malloc)(bytes);
    if (!p->spectrum || !tmp) {
        FFTW(free)(tmp);
        CT_FAIL(CT_ENOMEM, "propagator %d x %d: out of memory", n, n);
    }
    unsigned flags = efforts[p->o.effort];
    p->plan_fwd = FFTW(plan_dft_2d)(n, n, p->spectrum, p->spectrum, FFTW_FORWARD, flags);
    p->plan_inv = FFTW(plan_dft_2d)(n, n, tmp, tmp, FFTW_BACKWARD, flags);
    FFTW(free)(tmp);
    if (!p->plan_fwd || !p->plan_inv)
        CT_FAIL(CT_EFFTW, "FFTW could not plan a %d x %d transform", n, n);
    return CT_OK;
}

static void K(unplan)(ct_propagator *p)
{
    if (p->plan_fwd) FFTW(destroy_plan)((FFTW(plan))p->plan_fwd);
    if (p->plan_inv) FFTW(destroy_plan)((FFTW(plan))p->plan_inv);
    FFTW(free)(p->spectrum);
}

static void *K(alloc)(size_t bytes) { return FFTW(malloc)(bytes); }
static void K(free)(void *ptr) { FFTW(free)(ptr); }

static const struct kernels K(kernels) = {
    .element = sizeof(REAL),
    .intensity = K(intensity),
    .field = K(field),
    .load_heights = K(load_heights),
    .load_field = K(load_field),
    .bin_energy = K(bin_energy),
    .plan = K(plan),
    .unplan = K(unplan),
    .alloc = K(alloc),
    .free = K(free),
};

#undef K
#undef KNAME
#undef KNAME_
