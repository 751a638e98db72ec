"""The run's random numbers: one stream of uniforms from the run's generator, in order.

Everything random in a run (where the objects are, the noise of sensing and actuation, the
classifier's answers, the operator's choices) is made from this stream by the project's own
arithmetic (`trustcli.sim.arith`): normals by Box–Muller, an index by scaling. The stream is
numpy's `Generator.random`, whose doubles are made from the bit generator's integers by
exact operations, so it is the same on every machine; numpy's own normal and integer
samplers are not used (their ziggurat tables call libm, and their draw counts vary).

A run's generator is numpy's PCG64 seeded by `SeedSequence(seed, spawn_key=key)`. Made by
numpy, that seeding costs more than the Python of a whole run, so a run given its seed as
numbers (`RunSeed`) gets its generator by a shorter way to the same state: SeedSequence's
hash is computed by a kernel (`seed_words`, numpy's integer operations in numpy's order)
and handed to PCG64 as the words its seed sequence would give. The generator is numpy's own
from there on: the same numbers, bit for bit (tests/sim/test_draws.py holds the two to the
same states and streams for seeds and keys of every size).

Kernels read the stream as an array and a cursor (`u`, `at`) and advance the cursor as they
draw; Python draws through the same array. A kernel that might run out is handed a stream
with enough left (`reserve`), or stops before the step that would and is called again after
`reserve`: the stream continues where it was, whatever the chunks it was drawn in.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.random.bit_generator import ISeedSequence

from trustcli.sim.arith import normal_pair
from trustcli.sim.compiled import kernel

#: Room for uniforms in a run's stream at first [count]: 99.9 % of the paper's runs use fewer
#: (a run that needs more runs again with twice the room, and takes the same numbers).
CHUNK = 2048

# `at`, the stream's counters and its generator (int64): the uniforms used, the uniforms
# drawn into `u` so far, and PCG64's 128-bit state and increment as four words (high, low),
# held as the bits of uint64s.
USED, FILLED, STATE = 0, 1, 2
AT_SIZE = 6
#: Uniforms drawn at a time into `u` once a kernel needs more [count] (fewer calls; the
#: numbers are the same in any batches).
BATCH = 64

# PCG64 (O'Neill's PCG XSL RR 128/64, numpy's `PCG64`): its multiplier, in two words.
_MULT_HI, _MULT_LO = 2549297995355413924, 4865540595714422341
_M64 = 0xFFFFFFFFFFFFFFFF


@dataclass(frozen=True, slots=True)
class RunSeed:
    """The seed of a run's generator as numbers: its stream is that of
    `np.random.default_rng(np.random.SeedSequence(entropy, spawn_key=spawn_key))`.

    Attributes:
        entropy: the campaign's root seed (a non-negative integer).
        spawn_key: the run's place below it (non-negative integers).
    """

    entropy: int
    spawn_key: tuple[int, ...]

    def generator(self) -> np.random.Generator:
        """The generator, in the state numpy's seeding gives it: PCG64 seeded by the words
        `SeedSequence(entropy, spawn_key=spawn_key).generate_state(4, np.uint64)` would
        return, computed here (`seed_words`)."""
        return np.random.Generator(np.random.PCG64(_Words(seed_words(entropy_words(self)))))


class SeededGenerator:
    """The generator of a `RunSeed` (`seed.generator()`), made only if needed: `integers(n)`,
    all that ties and random behaviors draw, comes from the seed's PCG64 stepped in compiled
    code (`below`, seeded at the first draw); anything else is asked of numpy's `Generator`,
    put in the state those draws left, and every draw from then on is numpy's. Either way
    the numbers are `seed.generator()`'s, bit for bit, at a fraction of its cost (making
    numpy's generator costs more than an explanation; most explanations draw nothing).

    Attributes:
        seed: the seed of the generator it stands for.
    """

    __slots__ = ("_at", "_numpy", "seed")

    def __init__(self, seed: RunSeed):
        self.seed = seed
        self._at: np.ndarray | None = None
        self._numpy: np.random.Generator | None = None

    def integers(self, low, high=None, size=None, dtype=np.int64, endpoint=False):
        """`Generator.integers`; one int64 below an int 1 ≤ low < 2**32 drawn in compiled code."""
        if (
            self._numpy is None
            and high is None
            and size is None
            and dtype is np.int64
            and not endpoint
            and type(low) is int
            and 0 < low < _TWO32
        ):
            if self._at is None:
                self._at = seeded(entropy_words(self.seed))
            return np.int64(below(self._at, low))
        return self.generator().integers(low, high, size, dtype, endpoint)

    def generator(self) -> np.random.Generator:
        """numpy's generator, in the state the draws so far left (made once)."""
        if self._numpy is None:
            rng = self.seed.generator()
            if self._at is not None:
                hi, lo, inc_hi, inc_lo = (int(w) for w in self._at[STATE:].view(np.uint64))
                state = rng.bit_generator.state
                state["state"] = {"state": hi << 64 | lo, "inc": inc_hi << 64 | inc_lo}
                state["has_uint32"] = int(self._at[HAS_HALF])
                state["uinteger"] = int(self._at[HALF])
                rng.bit_generator.state = state
            self._numpy = rng
        return self._numpy

    def __getattr__(self, name: str):  # what a Generator has and this lacks: numpy's
        if name.startswith("_"):  # a slot not yet set (a copy, an unpickling)
            raise AttributeError(name)
        return getattr(self.generator(), name)


_TWO32 = 1 << 32


class _Words:
    """A seed sequence that gives the words it was made with (PCG64 asks for four 64-bit
    words once). It cannot spawn: a run's generator never does."""

    __slots__ = ("words",)

    def __init__(self, words: np.ndarray):
        self.words = words

    def generate_state(self, n_words: int, dtype=np.uint32) -> np.ndarray:
        if n_words != self.words.shape[0] or np.dtype(dtype) != self.words.dtype:
            raise ValueError(f"holds {self.words.shape[0]} words of {self.words.dtype}")
        return self.words


ISeedSequence.register(_Words)


class Draws:
    """The uniforms of one run: `u[:at[FILLED]]` drawn so far, `u[at[USED]:at[FILLED]]` not
    yet used, and (in `at`) the generator they are drawn from, in the kernels as they need
    them (`drawn`): a run draws the uniforms it uses and no more.

    Made by `of`: from the run's seed (`RunSeed`: PCG64 seeded in a kernel, `seeded`) or
    from a numpy generator; a PCG64 one is continued from its state in the kernels, and left
    where the run stopped drawing (`leave`); any other fills the whole room at once from
    its own `random`."""

    __slots__ = ("_first", "_numpy", "at", "rng", "u")

    def __init__(self, at: np.ndarray, rng: np.random.Generator | None = None):
        self.at, self.rng = at, rng
        self._first = at.copy()  # the stream at its start, for a run that runs again
        self._numpy = rng is not None and not isinstance(rng.bit_generator, np.random.PCG64)
        self.u = rng.random(CHUNK) if self._numpy else np.empty(CHUNK)
        if self._numpy:
            at[FILLED] = CHUNK

    @classmethod
    def of(cls, rng: np.random.Generator | RunSeed) -> Draws:
        """The stream of the run seeded `rng`."""
        if isinstance(rng, RunSeed):
            return cls(seeded(entropy_words(rng)))
        at = np.zeros(AT_SIZE, dtype=np.int64)
        if isinstance(rng.bit_generator, np.random.PCG64):
            state = rng.bit_generator.state["state"]
            at[STATE:].view(np.uint64)[:] = [
                state["state"] >> 64, state["state"] & _M64, state["inc"] >> 64,
                state["inc"] & _M64,
            ]  # fmt: skip
        return cls(at, rng)

    def _grow(self, capacity: int) -> None:
        """Room for `capacity` uniforms, those drawn kept (a numpy generator's: all drawn)."""
        filled = int(self.at[FILLED])
        if self._numpy:
            self.u = np.concatenate((self.u, self.rng.random(capacity - self.u.shape[0])))
            self.at[FILLED] = capacity
        else:
            u = np.empty(capacity)
            u[:filled] = self.u[:filled]
            self.u = u

    def again(self) -> None:
        """Start the stream again from its first uniform, with twice the room (for a run
        that stopped short of draws): the same numbers come again, and more."""
        self._grow(2 * self.u.shape[0])
        self.restart()

    def restart(self) -> None:
        """Start the stream again from its first uniform."""
        if self._numpy:
            self.at[USED] = 0
        else:
            self.at[:] = self._first

    def leave(self) -> None:
        """Leave a PCG64 generator the stream was continued from where the run stopped
        drawing (as if it had drawn the run's uniforms itself)."""
        if self.rng is not None and not self._numpy:
            words = [int(w) for w in self.at[STATE:].view(np.uint64)]
            state = self.rng.bit_generator.state
            state["state"] = {"state": words[0] << 64 | words[1], "inc": words[2] << 64 | words[3]}
            self.rng.bit_generator.state = state

    def reserve(self, count: int) -> None:
        """Make sure at least `count` uniforms are drawn past those used."""
        end = int(self.at[USED]) + count
        if end > self.u.shape[0]:
            self._grow(max(end, 2 * self.u.shape[0]))
        drawn(self.u, self.at, end)

    def uniform(self) -> float:
        """The next uniform in [0, 1)."""
        self.reserve(1)
        at = int(self.at[USED])
        self.at[USED] = at + 1
        return float(self.u[at])

    def normals(self) -> tuple[float, float]:
        """The next two independent standard normals (Box–Muller on the next two uniforms)."""
        self.reserve(2)
        at = int(self.at[USED])
        self.at[USED] = at + 2
        return normal_pair(float(self.u[at]), float(self.u[at + 1]))


@kernel(wrapping=True)
def _mul_hi(a, b):
    """The high 64 bits of the 128-bit product of the uint64s a and b (by 32-bit halves,
    as Hacker's Delight multiplies: no partial sum overflows)."""
    m32, s32 = np.uint64(_MASK32), np.uint64(32)
    a0, a1, b0, b1 = a & m32, a >> s32, b & m32, b >> s32
    t = a0 * b0
    k = t >> s32
    t = a1 * b0 + k
    w1, w2 = t & m32, t >> s32
    t = a0 * b1 + w1
    return a1 * b1 + w2 + (t >> s32)


@kernel(wrapping=True, inline=True)
def _step(pcg):
    """PCG64's step, state ← state × multiplier + increment (mod 2**128), on `pcg` (state
    high, low, increment high, low: uint64)."""
    m_hi, m_lo = np.uint64(_MULT_HI), np.uint64(_MULT_LO)
    s_hi, s_lo = pcg[0], pcg[1]
    hi = _mul_hi(s_lo, m_lo) + s_lo * m_hi + s_hi * m_lo
    lo = s_lo * m_lo
    new_lo = lo + pcg[3]
    carry = np.uint64(1) if new_lo < lo else np.uint64(0)
    pcg[0], pcg[1] = hi + pcg[2] + carry, new_lo


@kernel(wrapping=True)
def seeded(entropy):
    """A stream's `at` for PCG64 seeded as numpy seeds it from the seed sequence's
    assembled `entropy` (`entropy_words`): from the four words of its state (`seed_words`),
    state 0, increment (words[2:4] << 1) | 1, a step, the state plus words[0:2], a step
    (O'Neill's `pcg_setseq_128_srandom_r`)."""
    words = seed_words(entropy)
    at = np.zeros(AT_SIZE, dtype=np.int64)
    pcg = at[STATE:].view(np.uint64)
    one, s63 = np.uint64(1), np.uint64(63)
    pcg[2] = (words[2] << one) | (words[3] >> s63)
    pcg[3] = (words[3] << one) | one
    _step(pcg)
    lo = pcg[1] + words[1]
    carry = np.uint64(1) if lo < pcg[1] else np.uint64(0)
    pcg[0], pcg[1] = pcg[0] + words[0] + carry, lo
    _step(pcg)
    return at


@kernel(wrapping=True)
def drawn(u, at, end):
    """Whether the stream holds its uniforms up to `end` (exclusive), drawing them (and up
    to BATCH more) into `u` from the generator in `at` if not yet drawn: False when `u` has
    no room for them (the run stops short and runs again with more, `Draws.again`).

    A uniform is numpy's `Generator.random`: the top 53 bits of PCG64's next output (XSL
    RR: the state's two words xor-ed, rotated right by its top six bits), times 2**-53."""
    filled = at[FILLED]
    if end <= filled:
        return True
    if end > u.shape[0]:
        return False
    pcg = at[STATE:].view(np.uint64)
    s11 = np.uint64(11)
    last = min(max(end, filled + BATCH), u.shape[0])
    for k in range(filled, last):
        u[k] = float(_next64(pcg) >> s11) * 1.1102230246251565e-16  # 2**-53
    at[FILLED] = last
    return True


@kernel(wrapping=True, inline=True)
def _next64(pcg):
    """PCG64's next output (uint64): a step, then XSL RR, the state's two words xor-ed and
    rotated right by its top six bits."""
    _step(pcg)
    x = pcg[0] ^ pcg[1]
    rot = pcg[0] >> np.uint64(58)
    return (x >> rot) | (x << ((np.uint64(64) - rot) & np.uint64(63)))


# An integer stream's `at` (`SeededGenerator`): PCG64's state where a run's stream has it,
# and in the two counters' places, as numpy's PCG64 keeps them, whether the high half of its
# last output is held for the next 32-bit draw, and that half.
HAS_HALF, HALF = USED, FILLED


@kernel(wrapping=True)
def _next32(at):
    """numpy's PCG64 `next_uint32`: the half held, or the low half of the next output
    (holding its high half)."""
    if at[HAS_HALF]:
        at[HAS_HALF] = 0
        return np.uint64(at[HALF])
    out = _next64(at[STATE:].view(np.uint64))
    at[HAS_HALF], at[HALF] = 1, np.int64(out >> np.uint64(32))
    return out & np.uint64(_MASK32)


@kernel(wrapping=True)
def below(at, n):
    """numpy's `Generator.integers(n)` (int64, 1 ≤ n < 2**32) from the stream in `at`:
    n = 1 draws nothing; otherwise Lemire's multiply-and-shift of a 32-bit draw, drawing
    again while the product's low half falls below (2**32 − n) mod n
    (`buffered_bounded_lemire_uint32` of numpy's distributions.c)."""
    if n == 1:
        return 0
    excl = np.uint64(n)
    m32 = np.uint64(_MASK32)
    m = _next32(at) * excl
    leftover = m & m32
    if leftover < excl:
        threshold = (m32 - (excl - np.uint64(1))) % excl
        while leftover < threshold:
            m = _next32(at) * excl
            leftover = m & m32
    return np.int64(m >> np.uint64(32))


# numpy's SeedSequence (numpy/random/bit_generator.pyx): its pool of four 32-bit words, and
# the constants of its hash.
_POOL = 4
_MASK32 = 0xFFFFFFFF
_INIT_A, _MULT_A = 0x43B0D7E5, 0x931E8875
_INIT_B, _MULT_B = 0x8B51F9DD, 0x58F38DED
_MIX_L, _MIX_R = 0xCA01F9DD, 0x4973F715
_SHIFT = 16


def _words(value: int) -> list[int]:
    """A non-negative integer as SeedSequence takes it: 32-bit words, least significant
    first; 0 is one word."""
    if value < 0:
        raise ValueError(f"a seed is a non-negative integer, not {value}")
    words = [value & _MASK32]
    value >>= 32
    while value:
        words.append(value & _MASK32)
        value >>= 32
    return words


def entropy_words(seed: RunSeed) -> np.ndarray:
    """SeedSequence's assembled entropy: the seed's words, padded with zeros to the pool's
    size when there is a spawn key, then each key's words."""
    entropy, key = seed.entropy, seed.spawn_key
    try:  # one word each (every seed and key of the project's), made at once
        return np.array(_one_word_each(seed), dtype=np.uint32).astype(np.int64)
    except OverflowError:  # numpy refuses a number no uint32 holds: a negative or a long one
        pass
    run = _words(entropy)
    spawn = [w for k in key for w in _words(k)]
    if spawn and len(run) < _POOL:
        run += [0] * (_POOL - len(run))
    return np.array(run + spawn, dtype=np.int64)


def entropy_rows(seeds: list[RunSeed]) -> np.ndarray | None:
    """`entropy_words` of each of `seeds`, a row each, made at once: None unless every seed
    and key word fits one 32-bit word and all the keys are of one length."""
    sizes = {len(seed.spawn_key) for seed in seeds}
    if len(sizes) != 1 or not sizes.pop():
        return None
    try:
        rows = np.array([_one_word_each(s) for s in seeds], dtype=np.uint32)
    except OverflowError:
        return None
    return rows.astype(np.int64)


def _one_word_each(seed: RunSeed) -> tuple[int, ...]:
    """`entropy_words` of a seed whose entropy and key numbers each fit one 32-bit word."""
    key = seed.spawn_key
    return (seed.entropy, *(0,) * (_POOL - 1), *key) if key else (seed.entropy,)


@kernel(inline=True)
def _hashmix(value, h, mult):
    """SeedSequence's hashmix: `value` mixed with the hash constant `h`, which it steps by
    `mult`. Returns (the mixed value, h's next value), 32-bit words held in int64."""
    value ^= h
    h = (h * mult) & _MASK32
    value = (value * h) & _MASK32
    return value ^ (value >> _SHIFT), h


@kernel(inline=True)
def _mix(x, y):
    """SeedSequence's mix of a pool word x with a hashmixed word y."""
    result = (_MIX_L * x - _MIX_R * y) & _MASK32
    return result ^ (result >> _SHIFT)


@kernel
def seed_words(entropy):
    """SeedSequence's `generate_state(4, np.uint64)` for the assembled `entropy` (int64
    holding 32-bit words): its pool mixed from the entropy, eight 32-bit words drawn from
    it, and each two (the low one first) made a 64-bit word. Every product is masked to 32
    bits, so the int64 arithmetic here (which wraps compiled, and is exact in Python)
    gives numpy's uint32 results."""
    pool = np.zeros(_POOL, dtype=np.int64)
    h = _INIT_A
    for i in range(_POOL):  # hashmix of each word, or of 0 past the entropy's end
        pool[i], h = _hashmix(int(entropy[i]) if i < entropy.shape[0] else 0, h, _MULT_A)
    for i_src in range(_POOL):  # every word of the pool into every other
        for i_dst in range(_POOL):
            if i_src != i_dst:
                value, h = _hashmix(int(pool[i_src]), h, _MULT_A)
                pool[i_dst] = _mix(int(pool[i_dst]), value)
    for i_src in range(_POOL, entropy.shape[0]):  # the entropy beyond the pool's size
        for i_dst in range(_POOL):
            value, h = _hashmix(int(entropy[i_src]), h, _MULT_A)
            pool[i_dst] = _mix(int(pool[i_dst]), value)
    halves = np.zeros(2 * _POOL, dtype=np.int64)
    h = _INIT_B
    for i in range(2 * _POOL):
        halves[i], h = _hashmix(int(pool[i % _POOL]), h, _MULT_B)
    out = np.zeros(_POOL, dtype=np.uint64)
    for j in range(_POOL):
        out[j] = np.uint64(halves[2 * j]) | (np.uint64(halves[2 * j + 1]) << np.uint64(32))
    return out


@kernel
def choose(u, count):
    """The index below `count` that the uniform `u` in [0, 1) falls on."""
    k = int(u * count)
    return k if k < count else count - 1
