/**
 * @file fc_baselines.h
 * @brief Model-based friction compensators a reviewer compares the neuro-fuzzy
 *        controller against: the compensation torque T2 of the baselines (c)-(e).
 *
 * Each baseline is used through the controller (fc_controller.h), which adds the
 * same PI part T1, owns saturation and anti-windup, and switches T2 off for good
 * if it ever becomes non-finite. Every baseline below additionally keeps its own
 * state bounded, so a finite input never produces a non-finite T2.
 *
 * Notation: w_d the reference velocity, w the measured velocity (the sensor
 * output the controller receives, never the simulator's true velocity), u the
 * torque actually applied in the previous control period (after saturation),
 * Ts the control period, sgn(0) = 0.
 *
 * (c) Fixed Coulomb feedforward, with a user-given (possibly wrong) level:
 *     @f$T_2 = \hat F_c\,\mathrm{sgn}(v_s)@f$, @f$v_s = w_d@f$ (default) or @f$w@f$,
 *     and @f$T_2 = 0@f$ while @f$|v_s| \le@f$ the dead band.
 *     Using the sign of the reference is the usual choice (e.g. Armstrong-Hélouvry,
 *     Dupont, Canudas de Wit, Automatica 30(7) 1994, sec. 6.2): it does not chatter
 *     on measurement noise at rest and it pushes through breakaway before the
 *     shaft moves; the measured sign cannot break a stuck shaft away (sgn(0) = 0).
 *
 * (d) LuGre observer-based compensation, Canudas de Wit, Olsson, Åström,
 *     Lischinsky, IEEE TAC 40(3) 1995, sec. V, with nominal (possibly wrong)
 *     parameters @f$\sigma_0, \sigma_1, \sigma_2, F_c, F_s, w_s, \delta@f$:
 *     @f$\dot{\hat z} = v - \sigma_0 \frac{|v|}{g(v)} \hat z - k\,e@f$,
 *     @f$g(v) = F_c + (F_s - F_c)\,e^{-|v/w_s|^\delta}@f$,
 *     @f$T_2 = \hat F = \sigma_0 \hat z + \sigma_1 \dot{\hat z} + \sigma_2 v@f$.
 *     v is the measured velocity w (as in the paper; the reference w_d can be
 *     chosen instead). e = w - w_d is the velocity tracking error, plant minus
 *     reference: the paper's e = x - x_d is the error whose map from the friction
 *     estimation error is positive real under its position PID; for this velocity
 *     PI loop that error is the velocity error. k >= 0 is dimensionless
 *     (k = 0 gives the open-loop LuGre observer). The linear ODE in ẑ is
 *     integrated exactly over a period with v and e held (exponential
 *     integrator), so the observer is stable for any σ0, Ts; |ẑ| is kept
 *     within 10 F_s/σ0 (ten times its largest steady state), since at v = 0
 *     the −k e term integrates a persistent error.
 *
 * (e) Adaptive Coulomb compensation, Friedland & Park, IEEE TAC 37(10) 1992,
 *     reduced-order observer of the Coulomb level a for
 *     @f$J\dot w = u - B w - a\,\mathrm{sgn}(w)@f$ with nominal J, B:
 *     @f$\hat a = z - k|w|^\mu@f$,
 *     @f$\dot z = \frac{k\mu}{J}|w|^{\mu-1}\,[u - B w - \hat a\,\mathrm{sgn}(w)]\,\mathrm{sgn}(w)@f$,
 *     @f$T_2 = \hat a\,\mathrm{sgn}(w)@f$ (0 inside the dead band). Then
 *     @f$\dot{\hat a} = \frac{k\mu}{J}|w|^{\mu-1}(a - \hat a)@f$ in continuous time.
 *     Discretised by forward Euler over the previous period (w(k-1), u(k-1), â(k-1)),
 *     with three guards: |w| in |w|^{μ-1} is floored at `velocity_floor` when μ < 1,
 *     the gain of one update kμ|w|^{μ-1}Ts/J is capped at 1 (no overshoot of the
 *     Euler step), and â is projected onto [0, estimate_limit] (a Coulomb level is
 *     not negative; without the projection, quantised velocity drives â negative).
 */
#ifndef FC_BASELINES_H
#define FC_BASELINES_H

#include "fc_types.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum {
    FC_VELOCITY_REFERENCE = 0, /**< w_d, the reference */
    FC_VELOCITY_MEASURED = 1   /**< w, the measured velocity */
} fc_velocity_source_t;

/** (c) Fixed Coulomb feedforward. */
typedef struct {
    fc_real_t coulomb;                /**< F̂_c [N·m], >= 0 */
    fc_velocity_source_t sign_source; /**< whose sign: FC_VELOCITY_REFERENCE (default) or FC_VELOCITY_MEASURED */
    fc_real_t deadband;               /**< T2 = 0 while |v_s| <= this [rad/s], >= 0 */
} fc_coulomb_ff_config_t;

/** (d) LuGre observer: nominal friction parameters and the observer gain. */
typedef struct {
    fc_real_t coulomb;                    /**< F_c [N·m], > 0 */
    fc_real_t breakaway;                  /**< F_s [N·m], >= F_c */
    fc_real_t stribeck_velocity;          /**< w_s [rad/s], > 0 */
    fc_real_t stribeck_exponent;          /**< delta [-], > 0 */
    fc_real_t stiffness;                  /**< sigma_0 [N·m/rad], > 0 */
    fc_real_t damping;                    /**< sigma_1 [N·m·s/rad], >= 0 */
    fc_real_t viscous;                    /**< sigma_2 [N·m·s/rad], >= 0 */
    fc_real_t gain;                       /**< k [-], >= 0: weight of e = w - w_d in dẑ/dt */
    fc_velocity_source_t velocity_source; /**< v: FC_VELOCITY_MEASURED (default, the paper) or FC_VELOCITY_REFERENCE */
} fc_lugre_observer_config_t;

/** (e) Friedland-Park adaptive Coulomb compensation. */
typedef struct {
    fc_real_t gain;             /**< k [N·m/(rad/s)^mu], > 0 */
    fc_real_t exponent;         /**< mu [-], > 0 (Friedland & Park use mu > 1; 2 is common) */
    fc_real_t inertia;          /**< nominal J [kg·m²], > 0 */
    fc_real_t damping;          /**< nominal B [N·m·s/rad], >= 0 */
    fc_real_t initial_estimate; /**< â(0) [N·m], in [0, estimate_limit] */
    fc_real_t estimate_limit;   /**< 0 <= â <= this [N·m], > 0 (INFINITY = none) */
    fc_real_t velocity_floor;   /**< |w| floor in |w|^(mu-1) when mu < 1 [rad/s], > 0 */
    fc_real_t deadband;         /**< T2 = 0 while |w| <= this [rad/s], >= 0 */
} fc_friedland_park_config_t;

/** Settings of all three baselines; the controller kind selects the one used. */
typedef struct {
    fc_coulomb_ff_config_t coulomb_ff;
    fc_lugre_observer_config_t lugre;
    fc_friedland_park_config_t friedland_park;
} fc_baseline_config_t;

/** Which baseline an fc_baseline_t runs. */
typedef enum {
    FC_BASELINE_COULOMB_FF = 0,
    FC_BASELINE_LUGRE_OBSERVER = 1,
    FC_BASELINE_FRIEDLAND_PARK = 2
} fc_baseline_kind_t;

/** Baseline state. Fields are read-only for users. */
typedef struct {
    fc_baseline_kind_t kind;
    fc_baseline_config_t cfg;
    fc_real_t period;        /**< Ts [s] */
    fc_real_t z;             /**< LuGre: ẑ [rad]; Friedland-Park: z [N·m] */
    fc_real_t estimate;      /**< LuGre: F̂ [N·m]; Friedland-Park: â [N·m] */
    int32_t history;         /**< 1 once a previous sample (w, u, â) is recorded */
    fc_real_t velocity_past; /**< w(k-1) [rad/s] */
    fc_real_t torque_past;   /**< u(k-1) applied [N·m] */
} fc_baseline_t;

/** Defaults: F̂_c = 0.3 from the reference sign; LuGre at the paper preset's friction with k = 1;
 *  Friedland-Park with k = 0.05, mu = 2 and the paper's J, B. */
fc_baseline_config_t fc_baseline_default_config(void);

/**
 * Checks the settings of baseline `kind` (the other two are ignored); on an error names the
 * member in `field`, e.g. "lugre.stiffness" (fc_types.h, "validator reports"; field may be NULL;
 * NULL for an unknown kind).
 * @return FC_OK, FC_ERR_NULL, FC_ERR_CONTROLLER (unknown kind or velocity source),
 *         FC_ERR_NONFINITE, FC_ERR_FRICTION_PARAM (LuGre parameters), FC_ERR_GAIN,
 *         FC_ERR_INERTIA, FC_ERR_DAMPING or FC_ERR_LIMIT.
 */
fc_status_t fc_baseline_validate(fc_baseline_kind_t kind, const fc_baseline_config_t *cfg, const char **field);

/**
 * Checks the period (FC_ERR_NONFINITE, FC_ERR_PERIOD), then fc_baseline_validate; copies the settings and resets.
 * @return FC_OK, FC_ERR_NULL, FC_ERR_CONTROLLER (unknown kind or velocity source),
 *         FC_ERR_NONFINITE, FC_ERR_PERIOD, FC_ERR_FRICTION_PARAM (LuGre parameters),
 *         FC_ERR_GAIN (negative or zero gain, mu <= 0), FC_ERR_INERTIA, FC_ERR_DAMPING or FC_ERR_LIMIT.
 */
fc_status_t fc_baseline_init(fc_baseline_t *b, fc_baseline_kind_t kind, const fc_baseline_config_t *cfg,
                             fc_real_t period);

/** Observer states back to their initial values (â(0), ẑ = 0), history cleared. */
void fc_baseline_reset(fc_baseline_t *b);

/** A new run: histories cleared, LuGre ẑ back to 0, the learned Friedland-Park â kept. */
void fc_baseline_restart(fc_baseline_t *b);

/**
 * The compensation T2(k) [N·m] from w_d(k) and the measured w(k); advances the observer.
 * Finite for finite inputs; NaN only if the state was corrupted from outside.
 */
fc_real_t fc_baseline_step(fc_baseline_t *b, fc_real_t reference, fc_real_t measured);

/** Records the torque applied in this period (after saturation) and w(k), for the observers. */
void fc_baseline_record(fc_baseline_t *b, fc_real_t applied_torque, fc_real_t measured);

#ifdef __cplusplus
}
#endif

#endif /* FC_BASELINES_H */
