/*
 * deflate.c -- a zlib stream (RFC 1950) of Huffman-coded deflate blocks
 * (RFC 1951, dynamic codes, literals only) for the PNG writer.
 *
 * Why not zlib: on this program's 16-bit caustic slices string matching
 * finds almost nothing (the low bytes are noise to it): zlib's run-length
 * and Huffman-only strategies give the same sizes (0.84-0.88 of the raw
 * filtered rows on 512^2 slices at 0.1-2 m), and zlib still spends ~5 ms
 * a slice scanning for matches and moving its buffers. Coding literals
 * directly -- one histogram pass and one bit-packing pass per block --
 * gives the same code lengths at a fraction of the time. Each block gets
 * its own optimal code (Moffat and Katajainen's in-place algorithm,
 * limited to 15 bits as JPEG's Annex K.3 limits it), or is stored raw if
 * that is smaller, so no input grows by more than the stored blocks' 5
 * bytes per 64 KiB.
 */
#include "io/blob.h"
#include "io/writer.h"

#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <zlib.h>

#define LITERALS 257   /* bytes 0 .. 255 and the end of block (256) */
#define MAX_BITS 15    /* deflate's longest code */
#define LENGTH_CODES 19
#define LENGTH_BITS 7  /* the code lengths' own code's longest */
#define STORED_MAX 65535

/* The order in which the code-length code's lengths are sent (RFC 1951 3.2.7). */
static const unsigned char length_order[LENGTH_CODES] = {16, 17, 18, 0, 8, 7, 9, 6, 10, 5, 11, 4, 12, 3, 13, 2, 14, 1, 15};

struct bitwriter {
    unsigned char *out;  /* the next byte to write */
    uint64_t acc;        /* bits not yet written, the first in bit 0 */
    unsigned count;      /* how many */
};

static inline void put_bits(struct bitwriter *w, uint32_t value, unsigned bits)
{
    w->acc |= (uint64_t)value << w->count;
    w->count += bits;
    if (w->count >= 32) {
        uint32_t low = (uint32_t)w->acc;
        memcpy(w->out, &low, 4);  /* little-endian: deflate packs bits from the lowest */
        w->out += 4, w->acc >>= 32, w->count -= 32;
    }
}

static void flush_bits(struct bitwriter *w)
{
    while (w->count > 0) {
        *w->out++ = (unsigned char)w->acc;
        w->acc >>= 8, w->count = w->count > 8 ? w->count - 8 : 0;
    }
}

/* The bytes in[0..n-1] by their codes: three codes (at most 45 bits) between
 * unaligned 8-byte stores, whole bytes written, the rest kept. out has 8
 * bytes of room past the codes' end. */
static void put_literals(struct bitwriter *w, const unsigned char *in, size_t n, const uint16_t *code,
                         const unsigned char *len)
{
    uint64_t acc = w->acc;
    unsigned count = w->count;
    unsigned char *out = w->out;
    size_t i = 0;
    for (;; i += 3) {
        memcpy(out, &acc, 8);  /* count < 64: the bits so far, then whole bytes away */
        out += count >> 3, acc >>= count & ~7u, count &= 7;
        if (i + 3 > n) break;
        acc |= (uint64_t)code[in[i]] << count, count += len[in[i]];
        acc |= (uint64_t)code[in[i + 1]] << count, count += len[in[i + 1]];
        acc |= (uint64_t)code[in[i + 2]] << count, count += len[in[i + 2]];
    }
    w->acc = acc, w->count = count, w->out = out;
    for (; i < n; i++) put_bits(w, code[in[i]], len[in[i]]);
}

/* Sorts symbols by frequency (then symbol) for the code construction. */
struct weighted { uint32_t freq; uint16_t symbol; };

static int by_freq(const void *a, const void *b)
{
    const struct weighted *x = a, *y = b;
    return x->freq != y->freq ? (x->freq < y->freq ? -1 : 1) : x->symbol - y->symbol;
}

/* Optimal code lengths of n >= 2 weights sorted ascending, in place
 * (Moffat and Katajainen, "In-place calculation of minimum-redundancy
 * codes", 1995): on return w[i] is the length of the i-th, non-increasing
 * in i. */
static void minimum_redundancy(uint32_t *w, int n)
{
    int root = 0, leaf = 2, next;
    w[0] += w[1];
    for (next = 1; next < n - 1; next++) {  /* pass 1: the tree's internal weights, as parent pointers */
        if (leaf >= n || w[root] < w[leaf]) w[next] = w[root], w[root++] = (uint32_t)next;
        else w[next] = w[leaf++];
        if (leaf >= n || (root < next && w[root] < w[leaf])) w[next] += w[root], w[root++] = (uint32_t)next;
        else w[next] += w[leaf++];
    }
    w[n - 2] = 0;  /* pass 2: internal depths */
    for (next = n - 3; next >= 0; next--) w[next] = w[w[next]] + 1;
    int avail = 1, used = 0, depth = 0;  /* pass 3: leaf depths */
    root = n - 2, next = n - 1;
    while (avail > 0) {
        while (root >= 0 && (int)w[root] == depth) used++, root--;
        while (avail > used) w[next--] = (uint32_t)depth, avail--;
        avail = 2 * used, depth++, used = 0;
    }
}

/* Code lengths (0: unused) of n symbols with the given frequencies, at
 * most max_bits, every code complete: at least two symbols get a code
 * (deflate's decoders expect it). */
static void code_lengths(const uint32_t *freq, int n, unsigned max_bits, unsigned char *len)
{
    struct weighted s[LITERALS];
    int used = 0;
    for (int i = 0; i < n; i++)
        if (freq[i]) s[used].freq = freq[i], s[used].symbol = (uint16_t)i, used++;
    for (int i = 0; used < 2; i++)  /* a lone symbol gets a partner of weight 0 */
        if (!freq[i]) s[used].freq = 0, s[used].symbol = (uint16_t)i, used++;
    qsort(s, (size_t)used, sizeof *s, by_freq);
    uint32_t w[LITERALS];
    for (int i = 0; i < used; i++) w[i] = s[i].freq;
    minimum_redundancy(w, used);
    unsigned count[LITERALS + 1] = {0}, longest = 0;
    for (int i = 0; i < used; i++) count[w[i]]++, longest = w[i] > longest ? w[i] : longest;
    /* JPEG's limit (ITU T.81 Annex K.3, Adjust_BITS): two codes of the
     * longest length become one a bit shorter and lengthen one shorter code
     * into two; the Kraft sum stays 1 */
    for (unsigned i = longest; i > max_bits; i--)
        while (count[i] > 0) {
            unsigned j = i - 2;
            while (count[j] == 0) j--;
            count[i] -= 2, count[i - 1]++, count[j + 1] += 2, count[j]--;
        }
    memset(len, 0, (size_t)n);
    int k = 0;  /* the longest codes to the rarest symbols */
    for (unsigned bits = longest < max_bits ? longest : max_bits; bits > 0; bits--)
        for (unsigned c = 0; c < count[bits]; c++) len[s[k++].symbol] = (unsigned char)bits;
}

/* Canonical codes of the lengths (RFC 1951 3.2.2), bit-reversed: deflate
 * sends a code's most significant bit first into the low end. */
static void canonical_codes(const unsigned char *len, int n, uint16_t *code)
{
    unsigned count[MAX_BITS + 1] = {0}, next[MAX_BITS + 2];
    for (int i = 0; i < n; i++) count[len[i]]++;
    count[0] = 0;
    next[1] = 0;
    for (int b = 1; b <= MAX_BITS; b++) next[b + 1] = (next[b] + count[b]) << 1;
    for (int i = 0; i < n; i++) {
        if (!len[i]) continue;
        unsigned c = next[len[i]]++, r = 0;
        for (int b = 0; b < len[i]; b++) r = (r << 1) | ((c >> b) & 1);
        code[i] = (uint16_t)r;
    }
}

/* The literal and distance code lengths, run-length coded (RFC 1951
 * 3.2.7): symbols 0-15, 16 (repeat the last 3-6 times), 17 (3-10 zeros),
 * 18 (11-138 zeros), each with its extra bits' value. Returns the count. */
static int run_lengths(const unsigned char *len, int n, unsigned char *sym, unsigned char *extra)
{
    int out = 0;
    for (int i = 0; i < n;) {
        int run = 1;
        while (i + run < n && len[i + run] == len[i]) run++;
        if (len[i] == 0 && run >= 3) {
            int r = run > 138 ? 138 : run;
            sym[out] = r >= 11 ? 18 : 17, extra[out++] = (unsigned char)(r >= 11 ? r - 11 : r - 3);
            i += r;
        } else if (len[i] != 0 && run >= 4) {
            sym[out] = len[i], extra[out++] = 0;
            int r = run - 1 > 6 ? 6 : run - 1;
            sym[out] = 16, extra[out++] = (unsigned char)(r - 3);
            i += 1 + r;
        } else {
            sym[out] = len[i], extra[out++] = 0;
            i++;
        }
    }
    return out;
}

static const unsigned char extra_bits[LENGTH_CODES] = {[16] = 2, [17] = 3, [18] = 7};

/* One block of in[0..n-1], final or not: Huffman-coded, or stored where
 * that is smaller. out has room for n + n / 8 + 1024 bytes. */
static void put_block(struct bitwriter *w, const unsigned char *in, size_t n, int final)
{
    uint32_t freq[4][LITERALS] = {{0}};  /* four tables: successive equal bytes do not wait on each other */
    size_t i = 0;
    for (; i + 4 <= n; i += 4) freq[0][in[i]]++, freq[1][in[i + 1]]++, freq[2][in[i + 2]]++, freq[3][in[i + 3]]++;
    for (; i < n; i++) freq[0][in[i]]++;
    for (int s = 0; s < 256; s++) freq[0][s] += freq[1][s] + freq[2][s] + freq[3][s];
    freq[0][256] = 1;
    unsigned char len[LITERALS + 2], clen[LENGTH_CODES], sym[LITERALS + 2], extra[LITERALS + 2];
    code_lengths(freq[0], LITERALS, MAX_BITS, len);
    len[LITERALS] = len[LITERALS + 1] = 1;  /* two distance codes, never used: a complete code */
    int runs = run_lengths(len, LITERALS + 2, sym, extra);
    uint32_t cfreq[LENGTH_CODES] = {0};
    for (int r = 0; r < runs; r++) cfreq[sym[r]]++;
    code_lengths(cfreq, LENGTH_CODES, LENGTH_BITS, clen);
    int hclen = LENGTH_CODES;
    while (hclen > 4 && clen[length_order[hclen - 1]] == 0) hclen--;
    uint64_t bits = 3 + 5 + 5 + 4 + 3 * (uint64_t)hclen;
    for (int r = 0; r < runs; r++) bits += clen[sym[r]] + extra_bits[sym[r]];
    for (int s = 0; s < LITERALS; s++) bits += (uint64_t)freq[0][s] * len[s];
    uint64_t stored = 3 + 7 + 32 + 8 * (uint64_t)n;  /* at worst: header bits, padding, LEN and NLEN */
    if (stored < bits) {
        put_bits(w, (unsigned)final, 3);  /* BTYPE 00 */
        flush_bits(w);
        w->out[0] = (unsigned char)n, w->out[1] = (unsigned char)(n >> 8);
        w->out[2] = (unsigned char)~n, w->out[3] = (unsigned char)(~n >> 8);
        memcpy(w->out + 4, in, n);
        w->out += 4 + n;
        return;
    }
    uint16_t code[LITERALS + 2], ccode[LENGTH_CODES];
    canonical_codes(len, LITERALS, code);
    canonical_codes(clen, LENGTH_CODES, ccode);
    put_bits(w, (unsigned)final | 2u << 1, 3);  /* BTYPE 10: dynamic codes */
    put_bits(w, LITERALS - 257, 5), put_bits(w, 2 - 1, 5), put_bits(w, (unsigned)hclen - 4, 4);
    for (int c = 0; c < hclen; c++) put_bits(w, clen[length_order[c]], 3);
    for (int r = 0; r < runs; r++) {
        put_bits(w, ccode[sym[r]], clen[sym[r]]);
        if (extra_bits[sym[r]]) put_bits(w, extra[r], extra_bits[sym[r]]);
    }
    put_literals(w, in, n, code, len);
    put_bits(w, code[256], len[256]);
}

int ct_deflate_literals(ct_blob *out, const unsigned char *in, size_t n, size_t block)
{
    if (block == 0 || block > STORED_MAX) block = STORED_MAX;
    size_t blocks = n / block + 1, bound = n + n / 8 + 1024 * blocks + 6;
    if (ct_blob_reserve((void **)&out->data, &out->cap, out->size + bound) != 0) return -1;
    struct bitwriter w = {out->data + out->size, 0, 0};
    *w.out++ = 0x78, *w.out++ = 0x01;  /* deflate, 32 KiB window, the fastest level: (0x7801 % 31 == 0) */
    size_t at = 0;
    do {
        size_t len = n - at < block ? n - at : block;
        put_block(&w, in + at, len, at + len == n);
        at += len;
    } while (at < n);
    flush_bits(&w);
    uLong adler = adler32_z(adler32(0L, Z_NULL, 0), in, n);
    for (int s = 24; s >= 0; s -= 8) *w.out++ = (unsigned char)(adler >> s);
    out->size = (size_t)(w.out - out->data);
    return 0;
}
