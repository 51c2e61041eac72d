/*
 * test_png_codec.c -- the PNG writer's parts against references:
 *   - the percentile a slice maps to white (ct_percentile, a radix
 *     selection) equals the k-th value of the values sorted by qsort, for
 *     short and 512^2-sized arrays, ties, negatives and every percentile;
 * and its deflate encoder (src/lib/io/deflate.c) against zlib's own
 * decoder (inflate), the reference for the format:
 *   - every input comes back byte for byte, from empty to several blocks:
 *     one byte, one value repeated (a one-symbol alphabet), uniform noise
 *     (stored blocks must win), a caustic-like 16-bit image's filtered
 *     rows, and skewed frequencies (Fibonacci counts, which make an
 *     unlimited Huffman code deeper than deflate's 15 bits);
 *   - sizes: noise grows by at most 5 bytes a block; the skewed input and
 *     a caustic-like image code within 1% and 2% of zlib's Huffman-only
 *     strategy on the same bytes (zlib limits its codes its own way), and
 *     within 6% of the skewed input's order-0 entropy (a Huffman code's
 *     redundancy where one symbol has p = 0.38).
 */
#include "check.h"
#include "io/blob.h"
#include "io/writer.h"

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <zlib.h>

/* Inflates a zlib stream with zlib; returns the length or -1. */
static long inflate_all(const unsigned char *z, size_t zn, unsigned char *out, size_t cap)
{
    z_stream s;
    memset(&s, 0, sizeof s);
    if (inflateInit(&s) != Z_OK) return -1;
    s.next_in = (unsigned char *)z, s.avail_in = (uInt)zn, s.next_out = out, s.avail_out = (uInt)cap;
    int rc = inflate(&s, Z_FINISH);
    long got = rc == Z_STREAM_END && s.avail_in == 0 ? (long)(cap - s.avail_out) : -1;
    inflateEnd(&s);
    return got;
}

/* Round trip of in[0..n-1] with blocks of `block` bytes; returns the coded size or 0 on failure. */
static size_t round_trip(const unsigned char *in, size_t n, size_t block)
{
    ct_blob z = {0};
    unsigned char *back = malloc(n + 1);
    size_t size = 0;
    if (back && ct_deflate_literals(&z, in, n, block) == 0) {
        long got = inflate_all(z.data, z.size, back, n + 1);
        if (got == (long)n && memcmp(back, in, n) == 0) size = z.size;
    }
    free(back);
    ct_blob_free(&z);
    return size;
}

static uint64_t rng = 88172645463325252ull;
static uint32_t next_random(void)
{
    rng ^= rng << 13, rng ^= rng >> 7, rng ^= rng << 17;
    return (uint32_t)(rng >> 16);
}

/* Order-0 entropy of the bytes, in bytes. */
static double entropy_bytes(const unsigned char *in, size_t n)
{
    double count[256] = {0}, h = 0;
    for (size_t i = 0; i < n; i++) count[in[i]]++;
    for (int s = 0; s < 256; s++)
        if (count[s]) h -= count[s] * log2(count[s] / (double)n);
    return h / 8;
}

/* Fibonacci counts of 24 symbols, shuffled: an optimal code is 23 bits deep. */
static size_t fibonacci_bytes(unsigned char *out)
{
    size_t n = 0, a = 1, b = 1;
    for (int s = 0; s < 24; s++) {
        for (size_t k = 0; k < a; k++) out[n++] = (unsigned char)(s * 7 + 3);
        size_t t = a + b;
        a = b, b = t;
    }
    for (size_t i = n - 1; i > 0; i--) {
        size_t j = next_random() % (i + 1);
        unsigned char t = out[i];
        out[i] = out[j], out[j] = t;
    }
    return n;
}

/* The filtered rows of a 256^2 16-bit image like a caustic slice: a smooth
 * pattern plus a little noise, Paeth-filtered as the PNG writer does. */
static size_t caustic_rows(unsigned char *out)
{
    size_t w = 256, len = 2 * w, n = 0;
    unsigned char prev[512] = {0}, cur[512];
    for (size_t j = 0; j < w; j++) {
        for (size_t i = 0; i < w; i++) {
            double v = 1 + 0.6 * sin(0.21 * (double)i + 0.13 * (double)j) * cos(0.17 * (double)j - 0.05 * (double)i);
            unsigned q = (unsigned)fmin(65535, 20000 * v * v + (next_random() % 300));
            cur[2 * i] = (unsigned char)(q >> 8), cur[2 * i + 1] = (unsigned char)q;
        }
        out[n++] = 4;
        for (size_t i = 0; i < len; i++) {
            int a = i >= 2 ? cur[i - 2] : 0, b = prev[i], c = i >= 2 ? prev[i - 2] : 0, p = a + b - c;
            int pa = abs(p - a), pb = abs(p - b), pc = abs(p - c);
            int pred = pa <= pb && pa <= pc ? a : pb <= pc ? b : c;
            out[n++] = (unsigned char)(cur[i] - pred);
        }
        memcpy(prev, cur, len);
    }
    return n;
}

static int by_value(const void *a, const void *b)
{
    float x = *(const float *)a, y = *(const float *)b;
    return x < y ? -1 : x > y;
}

/* ct_percentile against qsort on 40 arrays; returns the failures. */
static int percentiles(float *a, float *sorted, size_t n)
{
    int bad = 0;
    for (int t = 0; t < 40; t++) {
        size_t m = t < 10 ? 1 + next_random() % 50 : n;
        for (size_t i = 0; i < m; i++) {
            double u = (next_random() & 0xffffff) / 16777216.0;
            a[i] = t % 4 == 0 ? (float)(10 * u * u) : t % 4 == 1 ? (float)(next_random() % 7)  /* ties */
                 : t % 4 == 2 ? (float)(u - 0.3) : (float)exp(8 * u - 4);                       /* negatives; decades */
        }
        memcpy(sorted, a, m * sizeof *a);
        qsort(sorted, m, sizeof *sorted, by_value);
        double pct = (t * 7) % 101 + (t % 3) * 0.25;
        size_t k = (size_t)fmin((double)(m - 1), floor(pct / 100.0 * (double)(m - 1) + 0.5));
        bad += ct_percentile(a, m, pct) != sorted[k];
    }
    return bad;
}

static size_t zlib_huffman_only(const unsigned char *in, size_t n)
{
    z_stream s;
    memset(&s, 0, sizeof s);
    unsigned char *out = malloc(n + n / 2 + 1024);
    if (!out || deflateInit2(&s, 1, Z_DEFLATED, 15, 8, Z_HUFFMAN_ONLY) != Z_OK) return free(out), 0;
    s.next_in = (unsigned char *)in, s.avail_in = (uInt)n, s.next_out = out, s.avail_out = (uInt)(n + n / 2 + 1024);
    size_t size = deflate(&s, Z_FINISH) == Z_STREAM_END ? s.total_out : 0;
    deflateEnd(&s);
    free(out);
    return size;
}

int main(void)
{
    size_t cap = 1 << 20;
    unsigned char *buf = malloc(cap);
    if (!buf) return 1;
    float *a = malloc(262144 * sizeof *a), *sorted = malloc(262144 * sizeof *sorted);
    int wrong = a && sorted ? percentiles(a, sorted, 262144) : -1;
    CHECK(wrong == 0, "ct_percentile: the k-th of the sorted values (40 arrays: ties, negatives, every percentile)",
          "%d wrong", wrong);
    free(a), free(sorted);
    memset(buf, 0, cap);
    int ok = round_trip(buf, 0, 0) != 0;
    buf[0] = 42;
    ok = ok && round_trip(buf, 1, 0) != 0;
    memset(buf, 7, 100000);
    size_t same = round_trip(buf, 100000, 0);
    ok = ok && same != 0 && same < 100000 / 7;  /* one symbol: about one bit a byte */
    CHECK(ok, "deflate: empty, one byte and one value repeated inflate back (zlib)", "repeated: %zu bytes", same);

    for (size_t i = 0; i < 300000; i++) buf[i] = (unsigned char)next_random();
    size_t noise = round_trip(buf, 300000, 0), blocks = 300000 / 65535 + 1;
    CHECK(noise != 0 && noise <= 300000 + 5 * blocks + 6, "deflate: uniform noise inflates back, stored (+5 bytes a block)",
          "%zu bytes for 300000", noise);

    size_t n = fibonacci_bytes(buf);
    size_t fib = round_trip(buf, n, 0), fib_zlib = zlib_huffman_only(buf, n);
    double h = entropy_bytes(buf, n);
    CHECK(fib != 0 && (double)fib < 1.01 * (double)fib_zlib && (double)fib < 1.06 * h,
          "deflate: skewed counts (an optimal code 23 bits deep) limited to 15 bits",
          "%zu bytes, zlib %zu, entropy %.0f, n %zu", fib, fib_zlib, h, n);

    n = caustic_rows(buf);
    size_t ours = round_trip(buf, n, 32768), theirs = zlib_huffman_only(buf, n);
    size_t small_blocks = round_trip(buf, n, 1000);
    CHECK(ours != 0 && theirs != 0 && (double)ours < 1.02 * (double)theirs && small_blocks != 0,
          "deflate: a caustic-like image's filtered rows, 32 KiB and 1000-byte blocks, within 2% of zlib's Huffman-only",
          "ours %zu, zlib %zu, 1000-byte blocks %zu", ours, theirs, small_blocks);
    printf("# caustic-like rows: %zu bytes -> ours %zu (32 KiB blocks), zlib Huffman-only %zu\n", n, ours, theirs);
    free(buf);
    CHECK_DONE();
}
