/* The neuro-fuzzy parameter file of src/fricomp/system.py (_params_to_dict):
 *
 *   {"format": "fricomp-neurofuzzy-params/1",
 *    "nni": {"hidden": H, "use_bias": bool, "v": [[4 numbers] x H], "b": [H], "w": [H], "bo": x},
 *    "nfn": {"terms": [n0, n1, n2], "centres": [[n_i numbers] x 3], "widths": [[n_i] x 3],
 *            "weights": [n0 n1 n2 numbers]}}
 *
 * A recursive-descent JSON parser walks the text and hands every scalar to
 * assign() with its path (keys and indices); assign() knows the few paths of the
 * format, and a final check makes sure each array had exactly the length the
 * sizes ask for. */
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "params_json.h"

#define PJ_FORMAT "fricomp-neurofuzzy-params/1"
#define PJ_MAX_TEXT (256 * 1024)
#define PJ_MAX_DEPTH 4
#define PJ_KEY 32

typedef struct {
    int is_index;
    int index;
    char key[PJ_KEY];
} pj_seg_t;

typedef struct {
    const char *s;            /* text */
    size_t pos, len;
    pj_seg_t path[PJ_MAX_DEPTH + 1];
    int depth;
    char *error;
    size_t error_size;
    int failed;
    fc_nfc_params_t *p;
    /* what was seen, to check every array's length at the end */
    int format_ok, have_hidden, have_bias, have_bo;
    unsigned char v[FC_NNI_MAX_HIDDEN][FC_NNI_INPUTS];
    unsigned char b[FC_NNI_MAX_HIDDEN], w[FC_NNI_MAX_HIDDEN];
    int rows_v, rows_b, rows_w;
    unsigned char terms[FC_NFN_INPUTS];
    int count_terms;
    unsigned char centre[FC_NFN_INPUTS][FC_NFN_MAX_TERMS], width[FC_NFN_INPUTS][FC_NFN_MAX_TERMS];
    int len_centre[FC_NFN_INPUTS], len_width[FC_NFN_INPUTS], rows_centre, rows_width;
    unsigned char weight[FC_NFN_MAX_RULES];
    int count_weight;
} pj_t;

static char pj_text[PJ_MAX_TEXT + 1];

static int pj_fail(pj_t *j, const char *fmt, ...)
{
    va_list ap;
    if (j->failed)
        return -1;
    j->failed = 1;
    if (j->error && j->error_size) {
        va_start(ap, fmt);
        vsnprintf(j->error, j->error_size, fmt, ap);
        va_end(ap);
    }
    return -1;
}

/* "nni.v[2][3]" for messages */
static const char *pj_path(const pj_t *j)
{
    static char buf[128];
    size_t n = 0;
    int i;
    buf[0] = 0;
    for (i = 0; i < j->depth && n < sizeof buf - 16; ++i) {
        if (j->path[i].is_index)
            n += (size_t)snprintf(buf + n, sizeof buf - n, "[%d]", j->path[i].index);
        else
            n += (size_t)snprintf(buf + n, sizeof buf - n, "%s%s", i ? "." : "", j->path[i].key);
    }
    return buf;
}

static int pj_is(const pj_t *j, int d, const char *key)
{
    return d < j->depth && !j->path[d].is_index && strcmp(j->path[d].key, key) == 0;
}

static int pj_index(const pj_t *j, int d)
{
    return d < j->depth && j->path[d].is_index ? j->path[d].index : -1;
}

static int pj_max(int a, int b) { return a > b ? a : b; }

/* One scalar at the current path. kind: 'n' number, 'b' boolean, 's' string, 'z' null. */
static void pj_assign(pj_t *j, char kind, double x, const char *str)
{
    fc_nfc_params_t *p = j->p;
    int d = j->depth, i0 = pj_index(j, 2), i1 = pj_index(j, 3);
    if (d == 1 && pj_is(j, 0, "format")) {
        if (kind != 's' || strcmp(str, PJ_FORMAT) != 0)
            pj_fail(j, "format: expected \"%s\"", PJ_FORMAT);
        else
            j->format_ok = 1;
        return;
    }
    if (!pj_is(j, 0, "nni") && !pj_is(j, 0, "nfn"))
        return; /* unknown top-level key: ignored */
    if (pj_is(j, 0, "nni") && d == 2 && pj_is(j, 1, "use_bias")) {
        if (kind != 'b')
            pj_fail(j, "nni.use_bias: expected true or false");
        p->use_bias = x != 0;
        j->have_bias = 1;
        return;
    }
    if (kind != 'n') {
        if (d >= 2 && (pj_is(j, 0, "nni") || pj_is(j, 0, "nfn")))
            pj_fail(j, "%s: expected a number", pj_path(j));
        return;
    }
    if (!isfinite(x)) {
        pj_fail(j, "%s: not a finite number", pj_path(j));
        return;
    }
    if (pj_is(j, 0, "nni")) {
        if (d == 2 && pj_is(j, 1, "hidden")) {
            if (x != floor(x) || x < 1 || x > FC_NNI_MAX_HIDDEN)
                pj_fail(j, "nni.hidden: %g is not a count in 1..%d", x, FC_NNI_MAX_HIDDEN);
            p->hidden = (int32_t)x;
            j->have_hidden = 1;
        } else if (d == 2 && pj_is(j, 1, "bo")) {
            p->nni_bo = (fc_real_t)x;
            j->have_bo = 1;
        } else if (d == 4 && pj_is(j, 1, "v") && i0 >= 0 && i1 >= 0) {
            if (i0 >= FC_NNI_MAX_HIDDEN || i1 >= FC_NNI_INPUTS) {
                pj_fail(j, "%s: beyond %d rows of %d", pj_path(j), FC_NNI_MAX_HIDDEN, FC_NNI_INPUTS);
                return;
            }
            p->nni_v[i0][i1] = (fc_real_t)x;
            j->v[i0][i1] = 1;
            j->rows_v = pj_max(j->rows_v, i0 + 1);
        } else if (d == 3 && (pj_is(j, 1, "b") || pj_is(j, 1, "w")) && i0 >= 0) {
            if (i0 >= FC_NNI_MAX_HIDDEN) {
                pj_fail(j, "%s: beyond %d hidden units", pj_path(j), FC_NNI_MAX_HIDDEN);
                return;
            }
            if (pj_is(j, 1, "b")) {
                p->nni_b[i0] = (fc_real_t)x;
                j->b[i0] = 1;
                j->rows_b = pj_max(j->rows_b, i0 + 1);
            } else {
                p->nni_w[i0] = (fc_real_t)x;
                j->w[i0] = 1;
                j->rows_w = pj_max(j->rows_w, i0 + 1);
            }
        } else {
            pj_fail(j, "%s: not a field of the format", pj_path(j));
        }
        return;
    }
    /* nfn */
    if (d == 3 && pj_is(j, 1, "terms") && i0 >= 0) {
        if (i0 >= FC_NFN_INPUTS) {
            pj_fail(j, "nfn.terms: more than %d counts", FC_NFN_INPUTS);
            return;
        }
        if (x != floor(x) || x < 1 || x > FC_NFN_MAX_TERMS)
            pj_fail(j, "%s: %g is not a count in 1..%d", pj_path(j), x, FC_NFN_MAX_TERMS);
        p->terms[i0] = (int32_t)x;
        j->terms[i0] = 1;
        j->count_terms = pj_max(j->count_terms, i0 + 1);
    } else if (d == 4 && (pj_is(j, 1, "centres") || pj_is(j, 1, "widths")) && i0 >= 0 && i1 >= 0) {
        int c = pj_is(j, 1, "centres");
        if (i0 >= FC_NFN_INPUTS || i1 >= FC_NFN_MAX_TERMS) {
            pj_fail(j, "%s: beyond %d inputs of %d terms", pj_path(j), FC_NFN_INPUTS, FC_NFN_MAX_TERMS);
            return;
        }
        if (c) {
            p->centre[i0][i1] = (fc_real_t)x;
            j->centre[i0][i1] = 1;
            j->len_centre[i0] = pj_max(j->len_centre[i0], i1 + 1);
            j->rows_centre = pj_max(j->rows_centre, i0 + 1);
        } else {
            p->width[i0][i1] = (fc_real_t)x;
            j->width[i0][i1] = 1;
            j->len_width[i0] = pj_max(j->len_width[i0], i1 + 1);
            j->rows_width = pj_max(j->rows_width, i0 + 1);
        }
    } else if (d == 3 && pj_is(j, 1, "weights") && i0 >= 0) {
        if (i0 >= FC_NFN_MAX_RULES) {
            pj_fail(j, "nfn.weights: more than %d rules", FC_NFN_MAX_RULES);
            return;
        }
        p->weight[i0] = (fc_real_t)x;
        j->weight[i0] = 1;
        j->count_weight = pj_max(j->count_weight, i0 + 1);
    } else {
        pj_fail(j, "%s: not a field of the format", pj_path(j));
    }
}

/* ---- JSON syntax ---- */

static void pj_space(pj_t *j)
{
    while (j->pos < j->len && strchr(" \t\r\n", j->s[j->pos]) && j->s[j->pos])
        ++j->pos;
}

static int pj_peek(pj_t *j)
{
    pj_space(j);
    return j->pos < j->len ? (unsigned char)j->s[j->pos] : -1;
}

static int pj_expect(pj_t *j, char c)
{
    if (pj_peek(j) != (unsigned char)c) {
        pj_fail(j, "JSON syntax: expected '%c' at byte %lu", c, (unsigned long)j->pos);
        return 0;
    }
    ++j->pos;
    return 1;
}

/* A string without escapes beyond \" \\ \/ (the format's keys and value need none). */
static int pj_string(pj_t *j, char *out, size_t size)
{
    size_t n = 0;
    if (!pj_expect(j, '"'))
        return 0;
    while (j->pos < j->len && j->s[j->pos] != '"') {
        char c = j->s[j->pos++];
        if (c == '\\') {
            if (j->pos >= j->len || !strchr("\"\\/", j->s[j->pos])) {
                pj_fail(j, "JSON: unsupported escape in a string at byte %lu", (unsigned long)j->pos);
                return 0;
            }
            c = j->s[j->pos++];
        }
        if ((unsigned char)c < 0x20) {
            pj_fail(j, "JSON syntax: control character in a string at byte %lu", (unsigned long)j->pos);
            return 0;
        }
        if (n + 1 < size)
            out[n++] = c;
    }
    if (j->pos >= j->len) {
        pj_fail(j, "JSON syntax: unterminated string");
        return 0;
    }
    ++j->pos;
    out[n] = 0;
    return 1;
}

/* JSON number grammar: -?(0|[1-9][0-9]*)(\.[0-9]+)?([eE][+-]?[0-9]+)? ; NaN/Infinity are not JSON. */
static int pj_number(pj_t *j, double *x)
{
    size_t start = j->pos, i = j->pos;
    const char *s = j->s;
    char buf[64];
    if (i < j->len && s[i] == '-')
        ++i;
    if (i < j->len && s[i] == '0')
        ++i;
    else if (i < j->len && s[i] >= '1' && s[i] <= '9')
        while (i < j->len && s[i] >= '0' && s[i] <= '9')
            ++i;
    else
        goto bad;
    if (i < j->len && s[i] == '.') {
        ++i;
        if (!(i < j->len && s[i] >= '0' && s[i] <= '9'))
            goto bad;
        while (i < j->len && s[i] >= '0' && s[i] <= '9')
            ++i;
    }
    if (i < j->len && (s[i] == 'e' || s[i] == 'E')) {
        ++i;
        if (i < j->len && (s[i] == '+' || s[i] == '-'))
            ++i;
        if (!(i < j->len && s[i] >= '0' && s[i] <= '9'))
            goto bad;
        while (i < j->len && s[i] >= '0' && s[i] <= '9')
            ++i;
    }
    if (i - start >= sizeof buf)
        goto bad;
    memcpy(buf, s + start, i - start);
    buf[i - start] = 0;
    errno = 0;
    *x = strtod(buf, NULL);
    if (errno == ERANGE && fabs(*x) > 1) {
        pj_fail(j, "%s: %s is out of range", pj_path(j), buf);
        return 0;
    }
    j->pos = i;
    return 1;
bad:
    pj_fail(j, "%s: invalid JSON value at byte %lu", pj_path(j), (unsigned long)start);
    return 0;
}

static int pj_literal(pj_t *j, const char *word)
{
    size_t n = strlen(word);
    if (j->len - j->pos >= n && strncmp(j->s + j->pos, word, n) == 0) {
        j->pos += n;
        return 1;
    }
    return 0;
}

static void pj_value(pj_t *j);

static void pj_object(pj_t *j)
{
    pj_expect(j, '{');
    if (pj_peek(j) == '}') {
        ++j->pos;
        return;
    }
    while (!j->failed) {
        pj_seg_t *seg = &j->path[j->depth];
        seg->is_index = 0;
        if (!pj_string(j, seg->key, sizeof seg->key) || !pj_expect(j, ':'))
            return;
        ++j->depth;
        pj_value(j);
        --j->depth;
        if (pj_peek(j) == ',') {
            ++j->pos;
            continue;
        }
        pj_expect(j, '}');
        return;
    }
}

static void pj_array(pj_t *j)
{
    int k = 0;
    pj_expect(j, '[');
    if (pj_peek(j) == ']') {
        ++j->pos;
        return;
    }
    while (!j->failed) {
        j->path[j->depth].is_index = 1;
        j->path[j->depth].index = k++;
        ++j->depth;
        pj_value(j);
        --j->depth;
        if (pj_peek(j) == ',') {
            ++j->pos;
            continue;
        }
        pj_expect(j, ']');
        return;
    }
}

static void pj_value(pj_t *j)
{
    int c = pj_peek(j);
    double x;
    char str[64];
    if (j->failed)
        return;
    if ((c == '{' || c == '[') && j->depth >= PJ_MAX_DEPTH) {
        pj_fail(j, "%s: nested deeper than the format", pj_path(j));
        return;
    }
    if (c == '{')
        pj_object(j);
    else if (c == '[')
        pj_array(j);
    else if (c == '"') {
        if (pj_string(j, str, sizeof str))
            pj_assign(j, 's', 0, str);
    } else if (pj_literal(j, "true"))
        pj_assign(j, 'b', 1, NULL);
    else if (pj_literal(j, "false"))
        pj_assign(j, 'b', 0, NULL);
    else if (pj_literal(j, "null"))
        pj_assign(j, 'z', 0, NULL);
    else if (pj_number(j, &x))
        pj_assign(j, 'n', x, NULL);
}

/* ---- lengths ---- */

static int pj_check(pj_t *j)
{
    const fc_nfc_params_t *p = j->p;
    int m, i, k, rules = 1;
    if (!j->format_ok)
        return pj_fail(j, "format: missing (expected \"%s\")", PJ_FORMAT);
    if (!j->have_hidden || !j->have_bias || !j->have_bo)
        return pj_fail(j, "nni: needs hidden, use_bias, v, b, w and bo");
    if (j->rows_v != p->hidden || j->rows_b != p->hidden || j->rows_w != p->hidden)
        return pj_fail(j, "nni: v, b and w need %d rows (hidden), found %d, %d, %d", p->hidden, j->rows_v,
                       j->rows_b, j->rows_w);
    for (m = 0; m < p->hidden; ++m) {
        for (i = 0; i < FC_NNI_INPUTS; ++i)
            if (!j->v[m][i])
                return pj_fail(j, "nni.v[%d]: needs %d numbers", m, FC_NNI_INPUTS);
        if (!j->b[m] || !j->w[m])
            return pj_fail(j, "nni.b/w[%d]: missing", m);
    }
    if (j->count_terms != FC_NFN_INPUTS)
        return pj_fail(j, "nfn.terms: needs %d counts, found %d", FC_NFN_INPUTS, j->count_terms);
    if (j->rows_centre != FC_NFN_INPUTS || j->rows_width != FC_NFN_INPUTS)
        return pj_fail(j, "nfn.centres/widths: need %d rows", FC_NFN_INPUTS);
    for (i = 0; i < FC_NFN_INPUTS; ++i) {
        if (j->len_centre[i] != p->terms[i] || j->len_width[i] != p->terms[i])
            return pj_fail(j, "nfn.centres/widths[%d]: need %d values (terms)", i, p->terms[i]);
        for (k = 0; k < p->terms[i]; ++k)
            if (!j->centre[i][k] || !j->width[i][k])
                return pj_fail(j, "nfn.centres/widths[%d][%d]: missing", i, k);
        rules *= p->terms[i];
    }
    if (j->count_weight != rules)
        return pj_fail(j, "nfn.weights: %d values for %d rules", j->count_weight, rules);
    for (k = 0; k < rules; ++k)
        if (!j->weight[k])
            return pj_fail(j, "nfn.weights[%d]: missing", k);
    return 0;
}

int fc_rt_params_read(const char *path, fc_nfc_params_t *params, char *error, size_t error_size)
{
    static pj_t j;
    FILE *f;
    size_t n;
    memset(&j, 0, sizeof j);
    memset(params, 0, sizeof *params);
    j.error = error;
    j.error_size = error_size;
    j.p = params;
    f = fopen(path, "rb");
    if (!f) {
        pj_fail(&j, "cannot open: %s", strerror(errno));
        return -1;
    }
    n = fread(pj_text, 1, PJ_MAX_TEXT + 1, f);
    fclose(f);
    if (n > PJ_MAX_TEXT) {
        pj_fail(&j, "larger than %d bytes, not a parameter file", PJ_MAX_TEXT);
        return -1;
    }
    pj_text[n] = 0;
    j.s = pj_text;
    j.len = n;
    if (pj_peek(&j) != '{')
        pj_fail(&j, "JSON: expected an object");
    else
        pj_value(&j);
    if (!j.failed && pj_peek(&j) != -1)
        pj_fail(&j, "JSON syntax: trailing text at byte %lu", (unsigned long)j.pos);
    if (!j.failed)
        pj_check(&j);
    return j.failed ? -1 : 0;
}

static void pj_row(FILE *f, const fc_real_t *x, int n)
{
    int i;
    fputc('[', f);
    for (i = 0; i < n; ++i)
        fprintf(f, "%s%.17g", i ? ", " : "", (double)x[i]);
    fputc(']', f);
}

int fc_rt_params_write(const char *path, const fc_nfc_params_t *p, char *error, size_t error_size)
{
    FILE *f;
    int m, i, k, rules = 1, ok;
    for (i = 0; i < FC_NFN_INPUTS; ++i)
        rules *= p->terms[i];
    for (m = 0; m < p->hidden; ++m)
        for (i = 0; i < FC_NNI_INPUTS; ++i)
            if (!isfinite(p->nni_v[m][i]) || !isfinite(p->nni_b[m]) || !isfinite(p->nni_w[m])) {
                snprintf(error, error_size, "the NNI weights are not finite; nothing written");
                return -1;
            }
    for (k = 0; k < rules; ++k)
        if (!isfinite(p->weight[k])) {
            snprintf(error, error_size, "the NFN weights are not finite; nothing written");
            return -1;
        }
    f = fopen(path, "w");
    if (!f) {
        snprintf(error, error_size, "cannot open: %s", strerror(errno));
        return -1;
    }
    fprintf(f, "{\n \"format\": \"%s\",\n \"nni\": {\n  \"hidden\": %d,\n  \"use_bias\": %s,\n  \"v\": [", PJ_FORMAT,
            (int)p->hidden, p->use_bias ? "true" : "false");
    for (m = 0; m < p->hidden; ++m) {
        fputs(m ? ", " : "", f);
        pj_row(f, p->nni_v[m], FC_NNI_INPUTS);
    }
    fputs("],\n  \"b\": ", f);
    pj_row(f, p->nni_b, p->hidden);
    fputs(",\n  \"w\": ", f);
    pj_row(f, p->nni_w, p->hidden);
    fprintf(f, ",\n  \"bo\": %.17g\n },\n \"nfn\": {\n  \"terms\": [%d, %d, %d],\n  \"centres\": [", (double)p->nni_bo,
            (int)p->terms[0], (int)p->terms[1], (int)p->terms[2]);
    for (i = 0; i < FC_NFN_INPUTS; ++i) {
        fputs(i ? ", " : "", f);
        pj_row(f, p->centre[i], p->terms[i]);
    }
    fputs("],\n  \"widths\": [", f);
    for (i = 0; i < FC_NFN_INPUTS; ++i) {
        fputs(i ? ", " : "", f);
        pj_row(f, p->width[i], p->terms[i]);
    }
    fputs("],\n  \"weights\": ", f);
    pj_row(f, p->weight, rules);
    fputs("\n }\n}\n", f);
    ok = !ferror(f);
    if (fclose(f) != 0 || !ok) {
        snprintf(error, error_size, "write failed");
        return -1;
    }
    return 0;
}
