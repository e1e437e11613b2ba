/*
 * The assert macros of the C tests: each CHECK counts a pass or prints the
 * failing expression with its file and line, and check_summary() prints the
 * closing line "N passed, M failed" and gives the exit status. One test
 * program per translation unit includes this once.
 */
#ifndef FC_TEST_CHECK_H
#define FC_TEST_CHECK_H

#include <math.h>
#include <stdio.h>

#include "fricomp.h"

static int g_passed, g_failed;

#define CHECK(cond)                                                                                                    \
    do {                                                                                                               \
        if (cond) {                                                                                                    \
            ++g_passed;                                                                                                \
        } else {                                                                                                       \
            ++g_failed;                                                                                                \
            printf("FAIL %s:%d: %s\n", __FILE__, __LINE__, #cond);                                                     \
        }                                                                                                              \
    } while (0)

#define CHECK_STATUS(expr, expected)                                                                                   \
    do {                                                                                                               \
        fc_status_t st_ = (expr);                                                                                      \
        if (st_ == (expected)) {                                                                                       \
            ++g_passed;                                                                                                \
        } else {                                                                                                       \
            ++g_failed;                                                                                                \
            printf("FAIL %s:%d: %s returned %s, expected %s\n", __FILE__, __LINE__, #expr, fc_status_name(st_),        \
                   fc_status_name(expected));                                                                          \
        }                                                                                                              \
    } while (0)

#define CHECK_NEAR(a, b, tol)                                                                                          \
    do {                                                                                                               \
        double a_ = (double)(a), b_ = (double)(b);                                                                     \
        if (fabs(a_ - b_) <= (tol)) {                                                                                  \
            ++g_passed;                                                                                                \
        } else {                                                                                                       \
            ++g_failed;                                                                                                \
            printf("FAIL %s:%d: %s = %.17g, expected %s = %.17g (tol %g)\n", __FILE__, __LINE__, #a, a_, #b, b_,       \
                   (double)(tol));                                                                                     \
        }                                                                                                              \
    } while (0)

static int check_summary(const char *name)
{
    printf("%s: %d passed, %d failed\n", name, g_passed, g_failed);
    return g_failed == 0 ? 0 : 1;
}

#endif
