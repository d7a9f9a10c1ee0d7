import numpy as np

from partmorph.bezier import bernstein_basis, bezier_frames, de_casteljau


def test_bernstein_equals_de_casteljau():
    rng = np.random.default_rng(1)
    for degree in (1, 2, 5, 12):
        P = rng.normal(size=(degree + 1, 40, 3))
        alphas = rng.uniform(size=9)
        frames = bezier_frames(P, alphas)
        for t, alpha in enumerate(alphas):
            np.testing.assert_allclose(frames[t], de_casteljau(P, alpha), atol=1e-12)


def test_basis_is_a_partition_of_unity_with_exact_endpoints():
    B = bernstein_basis(7, np.array([0.0, 0.3, 1.0]))
    np.testing.assert_allclose(B.sum(axis=1), 1.0, atol=1e-14)
    assert np.array_equal(B[0], np.eye(8)[0])
    assert np.array_equal(B[2], np.eye(8)[7])


def test_two_control_points_move_exactly_linearly():
    rng = np.random.default_rng(2)
    P = rng.normal(size=(2, 30, 3))
    alphas = np.linspace(0, 1, 11)
    linear = (1 - alphas)[:, None, None] * P[0] + alphas[:, None, None] * P[1]
    np.testing.assert_allclose(bezier_frames(P, alphas), linear, atol=1e-15)
