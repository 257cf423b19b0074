/* The real inverse DFT of the road synthesis, without a planner.
 *
 *   out[j] = sum_{k=0}^{n-1} Y_k e^{+2 pi i j k / n},  Y_{n-k} = conj(Y_k),
 *
 * for even n, from Y_0..Y_{n/2} (the imaginary parts of Y_0 and Y_{n/2}
 * ignored): what FFTW's c2r computes (FFTW manual §4.8.3), used before.
 * Why not FFTW: one road is one transform, and FFTW's planner, even with
 * FFTW_ESTIMATE, spends 1.4-3.4 ms choosing a plan for a new size of 10^4
 * points (measured here, FFTW 3.3.10) against 0.2-0.4 ms for the transform
 * itself, which made it most of the set-up of a run (issue 17).
 *
 * Method. The even and odd samples of a real sequence are the real and
 * imaginary parts of one complex sequence of half the length (the standard
 * "two real transforms for one complex" packing; e.g. W. H. Press et al.,
 * Numerical Recipes, 3rd ed., §12.3.2): with M = n/2 and w = e^{2 pi i/n},
 *   out[2j] + i out[2j+1] = sum_{k<M} Z_k e^{2 pi i j k/M},
 *   Z_k = E_k + i O_k,  E_k = Y_k + Y_{k+M},  O_k = (Y_k - Y_{k+M}) w^k,
 * and Y_{k+M} = conj(Y_{M-k}). The length-M complex transform is mixed-
 * radix decimation in time (Cooley & Tukey, Math. Comp. 19, 1965; for
 * mixed radices, e.g. C. Van Loan, Computational Frameworks for the FFT,
 * SIAM 1992, §2.1): X = sum of p interleaved transforms of length M/p,
 * twiddled and combined by a radix-p butterfly, recursively. Radix 4 and
 * 2 are written out; an odd radix p uses the pairing of r and p - r
 * (cosine and sine halves), O(p^2) per butterfly, so any length works and
 * the 7-smooth lengths of vbi_road_fft_length are fast.
 *
 * Same arithmetic for the same n on every run, thread and machine (plain
 * C, no state shared between calls); against FFTW the results agree to
 * round-off (tests/test_road.c). */
#include <math.h>
#include <stddef.h>

#include "common/alloc.h"
#include "road/road_internal.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

typedef struct {
    double re, im;
} cpx;

/* The roots e^{2 pi i t/n}, t < n, from half a table (t >= n/2: minus the
 * root of t - n/2). */
typedef struct {
    const cpx *half; /* t = 0 .. n/2 - 1 */
    size_t n, h;
} roots;

static cpx root(const roots *w, size_t t)
{
    if (t < w->h)
        return w->half[t];
    const cpx r = w->half[t - w->h];
    return (cpx){-r.re, -r.im};
}

static cpx cmul(cpx a, cpx b) { return (cpx){a.re * b.re - a.im * b.im, a.re * b.im + a.im * b.re}; }

/* Z_k = E_k + i O_k from A = Y_k and B = Y_{M-k}: E = A + conj(B),
 * O = (A - conj(B)) w^k. */
static cpx pack(cpx A, cpx B, cpx wk)
{
    const cpx E = {A.re + B.re, A.im - B.im};
    const cpx O = cmul((cpx){A.re - B.re, A.im + B.im}, wk);
    return (cpx){E.re - O.im, E.im + O.re};
}

enum { MAX_FACTORS = 64, MAX_RADIX_STACK = 64 };

/* The radix-p butterfly in place on t[0..p): y_q = sum_r t_r e^{2 pi i r q/p},
 * with e[s] = e^{2 pi i s/p}, s < p; y: scratch of p entries. */
static void butterfly(cpx *t, int p, const cpx *e, cpx *y)
{
    if (p == 2) {
        const cpx a = t[0], b = t[1];
        t[0] = (cpx){a.re + b.re, a.im + b.im};
        t[1] = (cpx){a.re - b.re, a.im - b.im};
        return;
    }
    if (p == 4) { /* e^{+i pi/2} = i */
        const cpx a = t[0], b = t[1], c = t[2], d = t[3];
        const cpx s0 = {a.re + c.re, a.im + c.im}, s1 = {a.re - c.re, a.im - c.im};
        const cpx s2 = {b.re + d.re, b.im + d.im}, s3 = {b.re - d.re, b.im - d.im};
        t[0] = (cpx){s0.re + s2.re, s0.im + s2.im};
        t[2] = (cpx){s0.re - s2.re, s0.im - s2.im};
        t[1] = (cpx){s1.re - s3.im, s1.im + s3.re}; /* s1 + i s3 */
        t[3] = (cpx){s1.re + s3.im, s1.im - s3.re}; /* s1 - i s3 */
        return;
    }
    /* odd p: t_r w^{rq} + t_{p-r} w^{-rq} = a_r cos + i b_r sin with
     * a_r = t_r + t_{p-r}, b_r = t_r - t_{p-r} */
    const int hp = p / 2;
    cpx *a = y, *b = y + hp; /* hp a's, then hp b's */
    cpx sum = t[0];
    for (int r = 1; r <= hp; r++) {
        a[r - 1] = (cpx){t[r].re + t[p - r].re, t[r].im + t[p - r].im};
        b[r - 1] = (cpx){t[r].re - t[p - r].re, t[r].im - t[p - r].im};
        sum.re += a[r - 1].re;
        sum.im += a[r - 1].im;
    }
    const cpx t0 = t[0];
    t[0] = sum;
    for (int q = 1; q <= hp; q++) {
        cpx c = t0, sn = {0, 0};
        int idx = 0; /* r q mod p */
        for (int r = 1; r <= hp; r++) {
            idx += q;
            if (idx >= p)
                idx -= p;
            c.re += a[r - 1].re * e[idx].re;
            c.im += a[r - 1].im * e[idx].re;
            sn.re += b[r - 1].re * e[idx].im;
            sn.im += b[r - 1].im * e[idx].im;
        }
        /* y_q = c + i sn, y_{p-q} = c - i sn */
        t[q] = (cpx){c.re - sn.im, c.im + sn.re};
        t[p - q] = (cpx){c.re + sn.im, c.im - sn.re};
    }
}

/* out[0..m) = the length-m transform of in[0], in[stride], ...; `tstep` =
 * n / m for the roots of unity of length m; f: the radices of m. */
static void fft_rec(size_t m, const cpx *in, size_t stride, cpx *out, const int *f,
                    const roots *w, size_t tstep)
{
    const int p = f[0];
    const size_t q = m / (size_t)p;
    cpx t[MAX_RADIX_STACK], y[MAX_RADIX_STACK], e[MAX_RADIX_STACK];
    e[0] = (cpx){1.0, 0.0};
    for (int r = 1; r < p; r++) /* e^{2 pi i r/p} = root(n r/p) */
        e[r] = root(w, (size_t)r * tstep * q);
    if (q == 1) {
        for (int r = 0; r < p; r++)
            t[r] = in[(size_t)r * stride];
        butterfly(t, p, e, y);
        for (int r = 0; r < p; r++)
            out[r] = t[r];
        return;
    }
    for (int r = 0; r < p; r++)
        fft_rec(q, in + (size_t)r * stride, stride * (size_t)p, out + (size_t)r * q, f + 1, w,
                tstep * (size_t)p);
    /* X[k + s q] = sum_r (w_m^{r k} X_r[k]) e^{2 pi i r s/p}; r k tstep < n */
    for (size_t k = 0; k < q; k++) {
        t[0] = out[k];
        for (int r = 1; r < p; r++)
            t[r] = k ? cmul(out[(size_t)r * q + k], root(w, (size_t)r * k * tstep))
                     : out[(size_t)r * q + k];
        butterfly(t, p, e, y);
        for (int s = 0; s < p; s++)
            out[k + (size_t)s * q] = t[s];
    }
}

/* Radices of m: 4s first, then 2, 3, 5, 7 and any other prime (radix p
 * needs p <= MAX_RADIX_STACK, so a prime factor above that is refused). */
static int factorize(size_t m, int *f)
{
    int nf = 0;
    while (m % 4 == 0 && nf < MAX_FACTORS)
        f[nf++] = 4, m /= 4;
    for (size_t p = 2; m > 1 && nf < MAX_FACTORS;) {
        if (m % p == 0) {
            if (p > MAX_RADIX_STACK)
                return -1;
            f[nf++] = (int)p;
            m /= p;
        } else {
            p++;
        }
    }
    return m == 1 ? nf : -1;
}

int vbi_road_c2r(size_t n, double (*Y)[2], double *out)
{
    if (n < 2 || n % 2)
        return -1;
    const size_t M = n / 2;
    int f[MAX_FACTORS];
    if (factorize(M, f) < 0)
        return -1;
    cpx *half = vbi_malloc(M, sizeof *half);
    if (!half)
        return -2;
    /* e^{2 pi i t/n} for t <= M/2, the rest of t < M by e^{i (pi - a)} =
     * -conj(e^{i a}) */
    for (size_t t = 0; 2 * t <= M; t++) {
        const double a = 2.0 * M_PI * (double)t / (double)n;
        half[t] = (cpx){cos(a), sin(a)};
    }
    for (size_t t = M / 2 + 1; t < M; t++)
        half[t] = (cpx){-half[M - t].re, half[M - t].im};
    const roots w = {half, n, M};
    /* Z in place of Y[0..M), each pair k, M - k at once (Y[M] is read
     * first, as k = 0's partner) */
    cpx *Z = (cpx *)(void *)Y;
    for (size_t k = 0; 2 * k <= M; k++) {
        const size_t l = M - k; /* the partner; k = 0 pairs with M */
        const cpx Yk = {Y[k][0], k ? Y[k][1] : 0.0}, Yl = {Y[l][0], k ? Y[l][1] : 0.0};
        const cpx zk = pack(Yk, Yl, half[k]);
        if (k > 0 && l < M && l != k)
            Z[l] = pack(Yl, Yk, root(&w, l));
        Z[k] = zk;
    }
    cpx *X = (cpx *)(void *)out;
    if (M == 1)
        X[0] = Z[0];
    else
        fft_rec(M, Z, 1, X, f, &w, 2); /* roots of length M: every 2nd of n */
    vbi_free(half);
    return 0;
}
