/**
 * @file params_json.h
 * @brief Reads and writes the neuro-fuzzy parameter file of the Python package
 *        (format "fricomp-neurofuzzy-params/1", written by `_params_to_dict` in
 *        src/fricomp/system.py through `Simulation.save_params` and
 *        `ControllerRuntime.save_params`), so parameters trained in Python or on
 *        the motor move between the two without conversion.
 *
 * The reader is purpose-written, not a general JSON library: it accepts any
 * valid JSON text whose structure is that format (keys in any order, any white
 * space, unknown keys ignored) and rejects everything else with a message that
 * names the offending field. Called outside the timed loop only.
 */
#ifndef FC_RT_PARAMS_JSON_H
#define FC_RT_PARAMS_JSON_H

#include <stddef.h>

#include "fricomp.h"

/**
 * Reads `path` into `params`.
 * @param error  receives a one-line reason on failure (may be NULL)
 * @return 0 on success, -1 on failure
 */
int fc_rt_params_read(const char *path, fc_nfc_params_t *params, char *error, size_t error_size);

/**
 * Writes `params` to `path` in the same format (floats with 17 significant
 * digits, so they round-trip exactly). Refuses non-finite values.
 * @return 0 on success, -1 on failure (reason in `error`)
 */
int fc_rt_params_write(const char *path, const fc_nfc_params_t *params, char *error, size_t error_size);

#endif
