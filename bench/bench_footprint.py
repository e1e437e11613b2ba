"""Footprint: the flash and RAM a firmware needs for the fricomp core.

Compiles every csrc/fricomp/*.c with ``-Os`` (``-ffunction-sections
-fdata-sections``), in single precision (``-DFC_USE_FLOAT``) and in double, for
the host compiler and, when ``arm-none-eabi-gcc`` is installed, for a Cortex-M4F
(``-mcpu=cortex-m4 -mthumb -mfloat-abi=hard -mfpu=fpv4-sp-d16``). Reports:

- ``.text/.data/.bss`` of every object (``size``), and the sums for
  * the neuro-fuzzy controller alone: fc_controller, fc_pi, fc_nni, fc_nfn,
    fc_baselines, fc_rng, fc_types (what a firmware compiles);
  * fc_plant + fc_friction, which fc_controller.o references only for the
    simulator's ORACLE kind (a linker with --gc-sections drops most of it);
  * the whole core (with the simulator, plant and sensor models);
- ``sizeof`` of fc_controller_t, fc_controller_config_t, fc_nfc_params_t and
  fc_sim_t: the RAM of one instance (a tiny C program prints them on the host;
  for ARM they are read from the symbol sizes of a compiled object);
- on ARM, a linked firmware (newlib-nano, --gc-sections) that calls
  fc_controller_init once and fc_controller_step from a timer interrupt
  handler, minus the same firmware without fricomp: the flash the controller
  really costs, libm included.

The core's state lives in the structs (no heap), so RAM = sizeof(fc_controller_t)
+ the stack of one fc_controller_step; .bss/.data of the core objects are 0.

    .venv/bin/python bench/bench_footprint.py [--cc cc] [--no-arm]
"""
from __future__ import annotations

import argparse
import glob
import os
import re
import shutil
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
CORE = os.path.join(ROOT, "csrc", "fricomp")
CONTROLLER = ["fc_controller", "fc_pi", "fc_nni", "fc_nfn", "fc_baselines", "fc_rng", "fc_types"]
ORACLE_DEPS = ["fc_plant", "fc_friction"]
STRUCTS = ["fc_controller_t", "fc_controller_config_t", "fc_nfc_params_t", "fc_sim_t"]
COMMON = ["-std=c99", "-Os", "-Wall", "-Wextra", "-Werror", "-ffunction-sections", "-fdata-sections", f"-I{CORE}"]
# functions one fc_controller_step of the neuro-fuzzy kind can run (their frames summed: a bound, not every one nests)
STEP_PATH = ["fc_controller_step", "fc_nni_forward", "fc_nni_jacobian", "fc_nni_learn", "fc_nfn_learn",
             "fc_nfn_gradient", "fc_nfn_forward", "fc_pi_candidate", "fc_pi_output", "fc_pi_commit",
             "fc_pi_saturate", "fc_rng_uniform"]
SETUP = ["fc_controller_default_config", "fc_controller_init", "fc_controller_check_params", "fc_controller_set_params",
         "fc_controller_get_params"]
ARM = ["-mcpu=cortex-m4", "-mthumb", "-mfloat-abi=hard", "-mfpu=fpv4-sp-d16"]

SIZEOF_C = "#include <stdio.h>\n#include \"fricomp.h\"\nint main(void)\n{\n" + "".join(
    f'    printf("{s} %lu\\n", (unsigned long)sizeof({s}));\n' for s in STRUCTS) + "    return 0;\n}\n"
# for a cross target that cannot run: one array per struct, sized by sizeof, read back with nm -S
SIZEOF_NM_C = "#include \"fricomp.h\"\n" + "".join(f"char sizeof_{s}[sizeof({s})];\n" for s in STRUCTS)

FIRMWARE_C = r"""
#include "fricomp.h"
/* a minimal firmware: init once, step from a timer interrupt at 1 kHz */
volatile float g_reference, g_measured, g_torque;
#ifdef WITH_FRICOMP
static fc_controller_t ctrl;
void SysTick_Handler(void)
{
    g_torque = (float)fc_controller_step(&ctrl, g_reference, g_measured, 0);
}
#else
void SysTick_Handler(void) { g_torque = g_reference - g_measured; }
#endif
int main(void)
{
#ifdef WITH_FRICOMP
    fc_controller_config_t cfg = fc_controller_default_config();
    cfg.kind = FC_CONTROLLER_NEUROFUZZY;
    cfg.period = 0.001f;
    if (fc_controller_init(&ctrl, &cfg) != FC_OK)
        return 1;
#endif
    for (;;)
        SysTick_Handler();
}
"""


def sh(cmd, **kw):
    return subprocess.run(cmd, check=True, capture_output=True, text=True, **kw)


def berkeley(size_tool, paths):
    """{path: (text, data, bss)} from `size` (Berkeley format)."""
    out = sh([size_tool, *paths]).stdout.splitlines()[1:]
    res = {}
    for line in out:
        f = line.split()
        res[f[5]] = (int(f[0]), int(f[1]), int(f[2]))
    return res


def compile_core(cc, flags, tmp):
    objs = {}
    for src in sorted(glob.glob(os.path.join(CORE, "*.c"))):
        name = os.path.splitext(os.path.basename(src))[0]
        obj = os.path.join(tmp, name + ".o")
        sh([cc, *COMMON, *flags, "-fstack-usage", "-c", "-o", obj, src], cwd=tmp)
        objs[name] = obj
    return objs


def stack_frames(tmp):
    """{function: frame bytes} from the -fstack-usage files (file:line:col:name<TAB>bytes<TAB>kind)."""
    res = {}
    for su in glob.glob(os.path.join(tmp, "*.su")):
        with open(su) as fh:
            for line in fh:
                where, size, _kind = line.rstrip("\n").split("\t")
                res[where.rsplit(":", 1)[1]] = int(size)
    return res


def host_sizeof(cc, flags, tmp, objs):
    src = os.path.join(tmp, "sizeof.c")
    exe = os.path.join(tmp, "sizeof")
    with open(src, "w") as fh:
        fh.write(SIZEOF_C)
    sh([cc, *COMMON, *flags, "-o", exe, src, *objs.values(), "-lm"])
    return {k: int(v) for k, v in (line.split() for line in sh([exe]).stdout.splitlines())}


def nm_sizeof(cc, nm, flags, tmp):
    src = os.path.join(tmp, "sizeof_nm.c")
    obj = os.path.join(tmp, "sizeof_nm.o")
    with open(src, "w") as fh:
        fh.write(SIZEOF_NM_C)
    sh([cc, *COMMON, *flags, "-fno-common", "-c", "-o", obj, src])
    res = {}
    for line in sh([nm, "-S", obj]).stdout.splitlines():
        m = re.match(r"[0-9a-f]+ ([0-9a-f]+) \w sizeof_(\w+)$", line)
        if m:
            res[m.group(2)] = int(m.group(1), 16)
    return res


def arm_firmware(cc, size_tool, flags, tmp, with_fricomp):
    src = os.path.join(tmp, "firmware.c")
    elf = os.path.join(tmp, f"firmware_{int(with_fricomp)}.elf")
    with open(src, "w") as fh:
        fh.write(FIRMWARE_C)
    defs = ["-DWITH_FRICOMP"] if with_fricomp else []
    srcs = sorted(glob.glob(os.path.join(CORE, "*.c"))) if with_fricomp else []
    sh([cc, *COMMON, *flags, *defs, "--specs=nano.specs", "--specs=nosys.specs", "-Wl,--gc-sections",
        "-o", elf, src, *srcs, "-lm"])
    return berkeley(size_tool, [elf])[elf]


def table(sizes, objs):
    rows = []
    total = [0, 0, 0]
    for name in sorted(objs):
        t = sizes[objs[name]]
        rows.append((name, *t))
    return rows


def group_sum(sizes, objs, names):
    return tuple(sum(sizes[objs[n]][i] for n in names if n in objs) for i in range(3))


def report_target(label, cc, size_tool, nm, flags, run_sizeof, firmware):
    with tempfile.TemporaryDirectory() as tmp:
        objs = compile_core(cc, flags, tmp)
        sizes = berkeley(size_tool, list(objs.values()))
        print(f"\n## {label}: {os.path.basename(cc)} {' '.join(flags)} -Os")
        print(f"  {'object':<16}{'.text':>8}{'.data':>8}{'.bss':>8}")
        for name, text, data, bss in table(sizes, objs):
            mark = "*" if name in CONTROLLER else ("o" if name in ORACLE_DEPS else " ")
            print(f"  {mark}{name:<15}{text:>8}{data:>8}{bss:>8}")
        groups = (("controller alone (*)", CONTROLLER), ("oracle deps (o)", ORACLE_DEPS),
                  ("whole core", list(objs)))
        for gl, names in groups:
            t, d, b = group_sum(sizes, objs, names)
            print(f"  {gl:<22}{t:>8}{d:>8}{b:>8}   flash {t + d} B, static RAM {d + b} B")
        sz = host_sizeof(cc, flags, tmp, objs) if run_sizeof else nm_sizeof(cc, nm, flags, tmp)
        print("  sizeof [B]: " + ", ".join(f"{k} {v}" for k, v in sz.items()))
        frames = stack_frames(tmp)
        step = {f: frames[f] for f in STEP_PATH if f in frames}
        print(f"  stack of one neuro-fuzzy step <= {sum(step.values())} B (sum of the frames of "
              f"{', '.join(f'{k} {v}' for k, v in step.items())}; libm not counted)")
        print("  stack of the setup calls [B]: " + ", ".join(f"{f} {frames[f]}" for f in SETUP if f in frames))
        if firmware:
            base = arm_firmware(cc, size_tool, flags, tmp, False)
            full = arm_firmware(cc, size_tool, flags, tmp, True)
            diff = tuple(f - b for f, b in zip(full, base))
            print(f"  linked firmware (newlib-nano, --gc-sections): text/data/bss {full[0]}/{full[1]}/{full[2]} B; "
                  f"without fricomp {base[0]}/{base[1]}/{base[2]} B")
            print(f"  => the neuro-fuzzy controller costs {diff[0] + diff[1]} B of flash (text {diff[0]} + data "
                  f"{diff[1]}, libm included) and {diff[1] + diff[2]} B of static RAM (= sizeof(fc_controller_t) "
                  f"{sz['fc_controller_t']} + libm/newlib state), plus the stack of one step")


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cc", default=os.environ.get("CC", "cc"))
    ap.add_argument("--no-arm", action="store_true", help="skip the Cortex-M4F build even when the compiler is present")
    args = ap.parse_args()
    size_tool = shutil.which("size")
    if not size_tool:
        print("bench_footprint: `size` (binutils) not found", file=sys.stderr)
        return 1
    print("# fricomp core footprint (-Os; * = needed by the neuro-fuzzy controller, "
          "o = referenced by it only for the ORACLE kind)")
    for label, flags in (("host, float", ["-DFC_USE_FLOAT"]), ("host, double", [])):
        report_target(label, args.cc, size_tool, shutil.which("nm"), flags, True, False)
    arm_cc = shutil.which("arm-none-eabi-gcc")
    if args.no_arm:
        print("\n## Cortex-M4F: skipped (--no-arm)")
    elif not arm_cc:
        print("\n## Cortex-M4F: arm-none-eabi-gcc not found, skipped "
              "(Debian: apt-get install gcc-arm-none-eabi libnewlib-arm-none-eabi)")
    else:
        arm_size, arm_nm = shutil.which("arm-none-eabi-size"), shutil.which("arm-none-eabi-nm")
        report_target("Cortex-M4F, float", arm_cc, arm_size, arm_nm, [*ARM, "-DFC_USE_FLOAT"], False, True)
        report_target("Cortex-M4F, double (software double: for comparison only)", arm_cc, arm_size, arm_nm, ARM,
                      False, True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
