/**
 * @file fc_friction.h
 * @brief Friction models: the torque T_f of eq. (1) of the paper.
 *
 * Sign convention: T_f opposes motion, J dw/dt = -B w + T - T_f - T_d.
 * Every parameter is in SI units of the motor axis: torques [N·m], velocities
 * [rad/s]. The plant's own viscous coefficient B is separate; the per-side
 * `viscous` term below adds to it.
 *
 * Static models (COULOMB, STRIBECK, ASYMMETRIC, TABLE) have true stiction: at
 * w = 0 the friction is set-valued and balances the net applied torque
 * u = T - T_d as long as -F_s^- <= u <= F_s^+ (the breakaway levels); the
 * plant integrator (fc_plant.c) locates every zero crossing of w and decides
 * stick or slip there. This is how eq. (2) is realised: a Coulomb term plus a
 * Stribeck term that vanishes beyond a critical velocity (about 3 w_s).
 */
#ifndef FC_FRICTION_H
#define FC_FRICTION_H

#include "fc_types.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum {
    FC_FRICTION_NONE = 0, /**< T_f = 0 */
    /** Viscous + Coulomb: @f$T_f = F_c\,\mathrm{sgn}(w) + F_v w@f$, stiction at F_c. */
    FC_FRICTION_COULOMB = 1,
    /** Stribeck with breakaway: @f$T_f = \mathrm{sgn}(w)\,[F_c + (F_s - F_c)\,e^{-|w/w_s|^\delta}] + F_v w@f$,
     *  stiction at F_s. */
    FC_FRICTION_STRIBECK = 2,
    /** Stribeck with its own side parameters for w > 0 (`positive`) and w < 0 (`negative`). */
    FC_FRICTION_ASYMMETRIC = 3,
    /** LuGre (Canudas de Wit et al. 1995), bristle state z [rad]:
     *  @f$\dot z = w - \sigma_0 |w| z / g(w)@f$, @f$g(w) = F_c + (F_s - F_c) e^{-|w/w_s|^\delta}@f$,
     *  @f$T_f = \sigma_0 z + \sigma_1 \dot z + F_v w@f$. */
    FC_FRICTION_LUGRE = 4,
    /** Dahl (1968), state z [rad] with @f$F = \sigma_0 z@f$:
     *  @f$\dot F = \sigma_0 w\,|1 - \mathrm{sgn}(w) F/F_c|^{\alpha}\,\mathrm{sgn}(1 - \mathrm{sgn}(w) F/F_c)@f$,
     *  @f$T_f = F + F_v w@f$. */
    FC_FRICTION_DAHL = 5,
    /** Smooth Coulomb: @f$T_f = F_c \tanh(w/\varepsilon) + F_v w@f$ (no stiction). */
    FC_FRICTION_TANH = 6,
    /** Tabulated curve: @f$T_f = \mathrm{sgn}(w)\,\mathrm{interp}(|w|) + F_v w@f$, linear interpolation
     *  in (table_velocity, table_torque), constant beyond the last point; stiction at table_torque[0]. */
    FC_FRICTION_TABLE = 7
} fc_friction_model_t;

/** Parameters of one direction of motion. */
typedef struct {
    fc_real_t coulomb;           /**< F_c [N·m], >= 0 */
    fc_real_t breakaway;         /**< F_s [N·m], >= F_c (Stribeck, asymmetric, LuGre) */
    fc_real_t stribeck_velocity; /**< w_s [rad/s], > 0 */
    fc_real_t stribeck_exponent; /**< delta [-], > 0; 2 gives the Gaussian Stribeck curve */
    fc_real_t viscous;           /**< F_v [N·m·s/rad], >= 0, added to the plant's B */
} fc_friction_side_t;

typedef struct {
    fc_friction_model_t model;
    fc_friction_side_t positive;            /**< used by every model (for w > 0 by ASYMMETRIC) */
    fc_friction_side_t negative;            /**< used by ASYMMETRIC only, for w < 0 */
    fc_real_t stiffness;                    /**< sigma_0 [N·m/rad], > 0 (LuGre, Dahl) */
    fc_real_t damping;                      /**< sigma_1 [N·m·s/rad], >= 0 (LuGre micro-damping) */
    fc_real_t dahl_exponent;                /**< alpha [-], >= 1 (Dahl shape; 1 is the classic Dahl) */
    fc_real_t tanh_velocity;                /**< epsilon [rad/s], > 0 (TANH) */
    int32_t table_size;                     /**< points in the table, 2..FC_TABLE_MAX (TABLE) */
    fc_real_t table_velocity[FC_TABLE_MAX]; /**< [rad/s], first 0, strictly increasing */
    fc_real_t table_torque[FC_TABLE_MAX];   /**< friction magnitude [N·m], >= 0 */
} fc_friction_config_t;

/** A zero-friction configuration with every optional field at a valid default. */
fc_friction_config_t fc_friction_default_config(void);

/**
 * Checks a friction configuration (only the members its model uses); on an error names
 * the member in `field`, e.g. "negative.breakaway" (fc_types.h, "validator reports";
 * field may be NULL).
 * @return FC_OK, FC_ERR_NULL, FC_ERR_NONFINITE, FC_ERR_FRICTION_MODEL,
 *         FC_ERR_FRICTION_PARAM or FC_ERR_TABLE.
 */
fc_status_t fc_friction_validate(const fc_friction_config_t *cfg, const char **field);

/** 1 for models whose state z evolves (LuGre, Dahl), else 0. */
int fc_friction_is_dynamic(const fc_friction_config_t *cfg);

/** 1 for models with set-valued friction at rest (Coulomb, Stribeck, asymmetric, table). */
int fc_friction_has_stiction(const fc_friction_config_t *cfg);

/**
 * Breakaway level of a static model at rest for motion in direction `direction`
 * (+1 or -1) [N·m, >= 0]. 0 for models without stiction.
 */
fc_real_t fc_friction_breakaway(const fc_friction_config_t *cfg, int direction);

/**
 * Friction torque of a memoryless model [N·m] at velocity w, evaluated on the
 * branch of `direction` (+1/-1): the value used while the shaft moves that way,
 * continuous up to w = 0 (gives +-F_s there). TANH ignores `direction`.
 */
fc_real_t fc_friction_kinetic(const fc_friction_config_t *cfg, fc_real_t w, int direction);

/** Bristle-state derivative dz/dt [rad/s] of a dynamic model at (z, w). */
fc_real_t fc_friction_state_rate(const fc_friction_config_t *cfg, fc_real_t z, fc_real_t w);

/** Friction torque of a dynamic model [N·m] at (z, w). */
fc_real_t fc_friction_dynamic(const fc_friction_config_t *cfg, fc_real_t z, fc_real_t w);

/**
 * Steady-state friction curve [N·m] at constant velocity w: the kinetic value for
 * static models (0 at w = 0), the z-equilibrium value for LuGre and Dahl. This is
 * the characteristic of the paper's Fig. 1 and 5(b).
 */
fc_real_t fc_friction_steady(const fc_friction_config_t *cfg, fc_real_t w);

#ifdef __cplusplus
}
#endif

#endif /* FC_FRICTION_H */
