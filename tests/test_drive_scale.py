"""bench/drive_scale.py end to end, tiny: the default at another control rate and another torque scale.

Two rates (100 Hz, 1 kHz), two torque scales (1/10, 10), one seed, on bench/user_table.py's
independent simulator with the 2 ms current-loop lag; what is asserted is what the settings are
for: at 100 Hz tuned_period cuts the stuck time and the RMS of the per-sample default, at 1 kHz
it changes nothing (factor 1); across torque scales the default tracks as the nominal drive,
and without tuned_torque_limit the drive with 10 x the torques keeps sticking.
"""

from __future__ import annotations

import pytest

import bench_scripts

ds = bench_scripts.load("drive_scale")


def _rows(text: str) -> dict:
    """{(table, rate or scale, delay, controller): (stuck ms, RMS, max, phase cell)} from the printed tables."""
    out, table = {}, None
    for line in text.splitlines():
        if line.startswith("(a)"):
            table = "rate"
        elif line.startswith("(b)"):
            table = "scale"
        elif line.startswith("| ") and not line.startswith("| rate") and not line.startswith("| s |"):
            cells = [c.strip() for c in line.strip("|").split("|")]
            if table == "rate":
                key, delay, cells = cells[0], int(cells[1]), cells[2:]
            else:
                key, delay, cells = cells[0], 0, cells[1:]
            out[(table, key, delay, cells[0])] = (float(cells[1]), float(cells[2]), float(cells[3]), cells[4])
    return out


@pytest.fixture(scope="module")
def printed():
    import contextlib
    import io

    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        rc = ds.main(
            ["--rates", "100", "1000", "--delays", "0", "--scales", "0.1", "10", "--seeds", "1", "--workers", "1"]
        )
    assert rc == 0
    return buf.getvalue()


def test_both_tables_have_every_row(printed):
    rows = _rows(printed)
    assert len(rows) == 12
    for label in ("PI", "default", "setting off"):
        for rate in ("100 Hz", "1 kHz"):
            assert ("rate", rate, 0, label) in rows
        for s in ("0.1", "10"):
            assert ("scale", s, 0, label) in rows
    assert all(cell.startswith("COMPENSATE 1/1") for (*_, c), (*_, cell) in rows.items() if c != "PI")


def test_tuned_period_at_100_hz_and_factor_one_at_1_khz(printed):
    rows = _rows(printed)
    pi, nf, off = (rows[("rate", "100 Hz", 0, c)] for c in ("PI", "default", "setting off"))
    assert nf[0] <= 0.1 * pi[0] and nf[1] <= 0.3 * pi[1]  # measured 10 ms (one sample) against 167, RMS 0.04 / 0.18
    assert nf[0] < 0.5 * off[0] and nf[1] < 0.6 * off[1]  # per sample as tuned at 1 kHz: 77 ms, 0.11
    assert rows[("rate", "1 kHz", 0, "default")][:3] == rows[("rate", "1 kHz", 0, "setting off")][:3]


def test_tuned_torque_limit_across_scales(printed):
    rows = _rows(printed)
    small, large = rows[("scale", "0.1", 0, "default")], rows[("scale", "10", 0, "default")]
    assert small[:3] == pytest.approx(large[:3], abs=2e-3)  # scale-invariant (not bit-exact: 0.1, 10 are not 2^k)
    pi, off = rows[("scale", "10", 0, "PI")], rows[("scale", "10", 0, "setting off")]
    assert large[0] <= 0.1 * pi[0] < off[0]  # unscaled, T2's 2 N·m weight bound caps the compensation


def test_tuned_latency_paces_only_a_late_loop():
    """--rate-off tuned_latency: at 100 Hz without delay the loop answers within tuned_latency (one period, 10 ms),
    so the pace is the same with the setting off; with a period of delay (20 ms) the paced default overshoots less
    (max error 0.40 against 0.63 rad/s, medians of 3 seeds; seed 1 here: 0.37 against 0.44)."""
    import contextlib
    import io

    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        argv = ["--rates", "100", "--delays", "0", "1", "--delayed-rates", "100", "--scales", "--seeds", "1"]
        assert ds.main([*argv, "--workers", "1", "--rate-off", "tuned_latency"]) == 0
    text = buf.getvalue()
    assert "'setting off': tuned_latency = 0." in text
    rows = _rows(text)
    assert rows[("rate", "100 Hz", 0, "default")][:3] == rows[("rate", "100 Hz", 0, "setting off")][:3]
    late, unpaced = rows[("rate", "100 Hz", 1, "default")], rows[("rate", "100 Hz", 1, "setting off")]
    assert late[2] < 0.9 * unpaced[2] and late[1] < 1.1 * unpaced[1]


def test_bad_options_are_one_line_errors(capsys):
    for argv, field in ((["--rates", "1e7"], "--rates"), (["--seeds", "0"], "--seeds"), (["--lag", "-1"], "--lag")):
        with pytest.raises(SystemExit) as exc:
            ds.main(argv)
        assert exc.value.code == 2
        err = capsys.readouterr().err
        assert field in err and len(err.strip().splitlines()) == 1
