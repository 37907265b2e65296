"""The analytic model from Python equals `fssim dynamics` to the last bit at the same state,
and its momentum obeys the identities of docs/NOTATION.md."""

import glob
import json
import os

import numpy as np
import pytest

import fssim
from conftest import SOURCE_DIR, model

TESTBEDS = sorted(glob.glob(str(SOURCE_DIR / "models" / "*.yaml")))
EPS = np.finfo(float).eps


def states(n, seed):
    """Fixed-seed states: (q, qdot, base, bearing) as the command's flags would take them."""
    rng = np.random.default_rng(seed)
    q = rng.uniform(-1.2, 1.2, n)
    qdot = rng.uniform(-0.5, 0.5, n)
    quat = rng.normal(size=4)
    quat /= np.linalg.norm(quat)
    return [
        (None, None, None, None),
        (q, qdot, None, None),
        (q, qdot, [0.3, -0.2, 0.7], "ideal"),
        (q, qdot, [0.1, 0.2, 0.35, *quat], "free"),
        (q, qdot, [-0.4, 0.1, 2.5], "contact"),
    ]


def flags(q, qdot, base, bearing):
    """The same state as `fssim dynamics` flags (repr: the shortest round-trip text)."""
    out = []
    for name, v in (("--q", q), ("--qdot", qdot), ("--base", base)):
        if v is not None:
            out.append(name + "=" + ",".join(repr(float(x)) for x in v))
    if bearing is not None:
        out.append("--bearing=" + bearing)
    return out


def bits(a):
    return np.asarray(a, dtype=np.float64).view(np.uint64)


@pytest.mark.parametrize("path", TESTBEDS, ids=os.path.basename)
def test_matrices_equal_the_command_to_the_last_bit(cli, path):
    tb = fssim.load_testbed(path)
    for k, (q, qdot, base, bearing) in enumerate(states(tb.num_links, seed=7)):
        st = tb.dynamics(q=q, qdot=qdot, base=base, bearing=bearing)
        out = cli("dynamics", path, *flags(q, qdot, base, bearing)).stdout.decode()
        j = json.loads(out)
        for key, arr in (("H0", st.H0), ("H0m", st.H0m), ("Hm", st.Hm), ("C", st.C),
                         ("system_com_I", st.com), ("gravity_I", st.gravity_I),
                         ("base_twist_used", st.base_twist_used), ("q", st.q),
                         ("qdot", st.qdot)):
            ref = np.array(j[key], dtype=np.float64)
            assert arr.shape == ref.shape, (key, k)
            assert np.array_equal(bits(arr), bits(ref)), (key, k)
        assert np.array_equal(bits(st.base_twist_from_momentum),
                              bits(j["base_twist_from_momentum"]["t0"]))
        assert np.array_equal(bits(st.planar_base_rate_from_momentum),
                              bits(j["planar_base_rate_from_momentum"]["rate"]))
        assert np.array_equal(bits(st.R_IB), bits(j["base_pose"]["R_IB"]))
        assert np.array_equal(bits(st.p_I_B), bits(j["base_pose"]["p_I_B"]))
        assert st.total_mass == j["total_mass"]
        assert st.joints == j["joints"]
        # The whole report is the command's text.
        assert st.to_json() == out


def test_module_function_and_path():
    st = fssim.dynamics(model("fss_marsman_nominal.yaml"), q=[0.1, 0.2, 0.3, 0.4])
    assert st.H0.shape == (6, 6) and st.H0m.shape == (6, 4) and st.Hm.shape == (4, 4)
    assert st.C.shape == (10, 10) and st.H.shape == (10, 10)
    assert np.array_equal(st.H[:6, 6:], st.H0m) and np.array_equal(st.H[6:, :6], st.H0m.T)
    # Symmetric positive definite generalized inertia.
    assert np.array_equal(st.H, st.H.T)
    assert np.all(np.linalg.eigvalsh(st.H) > 0)


def test_momentum_identities():
    tb = fssim.load_testbed(model("fss_marsman_two_arm.yaml"))
    rng = np.random.default_rng(3)
    q, qdot, t0 = rng.uniform(-1, 1, 8), rng.uniform(-0.5, 0.5, 8), rng.uniform(-0.2, 0.2, 6)
    st = tb.dynamics(q=q, qdot=qdot, base=[0.2, 0.1, 0.3], bearing="free", base_twist=t0)
    assert np.array_equal(st.base_twist_used, t0)
    # H u is the momentum [L about the base CoM r_0; P]; moved to the system CoM c:
    # L_c = L_r0 - (c - r_0) x P (armature spin is not momentum: docs/NOTATION.md).
    u = np.concatenate([t0, qdot])
    h0 = st.H0 @ t0 + st.H0m @ qdot
    L_c = h0[:3] - np.cross(st.com - st.p_I_B, h0[3:])
    scale = np.abs(st.H).max() * np.abs(u).max()
    assert np.allclose(st.momentum[3:], h0[3:], rtol=0, atol=64 * EPS * scale)
    assert np.allclose(st.momentum[:3], L_c, rtol=0, atol=64 * EPS * scale)
    # P is the total mass times the CoM velocity: with the base at rest and no joint motion, 0.
    rest = tb.dynamics(q=q, bearing="free")
    assert np.all(rest.momentum == 0.0)
    # The zero-momentum twist gives zero momentum (to rounding).
    zero = tb.dynamics(q=q, qdot=qdot, bearing="free")
    assert np.abs(zero.momentum).max() < 64 * EPS * np.abs(zero.H).max()


def test_arrays_are_read_only_views():
    st = fssim.dynamics(model("fss_marsman_nominal.yaml"), q=[0.1, 0.2, 0.3, 0.4])
    H0 = st.H0
    assert not H0.flags.writeable
    with pytest.raises(ValueError):
        H0[0, 0] = 1.0
    assert np.shares_memory(H0, st.H0)  # views of the one immutable result, no copy
    assert H0.base is not None


def test_bad_state_names_the_key(cli):
    path = model("fss_marsman_nominal.yaml")
    with pytest.raises(fssim.InputError) as e:
        fssim.dynamics(path, q=[0.1, 0.2])
    assert e.value.key == "q" and e.value.file == "<python>" and e.value.line == 0
    assert "expected 4 joint values, got 2" in str(e.value)
    p = cli("dynamics", path, "--q=0.1,0.2", check=False)
    assert p.returncode == 2 and "expected 4 joint values, got 2" in p.stderr.decode()
    with pytest.raises(fssim.InputError) as e:
        fssim.dynamics(path, base=[0, 0, 0, 0, 0, 0, 0])
    assert e.value.key == "base" and "quaternion" in str(e.value)
    with pytest.raises(fssim.InputError):
        fssim.dynamics(path, base_twist=[0, 0, 1])


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_a_value_that_is_not_finite_names_its_key(bad):
    # Testbed.dynamics returned NaN matrices for q = [nan, ...] where `fssim dynamics --q nan`
    # exits 2: every state argument now refuses NaN and inf, naming its keyword.
    tb = fssim.load_testbed(model("fss_marsman_nominal.yaml"))
    for key, value in (("q", [bad, 0, 0, 0]), ("qdot", [0, 0, bad, 0]), ("base", [0, bad, 0]),
                       ("base_twist", [0, 0, 0, 0, 0, bad])):
        with pytest.raises(fssim.InputError) as e:
            tb.dynamics(**{key: value})
        assert e.value.key == key and "not a finite number" in str(e.value), key
