/*
 * libFuzzer harness of the parameter-file reader of rt/ (rt/params_json.c, jsmn inside):
 * arbitrary bytes into fc_rt_params_parse. Properties:
 *  - it returns 0 or -1, and a refusal is one line of printable ASCII;
 *  - an accepted set has sizes within the capacities and finite values (the commissioning
 *    section's floor may be -inf and its bound +inf: the file's null);
 *  - fc_rt_params_format writes text that parses back to the identical set (bit for bit);
 *  - loading it into the core's default neuro-fuzzy controller and into the recommended one
 *    (the two fricomp_rt --params loads into): fc_controller_check_params and
 *    fc_controller_set_params agree, and a loaded controller gives finite torques within
 *    the limit.
 * Build and run: make -C tests/fuzz (tests/fuzz/Makefile; EXTRA_SRC_params = rt/params_json.c).
 */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fc_recommended.h"
#include "params_json.h"

#define FAIL(what)                                                                                                     \
    do {                                                                                                               \
        fprintf(stderr, "params_fuzz: %s\n", what);                                                                    \
        abort();                                                                                                       \
    } while (0)

static char g_text[FC_RT_PARAMS_TEXT_MAX];

static void check_message(const char *msg)
{
    size_t i, n = strlen(msg);
    if (n == 0)
        FAIL("a refusal without a reason");
    for (i = 0; i < n; ++i)
        if ((unsigned char)msg[i] < 0x20 || (unsigned char)msg[i] > 0x7E)
            FAIL("a refusal that is not one line of printable ASCII");
}

static void check_accepted(const fc_nfc_params_t *p)
{
    int m, i, k, rules = 1;
    if (p->hidden < 1 || p->hidden > FC_NNI_MAX_HIDDEN || (p->use_bias != 0 && p->use_bias != 1))
        FAIL("accepted NNI sizes beyond the capacities");
    for (i = 0; i < FC_NFN_INPUTS; ++i) {
        if (p->terms[i] < 1 || p->terms[i] > FC_NFN_MAX_TERMS)
            FAIL("accepted NFN terms beyond the capacities");
        rules *= p->terms[i];
        for (k = 0; k < p->terms[i]; ++k)
            if (!fc_is_finite(p->centre[i][k]) || !fc_is_finite(p->width[i][k]))
                FAIL("accepted a non-finite centre or width");
    }
    for (m = 0; m < p->hidden; ++m) {
        for (i = 0; i < FC_NNI_INPUTS; ++i)
            if (!fc_is_finite(p->nni_v[m][i]))
                FAIL("accepted a non-finite NNI weight");
        if (!fc_is_finite(p->nni_b[m]) || !fc_is_finite(p->nni_w[m]))
            FAIL("accepted a non-finite NNI weight");
    }
    for (k = 0; k < rules; ++k)
        if (!fc_is_finite(p->weight[k]))
            FAIL("accepted a non-finite NFN weight");
    if (p->has_commissioning != 0 && p->has_commissioning != 1)
        FAIL("accepted a commissioning flag other than 0 or 1");
    if (p->has_commissioning && (!fc_is_finite(p->plant_gain) || !fc_is_finite(p->pi_kp) || !fc_is_finite(p->pi_ki) ||
                                 !fc_is_finite(p->viscous) || !fc_is_finite(p->latency) ||
                                 !(fc_is_finite(p->jacobian_floor) || p->jacobian_floor < 0) ||
                                 !(fc_is_finite(p->max_velocity_step) || p->max_velocity_step > 0)))
        FAIL("accepted a NaN or a wrong-signed infinity in the commissioning section");
}

static void check_round_trip(const fc_nfc_params_t *p)
{
    fc_nfc_params_t back;
    char err[256];
    long n = fc_rt_params_format(p, g_text, sizeof g_text, err, sizeof err);
    if (n < 0)
        FAIL("an accepted set could not be written");
    if (fc_rt_params_parse(g_text, (size_t)n, &back, err, sizeof err) != 0)
        FAIL("the written text is refused by the reader");
    if (memcmp(p, &back, sizeof back) != 0) /* both zeroed before parsing: padding and unused slots equal */
        FAIL("the written text reads back to another set");
}

static void check_load(const fc_nfc_params_t *p, int recommended)
{
    static fc_controller_t ctrl;
    fc_controller_config_t cfg = recommended ? fc_controller_recommended_config(1) : fc_controller_default_config();
    fc_params_fault_t fault;
    fc_status_t checked, set;
    int k;
    cfg.kind = FC_CONTROLLER_NEUROFUZZY;
    if (fc_controller_init(&ctrl, &cfg) != FC_OK)
        FAIL("the default neuro-fuzzy controller is refused");
    checked = fc_controller_check_params(&ctrl, p, &fault);
    set = fc_controller_set_params(&ctrl, p);
    if (checked != set || (checked == FC_OK) != (fault.field == NULL))
        FAIL("check_params and set_params disagree");
    if (set != FC_OK)
        return;
    for (k = 0; k < 8; ++k) {
        fc_real_t t = fc_controller_step(&ctrl, (fc_real_t)(k % 3) - 1, (fc_real_t)0.1 * (fc_real_t)k);
        if (!fc_is_finite(t) || t > cfg.pi.output_limit || t < -cfg.pi.output_limit)
            FAIL("a loaded controller gave a torque that is not finite or beyond the limit");
    }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    fc_nfc_params_t p;
    char err[256];
    int rc;
    err[0] = 0;
    rc = fc_rt_params_parse((const char *)data, size, &p, err, sizeof err);
    if (rc != 0 && rc != -1)
        FAIL("a status other than 0 or -1");
    if (rc != 0) {
        check_message(err);
        return 0;
    }
    check_accepted(&p);
    check_round_trip(&p);
    check_load(&p, 0);
    check_load(&p, 1);
    return 0;
}
