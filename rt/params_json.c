/* The neuro-fuzzy parameter file (schema: src/fricomp/schemas/params.schema.json):
 *
 *   {"format": "fricomp-neurofuzzy-params/2",
 *    "nni": {"hidden": H, "use_bias": bool, "v": [[4 numbers] x H], "b": [H], "w": [H], "bo": x},
 *    "nfn": {"terms": [n0, n1, n2], "centres": [[n_i numbers] x 3], "widths": [[n_i] x 3],
 *            "weights": [n0 n1 n2 numbers]},
 *    "commissioning": {"plant_gain": x, "pi_kp": x, "pi_ki": x,
 *                      "jacobian_floor": x or null, "max_velocity_step": x or null, "viscous": x,
 *                      "latency": x, "lag": x (both optional, 0 when absent: written before they existed)}}
 *
 * Format /1 is the same without "commissioning" (which it must not have); /2 must have it.
 * null stands for the infinities JSON cannot write: no floor (-inf), no bound (+inf).
 *
 * Three passes, each refusing with one line:
 *  1. bytes: at most FC_RT_PARAMS_MAX_BYTES, well-formed UTF-8 (as Python's strict decoder),
 *     no control character but tab, CR and LF;
 *  2. JSON (RFC 8259): jsmn splits the text into tokens; jsmn does not check what lies
 *     between tokens, how numbers and literals are spelled or what a string holds, so
 *     pj_value does: one ',' or ':' where the grammar has one and only white space
 *     elsewhere, the number grammar, true/false/null, escapes, finite numbers;
 *  3. the format: known keys only, none twice, types, counts and row lengths.
 * A valid file has at most about 300 tokens; a text with more than PJ_MAX_TOKENS cannot
 * be one. */
#define _POSIX_C_SOURCE 200809L /* open/fstat/mkstemp: only a regular file is read, writes are atomic */

#include <errno.h>
#include <fcntl.h>
#include <float.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#define JSMN_STATIC
#define JSMN_STRICT
#define JSMN_PARENT_LINKS
#include "third_party/jsmn/jsmn.h"

#include "params_json.h"

#define PJ_FORMAT_1 "fricomp-neurofuzzy-params/1" /* without "commissioning": read, written for such a set */
#define PJ_FORMAT "fricomp-neurofuzzy-params/2"   /* with it: what get_params gives */
#define PJ_MAX_TOKENS 512
#define PJ_MAX_DEPTH 4 /* containers: the object, nni/nfn, v/centres/widths, their rows */
#define PJ_KEY 64      /* "nfn.centres[2][4]": room for every path of the format */

typedef struct {
    const char *s;
    size_t len;
    const jsmntok_t *t;
    int n;
    char *error;
    size_t error_size;
} pj_t;

static int pj_fail(pj_t *j, const char *fmt, ...)
{
    va_list ap;
    if (j->error && j->error_size) {
        va_start(ap, fmt);
        vsnprintf(j->error, j->error_size, fmt, ap);
        va_end(ap);
    }
    return -1;
}

/* "what 'NaN, 0.5]' at line 3 column 9": up to 12 bytes of the text from `pos`, non-printable as '?' */
static int pj_fail_at(pj_t *j, const char *what, size_t pos)
{
    char shown[16];
    size_t i, line = 1, column = 1;
    for (i = 0; i < pos && i < j->len; ++i, ++column)
        if (j->s[i] == '\n')
            ++line, column = 0;
    for (i = 0; i < 12 && pos + i < j->len; ++i) {
        unsigned char c = (unsigned char)j->s[pos + i];
        shown[i] = c >= 0x20 && c < 0x7F ? (char)c : '?';
    }
    shown[i] = 0;
    return pj_fail(j, "%s '%s' at line %lu column %lu", what, shown, (unsigned long)line, (unsigned long)column);
}

/* ---- 1. bytes ---- */

/* Well-formed UTF-8 (Unicode Table 3-7: no overlong forms, no surrogates, at most U+10FFFF). */
static int pj_bytes(pj_t *j)
{
    const unsigned char *s = (const unsigned char *)j->s;
    size_t i = 0, n = j->len;
    while (i < n) {
        unsigned c = s[i];
        size_t k, more;
        unsigned lo = 0x80, hi = 0xBF;
        if (c < 0x80) {
            if (c < 0x20 && c != '\t' && c != '\n' && c != '\r')
                return pj_fail(j, "not JSON: control character 0x%02x at byte %lu", c, (unsigned long)i);
            ++i;
            continue;
        }
        if (c >= 0xC2 && c <= 0xDF)
            more = 1;
        else if (c >= 0xE0 && c <= 0xEF) {
            more = 2;
            lo = c == 0xE0 ? 0xA0 : 0x80;
            hi = c == 0xED ? 0x9F : 0xBF;
        } else if (c >= 0xF0 && c <= 0xF4) {
            more = 3;
            lo = c == 0xF0 ? 0x90 : 0x80;
            hi = c == 0xF4 ? 0x8F : 0xBF;
        } else
            return pj_fail(j, "not UTF-8 text (byte %lu)", (unsigned long)i);
        for (k = 1; k <= more; ++k) {
            unsigned d = i + k < n ? s[i + k] : 0;
            if (d < (k == 1 ? lo : 0x80) || d > (k == 1 ? hi : 0xBF))
                return pj_fail(j, "not UTF-8 text (byte %lu)", (unsigned long)i);
        }
        i += more + 1;
    }
    return 0;
}

/* ---- 2. JSON ---- */

static size_t pj_begin(const jsmntok_t *t)
{
    return (size_t)t->start - (t->type == JSMN_STRING);
}
static size_t pj_end(const jsmntok_t *t)
{
    return (size_t)t->end + (t->type == JSMN_STRING);
}
static int pj_space(char c)
{
    return c == ' ' || c == '\t' || c == '\n' || c == '\r';
}

/* s[from, to) holds only white space, and exactly one `sep` if sep != 0. */
static int pj_gap(pj_t *j, size_t from, size_t to, char sep)
{
    int seen = 0;
    for (; from < to; ++from) {
        char c = j->s[from];
        if (pj_space(c))
            continue;
        if (sep && c == sep && !seen) {
            seen = 1;
            continue;
        }
        if ((unsigned char)c >= 0x21 && (unsigned char)c < 0x7F)
            return pj_fail(j, "not JSON: unexpected '%c' at byte %lu", c, (unsigned long)from);
        return pj_fail(j, "not JSON: unexpected byte 0x%02x at byte %lu", (unsigned char)c, (unsigned long)from);
    }
    if (sep && !seen)
        return pj_fail(j, "not JSON: expected '%c' before byte %lu", sep, (unsigned long)to);
    return 0;
}

static int pj_hex(char c)
{
    return (c >= '0' && c <= '9') || (c >= 'a' && c <= 'f') || (c >= 'A' && c <= 'F');
}
static int pj_digit(char c)
{
    return c >= '0' && c <= '9';
}

/* The escapes of a string token are valid and no raw control character is in it. */
static int pj_string(pj_t *j, const jsmntok_t *t)
{
    size_t i = (size_t)t->start, end = (size_t)t->end;
    while (i < end) {
        char c = j->s[i];
        if ((unsigned char)c < 0x20)
            return pj_fail(j, "not JSON: control character in a string at byte %lu", (unsigned long)i);
        if (c != '\\') {
            ++i;
            continue;
        }
        if (i + 1 < end && strchr("\"\\/bfnrt", j->s[i + 1]) && j->s[i + 1]) {
            i += 2;
        } else if (i + 5 < end && j->s[i + 1] == 'u' && pj_hex(j->s[i + 2]) && pj_hex(j->s[i + 3]) &&
                   pj_hex(j->s[i + 4]) && pj_hex(j->s[i + 5])) {
            i += 6;
        } else
            return pj_fail(j, "not JSON: invalid escape in a string at byte %lu", (unsigned long)i);
    }
    return 0;
}

/* Length of the JSON number at s[i, end), or 0 if it is not one:
 * -?(0|[1-9][0-9]*)(\.[0-9]+)?([eE][+-]?[0-9]+)? */
static size_t pj_number_length(const char *s, size_t i, size_t end)
{
    size_t start = i;
    if (i < end && s[i] == '-')
        ++i;
    if (i < end && s[i] == '0')
        ++i;
    else if (i < end && s[i] >= '1' && s[i] <= '9')
        while (i < end && pj_digit(s[i]))
            ++i;
    else
        return 0;
    if (i < end && s[i] == '.') {
        if (!(++i < end && pj_digit(s[i])))
            return 0;
        while (i < end && pj_digit(s[i]))
            ++i;
    }
    if (i < end && (s[i] == 'e' || s[i] == 'E')) {
        ++i;
        if (i < end && (s[i] == '+' || s[i] == '-'))
            ++i;
        if (!(i < end && pj_digit(s[i])))
            return 0;
        while (i < end && pj_digit(s[i]))
            ++i;
    }
    return i - start;
}

/* The double of a number token (already checked by pj_number_length); strtod needs a NUL. */
static int pj_to_double(pj_t *j, const jsmntok_t *t, double *x)
{
    char small[128], *buf = small;
    size_t n = (size_t)(t->end - t->start);
    if (n >= sizeof small) {
        buf = malloc(n + 1);
        if (!buf)
            return pj_fail(j, "out of memory");
    }
    memcpy(buf, j->s + t->start, n);
    buf[n] = 0;
    *x = strtod(buf, NULL); /* correctly rounded; +-HUGE_VAL on overflow, 0 or subnormal on underflow */
    if (buf != small)
        free(buf);
    if (!isfinite(*x))
        return pj_fail(j, "not JSON: the number %.*s%s at byte %d is beyond the double range", n > 24 ? 24 : (int)n,
                       j->s + t->start, n > 24 ? "..." : "", t->start);
    return 0;
}

static int pj_primitive(pj_t *j, const jsmntok_t *t)
{
    const char *p = j->s + t->start;
    size_t n = (size_t)(t->end - t->start);
    double x;
    if ((n == 4 && memcmp(p, "true", 4) == 0) || (n == 5 && memcmp(p, "false", 5) == 0) ||
        (n == 4 && memcmp(p, "null", 4) == 0))
        return 0;
    if (n == 0 || pj_number_length(j->s, (size_t)t->start, (size_t)t->end) != n)
        return pj_fail(j, "not JSON: invalid value at byte %d", t->start);
    return pj_to_double(j, t, &x);
}

/* Checks the value at token *i and everything in it; *i moves past it. */
static int pj_value(pj_t *j, int *i, int depth)
{
    const jsmntok_t *t, *c;
    size_t cursor;
    int k, obj;
    if (*i >= j->n)
        return pj_fail(j, "not JSON: a value is missing");
    t = &j->t[(*i)++];
    if (t->type == JSMN_STRING)
        return t->size ? pj_fail(j, "not JSON: unexpected ':' after the string at byte %d", t->start - 1)
                       : pj_string(j, t);
    if (t->type == JSMN_PRIMITIVE)
        return pj_primitive(j, t);
    if (depth >= PJ_MAX_DEPTH)
        return pj_fail(j, "nested deeper than the format at byte %d", t->start);
    obj = t->type == JSMN_OBJECT;
    cursor = (size_t)t->start + 1;
    for (k = 0; k < t->size; ++k) {
        if (*i >= j->n)
            return pj_fail(j, "not JSON: a value is missing");
        c = &j->t[*i];
        if (pj_gap(j, cursor, pj_begin(c), k ? ',' : 0))
            return -1;
        if (obj) {
            if (c->type != JSMN_STRING || c->size != 1)
                return pj_fail(j, "not JSON: expected a key and ':' at byte %lu", (unsigned long)pj_begin(c));
            if (pj_string(j, c))
                return -1;
            if (++*i >= j->n)
                return pj_fail(j, "not JSON: a value is missing");
            if (pj_gap(j, pj_end(c), pj_begin(&j->t[*i]), ':'))
                return -1;
            c = &j->t[*i];
        }
        if (pj_value(j, i, depth + 1))
            return -1;
        cursor = pj_end(c);
    }
    return pj_gap(j, cursor, (size_t)t->end - 1, 0);
}

static int pj_json(pj_t *j, jsmntok_t *tokens)
{
    jsmn_parser parser;
    int r, i = 0;
    jsmn_init(&parser);
    r = jsmn_parse(&parser, j->s, j->len, tokens, PJ_MAX_TOKENS);
    if (r == JSMN_ERROR_NOMEM)
        return pj_fail(j, "more than %d values, not a parameter file", PJ_MAX_TOKENS);
    if (r == JSMN_ERROR_INVAL)
        return pj_fail_at(j, "not JSON: invalid text", parser.pos);
    if (r == JSMN_ERROR_PART)
        return pj_fail(j, "not JSON: the text ends inside a value");
    if (r <= 0)
        return pj_fail(j, "not JSON: no value");
    j->t = tokens;
    j->n = r;
    if (pj_gap(j, 0, pj_begin(&tokens[0]), 0) || pj_value(j, &i, 0))
        return -1;
    if (i != r)
        return pj_fail(j, "not JSON: text after the object at byte %d", tokens[i].start);
    return pj_gap(j, pj_end(&tokens[0]), j->len, 0);
}

/* ---- 3. the format ---- */

/* The token after the value at i (tokens are in text order, a container's inside after it). */
static int pj_skip(const pj_t *j, int i)
{
    int k = i + 1;
    if (j->t[i].type == JSMN_OBJECT || j->t[i].type == JSMN_ARRAY)
        while (k < j->n && j->t[k].start < j->t[i].end)
            ++k;
    return k;
}

/* 1 if the string token equals `word` once its escapes are decoded (the format's words are ASCII). */
static int pj_is(const pj_t *j, const jsmntok_t *t, const char *word)
{
    const char *s = j->s;
    int i = t->start;
    for (; i < t->end; ++word) {
        unsigned c = (unsigned char)s[i];
        if (c == '\\') {
            char e = s[i + 1];
            const char *from = "\"\\/bfnrt", *to = "\"\\/\b\f\n\r\t";
            if (e == 'u') {
                c = (unsigned)strtoul((char[5]){s[i + 2], s[i + 3], s[i + 4], s[i + 5], 0}, NULL, 16);
                i += 6;
            } else {
                c = (unsigned char)to[strchr(from, e) - from];
                i += 2;
            }
        } else
            ++i;
        if (*word == 0 || c >= 0x80 || (unsigned char)*word != c) /* "\u0000" is not the end of `word` */
            return 0;
    }
    return *word == 0;
}

/* A key as it is written, for messages: at most 24 bytes, anything not printable ASCII as '?'. */
static const char *pj_show_key(const pj_t *j, const jsmntok_t *t, char out[32])
{
    int i, n = t->end - t->start;
    for (i = 0; i < n && i < 24; ++i) {
        unsigned char c = (unsigned char)j->s[t->start + i];
        out[i] = c >= 0x20 && c < 0x7F ? (char)c : '?';
    }
    strcpy(out + i, n > 24 ? "..." : "");
    return out;
}

/* The value tokens of the object at `obj` for each of `names` (the first `required` required, the
 * others optional: -1 when absent; no others, none twice). */
static int pj_members_of(pj_t *j, int obj, const char *where, const char *const *names, int count, int required,
                         int *value)
{
    int m, k, key = obj + 1;
    char shown[32];
    for (m = 0; m < count; ++m)
        value[m] = -1;
    for (k = 0; k < j->t[obj].size; ++k) {
        for (m = 0; m < count && !pj_is(j, &j->t[key], names[m]); ++m)
            ;
        if (m == count)
            return pj_fail(j, "%s%s%s: not a field of the format", where, *where ? "." : "",
                           pj_show_key(j, &j->t[key], shown));
        if (value[m] >= 0)
            return pj_fail(j, "%s%s%s: appears twice", where, *where ? "." : "", names[m]);
        value[m] = key + 1;
        key = pj_skip(j, key + 1);
    }
    for (m = 0; m < required; ++m)
        if (value[m] < 0)
            return pj_fail(j, "%s%s%s: missing", where, *where ? "." : "", names[m]);
    return 0;
}

static int pj_members(pj_t *j, int obj, const char *where, const char *const *names, int count, int *value)
{
    return pj_members_of(j, obj, where, names, count, count, value);
}

/* What the value at i is, for "must be X, got Y" (numbers are shown as written, up to 24 bytes). */
static int pj_got(pj_t *j, int i, const char *key, const char *want)
{
    const jsmntok_t *t = &j->t[i];
    char shown[32];
    if (t->type == JSMN_OBJECT)
        return pj_fail(j, "%s: must be %s, got an object of %d keys", key, want, t->size);
    if (t->type == JSMN_ARRAY)
        return pj_fail(j, "%s: must be %s, got an array of %d", key, want, t->size);
    if (t->type == JSMN_STRING)
        return pj_fail(j, "%s: must be %s, got \"%s\"", key, want, pj_show_key(j, t, shown));
    return pj_fail(j, "%s: must be %s, got %s", key, want, pj_show_key(j, t, shown));
}

static int pj_is_number(const pj_t *j, int i)
{
    char c = j->s[j->t[i].start];
    return j->t[i].type == JSMN_PRIMITIVE && (c == '-' || pj_digit(c));
}

/* beyond a float build's range a value becomes inf, which fc_controller_check_params names,
 * instead of the undefined behaviour of an out-of-range conversion */
static fc_real_t pj_real(double x)
{
#ifdef FC_USE_FLOAT
    if (fabs(x) > FLT_MAX)
        return x > 0 ? INFINITY : -INFINITY;
#endif
    return (fc_real_t)x;
}

static int pj_number(pj_t *j, int i, const char *key, fc_real_t *out)
{
    double x;
    if (!pj_is_number(j, i))
        return pj_got(j, i, key, "a number");
    if (pj_to_double(j, &j->t[i], &x))
        return -1;
    *out = pj_real(x);
    return 0;
}

/* A number, or null for `none` (an infinity JSON cannot write). */
static int pj_number_or_null(pj_t *j, int i, const char *key, fc_real_t none, fc_real_t *out)
{
    const jsmntok_t *t = &j->t[i];
    if (t->type == JSMN_PRIMITIVE && t->end - t->start == 4 && memcmp(j->s + t->start, "null", 4) == 0) {
        *out = none;
        return 0;
    }
    if (!pj_is_number(j, i))
        return pj_got(j, i, key, "a number or null");
    return pj_number(j, i, key, out);
}

/* An integer in [lo, hi]; written as a number of any form (5, 5.0, 5e0), never truncated. */
static int pj_count(pj_t *j, int i, const char *key, int lo, int hi, int32_t *out)
{
    double x;
    if (!pj_is_number(j, i))
        return pj_got(j, i, key, "an integer");
    if (pj_to_double(j, &j->t[i], &x))
        return -1;
    if (x != floor(x))
        return pj_fail(j, "%s: must be an integer, got %.*s", key,
                       j->t[i].end - j->t[i].start > 24 ? 24 : j->t[i].end - j->t[i].start, j->s + j->t[i].start);
    if (x < lo || x > hi)
        return pj_fail(j, "%s: must be within [%d, %d], got %.17g", key, lo, hi, x);
    *out = (int32_t)x; /* in range, so exact */
    return 0;
}

/* An array of lo..hi values; returns its first element's token in *first. */
static int pj_array(pj_t *j, int i, const char *key, int lo, int hi, int *count, int *first)
{
    if (j->t[i].type != JSMN_ARRAY)
        return pj_got(j, i, key, "an array");
    *count = j->t[i].size;
    *first = i + 1;
    if (*count < lo || *count > hi) {
        if (lo == hi)
            return pj_fail(j, "%s: must have %d values, got %d", key, lo, *count);
        return pj_fail(j, "%s: must have %d to %d values, got %d", key, lo, hi, *count);
    }
    return 0;
}

/* A row of numbers into out[]; `n` is its length as the counts give it (-1 = any within the schema). */
static int pj_row(pj_t *j, int i, const char *key, int lo, int hi, int *count, fc_real_t *out)
{
    int k, e;
    char item[PJ_KEY];
    if (pj_array(j, i, key, lo, hi, count, &e))
        return -1;
    for (k = 0; k < *count; ++k, e = pj_skip(j, e)) {
        snprintf(item, sizeof item, "%s[%d]", key, k);
        if (pj_number(j, e, item, &out[k]))
            return -1;
    }
    return 0;
}

static int pj_nni(pj_t *j, int obj, fc_nfc_params_t *p, int *rows)
{
    static const char *const names[] = {"hidden", "use_bias", "v", "b", "w", "bo"};
    int at[6], k, e, n, len;
    char key[PJ_KEY];
    if (j->t[obj].type != JSMN_OBJECT)
        return pj_got(j, obj, "nni", "an object");
    if (pj_members(j, obj, "nni", names, 6, at) || pj_count(j, at[0], "nni.hidden", 1, FC_NNI_MAX_HIDDEN, &p->hidden))
        return -1;
    if (j->t[at[1]].type != JSMN_PRIMITIVE || (j->s[j->t[at[1]].start] != 't' && j->s[j->t[at[1]].start] != 'f'))
        return pj_got(j, at[1], "nni.use_bias", "true or false");
    p->use_bias = j->s[j->t[at[1]].start] == 't';
    if (pj_array(j, at[2], "nni.v", 1, FC_NNI_MAX_HIDDEN, &rows[0], &e))
        return -1;
    for (k = 0; k < rows[0]; ++k, e = pj_skip(j, e)) {
        snprintf(key, sizeof key, "nni.v[%d]", k);
        if (pj_row(j, e, key, FC_NNI_INPUTS, FC_NNI_INPUTS, &len, p->nni_v[k]))
            return -1;
    }
    if (pj_row(j, at[3], "nni.b", 1, FC_NNI_MAX_HIDDEN, &rows[1], p->nni_b) ||
        pj_row(j, at[4], "nni.w", 1, FC_NNI_MAX_HIDDEN, &rows[2], p->nni_w) ||
        pj_number(j, at[5], "nni.bo", &p->nni_bo))
        return -1;
    for (n = 0; n < 3; ++n)
        if (rows[n] != p->hidden)
            return pj_fail(j, "nni.%s: must have %d rows (nni.hidden), got %d", names[2 + n], (int)p->hidden, rows[n]);
    return 0;
}

static int pj_nfn(pj_t *j, int obj, fc_nfc_params_t *p)
{
    static const char *const names[] = {"terms", "centres", "widths", "weights"};
    int at[4], i, k, e, n, len, rules = 1, lens[2][FC_NFN_INPUTS];
    char key[PJ_KEY];
    if (j->t[obj].type != JSMN_OBJECT)
        return pj_got(j, obj, "nfn", "an object");
    if (pj_members(j, obj, "nfn", names, 4, at) ||
        pj_array(j, at[0], "nfn.terms", FC_NFN_INPUTS, FC_NFN_INPUTS, &n, &e))
        return -1;
    for (i = 0; i < FC_NFN_INPUTS; ++i, e = pj_skip(j, e)) {
        snprintf(key, sizeof key, "nfn.terms[%d]", i);
        if (pj_count(j, e, key, 1, FC_NFN_MAX_TERMS, &p->terms[i]))
            return -1;
        rules *= p->terms[i];
    }
    for (k = 0; k < 2; ++k) {
        fc_real_t(*rows)[FC_NFN_MAX_TERMS] = k ? p->width : p->centre;
        if (pj_array(j, at[1 + k], k ? "nfn.widths" : "nfn.centres", FC_NFN_INPUTS, FC_NFN_INPUTS, &n, &e))
            return -1;
        for (i = 0; i < FC_NFN_INPUTS; ++i, e = pj_skip(j, e)) {
            snprintf(key, sizeof key, "nfn.%s[%d]", names[1 + k], i);
            if (pj_row(j, e, key, 1, FC_NFN_MAX_TERMS, &lens[k][i], rows[i]))
                return -1;
        }
    }
    if (pj_row(j, at[3], "nfn.weights", 1, FC_NFN_MAX_RULES, &len, p->weight))
        return -1;
    for (k = 0; k < 2; ++k)
        for (i = 0; i < FC_NFN_INPUTS; ++i)
            if (lens[k][i] != p->terms[i])
                return pj_fail(j, "nfn.%s[%d]: must have %d values (nfn.terms[%d]), got %d", names[1 + k], i,
                               (int)p->terms[i], i, lens[k][i]);
    if (len != rules)
        return pj_fail(j, "nfn.weights: must have %d values (the product of nfn.terms), got %d", rules, len);
    return 0;
}

static int pj_commissioning(pj_t *j, int obj, fc_nfc_params_t *p)
{
    /* latency and lag last and optional: files written before them paced nothing and led nothing (0) */
    static const char *const names[] = {"plant_gain",        "pi_kp",   "pi_ki",   "jacobian_floor",
                                        "max_velocity_step", "viscous", "latency", "lag"};
    int at[8];
    if (j->t[obj].type != JSMN_OBJECT)
        return pj_got(j, obj, "commissioning", "an object");
    if (pj_members_of(j, obj, "commissioning", names, 8, 6, at) ||
        pj_number(j, at[0], "commissioning.plant_gain", &p->plant_gain) ||
        pj_number(j, at[1], "commissioning.pi_kp", &p->pi_kp) ||
        pj_number(j, at[2], "commissioning.pi_ki", &p->pi_ki) ||
        pj_number_or_null(j, at[3], "commissioning.jacobian_floor", -INFINITY, &p->jacobian_floor) ||
        pj_number_or_null(j, at[4], "commissioning.max_velocity_step", INFINITY, &p->max_velocity_step) ||
        pj_number(j, at[5], "commissioning.viscous", &p->viscous) ||
        (at[6] >= 0 && pj_number(j, at[6], "commissioning.latency", &p->latency)) ||
        (at[7] >= 0 && pj_number(j, at[7], "commissioning.lag", &p->lag)))
        return -1;
    p->has_commissioning = 1;
    return 0;
}

int fc_rt_params_parse(const char *text, size_t len, fc_nfc_params_t *params, char *error, size_t error_size)
{
    static const char *const names[] = {"format", "nni", "nfn", "commissioning"};
    jsmntok_t tokens[PJ_MAX_TOKENS];
    pj_t j;
    int at[4], rows[3], v2;
    char shown[32];
    memset(&j, 0, sizeof j);
    memset(params, 0, sizeof *params);
    j.s = text;
    j.len = len;
    j.error = error;
    j.error_size = error_size;
    if (len > FC_RT_PARAMS_MAX_BYTES)
        return pj_fail(&j, "larger than %d bytes, not a parameter file", FC_RT_PARAMS_MAX_BYTES);
    if (pj_bytes(&j) || pj_json(&j, tokens))
        return -1;
    if (tokens[0].type != JSMN_OBJECT)
        return pj_got(&j, 0, "the file", "an object");
    if (pj_members_of(&j, 0, "", names, 4, 3, at))
        return -1;
    v2 = tokens[at[0]].type == JSMN_STRING && pj_is(&j, &tokens[at[0]], PJ_FORMAT);
    if (!v2 && (tokens[at[0]].type != JSMN_STRING || !pj_is(&j, &tokens[at[0]], PJ_FORMAT_1))) {
        if (tokens[at[0]].type == JSMN_STRING)
            return pj_fail(&j, "format: must be \"%s\" or \"%s\", got \"%s\"", PJ_FORMAT, PJ_FORMAT_1,
                           pj_show_key(&j, &tokens[at[0]], shown));
        return pj_got(&j, at[0], "format", "\"" PJ_FORMAT "\" or \"" PJ_FORMAT_1 "\"");
    }
    if (v2 && at[3] < 0)
        return pj_fail(&j, "commissioning: missing (format %s)", PJ_FORMAT);
    if (!v2 && at[3] >= 0)
        return pj_fail(&j, "commissioning: not a field of the format %s", PJ_FORMAT_1);
    if (pj_nni(&j, at[1], params, rows) || pj_nfn(&j, at[2], params) || (v2 && pj_commissioning(&j, at[3], params))) {
        memset(params, 0, sizeof *params);
        return -1;
    }
    return 0;
}

/* ---- files ---- */

int fc_rt_params_read(const char *path, fc_nfc_params_t *params, char *error, size_t error_size)
{
    struct stat st;
    char *text;
    size_t n = 0;
    int fd, rc;
    pj_t j;
    memset(&j, 0, sizeof j);
    j.error = error;
    j.error_size = error_size;
    memset(params, 0, sizeof *params);
    /* non-blocking, so that a FIFO does not hang before fstat refuses it */
    fd = open(path, O_RDONLY | O_NONBLOCK | O_CLOEXEC);
    if (fd < 0)
        return pj_fail(&j, "cannot open: %s", strerror(errno));
    if (fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
        close(fd);
        return pj_fail(&j, "not a regular file");
    }
    if (st.st_size > FC_RT_PARAMS_MAX_BYTES) {
        close(fd);
        return pj_fail(&j, "larger than %d bytes, not a parameter file", FC_RT_PARAMS_MAX_BYTES);
    }
    text = malloc(FC_RT_PARAMS_MAX_BYTES + 1);
    if (!text) {
        close(fd);
        return pj_fail(&j, "out of memory");
    }
    while (n <= FC_RT_PARAMS_MAX_BYTES) { /* the file may grow after fstat: read one byte more than allowed */
        ssize_t got = read(fd, text + n, FC_RT_PARAMS_MAX_BYTES + 1 - n);
        if (got < 0 && errno == EINTR)
            continue;
        if (got < 0) {
            rc = pj_fail(&j, "cannot read: %s", strerror(errno));
            close(fd);
            free(text);
            return rc;
        }
        if (got == 0)
            break;
        n += (size_t)got;
    }
    close(fd);
    rc = fc_rt_params_parse(text, n, params, error, error_size);
    free(text);
    return rc;
}

/* The shortest %g that reads back as x (what Python's repr writes). */
static void pj_shortest(double x, char out[32])
{
    int digits;
    if (x == floor(x) && fabs(x) < 1e15) { /* 100, not 1e+02 */
        snprintf(out, 32, "%.0f", x);
        return;
    }
    for (digits = 1; digits < 17; ++digits) {
        snprintf(out, 32, "%.*g", digits, x);
        if (strtod(out, NULL) == x)
            return;
    }
    snprintf(out, 32, "%.17g", x);
}

int fc_rt_params_load(const char *path, fc_controller_t *ctrl, char *error, size_t error_size)
{
    fc_nfc_params_t p;
    if (fc_rt_params_read(path, &p, error, error_size) != 0)
        return -1;
    return fc_rt_params_apply(ctrl, &p, error, error_size);
}

int fc_rt_params_apply(fc_controller_t *ctrl, const fc_nfc_params_t *params, char *error, size_t error_size)
{
    fc_params_fault_t f;
    fc_status_t st;
    char key[PJ_KEY], value[32], low[32], high[32];
    st = fc_controller_check_params(ctrl, params, &f);
    if (st == FC_OK)
        return fc_controller_set_params(ctrl, params) == FC_OK ? 0 : -1;
    if (st != FC_ERR_PARAMS || !f.field) {
        snprintf(error, error_size, "the controller takes no parameters: %s", fc_status_name(st));
        return -1;
    }
    snprintf(key, sizeof key, "%s", f.field);
    if (f.index[0] >= 0)
        snprintf(key + strlen(key), sizeof key - strlen(key), "[%d]", (int)f.index[0]);
    if (f.index[1] >= 0)
        snprintf(key + strlen(key), sizeof key - strlen(key), "[%d]", (int)f.index[1]);
    pj_shortest((double)f.value, value);
    pj_shortest((double)f.low, low);
    pj_shortest((double)f.high, high);
    if (f.kind == FC_PARAMS_MISMATCH && strcmp(f.field, "nni.use_bias") == 0)
        snprintf(error, error_size, "%s: must be %s as the controller is configured, got %s", key,
                 f.low != 0 ? "true" : "false", f.value != 0 ? "true" : "false");
    else if (f.kind == FC_PARAMS_MISMATCH)
        snprintf(error, error_size, "%s: must be %s as the controller is configured, got %s", key, low, value);
    else if (f.kind == FC_PARAMS_NONFINITE && strcmp(f.field, "commissioning.jacobian_floor") == 0)
        snprintf(error, error_size, "%s: must be finite in the core's precision or null (no floor), got %s", key,
                 value);
    else if (f.kind == FC_PARAMS_NONFINITE && strcmp(f.field, "commissioning.max_velocity_step") == 0)
        snprintf(error, error_size, "%s: must be finite in the core's precision or null (no bound), got %s", key,
                 value);
    else if (f.kind == FC_PARAMS_NONFINITE)
        snprintf(error, error_size, "%s: must be finite in the core's precision, got %s", key, value);
    else if (f.kind == FC_PARAMS_NOT_POSITIVE)
        snprintf(error, error_size, "%s: must be > 0 or null (no bound), got %s", key, value);
    else if (strcmp(f.field, "commissioning.jacobian_floor") == 0)
        snprintf(error, error_size, "%s: must be <= %s, the controller's jacobian_max, or null (no floor), got %s", key,
                 high, value);
    else if (strcmp(f.field, "commissioning.viscous") == 0)
        snprintf(error, error_size, "%s: must be within [%s, %s], the controller's viscous_limit, got %s", key, low,
                 high, value);
    else if (strcmp(f.field, "commissioning.latency") == 0)
        snprintf(error, error_size, "%s: must be >= %s, a response latency [s], got %s", key, low, value);
    else if (strcmp(f.field, "commissioning.lag") == 0)
        snprintf(error, error_size, "%s: must be >= %s, an actuator lag [s], got %s", key, low, value);
    else if (strncmp(f.field, "commissioning.", 14) == 0)
        snprintf(error, error_size, "%s: must be >= %s, as the PI's gains, got %s", key, low, value);
    else if (f.low == 0 && f.high == 0)
        snprintf(error, error_size, "%s: must be 0 without nni.use_bias, got %s", key, value);
    else if (isinf(f.high))
        snprintf(error, error_size, "%s: must be >= %s, the controller's width floor, got %s", key, low, value);
    else
        snprintf(error, error_size, "%s: must be within [%s, %s], the controller's projection limit, got %s", key, low,
                 high, value);
    return -1;
}

/* ---- writing ---- */

typedef struct {
    char *s;
    size_t n, size;
    int full;
} pj_out_t;

static void pj_put(pj_out_t *o, const char *fmt, ...)
{
    va_list ap;
    int k;
    if (o->full)
        return;
    va_start(ap, fmt);
    k = vsnprintf(o->s + o->n, o->size - o->n, fmt, ap);
    va_end(ap);
    if (k < 0 || (size_t)k >= o->size - o->n)
        o->full = 1;
    else
        o->n += (size_t)k;
}

static void pj_put_row(pj_out_t *o, const fc_real_t *x, int n)
{
    char buf[32];
    int i;
    pj_put(o, "[");
    for (i = 0; i < n; ++i) {
        pj_shortest((double)x[i], buf);
        pj_put(o, "%s%s", i ? ", " : "", buf);
    }
    pj_put(o, "]");
}

static int pj_finite_rows(const fc_real_t *x, int n)
{
    int i;
    for (i = 0; i < n; ++i)
        if (!isfinite(x[i]))
            return 0;
    return 1;
}

long fc_rt_params_format(const fc_nfc_params_t *p, char *text, size_t size, char *error, size_t error_size)
{
    pj_out_t o;
    char bo[32];
    int m, i, rules = 1, ok = 1;
    pj_t j;
    memset(&j, 0, sizeof j);
    j.error = error;
    j.error_size = error_size;
    if (p->hidden < 1 || p->hidden > FC_NNI_MAX_HIDDEN)
        return pj_fail(&j, "nni.hidden: must be within [1, %d], got %d; nothing written", FC_NNI_MAX_HIDDEN,
                       (int)p->hidden);
    for (i = 0; i < FC_NFN_INPUTS; ++i) {
        if (p->terms[i] < 1 || p->terms[i] > FC_NFN_MAX_TERMS)
            return pj_fail(&j, "nfn.terms[%d]: must be within [1, %d], got %d; nothing written", i, FC_NFN_MAX_TERMS,
                           (int)p->terms[i]);
        rules *= p->terms[i];
        ok = ok && pj_finite_rows(p->centre[i], p->terms[i]) && pj_finite_rows(p->width[i], p->terms[i]);
    }
    for (m = 0; m < p->hidden; ++m)
        ok = ok && pj_finite_rows(p->nni_v[m], FC_NNI_INPUTS);
    ok = ok && pj_finite_rows(p->nni_b, p->hidden) && pj_finite_rows(p->nni_w, p->hidden) &&
         pj_finite_rows(&p->nni_bo, 1) && pj_finite_rows(p->weight, rules);
    if (p->has_commissioning) /* the floor's -inf and the bound's +inf are written as null */
        ok = ok && isfinite(p->plant_gain) && isfinite(p->pi_kp) && isfinite(p->pi_ki) && isfinite(p->viscous) &&
             isfinite(p->latency) && isfinite(p->lag) &&
             (isfinite(p->jacobian_floor) || p->jacobian_floor == -INFINITY) &&
             (isfinite(p->max_velocity_step) || p->max_velocity_step == INFINITY);
    if (!ok)
        return pj_fail(&j, "a parameter is not finite; nothing written");
    o.s = text;
    o.n = 0;
    o.size = size;
    o.full = size == 0;
    pj_put(&o, "{\n \"format\": \"%s\",\n \"nni\": {\n  \"hidden\": %d,\n  \"use_bias\": %s,\n  \"v\": [",
           p->has_commissioning ? PJ_FORMAT : PJ_FORMAT_1, (int)p->hidden, p->use_bias ? "true" : "false");
    for (m = 0; m < p->hidden; ++m) {
        pj_put(&o, m ? ", " : "");
        pj_put_row(&o, p->nni_v[m], FC_NNI_INPUTS);
    }
    pj_put(&o, "],\n  \"b\": ");
    pj_put_row(&o, p->nni_b, p->hidden);
    pj_put(&o, ",\n  \"w\": ");
    pj_put_row(&o, p->nni_w, p->hidden);
    pj_shortest((double)p->nni_bo, bo);
    pj_put(&o, ",\n  \"bo\": %s\n },\n \"nfn\": {\n  \"terms\": [%d, %d, %d],\n  \"centres\": [", bo, (int)p->terms[0],
           (int)p->terms[1], (int)p->terms[2]);
    for (i = 0; i < FC_NFN_INPUTS; ++i) {
        pj_put(&o, i ? ", " : "");
        pj_put_row(&o, p->centre[i], p->terms[i]);
    }
    pj_put(&o, "],\n  \"widths\": [");
    for (i = 0; i < FC_NFN_INPUTS; ++i) {
        pj_put(&o, i ? ", " : "");
        pj_put_row(&o, p->width[i], p->terms[i]);
    }
    pj_put(&o, "],\n  \"weights\": ");
    pj_put_row(&o, p->weight, rules);
    pj_put(&o, "\n }");
    if (p->has_commissioning) {
        char x[8][32];
        pj_shortest((double)p->plant_gain, x[0]);
        pj_shortest((double)p->pi_kp, x[1]);
        pj_shortest((double)p->pi_ki, x[2]);
        pj_shortest((double)p->jacobian_floor, x[3]);
        pj_shortest((double)p->max_velocity_step, x[4]);
        pj_shortest((double)p->viscous, x[5]);
        pj_shortest((double)p->latency, x[6]);
        pj_shortest((double)p->lag, x[7]);
        pj_put(&o,
               ",\n \"commissioning\": {\n  \"plant_gain\": %s,\n  \"pi_kp\": %s,\n  \"pi_ki\": %s,\n"
               "  \"jacobian_floor\": %s,\n  \"max_velocity_step\": %s,\n  \"viscous\": %s,\n  \"latency\": %s,\n"
               "  \"lag\": %s\n }",
               x[0], x[1], x[2], isfinite(p->jacobian_floor) ? x[3] : "null",
               isfinite(p->max_velocity_step) ? x[4] : "null", x[5], x[6], x[7]);
    }
    pj_put(&o, "\n}\n");
    if (o.full)
        return pj_fail(&j, "longer than %lu bytes; nothing written", (unsigned long)size);
    return (long)o.n;
}

int fc_rt_params_write(const char *path, const fc_nfc_params_t *p, char *error, size_t error_size)
{
    char *tmp, *text;
    long n;
    size_t done = 0;
    int fd, ok;
    mode_t mask;
    pj_t j;
    memset(&j, 0, sizeof j);
    j.error = error;
    j.error_size = error_size;
    text = malloc(FC_RT_PARAMS_TEXT_MAX);
    tmp = malloc(strlen(path) + 8);
    if (!text || !tmp) {
        free(text);
        free(tmp);
        return pj_fail(&j, "out of memory");
    }
    n = fc_rt_params_format(p, text, FC_RT_PARAMS_TEXT_MAX, error, error_size);
    if (n < 0) {
        free(text);
        free(tmp);
        return -1;
    }
    sprintf(tmp, "%s.XXXXXX", path);
    fd = mkstemp(tmp);
    if (fd < 0) {
        pj_fail(&j, "cannot create a file beside it: %s", strerror(errno));
        free(text);
        free(tmp);
        return -1;
    }
    while (done < (size_t)n) {
        ssize_t k = write(fd, text + done, (size_t)n - done);
        if (k < 0 && errno == EINTR)
            continue;
        if (k <= 0)
            break;
        done += (size_t)k;
    }
    mask = umask(0); /* mkstemp makes 0600; the file gets the usual permissions, as Python's writer does */
    umask(mask);
    ok = done == (size_t)n && fchmod(fd, 0666 & ~mask) == 0;
    ok = close(fd) == 0 && ok && rename(tmp, path) == 0;
    if (!ok) {
        pj_fail(&j, "write failed: %s", strerror(errno));
        unlink(tmp);
    }
    free(text);
    free(tmp);
    return ok ? 0 : -1;
}
