/**
 * @file fc_types.h
 * @brief Precision switch, status codes and compile-time sizes shared by the
 *        whole fricomp core.
 *
 * The core uses no heap, no I/O and no clock; every array lives inside a struct
 * and its size is fixed here, so a firmware build knows its RAM at link time.
 * Build with `-DFC_USE_FLOAT` to make every real number a `float` (for an MCU
 * with a single-precision FPU); the default is `double`.
 */
#ifndef FC_TYPES_H
#define FC_TYPES_H

#ifndef FC_CDEF
#include <stddef.h>
#include <stdint.h>
#endif

#ifdef __cplusplus
extern "C" {
#endif

#ifdef FC_USE_FLOAT
typedef float fc_real_t;
#else
typedef double fc_real_t;
#endif

/** Status codes returned by every init/setter (CMSIS style: OK = 0, errors < 0). */
typedef enum {
    FC_OK = 0,
    FC_ERR_NULL = -1,           /**< a required pointer is NULL */
    FC_ERR_NONFINITE = -2,      /**< a configuration value is NaN or infinite */
    FC_ERR_PERIOD = -3,         /**< control period <= 0 */
    FC_ERR_INERTIA = -4,        /**< J <= 0 */
    FC_ERR_DAMPING = -5,        /**< B < 0 */
    FC_ERR_SUBSTEPS = -6,       /**< sub-step count outside [1, FC_MAX_SUBSTEPS] */
    FC_ERR_FRICTION_MODEL = -7, /**< unknown friction model */
    FC_ERR_FRICTION_PARAM = -8, /**< friction parameter out of range */
    FC_ERR_TABLE = -9,          /**< friction table: size or ordering invalid */
    FC_ERR_SENSOR = -10,        /**< sensor configuration invalid */
    FC_ERR_LIMIT = -11,         /**< a limit (torque, weight, sigma floor) <= 0 */
    FC_ERR_GAIN = -12,          /**< a controller gain negative */
    FC_ERR_CONTROLLER = -13,    /**< unknown controller kind */
    FC_ERR_SIZE = -14,          /**< a network size outside the compiled maximum */
    FC_ERR_RATE = -15,          /**< a learning rate negative */
    FC_ERR_PARAMS = -16,        /**< imported parameters invalid (fc_controller_check_params names the value) */
    FC_ERR_ACTUATOR = -17,      /**< plant actuator invalid: torque lag < 0, delay outside [0, FC_MAX_DELAY], armature
                                   parameter out of range */
    FC_ERR_STIFF = -18 /**< plant too stiff for FC_MAX_SUBSTEPS RK4 sub-steps at this period (fc_plant_check_period) */
} fc_status_t;

/** Sticky fault flags of a controller (bit mask, read with a getter). */
enum {
    FC_FAULT_NONE = 0,
    FC_FAULT_NONFINITE_INPUT = 1, /**< reference or measurement was NaN/Inf */
    FC_FAULT_NONFINITE_STATE = 2, /**< a learned parameter became NaN/Inf: learning stopped, PI output used */
    FC_FAULT_SATURATED = 4,       /**< the torque command hit the limit at least once */
    FC_FAULT_IDENTIFICATION =
        8, /**< self-commissioning failed its checks: PI only (reason: fc_controller_commission_reason) */
    FC_FAULT_IMPLAUSIBLE_ACCELERATION =
        16,                             /**< a measurement changed faster than the torque limit allows: not learned */
    FC_FAULT_IMPLAUSIBLE_VELOCITY = 32, /**< a measurement beyond the plausible speed: not learned */
    FC_FAULT_FROZEN_MEASUREMENT =
        64, /**< the reading stayed at one non-zero value while the torque moved: not learned */
    FC_FAULT_SIGN_INCONSISTENT =
        128, /**< the speed persistently opposed a large torque against the identified gain: not learned */
    FC_FAULT_NO_FEEDFORWARD =
        256 /**< an FC_CONTROLLER_ORACLE was stepped without its feed-forward T2: refused, 0 N·m commanded */
};

/** Sticky fault flags of a plant (bit mask, fc_plant_t.faults): the simulation diverged.
 *  A faulted plant holds its last finite state until fc_plant_reset. */
enum {
    FC_PLANT_FAULT_NONE = 0,
    FC_PLANT_FAULT_NONFINITE = 1, /**< the state (velocity, current) became NaN or infinite */
    FC_PLANT_FAULT_RUNAWAY = 2    /**< |w| exceeded FC_MAX_SPEED rad/s: a runaway, not a motor */
};

/** The plant state that diverged first (fc_plant_t.fault_signal). */
enum {
    FC_PLANT_SIGNAL_NONE = 0,
    FC_PLANT_SIGNAL_VELOCITY = 1,
    FC_PLANT_SIGNAL_POSITION = 2,
    FC_PLANT_SIGNAL_BRISTLE = 3, /**< LuGre/Dahl state z */
    FC_PLANT_SIGNAL_CURRENT = 4  /**< armature current */
};

/* ---- compile-time capacities (raise them here for bigger networks) ---- */
#define FC_MAX_SUBSTEPS 1000 /**< plant integration sub-steps per control period */
#define FC_MAX_DELAY 8       /**< plant transport delay, control periods */
#define FC_MAX_SPEED 100000  /**< |w| [rad/s] beyond which the plant is declared a runaway (~955 000 rpm) */
/** encoder counts/rev (2^32): the count of 2^31 revolutions still fits int64 */
#define FC_MAX_COUNTS_PER_REV 4294967296
#define FC_TABLE_MAX 32      /**< points of a tabulated friction curve */
#define FC_NNI_INPUTS 4      /**< [T(k-1), T(k-2), w(k-1), w(k-2)] */
#define FC_NNI_MAX_HIDDEN 16 /**< hidden units of the identifier */
#define FC_NFN_INPUTS 3      /**< [e, integral of e, sgn(w)] */
#define FC_NFN_MAX_TERMS 5   /**< membership terms per input */
#define FC_NFN_MAX_RULES 125 /**< FC_NFN_MAX_TERMS ^ FC_NFN_INPUTS */

/* ---- validator reports ----
 * Every configuration struct has a validator, fc_<x>_validate(cfg, &field), called by its *_init.
 * On an error, field (if not NULL) is set to a string literal naming the rejected member as in
 * that struct ("positive.breakaway", "nfn.terms"; NULL for FC_ERR_NULL and FC_OK). Arrays are
 * named without an index. Each name is written once, as the member's path in fc_sim_config_t;
 * these prefixes say where each struct sits there, and the validator of a struct reports the
 * tail of that literal past its own prefix (so fc_sim_validate reports
 * "controller.neurofuzzy.nfn.terms" and fc_nfn_validate "terms", the same bytes).
 * fc_field_rule(field) gives the requirement the member failed, e.g. "must be > 0".
 * Build with -DFC_NO_FIELD_TEXT on a target that prints nothing: the statuses stay, the names
 * and rules (on a Cortex-M4F about 16 kB of flash for the whole core, 11.7 kB of a controller-only
 * firmware, docs/firmware.md) go, and every field (and its rule) is reported as "". */
#define FC_PATH_SIM ""
#define FC_PATH_PLANT "plant."
#define FC_PATH_FRICTION "plant.friction."
#define FC_PATH_ARMATURE "plant.armature."
#define FC_PATH_SENSOR "sensor."
#define FC_PATH_CONTROLLER "controller."
#define FC_PATH_PI "controller.pi."
#define FC_PATH_NFC "controller.neurofuzzy."
#define FC_PATH_NFN "controller.neurofuzzy.nfn."
#define FC_PATH_NNI "controller.neurofuzzy.nni."
#define FC_PATH_COMMISSION "controller.neurofuzzy.commission."
#define FC_PATH_PLAUSIBILITY "controller.neurofuzzy.plausibility."
#define FC_PATH_BASELINE "controller.baseline."

/** Returns 1 when x is neither NaN nor infinite (C99 isfinite without <math.h> in headers). */
int fc_is_finite(fc_real_t x);

/** Returns the status code's name, e.g. "FC_ERR_INERTIA". */
const char *fc_status_name(fc_status_t status);

/** The requirement a validator's reported field failed ("must be > 0"); NULL for a NULL field. */
const char *fc_field_rule(const char *field);

/** sizeof(fc_real_t): 4 in a float build, 8 in a double build. */
int fc_real_size(void);

#ifdef __cplusplus
}
#endif

#endif /* FC_TYPES_H */
