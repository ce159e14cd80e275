"""Generated catalogs: seeded, valid, faithful to the source classes' distributions."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from acquisition.catalog_generate import RANGE_MARGIN, fit_class, generate_catalog, write_catalog
from acquisition.twin.catalog import Catalog, load_catalog
from rocs.cli import app
from rocs.core.errors import RocsError

ROOT = Path(__file__).resolve().parents[2]
HOUSEHOLD = ROOT / "config" / "catalog" / "household.yaml"
CONFIG = ROOT / "config" / "rocs.yaml"

runner = CliRunner()


@pytest.fixture(scope="module")
def household() -> Catalog:
    return load_catalog(HOUSEHOLD)


def _generate(tmp_path: Path, name: str, *args: str) -> Path:
    out = tmp_path / name
    result = runner.invoke(app, ["catalog", "generate", *args, "--out", str(out), "--config", str(CONFIG), "--json"])
    assert result.exit_code == 0, result.output
    return out


def test_scale_same_seed_same_file_other_seed_other_instances(tmp_path):
    a = _generate(tmp_path, "a.yaml", "--classes", "11", "--instances", "4", "--seed", "7")
    b = _generate(tmp_path, "b.yaml", "--classes", "11", "--instances", "4", "--seed", "7")
    c = _generate(tmp_path, "c.yaml", "--classes", "11", "--instances", "4", "--seed", "8")
    assert a.read_bytes() == b.read_bytes()
    ca, cc = load_catalog(a), load_catalog(c)
    assert len(ca.classes) == 11 and all(len(s.instances) == 4 for s in ca.classes.values())
    assert all(x.size != y.size for s in ca.classes for x, y in zip(ca.classes[s].instances, cc.classes[s].instances))


def test_scale_an_instance_does_not_depend_on_how_many_are_generated(household):
    small = generate_catalog(household, 3, 5, seed=1)
    large = generate_catalog(household, 11, 40, seed=1)
    for cls, spec in small.classes.items():
        assert spec.instances == large.classes[cls].instances[:5]
    assert [i.name for i in large.classes["cup"].instances[:3]] == ["cup_1", "cup_2", "cup_3"]


def test_scale_generated_catalog_reads_back_and_keeps_each_class_shape(household, tmp_path):
    generated = generate_catalog(household, 11, 60, seed=2, source_name="household.yaml")
    write_catalog(generated, tmp_path / "g.yaml")
    assert load_catalog(tmp_path / "g.yaml") == generated
    for cls, spec in generated.classes.items():
        source = household.classes[cls]
        assert (spec.shape, spec.color) == (source.shape, source.color)
        for field in ("friction", "rolling_friction", "stiffness", "mass", "wall", "floor", "bottom_ratio"):
            listed = np.array([getattr(i, field) for i in source.instances])
            drawn = np.array([getattr(i, field) for i in spec.instances])
            if np.all(listed == listed[0]):
                # A parameter the class never varies (every ball's friction) stays put.
                assert np.all(drawn == listed[0]), (cls, field)
                continue
            space = np.log if np.all(listed > 0) else (lambda v: v)
            lo, hi = space(listed).min(), space(listed).max()
            margin = RANGE_MARGIN * (hi - lo) * (1 + 1e-6)
            assert space(drawn).min() >= lo - margin and space(drawn).max() <= hi + margin, (cls, field)
        sizes = np.array([i.size for i in spec.instances])
        listed_sizes = np.array([i.size for i in source.instances])
        for a, b in ((0, 1), (0, 2), (1, 2)):
            # Equal dimensions in every listed instance (a ball's diameter, a bowl's rim)
            # are equal in every drawn one; others vary apart.
            assert np.all(sizes[:, a] == sizes[:, b]) == np.all(listed_sizes[:, a] == listed_sizes[:, b]), (cls, a, b)


def test_scale_draws_follow_the_class_distribution(household):
    cls = "book"
    spec = household.classes[cls]
    model = fit_class(cls, spec)
    drawn = [model.sample(n, seed=3) for n in range(1, 2001)]
    listed_log_mass = np.log([i.mass for i in spec.instances])
    drawn_log_mass = np.log([i.mass for i in drawn])
    # The mean of 2000 draws lies within a few standard errors of the fitted mean (the
    # range cut trims the tails a little, symmetric on average).
    se = listed_log_mass.std(ddof=1) / np.sqrt(len(drawn))
    assert abs(drawn_log_mass.mean() - listed_log_mass.mean()) < 6 * se + 0.05 * listed_log_mass.std(ddof=1)
    # What goes together in the listed books goes together in the drawn ones.
    listed_area = np.log([i.size[0] * i.size[1] for i in spec.instances])
    drawn_area = np.log([i.size[0] * i.size[1] for i in drawn])
    listed_r = np.corrcoef(listed_area, listed_log_mass)[0, 1]
    drawn_r = np.corrcoef(drawn_area, drawn_log_mass)[0, 1]
    assert abs(listed_r) > 0.3, "the test needs a class whose area and mass correlate"
    assert np.sign(drawn_r) == np.sign(listed_r) and abs(drawn_r) > 0.8 * abs(listed_r)


def test_scale_two_instances_that_differ_only_in_mass_give_only_masses_between(household):
    base = household.classes["metal_box"].instances[0]
    spec = household.classes["metal_box"].model_copy(update={"instances": [
        base.model_copy(update={"name": "metal_box_1", "mass": 0.1}),
        base.model_copy(update={"name": "metal_box_2", "mass": 0.4}),
    ]})
    model = fit_class("metal_box", spec)
    drawn = [model.sample(n, seed=0) for n in range(1, 301)]
    assert {i.size for i in drawn} == {base.size} and {i.stiffness for i in drawn} == {base.stiffness}
    masses = np.array([i.mass for i in drawn])
    margin = RANGE_MARGIN * np.log(4.0)
    assert masses.min() >= 0.1 * np.exp(-margin) * 0.999999 and masses.max() <= 0.4 * np.exp(margin) * 1.000001
    assert len(set(masses)) > 250


def test_scale_bad_requests_are_readable_errors(household, tmp_path):
    one = household.classes["cup"].model_copy(update={"instances": household.classes["cup"].instances[:1]})
    with pytest.raises(RocsError, match="at least 2"):
        fit_class("cup", one)
    result = runner.invoke(app, ["catalog", "generate", "--classes", "12", "--instances", "3", "--out", str(tmp_path / "x.yaml"), "--config", str(CONFIG)])
    assert result.exit_code == 2 and "has 11 classes" in result.output
    result = runner.invoke(app, ["catalog", "generate", "--classes", "1", "--instances", "0", "--out", str(tmp_path / "x.yaml"), "--config", str(CONFIG)])
    assert result.exit_code == 2 and "at least 1 instance" in result.output
    assert not (tmp_path / "x.yaml").exists()


def test_scale_report_plans_the_acquisition(tmp_path):
    out = tmp_path / "p.yaml"
    result = runner.invoke(app, ["catalog", "generate", "--classes", "2", "--instances", "3", "--out", str(out), "--config", str(CONFIG), "--json"])
    report = json.loads(result.output)
    assert report["instances"] == 6 and report["planned_experiments"] == 6 * report["repetitions"] * 4
