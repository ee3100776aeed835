"""A study's `sample:` section: reproducible points, their distributions, their cases and ids, and the errors
of a bad section."""

from __future__ import annotations

import math

import numpy as np
import pytest

from isphcli.config.errors import ConfigError
from isphcli.config.models import Sample
from isphcli.config.sampling import design_points, sample_index, sample_label
from isphcli.config.study import load_study
from tests.config.test_study import write_study

SAMPLED = """\
base: ../configs/small.yaml
set:
  time.end: 0.2
sample:
  method: {method}
  samples: {samples}
  seed: {seed}
  parameters:
    numerics.shifting: {{low: 0.02, high: 0.08}}
    numerics.viscosity_ratio: {{distribution: loguniform, low: 30, high: 1000}}
"""


def sampled(method="lhs", samples=8, seed=3, extra=""):
    return SAMPLED.format(method=method, samples=samples, seed=seed) + extra


def test_cases_are_the_points_with_stable_ids_and_recorded_values(study_dir):
    study = load_study(write_study(study_dir, sampled()))
    assert [c.case_id for c in study.cases] == [f"sample={i:03d}" for i in range(8)]
    assert [c.sample_index for c in study.cases] == list(range(8))
    assert study.varied_keys == ["numerics.shifting", "numerics.viscosity_ratio"]
    points = design_points(study.config.sample)
    for case, point in zip(study.cases, points):
        assert case.config.numerics.shifting == point["numerics.shifting"]
        assert case.config.numerics.viscosity_ratio == point["numerics.viscosity_ratio"]
        assert case.overrides["time.end"] == 0.2 and case.config.time.end == 0.2  # `set` still applies
    assert sample_index("scheme=WHM,sample=012") == 12 and sample_index("viscosity_ratio=100") is None
    assert sample_label(7, 40) == "sample=007" and sample_label(7, 5120) == "sample=0007"


@pytest.mark.parametrize("method,samples,runs", [("lhs", 5, 5), ("sobol", 8, 8), ("saltelli", 4, 16)])
def test_sampling_is_reproducible_with_the_seed(study_dir, method, samples, runs):
    first = load_study(write_study(study_dir, sampled(method, samples, seed=11)))
    again = load_study(write_study(study_dir, sampled(method, samples, seed=11), name="again.yaml"))
    other = load_study(write_study(study_dir, sampled(method, samples, seed=12), name="other.yaml"))
    def values(study):
        return [(c.config.numerics.shifting, c.config.numerics.viscosity_ratio) for c in study.cases]

    assert len(first.cases) == runs == first.config.sample.runs
    assert values(first) == values(again)
    assert values(first) != values(other)


def test_saltelli_design_is_salib_s_blocks(study_dir):
    study = load_study(write_study(study_dir, sampled("saltelli", 4)))
    x = np.array([[c.config.numerics.shifting, c.config.numerics.viscosity_ratio] for c in study.cases])
    blocks = x.reshape(4, 4, 2)  # N blocks of k + 2 rows: A, AB_1, AB_2, B
    a, ab1, ab2, b = blocks[:, 0], blocks[:, 1], blocks[:, 2], blocks[:, 3]
    assert np.array_equal(ab1[:, 0], b[:, 0]) and np.array_equal(ab1[:, 1], a[:, 1])
    assert np.array_equal(ab2[:, 0], a[:, 0]) and np.array_equal(ab2[:, 1], b[:, 1])


def test_log_uniform_samples_lie_in_range_and_are_uniform_in_log():
    from scipy.stats import kstest

    sample = Sample.model_validate({"method": "lhs", "samples": 400, "seed": 5, "parameters": {
        "numerics.viscosity_ratio": {"distribution": "loguniform", "low": 30, "high": 1000}}})
    x = np.array([p["numerics.viscosity_ratio"] for p in design_points(sample)])
    assert x.min() >= 30 and x.max() <= 1000
    u = np.log(x / 30) / math.log(1000 / 30)
    assert kstest(u, "uniform").pvalue > 0.5  # a Latin hypercube is much more even than random draws
    # each of ten equal bins in log holds a tenth of the points (Latin hypercube strata), not of the range
    counts, _ = np.histogram(u, bins=10, range=(0, 1))
    assert counts.tolist() == [40] * 10
    assert np.median(x) == pytest.approx(math.sqrt(30 * 1000), rel=0.02)


def test_normal_samples_have_the_mean_and_std():
    sample = Sample.model_validate({"method": "sobol", "samples": 1024, "seed": 2, "parameters": {
        "numerics.cfl": {"distribution": "normal", "mean": 0.2, "std": 0.01}}})
    x = np.array([p["numerics.cfl"] for p in design_points(sample)])
    assert x.mean() == pytest.approx(0.2, abs=1e-4) and x.std() == pytest.approx(0.01, rel=0.02)


def test_sample_combined_with_a_grid_is_their_outer_product(study_dir):
    study = load_study(write_study(study_dir, sampled(samples=3, extra="vary:\n  numerics.scheme: [WHM, WAM]\n")))
    assert [c.case_id for c in study.cases] == [f"scheme={s},sample={i:03d}" for s in ("WHM", "WAM") for i in range(3)]
    assert study.varied_keys == ["numerics.scheme", "numerics.shifting", "numerics.viscosity_ratio"]
    whm, wam = study.cases[:3], study.cases[3:]
    assert [c.config.numerics.shifting for c in whm] == [c.config.numerics.shifting for c in wam]
    assert {c.config.numerics.scheme.value for c in wam} == {"WAM"}


def error_of(study_dir, text, overrides=None) -> str:
    with pytest.raises(ConfigError) as info:
        load_study(write_study(study_dir, text), overrides)
    return str(info.value)


BAD = [
    ("numerics.shifting: {low: 0.02, high: 0.08}", "method: latin",
     ["sample.method: 'latin' is not an allowed value", "allowed values: lhs, sobol, saltelli"]),
    ("numerics.shifting: {distribution: gauss, low: 0.02, high: 0.08}", "",
     ["sample.parameters.numerics.shifting.distribution: 'gauss'", "allowed values: uniform, loguniform, normal"]),
    ("numerics.shifting: {low: 0.08, high: 0.02}", "", ["low = 0.08 must be less than high = 0.02"]),
    ("numerics.shifting: {distribution: normal, low: 0.02, high: 0.08}", "",
     ["distribution 'normal' needs `mean` and `std`"]),
    ("numerics.shifting: {mean: 0.04, std: 0.01}", "", ["distribution 'uniform' needs `low` and `high`"]),
    ("numerics.shifting: {distribution: normal, mean: 0.04, std: 0}", "", ["std: 0 is out of range", "> 0"]),
    ("numerics.viscosity_ratio: {distribution: loguniform, low: 0, high: 10}", "",
     ["distribution 'loguniform' needs low > 0"]),
    ("numerics.shifting: {low: 0.02, high: 0.08}", "method: saltelli\n  samples: 6",
     ["sample.samples: 6 must be a power of 2 for method 'saltelli' (e.g. 4 or 8)"]),
    ("numerics.shiftin: {low: 0.02, high: 0.08}", "", ["sample → parameters → numerics.shiftin: unknown key",
                                                       "did you mean 'numerics.shifting'"]),
    ("numerics.h_ratio: {low: 1.0, high: 3.0}", "",
     ["sample → parameters → numerics.h_ratio → high: 3.0 is out of range", "must be ≥ 0.8 and ≤ 2"]),
    ("{}", "", ["sample.parameters: needs at least 1 entry"]),
    ("numerics.h_ratio: {distribution: normal, mean: 1.2, std: 1.0}", "",
     ["case sample=00", "→ numerics.h_ratio", "is out of range", "a normal distribution is unbounded"]),
]


@pytest.mark.parametrize("parameters,head,expected", BAD)
def test_bad_sample_sections_give_clear_errors(study_dir, parameters, head, expected):
    text = ("base: ../configs/small.yaml\nsample:\n  " + (head or "method: lhs") +
            ("\n  samples: 4" if "samples" not in head else "") + f"\n  parameters:\n    {parameters}\n")
    if parameters == "{}":
        text = text.replace("parameters:\n    {}", "parameters: {}")
    message = error_of(study_dir, text)
    assert "table1.yaml" in message  # the study file
    for part in expected:
        assert part in message, message


def test_a_sampled_key_cannot_also_be_set_varied_or_overridden(study_dir):
    message = error_of(study_dir, sampled(extra="vary:\n  numerics.shifting: [0.01]\n"))
    assert "sample → parameters → numerics.shifting: is also given in vary → numerics.shifting" in message
    message = error_of(study_dir, sampled().replace("  time.end: 0.2\n", "  numerics.shifting: 0.04\n"))
    assert "is also given in set → numerics.shifting" in message
    message = error_of(study_dir, sampled(), {"numerics.viscosity_ratio": 10})
    assert message.startswith("--set: numerics.viscosity_ratio: is sampled by the study")


def test_samples_is_required(study_dir):
    message = error_of(study_dir, sampled().replace("  samples: 8\n", ""))
    assert "sample.samples: required key is missing" in message
