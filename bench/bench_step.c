/* Times one full neuro-fuzzy controller step (NFN forward, NNI forward and
 * backward, every update, PI, saturation) on the core compiled as the user
 * builds it: the paper's configuration, then the self-commissioning default
 * per phase. The measurement comes from a first-order model of the motor so
 * the learning sees realistic signals; its cost is timed separately and
 * subtracted. Prints the median over repeats. */
#define _POSIX_C_SOURCE 199309L
#include <stdio.h>
#include <stdlib.h>
#include <math.h>
#include <time.h>
#include "fricomp.h"

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int cmp(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* w(k+1) = a w(k) + b (T - 0.3 sgn w): the ZOH motor at 1 kHz with Coulomb friction */
static fc_real_t model(fc_real_t w, fc_real_t t)
{
    return (fc_real_t)(0.9365 * w + 0.0677 * (t - 0.3 * ((w > 0) - (w < 0))));
}

/* The same loop with a proportional law in place of the controller: the model's and the loop's own cost
 * [ns/step], subtracted from the controller's figures */
static double time_model(int n, volatile fc_real_t *sink)
{
    fc_real_t w = 0, t;
    double t0 = now();
    int k;
    for (k = 0; k < n; ++k) {
        fc_real_t ref = (fc_real_t)sin(0.0015707963 * (double)k);
        t = ref * 4 - w;
        w = model(w, t);
    }
    *sink += w;
    return (now() - t0) / n * 1e9;
}

/* The self-commissioning default (fc_controller_recommended_config), from untrained, the way a user
 * runs it: 10 s of excitation and identification (the ARX fit, the plausibility checks, the retune
 * checks), then learning. Timed per phase, from a fresh controller each repeat. */
static void time_recommended(int repeats)
{
    static fc_controller_t c;
    const fc_controller_config_t cfg = fc_controller_recommended_config(1);
    const int n = 20000;
    double excite[64], learn[64], model_only[64], last[64], tail[64];
    int r, k;
    volatile fc_real_t sink = 0;
    for (r = 0; r < repeats && r < 64; ++r) {
        fc_real_t w = 0, t = 0;
        double t0, t1, t2;
        int switched = 0;
        if (fc_controller_init(&c, &cfg) != FC_OK)
            return;
        t0 = t1 = now();
        double window[64] = {0};
        /* only the excitation's last 64 steps are clocked one by one: clocking every step would add two
         * clock reads to the per-phase figures above */
        const long clocked_from = (long)((double)cfg.neurofuzzy.commission.excite_time / (double)cfg.period + 0.5) - 64;
        last[r] = tail[r] = 0;
        for (k = 0; k < n; ++k) {
            fc_real_t ref = (fc_real_t)sin(0.0015707963 * (double)k);
            const int exciting = fc_controller_phase(&c) == FC_PHASE_EXCITE, clocked = exciting && k >= clocked_from;
            double ts = 0;
            if (!switched && !exciting) {
                t1 = now();
                switched = k;
            }
            if (clocked)
                ts = now();
            t = fc_controller_step(&c, ref, w);
            if (clocked) {
                /* the excitation's last 64 steps hold the fit of the actuator lag, one lag of its grid a step,
                 * and the step that ends it evaluates the ARX fit and the checks */
                const double dt = (now() - ts) * 1e9;
                window[k % 64] = dt;
                if (fc_controller_phase(&c) != FC_PHASE_EXCITE) {
                    int i;
                    last[r] = dt;
                    for (i = 0; i < 64; ++i)
                        if (window[i] > tail[r])
                            tail[r] = window[i];
                }
            }
            w = model(w, t);
        }
        t2 = now();
        if (!switched)
            return;
        excite[r] = (t1 - t0) / switched * 1e9;
        learn[r] = (t2 - t1) / (n - switched) * 1e9;
        sink += w;
        model_only[r] = time_model(n, &sink);
    }
    qsort(excite, (size_t)r, sizeof(double), cmp);
    qsort(learn, (size_t)r, sizeof(double), cmp);
    qsort(model_only, (size_t)r, sizeof(double), cmp);
    qsort(last, (size_t)r, sizeof(double), cmp);
    qsort(tail, (size_t)r, sizeof(double), cmp);
    printf("self-commissioning default (%s, NFN %dx%dx%d, NNI 4-%d-1, from untrained): median %.1f ns/step "
           "while exciting and identifying, %.1f ns/step learning and compensating (model subtracted; phase %d "
           "at 20 s; %d repeats)\n",
           sizeof(fc_real_t) == 8 ? "double" : "float", cfg.neurofuzzy.nfn.terms[0], cfg.neurofuzzy.nfn.terms[1],
           cfg.neurofuzzy.nfn.terms[2], cfg.neurofuzzy.nni.hidden, excite[r / 2] - model_only[r / 2],
           learn[r / 2] - model_only[r / 2], (int)fc_controller_phase(&c), r);
    printf(
        "  the step that ends the excitation (the ARX fit's evaluation and the checks): median %.1f us; the longest of "
        "the excitation's last 64 steps (with the fit of the lag, a lag of its grid a step): median %.1f us\n",
        last[r / 2] * 1e-3, tail[r / 2] * 1e-3);
    if (sink != sink)
        printf("(non-finite)\n");
}

int main(int argc, char **argv)
{
    const int n = 200000, repeats = argc > 1 ? atoi(argv[1]) : 15;
    double per_step[64], model_only[64];
    fc_controller_config_t cfg = fc_controller_default_config();
    fc_controller_t c;
    int r, k;
    volatile fc_real_t sink = 0;
    cfg.kind = FC_CONTROLLER_NEUROFUZZY;
    cfg.neurofuzzy.jacobian_min = (fc_real_t)0.04;
    if (fc_controller_init(&c, &cfg) != FC_OK)
        return 1;
    for (r = 0; r < repeats && r < 64; ++r) {
        fc_real_t w = 0, t = 0;
        double t0, t1;
        t0 = now();
        for (k = 0; k < n; ++k) {
            fc_real_t ref = (fc_real_t)sin(0.0015707963 * (double)k);
            t = fc_controller_step(&c, ref, w);
            w = model(w, t);
        }
        t1 = now();
        per_step[r] = (t1 - t0) / n * 1e9;
        sink += w;
        model_only[r] = time_model(n, &sink);
    }
    qsort(per_step, (size_t)r, sizeof(double), cmp);
    qsort(model_only, (size_t)r, sizeof(double), cmp);
    printf("neuro-fuzzy controller step (%s, NFN %dx%dx%d = %d rules, NNI 4-%d-1): "
           "median %.1f ns/step (loop with model %.1f, model alone %.1f; %d repeats x %d steps)\n",
           sizeof(fc_real_t) == 8 ? "double" : "float", cfg.neurofuzzy.nfn.terms[0], cfg.neurofuzzy.nfn.terms[1],
           cfg.neurofuzzy.nfn.terms[2], fc_controller_nfn_rules(&c), cfg.neurofuzzy.nni.hidden,
           per_step[r / 2] - model_only[r / 2], per_step[r / 2], model_only[r / 2], r, n);
    printf("faults %u, final T %.4f\n", (unsigned)fc_controller_faults(&c),
           (double)fc_controller_torque(&c) + 0 * (double)sink);
    time_recommended(repeats);
    return 0;
}
