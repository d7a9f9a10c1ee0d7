import numpy as np

from partmorph.bezier import bernstein_basis, bezier_frames, de_casteljau, length_times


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


def test_length_times_cover_each_fraction_of_the_paths_length():
    rng = np.random.default_rng(3)
    # Near the ends too, where a zero-length first or last step flattens the
    # curve (Newton's method alone converges slowly there).
    tails = [1e-6, 1e-4, 0.9995, 1.0 - 1e-6]
    alphas = np.sort(np.r_[0.0, rng.uniform(size=20), tails, 1.0])
    for lengths in (
        [1.0, 1.0, 8.0],
        rng.uniform(0.1, 3.0, size=9),
        [0.0, 2.0, 0.0, 1.0],
        [0.0, 0.0, 1.0, 0.0, 0.0],
        [0.0, 0.0, 0.0, 3.0, 1.0, 0.0, 0.0, 0.0],
    ):
        lengths = np.array(lengths)
        t = length_times(lengths, alphas)
        s = np.r_[0.0, np.cumsum(lengths)] / lengths.sum()
        covered = [de_casteljau(s, time) for time in t]
        np.testing.assert_allclose(covered, alphas, atol=1e-12)
        assert np.all(np.diff(t) > 0) and t[0] == 0.0 and t[-1] == 1.0
    # Two short steps, then a long one: half the length is past half the time.
    assert length_times(np.array([1.0, 1.0, 8.0]), np.array([0.5]))[0] > 0.5


def test_even_steps_one_step_or_no_length_leave_alpha():
    alphas = np.linspace(0.0, 1.0, 11)
    np.testing.assert_allclose(
        length_times(np.full(6, 2.5), alphas), alphas, atol=1e-15
    )
    assert np.array_equal(length_times(np.array([3.0]), alphas), alphas)
    assert np.array_equal(length_times(np.zeros(4), alphas), alphas)
