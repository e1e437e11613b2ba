"""docs/firmware.md followed as written: its file list and its two C snippets, built and run.

A firmware engineer compiles exactly the files the guide lists ("Compile these files: ..."),
pastes the timer-interrupt example and the validation example, and fills in only what the
snippets leave to the application (the timers' registers, CPR, set_torque, log_line). This
script does that on the host, in float and in double, with -std=c99 -Wall -Wextra -Wpedantic
-Werror and UBSan, and runs the results:

- the interrupt example: controller_setup() succeeds, the encoder timer is a 16-bit counter
  (TIM3 of an STM32) stepped 3 counts per period through its wrap-around, and every velocity
  the handler passes to fc_controller_step is 3 counts per period (none is a wrap-around
  jump); every torque is finite and within the snippet's 2 N*m;
- the validation example prints the line its comment shows.

    python3 firmware_doc.py [CC]      (tests/c/Makefile: part of `make ctest`)
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
CORE = os.path.join(ROOT, "csrc", "fricomp")
DOC = os.path.join(ROOT, "docs", "firmware.md")
FLAGS = ["-std=c99", "-Wall", "-Wextra", "-Wpedantic", "-Werror", "-O1", "-g"]
SAN = ["-fsanitize=undefined,float-cast-overflow", "-fno-sanitize-recover=all"]

TIMER_PRELUDE = r"""
#include <stdint.h>
#include <stdio.h>
#include <math.h>
#include "fc_recommended.h"
/* what the snippet leaves to the MCU and the application */
typedef struct { volatile uint32_t CNT, SR; } timer_regs_t;
static timer_regs_t tim2, tim3;
#define TIM2 (&tim2)
#define TIM3 (&tim3)
#define CPR 4096
static int bad;
static double seen_measured;
static void set_torque(fc_real_t t)
{
    if (!(fabs((double)t) <= 2.0)) {
        ++bad;
        printf("FAIL torque %g\n", (double)t);
    }
}
/* the velocity the handler computed, on its way to the controller */
static fc_real_t seen_step(fc_controller_t *c, fc_real_t reference, fc_real_t measured)
{
    seen_measured = (double)measured;
    return fc_controller_step(c, reference, measured);
}
#define fc_controller_step seen_step
int controller_setup(void);
void TIM2_IRQHandler(void);
"""

TIMER_MAIN = r"""
int main(void)
{
    const double expected = 3 * 6.283185307179586 / (CPR * 0.001);
    long k, wrapped = 0;
    if (controller_setup() != 0) {
        printf("FAIL controller_setup\n");
        return 1;
    }
    velocity_ref = 1;
    for (k = 0; k < 30000; ++k) { /* 3 counts per ms: the 16-bit counter wraps after 21 845 ms */
        uint32_t next = (tim3.CNT + 3) & 0xFFFFu;
        wrapped += next < tim3.CNT;
        tim3.CNT = next;
        TIM2_IRQHandler();
        if (!(fabs(seen_measured - expected) <= 1e-4 * expected)) {
            if (++bad < 5)
                printf("FAIL sample %ld: w = %g rad/s, expected %g\n", k, seen_measured, expected);
        }
    }
    if (wrapped != 1) {
        printf("FAIL the counter wrapped %ld times\n", wrapped);
        ++bad;
    }
    printf("firmware.md timer example (%s): %s\n", sizeof(fc_real_t) == 4 ? "float" : "double", bad ? "FAIL" : "ok");
    return bad != 0;
}
"""

VALIDATE_PRELUDE = r"""
#include <stdarg.h>
#include <stdio.h>
#include "fc_recommended.h"
static void log_line(const char *format, ...)
{
    va_list args;
    va_start(args, format);
    vprintf(format, args);
    va_end(args);
    printf("\n");
}
int main(void)
{
    fc_controller_config_t cfg = fc_controller_recommended_config(1);
    cfg.neurofuzzy.nfn.terms[0] = FC_NFN_MAX_TERMS + 1;
    {
"""

VALIDATE_MAIN = r"""
    }
    return 0;
}
"""


def main() -> int:
    cc = sys.argv[1] if len(sys.argv) > 1 else "cc"
    with open(DOC, encoding="utf-8") as fh:
        doc = fh.read()
    listed = re.search(r"Compile these files: `([^`]+)`", doc)
    assert listed, "docs/firmware.md: no 'Compile these files: `...`'"
    sources = [os.path.join(CORE, name) for name in listed.group(1).split()]
    snippets = re.findall(r"```c\n(.*?)```", doc, flags=re.S)
    timer = [s for s in snippets if "TIM2_IRQHandler" in s]
    validate = [s for s in snippets if "fc_controller_validate" in s]
    assert len(timer) == 1 and len(validate) == 1, "docs/firmware.md: the two C examples not found"
    expected = re.search(r'e\.g\. (FC_ERR_\w+): "([^"]+)"', validate[0])
    assert expected, "the validation example's comment shows no output"
    failed = 0
    with tempfile.TemporaryDirectory() as tmp:
        for name, prelude, body, tail in (
            ("timer", TIMER_PRELUDE, timer[0], TIMER_MAIN),
            ("validate", VALIDATE_PRELUDE, validate[0], VALIDATE_MAIN),
        ):
            for precision, defines in (("double", []), ("float", ["-DFC_USE_FLOAT"])):
                src = os.path.join(tmp, f"{name}.c")
                exe = os.path.join(tmp, f"{name}_{precision}")
                with open(src, "w", encoding="utf-8") as fh:
                    fh.write(prelude + body + tail)
                cmd = [cc, *FLAGS, *SAN, *defines, f"-I{CORE}", "-o", exe, src, *sources, "-lm"]
                build = subprocess.run(cmd, capture_output=True, text=True)
                if build.returncode != 0:
                    print(f"FAIL docs/firmware.md {name} example ({precision}) with the listed files:")
                    print(build.stdout + build.stderr)
                    failed += 1
                    continue
                run = subprocess.run([exe], capture_output=True, text=True)
                out = run.stdout.strip()
                if name == "validate":
                    want = f"{expected.group(1)}: {expected.group(2)}"
                    ok = run.returncode == 0 and out == want
                    print(f"firmware.md validation example ({precision}): {'ok' if ok else 'FAIL'}: {out!r}")
                    if not ok:
                        print(f"  expected {want!r}")
                else:
                    ok = run.returncode == 0
                    print(out + run.stderr)
                failed += not ok
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
