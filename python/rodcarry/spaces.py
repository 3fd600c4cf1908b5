"""The spaces of rodcarry's environments.

Gymnasium's own ``Box``, ``Discrete`` and ``MultiDiscrete`` when ``import
gymnasium`` works; otherwise these small classes with the same fields
(``shape``, ``dtype``, ``low``, ``high``, ``n``, ``nvec``) and methods
(``sample``, ``contains``, ``seed``), so code written against Gymnasium's
spaces runs unchanged.
"""

import numpy as np

__all__ = ["Box", "Discrete", "MultiDiscrete", "GYMNASIUM"]


class _Space:
    def __init__(self, shape, dtype, seed=None):
        self._shape = tuple(shape)
        self.dtype = np.dtype(dtype)
        self._np_random = np.random.default_rng(seed)

    @property
    def shape(self):
        return self._shape

    @property
    def np_random(self):
        return self._np_random

    def seed(self, seed=None):
        self._np_random = np.random.default_rng(seed)
        return [seed]

    def __contains__(self, x):
        return self.contains(x)


class FallbackBox(_Space):
    """A box of real vectors: every element within [low, high]."""

    def __init__(self, low, high, shape=None, dtype=np.float32, seed=None):
        dtype = np.dtype(dtype)
        if shape is None:
            shape = np.shape(low) if np.ndim(low) else np.shape(high)
        super().__init__(shape, dtype, seed)
        self.low = np.full(self.shape, low, dtype=dtype)
        self.high = np.full(self.shape, high, dtype=dtype)

    def sample(self):
        low = self.low.astype(np.float64)
        high = self.high.astype(np.float64)
        out = np.empty(self.shape)
        both = np.isfinite(low) & np.isfinite(high)
        lo_only = np.isfinite(low) & ~np.isfinite(high)
        hi_only = ~np.isfinite(low) & np.isfinite(high)
        none = ~np.isfinite(low) & ~np.isfinite(high)
        rng = self.np_random
        out[both] = rng.uniform(low[both], high[both])
        out[lo_only] = low[lo_only] + rng.exponential(size=lo_only.sum())
        out[hi_only] = high[hi_only] - rng.exponential(size=hi_only.sum())
        out[none] = rng.normal(size=none.sum())
        return out.astype(self.dtype)

    def contains(self, x):
        try:
            x = x if isinstance(x, np.ndarray) else np.asarray(x, dtype=self.dtype)
        except (TypeError, ValueError):
            return False
        if x.shape != self.shape or not np.can_cast(x.dtype, self.dtype):
            return False
        return bool(np.all(x >= self.low) and np.all(x <= self.high))

    def __repr__(self):
        return f"Box({self.low.min()}, {self.high.max()}, {self.shape}, {self.dtype})"

    def __eq__(self, other):
        return (isinstance(other, FallbackBox) and self.shape == other.shape
                and self.dtype == other.dtype and np.array_equal(self.low, other.low)
                and np.array_equal(self.high, other.high))


class FallbackDiscrete(_Space):
    """The integers start, ..., start + n - 1."""

    def __init__(self, n, seed=None, start=0):
        super().__init__((), np.int64, seed)
        self.n = int(n)
        self.start = int(start)

    def sample(self):
        return np.int64(self.start + self.np_random.integers(self.n))

    def contains(self, x):
        if isinstance(x, (bool, np.bool_)):
            return False
        if isinstance(x, (int, np.integer)):
            v = int(x)
        elif isinstance(x, np.ndarray) and x.shape == () and x.dtype.kind in "iu":
            v = int(x)
        else:
            return False
        return self.start <= v < self.start + self.n

    def __repr__(self):
        return f"Discrete({self.n})"

    def __eq__(self, other):
        return isinstance(other, FallbackDiscrete) and (self.n, self.start) == (other.n, other.start)


class FallbackMultiDiscrete(_Space):
    """An array of integers, element i in [0, nvec[i])."""

    def __init__(self, nvec, dtype=np.int64, seed=None):
        self.nvec = np.asarray(nvec, dtype=dtype)
        super().__init__(self.nvec.shape, dtype, seed)

    def sample(self):
        return self.np_random.integers(self.nvec).astype(self.dtype)

    def contains(self, x):
        try:
            x = np.asarray(x)
        except (TypeError, ValueError):
            return False
        return (x.shape == self.shape and x.dtype.kind in "iu"
                and bool(np.all(x >= 0) and np.all(x < self.nvec)))

    def __repr__(self):
        return f"MultiDiscrete({self.nvec.tolist()})"

    def __eq__(self, other):
        return isinstance(other, FallbackMultiDiscrete) and np.array_equal(self.nvec, other.nvec)


try:
    import gymnasium.spaces as _gs

    Box, Discrete, MultiDiscrete = _gs.Box, _gs.Discrete, _gs.MultiDiscrete
    GYMNASIUM = True
except ImportError:
    Box, Discrete, MultiDiscrete = FallbackBox, FallbackDiscrete, FallbackMultiDiscrete
    GYMNASIUM = False
