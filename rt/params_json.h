/**
 * @file params_json.h
 * @brief Reads and writes the neuro-fuzzy parameter file, format
 *        "fricomp-neurofuzzy-params/2" (schema: src/fricomp/schemas/params.schema.json),
 *        which Python writes with `save_params` and reads with `load_params`
 *        (src/fricomp/params.py), so parameters trained in Python or on the motor move
 *        between the two without conversion.
 *
 * Format /2 adds the section "commissioning" (fc_nfc_params_t.has_commissioning: the plant
 * gain, the PI gains, the Jacobian floor and the plausibility bound commissioning left) to
 * the weights of /1. A /1 file is still read (has_commissioning = 0: loading it keeps those
 * values of the controller it is loaded into); a set without the section is written as /1,
 * one with it as /2 (fc_controller_get_params always gives it).
 *
 * The reader accepts exactly the files the Python reader accepts (tests/test_params_file.py
 * checks both on mutated files): one RFC 8259 JSON object in UTF-8, keys in any order and
 * any white space, no unknown or repeated keys, numbers only where numbers belong, rows of
 * the sizes the counts give. Everything else is refused with one line that names the JSON
 * path and the value. The text is split into tokens by jsmn (rt/third_party/jsmn). No static
 * state: the functions are reentrant. Called outside the timed loop only (the read allocates).
 */
#ifndef FC_RT_PARAMS_JSON_H
#define FC_RT_PARAMS_JSON_H

#include <stddef.h>

#include "fricomp.h"

/** Largest file read, in bytes: x-fricomp-max-bytes of the schema. */
#define FC_RT_PARAMS_MAX_BYTES 262144

/**
 * Parses the `len` bytes at `text` (need not end in a NUL) into `params`.
 * @param error  receives a one-line reason on failure (may be NULL)
 * @return 0 on success, -1 on failure
 */
int fc_rt_params_parse(const char *text, size_t len, fc_nfc_params_t *params, char *error, size_t error_size);

/** fc_rt_params_parse of a regular file of at most FC_RT_PARAMS_MAX_BYTES bytes. */
int fc_rt_params_read(const char *path, fc_nfc_params_t *params, char *error, size_t error_size);

/**
 * Reads `path` and loads it into `ctrl` when fc_controller_check_params accepts it (sizes
 * of the configuration, values within its projection limits); a refusal names the value
 * and changes nothing.
 * @return 0 on success, -1 on failure (reason in `error`)
 */
int fc_rt_params_load(const char *path, fc_controller_t *ctrl, char *error, size_t error_size);

/** The load of fc_rt_params_load for a set already read (and perhaps edited): checked, refused
 *  in one line naming the value, else loaded. @return 0 on success, -1 on failure */
int fc_rt_params_apply(fc_controller_t *ctrl, const fc_nfc_params_t *params, char *error, size_t error_size);

/** Longest text fc_rt_params_format writes (the largest network, every number at full length). */
#define FC_RT_PARAMS_TEXT_MAX 16384

/**
 * Formats `params` as the file's text (shortest decimals that read back exactly) into
 * `text`, NUL-terminated. Refuses non-finite values and sizes beyond the capacities.
 * @return the length, or -1 (reason in `error`)
 */
long fc_rt_params_format(const fc_nfc_params_t *params, char *text, size_t size, char *error, size_t error_size);

/**
 * Writes `params` to `path` in the same format (shortest decimals that read back exactly),
 * atomically: a temporary file beside it, renamed onto it. Refuses non-finite values.
 * @return 0 on success, -1 on failure (reason in `error`)
 */
int fc_rt_params_write(const char *path, const fc_nfc_params_t *params, char *error, size_t error_size);

#endif
