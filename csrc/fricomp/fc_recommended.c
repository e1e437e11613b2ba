#include "fc_recommended.h"
#include "fc_math.h"

fc_controller_config_t fc_controller_recommended_config(uint32_t seed)
{
    fc_controller_config_t cfg = fc_controller_default_config();
    fc_nfc_config_t *n = &cfg.neurofuzzy;
    fc_nfn_config_t *nfn = &n->nfn;
    int32_t j;
    cfg.kind = FC_CONTROLLER_NEUROFUZZY;
    cfg.dither_seed = seed;
    n->nni.seed = seed;
    /* a learned level per direction, barely shaped by e and I: terms on e and I let
     * feedback-error learning copy the PI's own gain into T2, which drove marginal
     * loops (a light plant with a few ms of lag and a delay) into oscillation */
    *nfn = fc_nfn_default_config(FC_RECOMMENDED_NFN_TERMS_E, FC_RECOMMENDED_NFN_TERMS_I, FC_RECOMMENDED_NFN_TERMS_SGN);
    nfn->input_scale[0] = 3;
    nfn->input_scale[1] = 3;
    /* narrow direction terms (2 % overlap): what one direction learns moving does not
     * unlearn the other direction's breakaway on slow references */
    for (j = 0; j < FC_RECOMMENDED_NFN_TERMS_SGN; ++j)
        nfn->width[2][j] = 1;
    /* several times any friction of the family, far below the torque limit: it bounds
     * what an oscillating loop can teach */
    nfn->weight_limit = 2;
    /* per N·m of teaching torque: about 3 s to learn 0.3 N·m */
    nfn->rate_weight = FC_R(3.3e-4);
    /* the terms stay where they are: a learned centre or width of the single e (or I) term shapes T2 by
     * the error again, i.e. copies the PI's gain into it, and on a marginal loop (5.7 ms of lag and 4
     * periods of delay) that oscillated at 1.8 x PI's RMS; on the family it changed nothing
     * (docs/learning.md) */
    nfn->rate_centre = 0;
    nfn->rate_width = 0;
    n->law = FC_NFC_LAW_HYBRID;
    /* stuck for more than 10 ms with an error beyond the dead band, the error teaches with
     * 100 x Kp: the breakaway level is learned within the first reversals, and slow references
     * (the 0.05 Hz triangle) no longer stop early where the Stribeck rise begins
     * (docs/learning.md: 10 x Kp after 20 ms cut PI's stuck time by 80 % in 89 % of the
     * family, this in 97.5 %) */
    n->rest_gain = FC_RECOMMENDED_REST_GAIN_FACTOR * cfg.pi.kp;
    n->rest_samples = 10;
    /* the Karnopp direction at rest: sgn(e) within 0.005 rad/s (2.5 sigma of the preset's noise) */
    n->sign_at_rest_from_error = 1;
    n->sign_deadband = FC_R(0.005);
    /* a reference at rest with the shaft at rest: no T2 (the direction sgn(e) would be the noise's, and
     * every kick of +-the learned level breaks the shaft away: 0.06 rad/s RMS on a held reference where
     * the PI keeps it still, bench/user_table.py). 1 mrad/s: a crossing reference passes it in a few ms
     * (the 0.05 Hz triangle: 5 ms; 5 mrad/s cost a case of the family's cut, docs/learning.md) */
    n->hold_deadband = FC_R(0.001);
    /* a shaft moving against the reference gets T2 in the reference's direction, not its own: with sgn(w)
     * the learned level drove it on the wrong way for 0.1-0.25 s after starts and reversals (paper plant,
     * Coulomb friction); on the drives family the counts stay within a case (docs/learning.md) */
    n->reference_direction = 1;
    /* the PI's viscous share goes to a feedforward b * w_d (fc_nfc_config_t.viscous_rate): the levels then
     * hold the friction, not B |w| as well, and stop overshooting at reversals; slow (b takes tens of
     * seconds), so the levels still carry part of it (docs/learning.md: 1e-4 against 0, 3e-4, 1e-3) */
    n->viscous_rate = FC_R(1e-4);
    n->viscous_limit = 5;
    /* every per-sample setting above was chosen at the default 1 kHz: at another control period the controller
     * rescales them to learn as fast per second and wait as long (at the paper's 100 Hz unscaled they learned
     * 10 x slower and waited 100 ms at rest: 40 ms stuck per crossing instead of 10, docs/learning.md) */
    n->tuned_period = cfg.period;
    /* and every torque-valued one for the default PI's 10 N·m limit: on a drive with another torque limit they
     * are rescaled with it (at 10 x the paper's torques T2 was capped at 2 N·m and kept 55 % of PI's stuck
     * time; docs/learning.md) */
    n->tuned_torque_limit = cfg.pi.output_limit;
    /* that pace holds on loops that answer within 10 ms: the family's at 1 kHz (at most about 6 ms with 2 periods
     * of delay and a 5 ms current loop) and the paper's 100 Hz without delay; a later one learns proportionally
     * slower (at 100 Hz with a period of delay the 1 kHz pace overshot: max error 0.63 rad/s against 0.40) */
    n->tuned_latency = FC_R(0.010);
    /* half the identified current-loop lag cancelled by a lead on the command: the PI's answer to the kick after a
     * breakaway then reaches the shaft sooner; without it that kick, (F_s - F_c) x latency / J, made the cases of the
     * drives family worse than PI (docs/learning.md) */
    n->lag_lead = FC_R(0.5);
    n->commission.enable = 1;
    n->plausibility.enable = 1;
    return cfg;
}
