"""Footprint: the flash and RAM a firmware needs for the fricomp core.

Compiles every csrc/fricomp/*.c with ``-Os`` (``-ffunction-sections
-fdata-sections``), in single precision (``-DFC_USE_FLOAT``) and in double, for
the host compiler and, when ``arm-none-eabi-gcc`` is installed, for a Cortex-M4F
(``-mcpu=cortex-m4 -mthumb -mfloat-abi=hard -mfpu=fpv4-sp-d16``). Reports:

- ``.text/.data/.bss`` of every object (``size``), and the sums for
  * the neuro-fuzzy controller alone: fc_controller, fc_commission, fc_pi, fc_nni, fc_nfn,
    fc_baselines, fc_rng, fc_types (what a firmware compiles);
  * fc_plant + fc_friction, the simulator's plant and friction models, which the
    controller does not reference (its ORACLE kind takes the true friction as a
    feed-forward input from the simulation loop): 0 B in a controller's link;
  * the whole core (with the simulator, plant and sensor models);
- ``sizeof`` of fc_controller_t, fc_controller_config_t, fc_nfc_params_t and
  fc_sim_t: the RAM of one instance (a tiny C program prints them on the host;
  for ARM they are read from the symbol sizes of a compiled object);
- on ARM the figures come from the firmware build that the Cortex-M4F test runs on
  QEMU (firmware/Makefile, its flags and objects): the linked firmware of the
  controller alone (firmware/controller_only.c: init once, one step per period,
  --gc-sections), split by its link map into the core's objects, libm and the rest
  (start-up, newlib, semihosting), and the same link with the core built -DFC_NO_FIELD_TEXT
  (no validator field names or rules); and, when qemu-system-arm is installed, the stack
  high-water marks measured on the target by stack painting (`make -C firmware test`).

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
CONTROLLER = ["fc_controller", "fc_commission", "fc_pi", "fc_nni", "fc_nfn", "fc_baselines", "fc_rng", "fc_types"]
ORACLE_DEPS = ["fc_plant", "fc_friction"]
STRUCTS = ["fc_controller_t", "fc_controller_config_t", "fc_nfc_params_t", "fc_sim_t"]
COMMON = ["-std=c99", "-Os", "-Wall", "-Wextra", "-Werror", "-ffunction-sections", "-fdata-sections", f"-I{CORE}"]
# functions one fc_controller_step of the neuro-fuzzy kind can run (their frames summed: a bound, not every one nests)
STEP_PATH = [
    "fc_controller_step",
    "fc_controller_step_inputs",
    "fc_nni_forward",
    "fc_nni_jacobian",
    "fc_nni_learn",
    "fc_nfn_learn",
    "fc_nfn_gradient",
    "fc_nfn_forward",
    "fc_pi_candidate",
    "fc_pi_output",
    "fc_pi_commit",
    "fc_pi_saturate",
    "fc_rng_uniform",
]
SETUP = [
    "fc_controller_default_config",
    "fc_controller_init",
    "fc_controller_check_params",
    "fc_controller_set_params",
    "fc_controller_get_params",
]
ARM = ["-mcpu=cortex-m4", "-mthumb", "-mfloat-abi=hard", "-mfpu=fpv4-sp-d16"]

SIZEOF_C = (
    '#include <stdio.h>\n#include "fricomp.h"\nint main(void)\n{\n'
    + "".join(f'    printf("{s} %lu\\n", (unsigned long)sizeof({s}));\n' for s in STRUCTS)
    + "    return 0;\n}\n"
)
# for a cross target that cannot run: one array per struct, sized by sizeof, read back with nm -S
SIZEOF_NM_C = '#include "fricomp.h"\n' + "".join(f"char sizeof_{s}[sizeof({s})];\n" for s in STRUCTS)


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


def table(sizes, objs):
    rows = []
    for name in sorted(objs):
        t = sizes[objs[name]]
        rows.append((name, *t))
    return rows


def group_sum(sizes, objs, names):
    return tuple(sum(sizes[objs[n]][i] for n in names if n in objs) for i in range(3))


def report_target(label, cc, size_tool, nm, flags, run_sizeof, objdir=None):
    """Sizes of the core objects: compiled here into a temporary folder, or the ones in
    `objdir` (the firmware build's, with their .su files)."""
    with tempfile.TemporaryDirectory() as tmp:
        if objdir:
            objs = {os.path.splitext(os.path.basename(o))[0]: o for o in sorted(glob.glob(os.path.join(objdir, "*.o")))}
            su_dir = objdir
        else:
            objs = compile_core(cc, flags, tmp)
            su_dir = tmp
        sizes = berkeley(size_tool, list(objs.values()))
        print(f"\n## {label}: {os.path.basename(cc)} {' '.join(flags)} -Os")
        print(f"  {'object':<16}{'.text':>8}{'.data':>8}{'.bss':>8}")
        for name, text, data, bss in table(sizes, objs):
            mark = "*" if name in CONTROLLER else ("o" if name in ORACLE_DEPS else " ")
            print(f"  {mark}{name:<15}{text:>8}{data:>8}{bss:>8}")
        groups = (("controller alone (*)", CONTROLLER), ("oracle deps (o)", ORACLE_DEPS), ("whole core", list(objs)))
        for gl, names in groups:
            t, d, b = group_sum(sizes, objs, names)
            print(f"  {gl:<22}{t:>8}{d:>8}{b:>8}   flash {t + d} B, static RAM {d + b} B")
        sz = host_sizeof(cc, flags, tmp, objs) if run_sizeof else nm_sizeof(cc, nm, flags, tmp)
        print("  sizeof [B]: " + ", ".join(f"{k} {v}" for k, v in sz.items()))
        frames = stack_frames(su_dir)
        step = {f: frames[f] for f in STEP_PATH if f in frames}
        print(
            f"  stack of one neuro-fuzzy step <= {sum(step.values())} B (sum of the frames of "
            f"{', '.join(f'{k} {v}' for k, v in step.items())}; libm not counted)"
        )
        print("  stack of the setup calls [B]: " + ", ".join(f"{f} {frames[f]}" for f in SETUP if f in frames))


FIRMWARE = os.path.join(ROOT, "firmware")
# an input section of a GNU ld map: name, then (on the same or the next line) address, size, file
MAP_SECTION = re.compile(r"^ (\.\S+|COMMON)(?:[ \t]*\n[ \t]+|[ \t]+)0x([0-9a-f]+)[ \t]+0x([0-9a-f]+)[ \t]+(\S+)$", re.M)


def map_sizes(path):
    """{owner: [flash, ram]} of the sections kept in a link, from its map file. Owners: each
    core object by name, "libm" (with its members), "other" (start-up, newlib, semihosting)."""
    with open(path) as fh:
        text = fh.read()
    text = text[text.index("Linker script and memory map") :]
    res, libm = {}, set()
    for name, _addr, size, owner in MAP_SECTION.findall(text):
        size = int(size, 16)
        if not size:
            continue
        if "/core/" in owner and owner.endswith(".o"):
            key = os.path.splitext(os.path.basename(owner))[0]
        elif "libm.a(" in owner:
            key = "libm"
            libm.add(owner.split("(")[1].rstrip(")").replace("lib_a-", "").replace(".o", ""))
        else:
            key = "other"
        flash_ram = res.setdefault(key, [0, 0])
        if name.startswith((".text", ".rodata", ".ARM", ".isr_vector")):
            flash_ram[0] += size
        elif name.startswith(".data"):
            flash_ram[0] += size
            flash_ram[1] += size
        elif name.startswith(".bss") or name == "COMMON":
            flash_ram[1] += size
    return res, sorted(libm)


def report_link(map_name, label):
    """Flash and static RAM of one link of the controller alone, by owner, from its map."""
    sizes, libm = map_sizes(os.path.join(FIRMWARE, "build", map_name))
    ctrl = [sum(sizes.get(n, [0, 0])[i] for n in CONTROLLER) for i in (0, 1)]
    oracle = [sum(sizes.get(n, [0, 0])[i] for n in ORACLE_DEPS) for i in (0, 1)]
    rest = [
        sum(v[i] for k, v in sizes.items() if k not in CONTROLLER + ORACLE_DEPS + ["libm", "other"]) for i in (0, 1)
    ]
    lm, other = sizes.get("libm", [0, 0]), sizes.get("other", [0, 0])
    print("  " + label)
    print(f"    controller objects (*)      flash {ctrl[0]:>6} B, static RAM {ctrl[1]} B")
    print(
        f"    fc_plant + fc_friction (o)  flash {oracle[0]:>6} B, static RAM {oracle[1]} B "
        "(the controller does not reference the plant; firmware/Makefile's test fails on such a symbol)"
    )
    if rest[0] or rest[1]:
        print(f"    other core objects          flash {rest[0]:>6} B, static RAM {rest[1]} B")
    print(f"    libm ({', '.join(libm)})  flash {lm[0]} B, static RAM {lm[1]} B")
    print(
        f"    => the core costs {ctrl[0] + oracle[0] + rest[0]} B of flash, {ctrl[0] + oracle[0] + rest[0] + lm[0]} B "
        f"with libm; its RAM is the controller instance (controller_only.c: static fc_controller_t) "
        f"plus the stack. Start-up, newlib and semihosting of the test: flash {other[0]} B, RAM {other[1]} B "
        "(not the core's)"
    )


def report_firmware(arm_cc, size_tool, nm):
    """The Cortex-M4F figures from firmware/'s build (and its QEMU run, if qemu is there)."""
    have_qemu = shutil.which("qemu-system-arm") is not None
    goals = ["build/controller_only.elf", "build/controller_only_notext.elf", "build/libm/closed_loop.elf"]
    if have_qemu:
        goals = ["test"]
    subprocess.run(["make", "-s", "-C", FIRMWARE, *goals], check=True, stdout=subprocess.DEVNULL)
    flags = sh(["make", "-s", "-C", FIRMWARE, "print-flags"]).stdout.split()
    report_target(
        "Cortex-M4F, float: the firmware build (firmware/Makefile)",
        arm_cc,
        size_tool,
        nm,
        [f for f in flags if f != "-Os" and not f.startswith("-I")],
        False,
        objdir=os.path.join(FIRMWARE, "build", "libm", "core"),
    )
    report_link(
        "controller_only.map",
        "linked firmware/build/controller_only.elf (one neuro-fuzzy controller: init, then one step per "
        "period; --gc-sections), from its link map:",
    )
    report_link(
        "controller_only_notext.map",
        "the same link, core built -DFC_NO_FIELD_TEXT (no validator field names or rules in flash), "
        "firmware/build/controller_only_notext.elf:",
    )
    if not have_qemu:
        print("  stack measured on the target: skipped (qemu-system-arm not found)")
        return
    measured = {}
    for out in (
        os.path.join(FIRMWARE, "build", "controller_only.out"),
        os.path.join(FIRMWARE, "build", "libm", "target.out"),
    ):
        with open(out) as fh:
            for line in fh:
                f = line.split()
                if f and f[0] in ("stack", "sizeof"):
                    measured[f"{f[0]} {f[1]}"] = int(f[2])
    print(
        "  measured on the target (QEMU mps2-an386, stack painting; bytes below the caller, libm included): "
        + ", ".join(f"{k.split(' ', 1)[1]} {v}" for k, v in measured.items() if k.startswith("stack"))
    )
    if "sizeof fc_controller_t" in measured:
        print(
            f"  RAM of one controller on the target: sizeof(fc_controller_t) {measured['sizeof fc_controller_t']} B "
            f"+ stack of a step {measured.get('stack fc_controller_step(neurofuzzy,alone)', '?')} B"
        )


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cc", default=os.environ.get("CC", "cc"))
    ap.add_argument("--no-arm", action="store_true", help="skip the Cortex-M4F build even when the compiler is present")
    args = ap.parse_args()
    size_tool = shutil.which("size")
    if not size_tool:
        print("bench_footprint: `size` (binutils) not found", file=sys.stderr)
        return 1
    print(
        "# fricomp core footprint (-Os; * = needed by the neuro-fuzzy controller, "
        "o = the plant and friction models, which it does not reference)"
    )
    for label, flags in (("host, float", ["-DFC_USE_FLOAT"]), ("host, double", [])):
        report_target(label, args.cc, size_tool, shutil.which("nm"), flags, True)
    arm_cc = shutil.which("arm-none-eabi-gcc")
    if args.no_arm:
        print("\n## Cortex-M4F: skipped (--no-arm)")
    elif not arm_cc:
        print(
            "\n## Cortex-M4F: arm-none-eabi-gcc not found, skipped "
            "(Debian: apt-get install gcc-arm-none-eabi libnewlib-arm-none-eabi)"
        )
    else:
        arm_size, arm_nm = shutil.which("arm-none-eabi-size"), shutil.which("arm-none-eabi-nm")
        report_firmware(arm_cc, arm_size, arm_nm)
        report_target("Cortex-M4F, double (software double: for comparison only)", arm_cc, arm_size, arm_nm, ARM, False)
    return 0


if __name__ == "__main__":
    sys.exit(main())
