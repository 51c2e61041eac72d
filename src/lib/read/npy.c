/*
 * npy.c -- the NumPy .npy header: read (format versions 1, 2, 3; float32 or
 * float64 of either byte order, C or Fortran order, 1 to 4 dims) for the
 * heightmap and info readers, and written (version 1.0, little-endian, C
 * order) for the table and slice writers.
 */
#define _POSIX_C_SOURCE 200809L
#include "read/npy.h"
#include "core/base.h"

#include <errno.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>


/* Finds 'key': in the header dict and returns the text after the colon. */
static const char *dict_value(const char *dict, const char *key)
{
    const char *p = strstr(dict, key);
    if (!p) return NULL;
    p = strchr(p + strlen(key), ':');
    if (!p) return NULL;
    for (p++; *p == ' '; p++) {}
    return p;
}

static ct_status parse_shape(const char *path, const char *v, ct_npy_header *h)
{
    unsigned long long dims[CT_NPY_MAX_DIMS + 1];
    int count = 0;
    if (!v || *v != '(') CT_FAIL(CT_EFORMAT, "%s: npy header has no shape", path);
    for (v++; count <= CT_NPY_MAX_DIMS;) {
        while (*v == ' ') v++;
        if (*v == ')') break;
        char *end;
        errno = 0;
        dims[count] = strtoull(v, &end, 10);
        if (end == v || errno) CT_FAIL(CT_EFORMAT, "%s: npy shape is malformed", path);
        count++;
        v = end;
        while (*v == ' ') v++;
        if (*v == ',') v++;
    }
    if (count < 1 || count > CT_NPY_MAX_DIMS)
        CT_FAIL(CT_EFORMAT, "%s: npy arrays of 1 to %d dimensions are supported", path, CT_NPY_MAX_DIMS);
    h->ndim = count;
    for (int i = 0; i < count; i++) {
        if (dims[i] > ((size_t)1 << 40)) CT_FAIL(CT_ELIMIT, "%s: npy dimension %llu is too large", path, dims[i]);
        h->dims[i] = (size_t)dims[i];
    }
    return CT_OK;
}

static ct_status parse_header(const char *path, FILE *fp, ct_npy_header *h, char **dict_out)
{
    unsigned char pre[10];
    struct stat sb;
    if (fstat(fileno(fp), &sb) == 0 && S_ISDIR(sb.st_mode)) CT_FAIL(CT_EINVAL, "%s: a directory, not a .npy file", path);
    if (fread(pre, 1, 8, fp) != 8 || memcmp(pre, "\x93NUMPY", 6) != 0)
        CT_FAIL(CT_EFORMAT, "%s: not a .npy file (it does not start as NumPy's .npy files do)", path);
    size_t len;
    if (pre[6] == 1) {
        if (fread(pre + 8, 1, 2, fp) != 2) CT_FAIL(CT_EFORMAT, "%s: truncated npy header", path);
        len = pre[8] | (size_t)pre[9] << 8;
    } else if (pre[6] == 2 || pre[6] == 3) {
        unsigned char b[4];
        if (fread(b, 1, 4, fp) != 4) CT_FAIL(CT_EFORMAT, "%s: truncated npy header", path);
        len = b[0] | (size_t)b[1] << 8 | (size_t)b[2] << 16 | (size_t)b[3] << 24;
    } else {
        CT_FAIL(CT_EFORMAT, "%s: npy format version %d is not supported (1, 2, 3 are)", path, pre[6]);
    }
    if (len > 65536) CT_FAIL(CT_EFORMAT, "%s: npy header of %zu bytes is implausible", path, len);
    char *dict = malloc(len + 1);
    if (!dict) CT_FAIL(CT_ENOMEM, "%s: out of memory", path);
    *dict_out = dict;
    if (fread(dict, 1, len, fp) != len) CT_FAIL(CT_EFORMAT, "%s: truncated npy header", path);
    dict[len] = 0;
    const char *descr = dict_value(dict, "'descr'");
    if (!descr || strlen(descr) < 5 || descr[0] != '\'' ||
        !strchr("<>|=", descr[1]) || descr[2] != 'f' || !strchr("48", descr[3]) || descr[4] != '\'')
        CT_FAIL(CT_EFORMAT, "%s: heightmap dtype must be float32 or float64 ('<f4', '<f8', '>f4', '>f8')", path);
    h->width = descr[3] - '0';
    h->big_endian = descr[1] == '>';
    const char *fo = dict_value(dict, "'fortran_order'");
    if (!fo || (strncmp(fo, "False", 5) != 0 && strncmp(fo, "True", 4) != 0))
        CT_FAIL(CT_EFORMAT, "%s: npy header has no valid fortran_order", path);
    h->fortran = fo[0] == 'T';
    return parse_shape(path, dict_value(dict, "'shape'"), h);
}

double ct_npy_decode(const unsigned char *p, int width, int swap)
{
    unsigned char b[8];
    for (int i = 0; i < width; i++) b[i] = swap ? p[width - 1 - i] : p[i];
    if (width == 4) {
        float f;
        memcpy(&f, b, 4);
        return f;
    }
    double d;
    memcpy(&d, b, 8);
    return d;
}


ct_status ct_npy_read_header(const char *path, FILE *fp, ct_npy_header *h)
{
    memset(h, 0, sizeof *h);
    char *dict = NULL;
    ct_status st = parse_header(path, fp, h, &dict);
    free(dict);
    return st;
}

int ct_npy_needs_swap(const ct_npy_header *h)
{
    const uint16_t one = 1;
    int host_big = *(const uint8_t *)&one == 0;
    return h->big_endian != host_big;
}

size_t ct_npy_header_bytes(unsigned char *buf, size_t size, int width, const char *shape)
{
    char dict[200];
    int len = snprintf(dict, sizeof dict, "{'descr': '<f%d', 'fortran_order': False, 'shape': %s, }", width, shape);
    size_t total = 10 + (size_t)len + 1, padded = (total + 63) / 64 * 64;  /* data 64-byte aligned, as NumPy */
    if (len < 0 || (size_t)len >= sizeof dict || padded > size) return 0;
    static const unsigned char magic[8] = {0x93, 'N', 'U', 'M', 'P', 'Y', 1, 0};
    memcpy(buf, magic, 8);
    buf[8] = (unsigned char)((padded - 10) & 0xff);
    buf[9] = (unsigned char)((padded - 10) >> 8);
    memcpy(buf + 10, dict, (size_t)len);
    memset(buf + 10 + len, ' ', padded - total);
    buf[padded - 1] = '\n';
    return padded;
}
