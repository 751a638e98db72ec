"""A run's generator from its seed as numbers (`draws.RunSeed`, `draws.SeededGenerator`):
numpy's own, bit for bit."""

from __future__ import annotations

import copy
import pickle

import numpy as np
import pytest

from trustcli.sim.draws import (
    FILLED,
    STATE,
    Draws,
    RunSeed,
    SeededGenerator,
    below,
    drawn,
    entropy_rows,
    entropy_words,
    seed_words,
    seeded,
)

# Seeds and keys of every shape SeedSequence assembles differently: no key, a key after a seed
# shorter than the pool (padded with zeros), words past the pool's four, seeds and keys of
# more than one 32-bit word, zeros.
_FIXED = [
    (0, ()),
    (0, (0,)),
    (2017, (3, 4, 0, 5)),
    (7001, (0, 12, 1)),
    (2**32 - 1, (2**32 - 1,)),
    (2**40 + 7, (1,)),
    (2**130 + 99, (2**33, 0, 7)),
    (123, (1, 2, 3, 4, 5, 6, 7)),
    (5, tuple(range(40))),
]


def _random_seeds(count: int) -> list[tuple[int, tuple[int, ...]]]:
    rng = np.random.default_rng(20261218)
    seeds = []
    for _ in range(count):
        entropy = int(rng.integers(0, 2**63)) >> int(rng.integers(0, 63))
        key = tuple(int(x) for x in rng.integers(0, 2**31, size=int(rng.integers(0, 7))))
        seeds.append((entropy, key))
    return seeds


@pytest.mark.parametrize("entropy, key", _FIXED + _random_seeds(200))
def test_a_run_seed_gives_numpys_generator(entropy, key):
    ours = RunSeed(entropy, key).generator()
    numpys = np.random.default_rng(np.random.SeedSequence(entropy, spawn_key=key))
    assert ours.bit_generator.state == numpys.bit_generator.state
    assert ours.random(64).tobytes() == numpys.random(64).tobytes()
    assert ours.integers(7, size=16).tolist() == numpys.integers(7, size=16).tolist()


@pytest.mark.parametrize("entropy, key", _FIXED + _random_seeds(200))
def test_a_runs_stream_is_numpys_stream(entropy, key):
    """The uniforms a run draws in the kernels (PCG64 seeded and stepped there) are
    `Generator.random`'s, in the state after them (the generator continued from there)."""
    stream = Draws.of(RunSeed(entropy, key))
    assert drawn(stream.u, stream.at, 300)
    numpys = np.random.default_rng(np.random.SeedSequence(entropy, spawn_key=key))
    assert stream.u[:300].tobytes() == numpys.random(300).tobytes()
    filled = int(stream.at[FILLED])
    state = numpys.bit_generator.state["state"]
    numpys.random(filled - 300)
    state = numpys.bit_generator.state["state"]
    words = [int(w) for w in stream.at[STATE:].view(np.uint64)]
    assert (words[0] << 64 | words[1], words[2] << 64 | words[3]) == (state["state"], state["inc"])


def test_the_stream_in_plain_python_is_the_compiled_one():
    """The same kernels run uncompiled (their uint64 arithmetic wraps as numpy's scalars do,
    with the overflow warning that plain-Python mode silences) give the same words."""
    for entropy, key in _FIXED:
        at = seeded(entropy_words(RunSeed(entropy, key)))
        u, plain_u = np.empty(200), np.empty(200)
        with np.errstate(over="ignore"):
            plain_at = getattr(seeded, "py_func", seeded)(entropy_words(RunSeed(entropy, key)))
            assert plain_at.tolist() == at.tolist()
            assert getattr(drawn, "py_func", drawn)(plain_u, plain_at, 200)
        assert drawn(u, at, 200)
        assert u.tobytes() == plain_u.tobytes() and plain_at.tolist() == at.tolist()


def test_the_words_are_seed_sequences_state():
    for entropy, key in _FIXED:
        words = seed_words(entropy_words(RunSeed(entropy, key)))
        expected = np.random.SeedSequence(entropy, spawn_key=key).generate_state(4, np.uint64)
        assert words.dtype == np.uint64
        assert words.tolist() == expected.tolist()


def test_the_words_in_plain_python_are_the_compiled_ones():
    for entropy, key in _FIXED:
        entropy_array = entropy_words(RunSeed(entropy, key))
        plain = getattr(seed_words, "py_func", seed_words)(entropy_array)
        assert plain.tolist() == seed_words(entropy_array).tolist()


def test_a_negative_seed_is_refused():
    with pytest.raises(ValueError, match="non-negative"):
        RunSeed(-1, ()).generator()
    with pytest.raises(ValueError, match="non-negative"):
        RunSeed(1, (2, -3)).generator()


# Bounds where Lemire's method rejects often (just above 2**31), never draws (1), or keeps the
# whole 32-bit range but one (2**32 − 1); and the small ones ties meet.
_BOUNDS = [1, 2, 3, 5, 7, 10, 16, 100, 2**31 + 1, 2**32 - 1, 3 * 2**30 + 7]


@pytest.mark.parametrize("entropy, key", _FIXED + _random_seeds(40))
def test_a_seeded_generator_draws_numpys_integers(entropy, key):
    """`SeededGenerator.integers(n)` in compiled code gives `Generator.integers(n)`'s
    numbers, through the 32-bit half numpy's PCG64 holds between draws, and a draw of
    another kind hands over to numpy's generator in the state they left."""
    ours = SeededGenerator(RunSeed(entropy, key))
    numpys = np.random.default_rng(np.random.SeedSequence(entropy, spawn_key=key))
    bounds = _BOUNDS * 3
    assert [ours.integers(n) for n in bounds] == [numpys.integers(n) for n in bounds]
    assert type(ours.integers(9)) is type(numpys.integers(9))
    assert ours.random(5).tobytes() == numpys.random(5).tobytes()  # numpy's from here on
    assert [ours.integers(n) for n in bounds] == [numpys.integers(n) for n in bounds]
    assert ours.bit_generator.state == numpys.bit_generator.state


@pytest.mark.parametrize("draws", [0, 1, 2, 3])
def test_a_seeded_generator_hands_over_in_numpys_state(draws):
    """After an odd or even number of 32-bit draws, numpy's generator takes over with the
    held half where numpy would hold it; a call numpy's fast path does not cover (a size,
    another dtype, a bool) is numpy's too."""
    ours = SeededGenerator(RunSeed(2017, (0, 3, 2, 12345)))
    numpys = np.random.default_rng(np.random.SeedSequence(2017, spawn_key=(0, 3, 2, 12345)))
    for _ in range(draws):
        assert ours.integers(6) == numpys.integers(6)
    assert ours.integers(6, size=4).tolist() == numpys.integers(6, size=4).tolist()
    assert ours.bit_generator.state == numpys.bit_generator.state
    assert ours.integers(True) == numpys.integers(True)


def test_a_seeded_generator_is_seeded_at_its_first_draw_and_copies_like_a_plain_object():
    lazy = SeededGenerator(RunSeed(2017, (0, 3, 2, 12345)))
    assert lazy._at is None and lazy._numpy is None
    lazy.integers(7)
    copied = pickle.loads(pickle.dumps(copy.copy(lazy)))
    numpys = np.random.default_rng(np.random.SeedSequence(2017, spawn_key=(0, 3, 2, 12345)))
    numpys.integers(7)
    assert [copied.integers(1000) for _ in range(5)] == [numpys.integers(1000) for _ in range(5)]


def test_bounded_draws_in_plain_python_are_the_compiled_ones():
    for entropy, key in _FIXED:
        at = seeded(entropy_words(RunSeed(entropy, key)))
        plain_at = at.copy()
        plain = getattr(below, "py_func", below)
        with np.errstate(over="ignore"):
            plain_draws = [int(plain(plain_at, n)) for n in _BOUNDS]
        assert [int(below(at, n)) for n in _BOUNDS] == plain_draws
        assert at.tolist() == plain_at.tolist()


def test_entropy_rows_are_each_seeds_entropy_words():
    """The rows a run of many is seeded from are each seed's own words; seeds of other key
    lengths, an empty key or a word past 32 bits give None (each is then seeded alone)."""
    seeds = [RunSeed(2015, (3, k, 0, n)) for k in (0, 7) for n in range(4)]
    rows = entropy_rows(seeds)
    assert rows.dtype == np.int64
    assert [r.tolist() for r in rows] == [entropy_words(s).tolist() for s in seeds]
    assert entropy_rows([RunSeed(1, (2,)), RunSeed(1, (2, 3))]) is None
    assert entropy_rows([RunSeed(1, ())]) is None
    assert entropy_rows([RunSeed(2**32, (1,))]) is None
    assert entropy_rows([RunSeed(1, (2**33,))]) is None
