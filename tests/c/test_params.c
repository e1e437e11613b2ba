/*
 * fc_controller_check_params / set_params: a parameter set is loaded only when its
 * sizes equal the configuration, every value is finite and the NFN's weights,
 * centres and widths lie in the ranges the learning law's projection keeps them in;
 * the first refused value is named as in the parameter file, and a refused set
 * changes nothing.
 */
#include <string.h>

#include "check.h"

#ifdef FC_USE_FLOAT
#define VARIANT "float"
#else
#define VARIANT "double"
#endif

static fc_controller_t ctrl;

static void init_controller(void)
{
    fc_controller_config_t cfg = fc_controller_default_config();
    cfg.kind = FC_CONTROLLER_NEUROFUZZY;
    CHECK_STATUS(fc_controller_init(&ctrl, &cfg), FC_OK);
}

/* One changed value must be refused with the given field, element and kind. */
static void expect_refused(const fc_nfc_params_t *p, const char *field, int32_t i0, int32_t i1,
                           fc_params_fault_kind_t kind)
{
    fc_params_fault_t f;
    fc_nfc_params_t before, after;
    memset(&before, 0, sizeof before); /* the struct has padding, which get_params leaves alone */
    memset(&after, 0, sizeof after);
    CHECK_STATUS(fc_controller_get_params(&ctrl, &before), FC_OK);
    CHECK_STATUS(fc_controller_check_params(&ctrl, p, &f), FC_ERR_PARAMS);
    CHECK(f.field && strcmp(f.field, field) == 0);
    CHECK(f.index[0] == i0 && f.index[1] == i1);
    CHECK(f.kind == kind);
    CHECK_STATUS(fc_controller_set_params(&ctrl, p), FC_ERR_PARAMS);
    CHECK_STATUS(fc_controller_get_params(&ctrl, &after), FC_OK);
    CHECK(memcmp(&before, &after, sizeof before) == 0);
    if (!f.field || strcmp(f.field, field) != 0)
        printf("  refused %s, expected %s\n", f.field ? f.field : "nothing", field);
}

static void test_limits_come_from_the_configuration(void)
{
    fc_nfc_params_shape_t s;
    fc_controller_config_t cfg = fc_controller_default_config();
    CHECK_STATUS(fc_controller_params_shape(&ctrl, &s), FC_OK);
    CHECK(s.hidden == cfg.neurofuzzy.nni.hidden && s.use_bias == cfg.neurofuzzy.nni.use_bias);
    CHECK(s.terms[0] == 3 && s.terms[1] == 3 && s.terms[2] == 2);
    CHECK(s.weight_limit == cfg.neurofuzzy.nfn.weight_limit);
    CHECK(s.centre_limit == cfg.neurofuzzy.nfn.centre_limit);
    CHECK(s.width_floor == cfg.neurofuzzy.nfn.width_floor);
}

static void test_accepts_its_own_and_boundary_values(void)
{
    fc_nfc_params_t p;
    fc_params_fault_t f;
    fc_nfc_params_shape_t s;
    CHECK_STATUS(fc_controller_params_shape(&ctrl, &s), FC_OK);
    CHECK_STATUS(fc_controller_get_params(&ctrl, &p), FC_OK);
    CHECK_STATUS(fc_controller_check_params(&ctrl, &p, &f), FC_OK);
    CHECK(f.field == NULL && f.kind == FC_PARAMS_OK);
    /* exactly on the projection's bounds: where learning can leave them */
    p.weight[0] = s.weight_limit;
    p.weight[17] = -s.weight_limit;
    p.centre[0][0] = -s.centre_limit;
    p.centre[2][1] = s.centre_limit;
    p.width[1][2] = s.width_floor;
    p.nni_v[4][3] = (fc_real_t)1e30; /* the NNI has no projection: finite is enough */
    CHECK_STATUS(fc_controller_set_params(&ctrl, &p), FC_OK);
    fc_controller_reset(&ctrl);
}

static void test_refuses_each_field_by_name(void)
{
    fc_nfc_params_t good, p;
    fc_nfc_params_shape_t s;
    CHECK_STATUS(fc_controller_params_shape(&ctrl, &s), FC_OK);
    CHECK_STATUS(fc_controller_get_params(&ctrl, &good), FC_OK);

    p = good, p.hidden = 4, expect_refused(&p, "nni.hidden", -1, -1, FC_PARAMS_MISMATCH);
    p = good, p.use_bias = 1, expect_refused(&p, "nni.use_bias", -1, -1, FC_PARAMS_MISMATCH);
    p = good, p.terms[2] = 3, expect_refused(&p, "nfn.terms", 2, -1, FC_PARAMS_MISMATCH);
    p = good, p.nni_v[1][2] = NAN, expect_refused(&p, "nni.v", 1, 2, FC_PARAMS_NONFINITE);
    p = good, p.nni_w[3] = INFINITY, expect_refused(&p, "nni.w", 3, -1, FC_PARAMS_NONFINITE);
    p = good, p.nni_b[0] = (fc_real_t)0.5, expect_refused(&p, "nni.b", 0, -1, FC_PARAMS_RANGE);
    p = good, p.nni_bo = (fc_real_t)-0.5, expect_refused(&p, "nni.bo", -1, -1, FC_PARAMS_RANGE);
    p = good, p.centre[1][2] = s.centre_limit * (fc_real_t)1.0001,
    expect_refused(&p, "nfn.centres", 1, 2, FC_PARAMS_RANGE);
    p = good, p.width[2][0] = s.width_floor * (fc_real_t)0.999, expect_refused(&p, "nfn.widths", 2, 0, FC_PARAMS_RANGE);
    p = good, p.width[0][1] = -1, expect_refused(&p, "nfn.widths", 0, 1, FC_PARAMS_RANGE);
    p = good, p.weight[17] = (fc_real_t)1e30, expect_refused(&p, "nfn.weights", 17, -1, FC_PARAMS_RANGE);
    p = good, p.weight[5] = -NAN, expect_refused(&p, "nfn.weights", 5, -1, FC_PARAMS_NONFINITE);
    /* what commissioning left, checked against the limits of the configuration it stands for */
    p = good, p.plant_gain = NAN, expect_refused(&p, "commissioning.plant_gain", -1, -1, FC_PARAMS_NONFINITE);
    p = good, p.pi_kp = -1, expect_refused(&p, "commissioning.pi_kp", -1, -1, FC_PARAMS_RANGE);
    p = good, p.pi_kp = INFINITY, expect_refused(&p, "commissioning.pi_kp", -1, -1, FC_PARAMS_NONFINITE);
    p = good, p.pi_ki = (fc_real_t)-1e-30, expect_refused(&p, "commissioning.pi_ki", -1, -1, FC_PARAMS_RANGE);
    p = good, p.jacobian_floor = INFINITY,
    expect_refused(&p, "commissioning.jacobian_floor", -1, -1, FC_PARAMS_NONFINITE);
    p = good, p.jacobian_floor = NAN, expect_refused(&p, "commissioning.jacobian_floor", -1, -1, FC_PARAMS_NONFINITE);
    p = good, p.max_velocity_step = 0,
    expect_refused(&p, "commissioning.max_velocity_step", -1, -1, FC_PARAMS_NOT_POSITIVE);
    p = good, p.max_velocity_step = -INFINITY,
    expect_refused(&p, "commissioning.max_velocity_step", -1, -1, FC_PARAMS_NONFINITE);
    p = good, p.max_velocity_step = NAN,
    expect_refused(&p, "commissioning.max_velocity_step", -1, -1, FC_PARAMS_NONFINITE);
    /* the learned viscous feedforward: within [0, viscous_limit] of the configuration (0 here: none) */
    p = good, p.viscous = (fc_real_t)1e-3, expect_refused(&p, "commissioning.viscous", -1, -1, FC_PARAMS_RANGE);
    p = good, p.viscous = -NAN, expect_refused(&p, "commissioning.viscous", -1, -1, FC_PARAMS_NONFINITE);
    /* without has_commissioning those values are not part of the set */
    p = good, p.has_commissioning = 0, p.plant_gain = NAN, p.pi_kp = -1, p.jacobian_floor = NAN;
    p.max_velocity_step = 0;
    CHECK_STATUS(fc_controller_check_params(&ctrl, &p, NULL), FC_OK);
    /* values beyond the configured sizes are not part of the set: ignored */
    p = good, p.weight[18] = NAN, p.centre[2][2] = NAN, p.nni_v[5][0] = NAN;
    CHECK_STATUS(fc_controller_check_params(&ctrl, &p, NULL), FC_OK);
}

/* get_params carries what commissioning left; set_params restores it, or keeps the controller's own
 * without has_commissioning; the Jacobian floor is bounded by the configured jacobian_max */
static void test_commissioning_values(void)
{
    static fc_controller_t c;
    fc_controller_config_t cfg = fc_controller_default_config();
    fc_nfc_params_t p, q;
    fc_params_fault_t f;
    cfg.kind = FC_CONTROLLER_NEUROFUZZY;
    cfg.neurofuzzy.gain = (fc_real_t)0.25;
    cfg.neurofuzzy.jacobian_max = 40;
    CHECK_STATUS(fc_controller_init(&c, &cfg), FC_OK);
    CHECK_STATUS(fc_controller_get_params(&c, &p), FC_OK);
    CHECK(p.has_commissioning == 1 && p.plant_gain == (fc_real_t)0.25);
    CHECK(p.pi_kp == cfg.pi.kp && p.pi_ki == cfg.pi.ki);
    CHECK(p.jacobian_floor == -INFINITY && p.max_velocity_step == INFINITY); /* none: accepted */
    CHECK_STATUS(fc_controller_check_params(&c, &p, NULL), FC_OK);
    p.plant_gain = -3; /* any finite gain, as neurofuzzy.gain: the laws use its sign */
    p.pi_kp = 0;       /* >= 0, as fc_pi_validate */
    p.pi_ki = (fc_real_t)7.5;
    p.jacobian_floor = 40; /* the configured jacobian_max, the largest accepted */
    p.max_velocity_step = (fc_real_t)0.125;
    CHECK_STATUS(fc_controller_set_params(&c, &p), FC_OK);
    CHECK_STATUS(fc_controller_get_params(&c, &q), FC_OK);
    CHECK(q.plant_gain == -3 && q.pi_kp == 0 && q.pi_ki == (fc_real_t)7.5);
    CHECK(q.jacobian_floor == 40 && fc_controller_jacobian_floor(&c) == 40);
    CHECK(q.max_velocity_step == (fc_real_t)0.125);
    CHECK(fc_controller_identification(&c)->max_velocity_step == (fc_real_t)0.125);
    /* restart keeps them */
    fc_controller_restart(&c);
    CHECK_STATUS(fc_controller_get_params(&c, &q), FC_OK);
    CHECK(q.plant_gain == -3 && q.pi_ki == (fc_real_t)7.5 && q.jacobian_floor == 40);
    /* a /1 set (no commissioning values) keeps the controller's */
    p.has_commissioning = 0, p.plant_gain = 9, p.pi_ki = 1;
    CHECK_STATUS(fc_controller_set_params(&c, &p), FC_OK);
    CHECK_STATUS(fc_controller_get_params(&c, &q), FC_OK);
    CHECK(q.plant_gain == -3 && q.pi_ki == (fc_real_t)7.5);
    p.has_commissioning = 1, p.jacobian_floor = (fc_real_t)40.5;
    CHECK_STATUS(fc_controller_check_params(&c, &p, &f), FC_ERR_PARAMS);
    CHECK(f.field && strcmp(f.field, "commissioning.jacobian_floor") == 0 && f.kind == FC_PARAMS_RANGE);
    CHECK(f.low == -INFINITY && f.high == 40 && f.value == (fc_real_t)40.5);
    /* reset: the configuration's again */
    fc_controller_reset(&c);
    CHECK_STATUS(fc_controller_get_params(&c, &q), FC_OK);
    CHECK(q.plant_gain == (fc_real_t)0.25 && q.pi_kp == cfg.pi.kp && q.pi_ki == cfg.pi.ki);
    CHECK(q.jacobian_floor == -INFINITY && q.max_velocity_step == INFINITY);
}

static void test_refuses_other_kinds_and_null(void)
{
    fc_controller_t pi;
    fc_controller_config_t cfg = fc_controller_default_config();
    fc_nfc_params_t p;
    fc_params_fault_t f;
    CHECK_STATUS(fc_controller_init(&pi, &cfg), FC_OK);
    CHECK_STATUS(fc_controller_get_params(&ctrl, &p), FC_OK);
    CHECK_STATUS(fc_controller_check_params(&pi, &p, &f), FC_ERR_CONTROLLER);
    CHECK_STATUS(fc_controller_set_params(&pi, &p), FC_ERR_CONTROLLER);
    CHECK_STATUS(fc_controller_check_params(&ctrl, NULL, &f), FC_ERR_NULL);
    CHECK_STATUS(fc_controller_set_params(NULL, &p), FC_ERR_NULL);
}

int main(void)
{
    init_controller();
    test_limits_come_from_the_configuration();
    test_accepts_its_own_and_boundary_values();
    test_refuses_each_field_by_name();
    test_commissioning_values();
    test_refuses_other_kinds_and_null();
    return check_summary("test_params (" VARIANT ")");
}
