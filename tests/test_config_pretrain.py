"""[controller.pretrain]: NNI pre-training from a scenario file."""

import pytest

from fricomp import config

BASE = """
[controller]
kind = "{kind}"
[controller.pretrain]
{pretrain}
[reference]
kind = "sine"
[simulation]
duration = 4.0
"""


@pytest.mark.parametrize(
    "line,key",
    [
        ("duration = 0.0", "controller.pretrain.duration"),
        ("duration = -1.0", "controller.pretrain.duration"),
        ("dither = -0.1", "controller.pretrain.dither"),
        ("dither = nan", "controller.pretrain.dither"),
        ('excitation = "noise"', "controller.pretrain.excitation"),
        ("amplitude = 0.0", "controller.pretrain.amplitude"),
        ("jacobian_floor_fraction = -0.5", "controller.pretrain.jacobian_floor_fraction"),
        ("epochs = 3", "controller.pretrain.epochs"),
    ],
    ids=lambda v: v if isinstance(v, str) and "=" in v else "",
)
def test_bad_pretrain_values_name_the_key(line, key):
    with pytest.raises(config.ConfigError) as err:
        config.loads(BASE.format(kind="neurofuzzy", pretrain=line))
    assert str(err.value).startswith(key)
    assert "\n" not in str(err.value)


def test_pretrain_only_for_neurofuzzy():
    with pytest.raises(config.ConfigError, match="^controller.pretrain"):
        config.loads(BASE.format(kind="pi", pretrain="duration = 5.0"))


@pytest.mark.parametrize("excitation", ["levels", "chirp"])
def test_pretrained_scenario_identifies_a_positive_gain_and_sets_the_floor(excitation):
    s = config.loads(BASE.format(kind="neurofuzzy", pretrain=f'excitation = "{excitation}"'))
    assert s.controller.jacobian_floor_fraction == 0.8
    sim = s.simulation()
    floor = sim.jacobian_floor  # the floor in force, through the C getter
    assert 0.8 * 0.03 < floor < 0.8 * 0.08  # 0.8 x an identified dw/dT near the true 0.0677
    res = sim.run(s.reference)
    assert res.metrics("sine")["faults"] == 0


def test_floor_fraction_zero_means_no_floor():
    s = config.loads(BASE.format(kind="neurofuzzy", pretrain="jacobian_floor_fraction = 0.0"))
    assert s.controller.jacobian_floor_fraction is None
    assert s.simulation().jacobian_floor == float("-inf")
