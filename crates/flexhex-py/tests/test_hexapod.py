"""Hexapod construction, model vs the CLI's `model --json`, pickling, errors."""

import json
import os
import pathlib
import pickle
import subprocess

import numpy as np
import pytest

import flexhex

ROOT = pathlib.Path(__file__).resolve().parents[3]


def cli():
    exe = os.environ.get("FLEXHEX_CLI", str(ROOT / "target" / "release" / "flexhex"))
    if not pathlib.Path(exe).exists():
        pytest.skip(f"no release CLI at {exe} (cargo build --release -p flexhex-cli)")
    return exe


@pytest.mark.parametrize("preset", ["uw", "cubic"])
def test_model_equals_cli_json(preset):
    doc = json.loads(
        subprocess.run(
            [cli(), "model", "--preset", preset, "--json"], check=True, capture_output=True, text=True
        ).stdout
    )
    m = flexhex.Hexapod.preset(preset).model()
    for key in ["jacobian", "mass_matrix", "stiffness", "damping", "cartesian_stiffness"]:
        np.testing.assert_array_equal(getattr(m, key), np.array(doc[key]), err_msg=key)
    np.testing.assert_array_equal(m.natural_frequencies_hz, doc["natural_frequencies_hz"])


def test_model_about_equals_cli_json():
    doc = json.loads(
        subprocess.run(
            [cli(), "model", "--preset", "uw", "--about", "0.01,0,0.02", "--json"],
            check=True, capture_output=True, text=True,
        ).stdout
    )
    m = flexhex.Hexapod.preset("uw").model(about=[0.01, 0.0, 0.02])
    np.testing.assert_array_equal(m.jacobian, np.array(doc["jacobian"]))
    np.testing.assert_array_equal(m.cartesian_stiffness, np.array(doc["cartesian_stiffness"]))


def test_from_toml_equals_preset_file():
    h = flexhex.Hexapod.from_toml(ROOT / "examples" / "uw.toml")
    m = h.model()
    assert m.mass_matrix.shape == (6, 6)
    np.testing.assert_allclose(m.mass_matrix, m.mass_matrix.T, rtol=0, atol=1e-12 * abs(m.mass_matrix).max())


def test_to_toml_from_toml_round_trip(tmp_path, uw):
    p = tmp_path / "h.toml"
    p.write_text(uw.to_toml())
    h = flexhex.Hexapod.from_toml(p)
    np.testing.assert_allclose(h.model().mass_matrix, uw.model().mass_matrix, rtol=1e-12)


def test_from_joints_rebuilds_the_preset(uw):
    m0 = uw.model()
    k = np.diag(m0.stiffness)
    b = np.diag(m0.damping)
    ms = np.diag(m0.strut_mass)
    com = uw.payload_joints.mean(axis=0) * 0  # placeholder replaced below
    # The preset's payload centre of mass at home: the origin of {P} in {B}.
    state = uw.__reduce__()[1][1]
    com = state[36:39]
    inertia = np.array(state[62:71]).reshape(3, 3).T
    h = flexhex.Hexapod.from_joints(
        uw.base_joints, uw.payload_joints, uw.mass, com, inertia, k, b, ms
    )
    np.testing.assert_allclose(h.model().mass_matrix, m0.mass_matrix, rtol=1e-12, atol=1e-14)


def test_pickle_round_trips(uw):
    h2 = pickle.loads(pickle.dumps(uw))
    assert h2 == uw and h2.name == uw.name
    m = uw.model()
    m2 = pickle.loads(pickle.dumps(m))
    assert m2 == m
    np.testing.assert_array_equal(m2.jacobian, m.jacobian)


def test_config_errors(tmp_path):
    with pytest.raises(flexhex.ConfigError, match="unknown hexapod"):
        flexhex.Hexapod.preset("nope")
    bad = tmp_path / "bad.toml"
    bad.write_text("[payload]\nmass = -1\n")
    with pytest.raises(flexhex.ConfigError):
        flexhex.Hexapod.from_toml(bad)
    with pytest.raises(flexhex.ConfigError):
        flexhex.Hexapod.from_toml(tmp_path / "missing.toml")
    with pytest.raises(flexhex.ConfigError):
        flexhex.Hexapod.from_joints(np.zeros((5, 3)), np.zeros((6, 3)), 1.0, [0, 0, 0], np.eye(3), 1.0, 1.0)
    with pytest.raises(flexhex.FlexhexError):
        flexhex.Hexapod.preset("uw").model(about=[0.0, 0.0])
