"""Method and parameter declarations, and the lookup that validates them.

A method is a named composition of operations (see :mod:`clearwater.ops`) with its
parameters declared once, here, as :class:`Param` objects. It has up to three parts:

``estimate(rgb_u8, **params) -> dict[str, ndarray]``
    Global statistics of one frame (background light, stretch limits, white point).
    The stream layer smooths these over time; a single image uses them as they are.
``render(rgb_u8, stats, **params) -> rgb_u8``
    The fast path: applies the method with the given statistics.
``reference(rgb_f64, **params) -> rgb_f64``
    The plain float64 path of the same computation (0..1), for tests and for
    ``enhance(..., reference=True)``. Methods written plainly already may omit it:
    their render path is their reference.
``process(rgb_u8, **params) -> rgb_u8`` (optional)
    ``render(frame, estimate(frame))`` of one image in one call, the same output, for a
    method that can overlap the two; :meth:`Method.run` picks it.
"""

from __future__ import annotations

import difflib
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .._jit import compiling

__all__ = ["Param", "Method", "close_matches", "checked_stats"]


def close_matches(name: str, valid: Sequence[str]) -> str:
    """'did you mean ...' text listing the valid names, closest first."""
    near = difflib.get_close_matches(name, list(valid), n=3, cutoff=0.5)
    hint = f" Did you mean {', '.join(repr(n) for n in near)}?" if near else ""
    return f"valid: {', '.join(sorted(valid))}.{hint}"


_BOOL_TRUE = {"1", "true", "yes", "on"}
_BOOL_FALSE = {"0", "false", "no", "off"}


@dataclass(frozen=True)
class Param:
    """One declared parameter of a method.

    ``kind`` is one of ``float``, ``int``, ``bool``, ``str``; ``choices`` restricts a
    ``str``; ``low``/``high`` bound numbers (inclusive).
    """

    name: str
    default: Any
    help: str
    kind: type = float
    low: float | None = None
    high: float | None = None
    choices: tuple[str, ...] | None = None
    #: A further check of a ``str`` value (for example that a file can be used): it
    #: returns the value or raises ValueError with a message that names the problem.
    validate: Callable[[str], str] | None = None

    def parse(self, text: str) -> Any:
        """Parse a command-line string (``--set name=TEXT``) into a checked value."""
        if self.kind is bool:
            low = text.strip().lower()
            if low in _BOOL_TRUE:
                return True
            if low in _BOOL_FALSE:
                return False
            raise ValueError(f"parameter {self.name!r}: expected true/false, got {text!r}")
        try:
            value = self.kind(text)
        except ValueError:
            raise ValueError(f"parameter {self.name!r}: expected {self.kind.__name__}, got {text!r}") from None
        return self.check(value)

    def check(self, value: Any) -> Any:
        """Validate (and coerce int -> float) a Python value; raise ValueError naming it."""
        if self.kind is bool:
            if not isinstance(value, (bool, np.bool_)):
                raise ValueError(f"parameter {self.name!r}: expected a bool, got {value!r}")
            return bool(value)
        if self.kind in (int, float):
            if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, float, np.integer, np.floating)):
                raise ValueError(f"parameter {self.name!r}: expected a number, got {value!r}")
            if self.kind is int:
                if float(value) != int(value):
                    raise ValueError(f"parameter {self.name!r}: expected an integer, got {value!r}")
                value = int(value)
            else:
                value = float(value)
            if not np.isfinite(value):
                raise ValueError(f"parameter {self.name!r}: must be finite, got {value!r}")
            if self.low is not None and value < self.low:
                raise ValueError(f"parameter {self.name!r}: must be >= {self.low}, got {value!r}")
            if self.high is not None and value > self.high:
                raise ValueError(f"parameter {self.name!r}: must be <= {self.high}, got {value!r}")
            return value
        value = str(value)
        if self.choices is not None and value not in self.choices:
            raise ValueError(f"parameter {self.name!r}: got {value!r}; " + close_matches(value, self.choices))
        return self.validate(value) if self.validate is not None else value

    def describe(self) -> str:
        rng = ""
        if self.choices:
            rng = f" one of {'|'.join(self.choices)}"
        elif self.low is not None or self.high is not None:
            rng = f" in [{'' if self.low is None else self.low}, {'' if self.high is None else self.high}]"
        return f"{self.name}={self.default!r} ({self.kind.__name__}{rng}): {self.help}"


def checked_stats(
    stats: Mapping[str, Any], shapes: Mapping[str, tuple[int, ...]], *, method: str
) -> dict[str, np.ndarray]:
    """The statistics ``render`` was given, as float64 arrays of the declared ``shapes``.

    Raises ValueError naming the method and the key that is missing, misshapen or not finite.
    """
    out = {}
    for key, shape in shapes.items():
        if key not in stats:
            raise ValueError(f"{method} stats lack {key!r}; expected keys {sorted(shapes)} (from estimate)")
        value = np.asarray(stats[key], dtype=np.float64)
        if value.shape != shape or not np.all(np.isfinite(value)):
            raise ValueError(f"{method} stats[{key!r}] must be finite with shape {shape}, got shape {value.shape}")
        out[key] = value
    return out


def _no_stats(image: np.ndarray, **params: Any) -> dict[str, np.ndarray]:
    return {}


@dataclass(frozen=True)
class Method:
    """A named, cited composition of operations with declared parameters."""

    name: str
    summary: str
    citation: str
    params: tuple[Param, ...]
    render: Callable[..., np.ndarray]
    estimate: Callable[..., dict] = field(default=_no_stats)
    reference: Callable[..., np.ndarray] | None = None
    #: ``render(frame, estimate(frame))`` in one call, the same output, for a method
    #: that can overlap the two (one image, no smoothing between them)
    process: Callable[..., np.ndarray] | None = None
    family: str = "other"

    @classmethod
    def from_statistics(
        cls,
        *,
        name: str,
        summary: str,
        citation: str,
        params: tuple[Param, ...],
        family: str,
        statistics: Callable[..., dict[str, np.ndarray]],
        apply: Callable[..., np.ndarray],
        luts: Callable[..., np.ndarray] | None = None,
        uses: tuple[str, ...] = (),
    ) -> Method:
        """A method defined by its global statistics and how it applies them.

        ``statistics(x, **rest)``: the global statistics of an RGB image (what a stream
        smooths), ``rest`` being the parameters not named in ``uses``;
        ``apply(x, stats, **used)``: the method on a float RGB image in 0..1 with given
        statistics, ``used`` the parameters named in ``uses``. The three paths follow:

        - without ``luts``, ``estimate`` and ``render`` run ``statistics`` and ``apply``
          on a float32 copy of the uint8 frame in 0..1, ``render`` rounding to uint8;
        - with ``luts`` (a method that maps each channel on its own;
          ``luts(stats, **used)`` gives its (3, 256) tables), ``estimate`` takes the
          statistics of the uint8 frame itself (0..255 units) and ``render`` looks the
          tables up (:func:`~clearwater.ops.channel_lut.apply_channel_luts`);
        - ``reference`` is ``apply(x, statistics(x))`` on the float64 image.
        """
        from .._image import to_uint8
        from ..ops.channel_lut import apply_channel_luts

        names = [p.name for p in params]
        unknown = [u for u in uses if u not in names]
        if unknown:
            raise ValueError(
                f"method {name!r}: uses names {', '.join(map(repr, unknown))}, not among its parameters: "
                f"{', '.join(names) or '(none)'}"
            )

        def split(values: dict[str, Any]) -> tuple[dict[str, Any], dict[str, Any]]:
            rest = {k: v for k, v in values.items() if k not in uses}
            return rest, {k: values[k] for k in uses}

        def unit_float32(frame: np.ndarray) -> np.ndarray:
            return frame.astype(np.float32) / np.float32(255.0)

        if luts is None:

            def estimate(frame: np.ndarray, **values: Any) -> dict[str, np.ndarray]:
                return statistics(unit_float32(frame), **split(values)[0])

            def render(frame: np.ndarray, stats: dict, **values: Any) -> np.ndarray:
                return to_uint8(apply(unit_float32(frame), stats, **split(values)[1]))
        else:

            def estimate(frame: np.ndarray, **values: Any) -> dict[str, np.ndarray]:
                return statistics(frame, **split(values)[0])

            def render(frame: np.ndarray, stats: dict, **values: Any) -> np.ndarray:
                return apply_channel_luts(frame, luts(stats, **split(values)[1]))

        def reference(x: np.ndarray, **values: Any) -> np.ndarray:
            rest, used = split(values)
            x = np.asarray(x, dtype=np.float64)
            return apply(x, statistics(x, **rest), **used)

        return cls(
            name=name,
            summary=summary,
            citation=citation,
            params=params,
            render=render,
            estimate=estimate,
            reference=reference,
            family=family,
        )

    def run(self, frame: np.ndarray, **values: Any) -> np.ndarray:
        """The fast path on one uint8 frame: ``process`` if the method has one, else
        ``render(frame, estimate(frame))``. ``values``: resolved parameters."""
        with compiling(self.name):  # names the method if its kernels compile now
            if self.process is not None:
                return self.process(frame, **values)
            return self.render(frame, self.estimate(frame, **values), **values)

    def defaults(self) -> dict[str, Any]:
        return {p.name: p.default for p in self.params}

    def resolve(self, overrides: Mapping[str, Any] | None = None) -> dict[str, Any]:
        """Defaults updated by ``overrides``, each checked; unknown names raise ValueError."""
        values = self.defaults()
        by_name = {p.name: p for p in self.params}
        for key, value in (overrides or {}).items():
            if key not in by_name:
                valid = list(by_name) or ["(this method takes no parameters)"]
                raise ValueError(f"method {self.name!r} has no parameter {key!r}; " + close_matches(key, valid))
            values[key] = by_name[key].check(value)
        return values

    def parse_overrides(self, pairs: Sequence[str]) -> dict[str, Any]:
        """Parse ``KEY=VALUE`` strings from the command line into checked values."""
        by_name = {p.name: p for p in self.params}
        out: dict[str, Any] = {}
        for pair in pairs:
            key, sep, text = pair.partition("=")
            key = key.strip()
            if not sep or not key:
                raise ValueError(f"--set expects KEY=VALUE, got {pair!r}")
            if key not in by_name:
                valid = list(by_name) or ["(this method takes no parameters)"]
                raise ValueError(f"method {self.name!r} has no parameter {key!r}; " + close_matches(key, valid))
            out[key] = by_name[key].parse(text.strip())
        return out
