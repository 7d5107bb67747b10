"""The online chain from raw sEMG to a controller reference, one output per sample at the stream's rate.

raw (n, C) → envelope (3.6) → activation p (3.7) → stiffness → stiffness mapping → ``Reference``.

The stiffness stage depends on what is given:

- a fitted :class:`~skilltransfer.emg.IncrementalStiffness` ``model`` → endpoint stiffness
  diagonal (3.1)–(3.3), N/m; with a robot ``jacobian`` (3, n) it is mapped to joint stiffness by
  (3.13)–(3.14) (:func:`~skilltransfer.control.map_stiffness`, N·m/rad), without one the reference
  is the Cartesian diagonal (3,) N/m;
- no model → the indicator p is mapped onto [K_min, K_max] per joint
  (:func:`~skilltransfer.control.indicator_to_stiffness`), or, without bounds, the reference
  carries p itself (1 column).

Every stage is the library's own online form (:class:`~skilltransfer.emg.EnvelopeFilter`,
``IncrementalStiffness.reset/update``) or a per-sample pure function, so :meth:`StiffnessChain.offline`
— the same chain on a whole recording with the offline forms (``envelope``, ``predict``) — gives
the online numbers (to rounding of the running sums).
"""

from __future__ import annotations

import copy
from dataclasses import dataclass

import numpy as np
from sklearn.utils.validation import check_is_fitted

from ..control.protocol import Reference
from ..control.stiffness import indicator_to_stiffness, map_stiffness, stiffness_bounds
from ..emg.activation import activation
from ..emg.envelope import EnvelopeFilter, envelope
from ..validation import (
    float_array,
    positive_finite,
    positive_int,
    validate_samples,
    validate_vector,
)

__all__ = ["ChainOutput", "StiffnessChain"]


@dataclass(frozen=True)
class ChainOutput:
    """The chain's output for n samples.

    Attributes
    ----------
    t : (n,) s
        The samples' stamps.
    envelope : (n, C)
        (3.6), units of the raw signal squared (or rectified).
    activation : (n,)
        p (3.7).
    endpoint : (n, 3) N/m or None
        Endpoint stiffness diagonal (3.3), when the chain has a model.
    stiffness : (n, k)
        The stiffness reference: joint (N·m/rad), Cartesian (N/m) or p, see :attr:`StiffnessChain.kind`.
    saturated : (n, k) bool
        Where the mapping brought a value back inside [K_min, K_max].
    """

    t: np.ndarray
    envelope: np.ndarray
    activation: np.ndarray
    endpoint: np.ndarray | None
    stiffness: np.ndarray
    saturated: np.ndarray

    def __len__(self) -> int:
        return int(self.t.shape[0])

    def reference(self, i: int = -1) -> Reference:
        """The controller reference of sample ``i`` (stamped with its time)."""
        return Reference(stiffness=self.stiffness[i].copy(), stamp=float(self.t[i]))

    def references(self) -> list[Reference]:
        """One reference per sample, at the stream's rate."""
        return [self.reference(i) for i in range(len(self))]

    @classmethod
    def concatenate(cls, outputs) -> ChainOutput:
        """Join consecutive outputs along time."""
        outputs = [o for o in outputs if len(o)] or list(outputs)[:1]
        if not outputs:
            raise ValueError("outputs: expected at least one ChainOutput")
        join = lambda key: None if getattr(outputs[0], key) is None else np.concatenate([getattr(o, key) for o in outputs])
        return cls(*(join(key) for key in ("t", "envelope", "activation", "endpoint", "stiffness", "saturated")))


class StiffnessChain:
    """Raw sEMG → stiffness reference, sample by sample (``reset`` then ``process``).

    Parameters
    ----------
    rate_hz : float
        sEMG rate.
    n_channels : int
        sEMG channels C.
    envelope_options : dict, optional
        Keyword arguments of :class:`~skilltransfer.emg.EnvelopeFilter` (band, notch_hz, rectify,
        lowpass_hz, window, order); its defaults otherwise.
    mvc : (C,), optional
        MVC levels normalising the envelopes before (3.7) (:func:`~skilltransfer.emg.mvc_levels`).
    model : IncrementalStiffness, optional
        A fitted calibration (3.1); copied, so one model can serve several chains.
    envelope0 : (C,), optional
        The envelope the incremental stiffness starts from (e.g. the relaxed arm's); default the
        first sample's, so the stiffness starts at the model's ``K0``.
    jacobian : (3, n), optional
        The robot's position Jacobian for (3.13); :meth:`process` takes the current one per block.
    K_min, K_max : float or (n,), optional
        Stiffness bounds of the mapping, N·m/rad.
    p_range : (float, float)
        The indicator span mapped onto [K_min, K_max] when there is no model.
    """

    def __init__(self, rate_hz: float, n_channels: int, *, envelope_options: dict | None = None, mvc=None,
                 model=None, envelope0=None, jacobian=None, K_min=None, K_max=None, p_range=(0.0, 1.0)):
        self.rate_hz = positive_finite(rate_hz, "rate_hz")
        self.n_channels = positive_int(n_channels, "n_channels")
        self.envelope_options = dict(envelope_options or {})
        self._filter = EnvelopeFilter(self.rate_hz, self.n_channels, **self.envelope_options)
        self.mvc = None if mvc is None else validate_vector(mvc, "mvc", self.n_channels)
        if model is not None:
            check_is_fitted(model)
            if model.coefficients_.shape[1] != self.n_channels:
                raise ValueError(f"model: calibrated for {model.coefficients_.shape[1]} channels, the stream has "
                                 f"{self.n_channels}")
            model = copy.deepcopy(model)
        self.model = model
        self.envelope0 = None if envelope0 is None else validate_vector(envelope0, "envelope0", self.n_channels)
        self.jacobian = None if jacobian is None else self._jacobian(jacobian)
        if (K_min is None) != (K_max is None):
            raise ValueError("K_min, K_max: give both bounds or neither")
        self.K_min, self.K_max = K_min, K_max
        self.p_range = (float(p_range[0]), float(p_range[1]))
        if self.jacobian is not None and (model is None or K_min is None):
            raise ValueError("jacobian: the (3.13)-(3.14) mapping needs a model (endpoint stiffness) and K_min, K_max")
        self.n_outputs = self._width()
        self.reset()

    @property
    def kind(self) -> str:
        """``"joint"`` (N·m/rad), ``"cartesian"`` (N/m) or ``"indicator"`` (p): what the reference carries."""
        if self.model is not None:
            return "joint" if self.jacobian is not None else "cartesian"
        return "joint" if self.K_min is not None else "indicator"

    @property
    def unit(self) -> str:
        return {"joint": "N*m/rad", "cartesian": "N/m", "indicator": "indicator"}[self.kind]

    def _jacobian(self, J) -> np.ndarray:
        J = float_array(J, "jacobian")
        if J.ndim != 2 or J.shape[0] != 3 or not np.isfinite(J).all():
            raise ValueError(f"jacobian: expected a finite (3, n) position Jacobian, got shape {J.shape}")
        return J

    def _width(self) -> int:
        if self.kind == "cartesian":
            return 3
        if self.kind == "indicator":
            return 1
        n = self.jacobian.shape[1] if self.jacobian is not None else max(np.size(self.K_min), np.size(self.K_max))
        stiffness_bounds(self.K_min, self.K_max, n)  # validates the bounds once, here
        return int(n)

    def describe(self) -> dict:
        """JSON-able settings (what a recording keeps of the chain)."""
        as_list = lambda v: None if v is None else np.asarray(v, dtype=float).tolist()
        return {"rate_hz": self.rate_hz, "n_channels": self.n_channels, "kind": self.kind, "unit": self.unit,
                "envelope_options": {k: (list(v) if isinstance(v, tuple) else v) for k, v in self.envelope_options.items()},
                "mvc": as_list(self.mvc), "K_min": as_list(self.K_min), "K_max": as_list(self.K_max),
                "p_range": list(self.p_range), "jacobian": as_list(self.jacobian),
                "model": None if self.model is None else {"coefficients": as_list(self.model.coefficients_),
                                                          "gain": float(self.model.gain), "K0": as_list(self.model.K0)}}

    def reset(self) -> None:
        """Start a new stream: filters at rest, the stiffness back at the model's K0."""
        self._filter.reset()
        if self.model is not None:
            self.model.reset(self.envelope0)

    def process(self, block, stamps, jacobian=None) -> ChainOutput:
        """The chain's output for the next raw samples ``block`` (n, C) stamped ``stamps`` (n,) s.

        ``jacobian`` (3, n_joints) is the robot's Jacobian at its current posture (kept for later blocks).
        """
        t = np.asarray(stamps, dtype=np.float64).reshape(-1)
        x = np.asarray(block, dtype=np.float64)
        if x.ndim != 2 or x.shape[0] != t.shape[0]:
            raise ValueError(f"block, stamps: expected (n, {self.n_channels}) and (n,), got {x.shape} and {t.shape}")
        if jacobian is not None:
            J = self._jacobian(jacobian)
            if self.jacobian is None or J.shape != self.jacobian.shape:
                raise ValueError(f"jacobian: expected shape {None if self.jacobian is None else self.jacobian.shape}, "
                                 f"got {J.shape}")
            self.jacobian = J
        if x.shape[0] == 0:
            return self._empty()
        env = self._filter.process(x)
        endpoint = None if self.model is None else np.array([self.model.update(e) for e in env])
        return self._finish(t, env, endpoint)

    def offline(self, raw, stamps=None) -> ChainOutput:
        """The same chain on a whole recording ``raw`` (N, C) with the offline forms; stamps default to i / rate.

        Equal to the online output only while the Jacobian was fixed: every sample is mapped with the
        chain's latest one.
        """
        x = validate_samples(raw, "raw", None)
        t = np.arange(x.shape[0]) / self.rate_hz if stamps is None else np.asarray(stamps, dtype=np.float64)
        env = envelope(x, self.rate_hz, **self.envelope_options)
        endpoint = None
        if self.model is not None:
            endpoint = (self.model.predict(env) if self.envelope0 is None
                        else self.model.predict(np.vstack([self.envelope0, env]))[1:])
        return self._finish(t, env, endpoint)

    def _finish(self, t: np.ndarray, env: np.ndarray, endpoint: np.ndarray | None) -> ChainOutput:
        p = activation(env, self.mvc)
        kind = self.kind
        if kind == "joint" and endpoint is not None:
            n = endpoint.shape[0]
            K = np.zeros((n, 3, 3))
            K[:, [0, 1, 2], [0, 1, 2]] = endpoint
            J = np.broadcast_to(self.jacobian, (n, *self.jacobian.shape))
            mapped = map_stiffness(K, J, self.K_min, self.K_max)
            stiffness, saturated = mapped.stiffness, mapped.saturated
        elif kind == "joint":
            mapped = indicator_to_stiffness(p, self.K_min, self.K_max, *self.p_range)
            stiffness, saturated = mapped.stiffness, mapped.saturated
        elif kind == "cartesian":
            stiffness, saturated = endpoint, np.zeros(endpoint.shape, dtype=bool)
        else:
            stiffness, saturated = p[:, None], np.zeros((p.shape[0], 1), dtype=bool)
        return ChainOutput(t, env, p, endpoint, stiffness, saturated)

    def _empty(self) -> ChainOutput:
        k, c = self.n_outputs, self.n_channels
        return ChainOutput(np.empty(0), np.empty((0, c)), np.empty(0), None if self.model is None else np.empty((0, 3)),
                           np.empty((0, k)), np.empty((0, k), dtype=bool))
