"""The run's random numbers: one stream of uniforms from the run's generator, in order.

Everything random in a run (where the objects are, the noise of sensing and actuation, the
classifier's answers, the operator's choices) is made from this stream by the project's own
arithmetic (`trustcli.sim.arith`): normals by Box–Muller, an index by scaling. The stream is
numpy's `Generator.random`, whose doubles are made from the bit generator's integers by
exact operations, so it is the same on every machine; numpy's own normal and integer
samplers are not used (their ziggurat tables call libm, and their draw counts vary).

Kernels read the stream as an array and a cursor (`u`, `at`) and advance the cursor as they
draw; Python draws through the same array. A kernel that might run out is handed a stream
with enough left (`reserve`), or stops before the step that would and is called again after
`reserve`: the stream continues where it was, whatever the chunks it was drawn in.
"""

from __future__ import annotations

import numpy as np

from trustcli.sim.arith import normal_pair
from trustcli.sim.compiled import kernel

#: Uniforms drawn at a time [count]: the first draw covers 99 % of the paper's runs.
CHUNK = 2048


class Draws:
    """The uniforms of one run: `u[at[0]:]` are the ones not yet used."""

    __slots__ = ("at", "rng", "u")

    def __init__(self, rng: np.random.Generator):
        self.rng = rng
        self.u = rng.random(CHUNK)
        self.at = np.zeros(1, dtype=np.int64)

    def reserve(self, count: int) -> None:
        """Make sure at least `count` uniforms are left, drawing more from the generator."""
        at = int(self.at[0])
        if at + count > self.u.shape[0]:
            self.u = np.concatenate((self.u[at:], self.rng.random(max(CHUNK, count))))
            self.at[0] = 0

    def more(self) -> None:
        """Draw another chunk (for a kernel that stopped short of draws)."""
        self.reserve(self.u.shape[0] - int(self.at[0]) + CHUNK)

    def uniform(self) -> float:
        """The next uniform in [0, 1)."""
        self.reserve(1)
        at = int(self.at[0])
        self.at[0] = at + 1
        return float(self.u[at])

    def normals(self) -> tuple[float, float]:
        """The next two independent standard normals (Box–Muller on the next two uniforms)."""
        self.reserve(2)
        at = int(self.at[0])
        self.at[0] = at + 2
        return normal_pair(float(self.u[at]), float(self.u[at + 1]))


@kernel
def choose(u, count):
    """The index below `count` that the uniform `u` in [0, 1) falls on."""
    k = int(u * count)
    return k if k < count else count - 1
