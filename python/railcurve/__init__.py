"""railcurve — rail vehicle curving dynamics from models compiled to specialised Rust.

The Python face of the railcurve analysis library: the same models, decks, analyses and
messages as the ``railcurve`` command line, with results as plain Python objects holding NumPy
arrays (``.to_dict()``, and ``.to_pandas()`` where the result is a table).

    >>> import railcurve as rc
    >>> m = rc.Model("conventional", deck="transit-baseline", set={"k_px": "5e5 lbf/ft"})
    >>> r = m.steady(curve_deg=10, superelevation_in=6, speed_fps=45)
    >>> r.flanging_wheel_work_n      # N (= J per metre run)

Units: SI everywhere (m, rad, N, N·m, W, s); the seed's US customary units are accepted where a
keyword says so (``curve_deg``, ``superelevation_in``, ``speed_fps``, ``speed_mph``, ``spiral_ft``)
and parameter values take a unit (``"5e5 lbf/ft"``), converted once in Rust.

Errors: bad input raises :class:`InputError` (a ``ValueError``) with the command line's message;
a solver that does not converge raises :class:`NotConverged` carrying its status and statistics
(pass ``check=False`` to get the result with ``converged == False`` instead); a bug raises
:class:`InternalError`. The GIL is released while Rust computes, so threads run in parallel,
and results are deterministic.
"""

from __future__ import annotations

import copy
import json
import os
from typing import Any, Dict, Iterable, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np

from . import _core
from ._core import InputError, InternalError

__all__ = [
    "Model",
    "models",
    "geometry",
    "creep",
    "InputError",
    "InternalError",
    "NotConverged",
    "Result",
    "SteadyResult",
    "CriticalSpeedResult",
    "EigenResult",
    "Simulation",
    "Sweep",
    "Roughness",
    "Param",
    "__version__",
]

__version__: str = _core.__version__

#: Rail-centre spacing used to turn rail heights into angles by default, m (the library's).
STANDARD_RAIL_SPACING_M: float = _core.STANDARD_RAIL_SPACING_M


class NotConverged(RuntimeError):
    """A solver did not converge (the command line's exit code 1).

    ``status`` is the solver's status (a dict with ``kind`` and its details), ``statistics`` its
    work, ``result`` the whole result object (its indices are ``None``: no number is given for a
    case that did not converge).
    """

    def __init__(self, message: str, status: Any, statistics: Any = None, result: Any = None):
        super().__init__(message)
        self.status = status
        self.statistics = statistics
        self.result = result


def _status_text(status: Any) -> str:
    if isinstance(status, dict):
        kind = status.get("kind", "?")
        rest = {k: v for k, v in status.items() if k != "kind"}
        return f"{kind} {json.dumps(rest)}" if rest else str(kind)
    return str(status)


class Result:
    """A typed report of the library: attribute access to its fields (``r.status``), the whole
    report as nested dicts and lists with :meth:`to_dict`."""

    def __init__(self, raw: Dict[str, Any]):
        object.__setattr__(self, "_raw", raw)

    def __getattr__(self, name: str) -> Any:
        raw = object.__getattribute__(self, "_raw")
        if name in raw:
            return raw[name]
        raise AttributeError(f"{type(self).__name__} has no field `{name}`; fields: {', '.join(raw)}")

    def __dir__(self) -> List[str]:
        return sorted(set(super().__dir__()) | set(self._raw))

    def to_dict(self) -> Dict[str, Any]:
        """The report as plain nested dicts and lists (a copy; SI units)."""
        return copy.deepcopy(self._raw)

    def __repr__(self) -> str:
        keys = ", ".join(list(self._raw)[:6])
        return f"<{type(self).__name__} {keys}, ...>"


def _pandas():
    try:
        import pandas as pd  # noqa: F401
    except ImportError as e:  # pragma: no cover - depends on the environment
        raise ImportError("to_pandas() needs pandas: pip install pandas") from e
    return pd


class SteadyResult(Result):
    """Steady curving on a constant curve (what ``railcurve steady --json`` prints).

    Key fields: ``converged``, ``status``, ``flanging_wheel_work_n``, ``total_work_n`` (N),
    ``power_w``, ``wheelsets`` (per wheelset: ``lateral_m``, ``angle_of_attack_rad``,
    ``outer_wheel_lateral_n``, ``l_over_v_max``, contacts), ``state``, ``statistics``.
    """

    @property
    def state(self) -> Dict[str, float]:
        """The equilibrium state, name → value (SI)."""
        return {k: v for k, v in self._raw["state"]}

    def to_pandas(self):
        """One row per wheelset (SI units)."""
        pd = _pandas()
        rows = []
        for w in self._raw["wheelsets"]:
            row = {k: v for k, v in w.items() if k not in ("contacts", "vertical_loads_n")}
            row["vertical_load_left_n"], row["vertical_load_right_n"] = w["vertical_loads_n"]
            rows.append(row)
        return pd.DataFrame(rows)

    def contacts(self):
        """One row per contact patch (wheelset, wheel, patch, forces, creepages, work), SI."""
        pd = _pandas()
        rows = []
        for w in self._raw["wheelsets"]:
            for c in w["contacts"]:
                row = {"wheelset": w["name"], **{k: v for k, v in c.items() if k != "semi_axes_m"}}
                row["a_m"], row["b_m"] = c["semi_axes_m"]
                rows.append(row)
        return pd.DataFrame(rows)


class CriticalSpeedResult(Result):
    """Linear critical speed: ``critical_speed_mps`` (``None`` unless ``status`` is found),
    ``frequency_hz``, ``stable_up_to_mps``, the coarse ``scan``, the crossing ``mode``."""

    def to_pandas(self):
        """The coarse scan: one row per speed."""
        return _pandas().DataFrame(self._raw["scan"])


class EigenResult(Result):
    """Eigenvalues at one speed: ``modes`` (``re``, ``im``, ``frequency_hz``, ``damping_ratio``,
    dominant components), ``max_oscillatory_real_part``."""

    @property
    def eigenvalues(self) -> np.ndarray:
        """The eigenvalues as a complex array, 1/s."""
        return np.array([complex(m["re"], m["im"]) for m in self._raw["modes"]])

    def to_pandas(self):
        """One row per mode."""
        return _pandas().DataFrame(
            [{k: v for k, v in m.items() if k != "dominant"} for m in self._raw["modes"]]
        )


class Simulation(Result):
    """A run. Histories as NumPy arrays against time ``t`` (s) and distance ``s`` (m):
    ``y[:, k]`` and ``angle_of_attack[:, k]`` for wheelset ``names[k]`` (leading first),
    ``lead_outer_force_n``, ``flanging_work_n``, ``lead_outer_l_over_v`` (NaN where the contact
    could not be evaluated); ``events`` (time, distance, wheel or element, kind); ``summary``
    (what ``railcurve simulate --json`` prints: peaks, the final-state check, events, work);
    ``status``, ``statistics``, ``steady`` (the final section's steady state)."""

    def __init__(self, raw: Dict[str, Any]):
        super().__init__(raw)
        smp = raw["samples"]
        nan = float("nan")
        arr = lambda key: np.array([nan if x[key] is None else x[key] for x in smp], dtype=float)  # noqa: E731
        ws = np.array([x["wheelsets"] for x in smp], dtype=float).reshape(len(smp), len(raw["names"]), 2)
        object.__setattr__(self, "t", arr("t"))
        object.__setattr__(self, "s", arr("s"))
        object.__setattr__(self, "y", ws[:, :, 0])
        object.__setattr__(self, "angle_of_attack", ws[:, :, 1])
        object.__setattr__(self, "lead_outer_force_n", arr("lead_outer_force_n"))
        object.__setattr__(self, "flanging_work_n", arr("flanging_work_n"))
        object.__setattr__(self, "lead_outer_l_over_v", arr("lead_outer_l_over_v"))
        object.__setattr__(self, "events", raw.get("events", []))
        object.__setattr__(self, "summary", raw.get("summary", {}))

    @property
    def completed(self) -> bool:
        """Whether the integration reached the end of the route."""
        return self._raw["status"] == "completed" or (
            isinstance(self._raw["status"], dict) and self._raw["status"].get("kind") == "completed"
        )

    def to_pandas(self):
        """The history: one row per sample (the columns of ``history.csv``)."""
        pd = _pandas()
        cols = {"t_s": self.t, "s_m": self.s}
        for k, n in enumerate(self._raw["names"]):
            cols[f"{n}.y_m"] = self.y[:, k]
            cols[f"{n}.angle_of_attack_rad"] = self.angle_of_attack[:, k]
        cols["lead_outer_wheel_lateral_force_n"] = self.lead_outer_force_n
        cols["flanging_wheel_work_n"] = self.flanging_work_n
        cols["lead_outer_wheel_l_over_v"] = self.lead_outer_l_over_v
        return pd.DataFrame(cols)


#: Columns of a sweep table (those of ``sweep.csv``, with the curve's label and SI values).
SWEEP_COLUMNS = [
    "curve",
    "index",
    "value",
    "converged",
    "status",
    "flanging_work_n",
    "total_work_n",
    "lead_aoa_rad",
    "lead_outer_force_n",
    "lead_l_over_v",
]


class Sweep(Result):
    """A parameter sweep: ``points`` (one dict per grid point and curve), ``vary`` (key, grid
    values SI, log), ``curves``, ``unit``, ``fingerprint``. ``to_pandas()`` gives the table;
    failed points have ``NaN`` indices and ``converged == False``."""

    def to_pandas(self):
        pd = _pandas()
        labels = [c["label"] for c in self._raw["curves"]]
        rows = []
        for p in self._raw["points"]:
            row = {k: p[k] for k in SWEEP_COLUMNS if k != "curve"}
            row["curve"] = labels[p["curve"]]
            rows.append(row)
        df = pd.DataFrame(rows, columns=SWEEP_COLUMNS)
        for c in SWEEP_COLUMNS[5:]:
            df[c] = df[c].astype(float)
        return df

    def array(self, metric: str = "flanging_work_n") -> np.ndarray:
        """``metric`` as an array [curve, grid point] (NaN where not converged)."""
        nc, nv = len(self._raw["curves"]), len(self._raw["vary"]["values"])
        out = np.full((nc, nv), np.nan)
        for p in self._raw["points"]:
            if p[metric] is not None:
                out[p["curve"], p["index"]] = p[metric]
        return out


class Roughness(Result):
    """A Monte Carlo curve-entry study (``railcurve roughness``): ``realisations`` (draws, status,
    peaks), ``metrics`` (per metric: mean, std, percentiles, the 95th percentile's confidence
    interval and convergence check), ``completed``, ``failed``."""

    def to_pandas(self):
        """One row per realisation (the columns of ``realisations.csv``)."""
        df = _pandas().DataFrame(self._raw["realisations"])
        for c in ("peak_lateral_force_n", "peak_l_over_v", "peak_flanging_work_n"):
            df[c] = df[c].astype(float)
        return df

    def percentiles(self):
        """One row per metric: n, mean, std, p50, p90, p95, p99, max, convergence."""
        rows = []
        for m in self._raw["metrics"]:
            row = {k: m[k] for k in ("name", "unit", "n", "mean", "std")}
            row.update(m["percentiles"])
            row["p95_ci_low"], row["p95_ci_high"] = m["p95_ci"]
            row["p95_change_rel"] = m["p95_change_rel"]
            row["p95_ci_rel"] = m["p95_ci_rel"]
            row["converged"] = m["converged"]
            rows.append(row)
        return _pandas().DataFrame(rows)


class Param:
    """One parameter: ``value`` (SI), ``unit``, ``meaning`` and ``origin`` (model default, a deck
    and the source it cites, or an override)."""

    __slots__ = ("name", "value", "unit", "meaning", "origin")

    def __init__(self, name: str, value: float, unit: str, meaning: str, origin: Dict[str, Any]):
        self.name, self.value, self.unit, self.meaning, self.origin = name, value, unit, meaning, origin

    def __repr__(self) -> str:
        return f"Param({self.name} = {self.value!r} {self.unit}, from {self.origin.get('kind')})"

    def to_dict(self) -> Dict[str, Any]:
        return {"name": self.name, "value": self.value, "unit": self.unit, "meaning": self.meaning, "origin": self.origin}


def models() -> List[Dict[str, Any]]:
    """The built-in models: name, summary, default deck, bodies, DOFs and parameter counts."""
    return json.loads(_core.models())


ParamValue = Union[str, float, int]


def _text(v: ParamValue) -> str:
    if isinstance(v, bool):
        raise InputError(f"parameter value {v!r}: give a number or a string with a unit")
    if isinstance(v, (int, float, np.floating, np.integer)):
        return repr(float(v))
    if isinstance(v, str):
        return v
    raise InputError(f"parameter value {v!r}: give a number (SI) or a string with a unit, e.g. '5e5 lbf/ft'")


class Model:
    """A model with its decks, parameter overrides and contact settings (immutable: ``with_*``
    return new models). Cheap to create and to pickle (it is plain data; Dask ships it)."""

    def __init__(
        self,
        name: str,
        deck: Optional[str] = None,
        set: Optional[Mapping[str, ParamValue]] = None,  # noqa: A002 - mirrors --set
        contact: Optional[Mapping[str, ParamValue]] = None,
        params_file: Optional[Union[str, os.PathLike]] = None,
        *,
        _source: Optional[Dict[str, Any]] = None,
    ):
        spec: Dict[str, Any] = {
            "model": _source if _source is not None else {"builtin": name},
            "deck": {"builtin": deck} if deck is not None else None,
            "extra_decks": [],
            "set": [[k, _text(v)] for k, v in (set or {}).items()],
            "contact": [[k, _text(v)] for k, v in (contact or {}).items()],
        }
        if params_file is not None:
            p = os.fspath(params_file)
            try:
                with open(p, encoding="utf-8") as f:
                    spec["extra_decks"].append({"text": {"name": p, "text": f.read()}})
            except OSError as e:
                raise InputError(f"cannot read parameter deck `{p}`: {e.strerror}") from None
        self._spec = spec
        self._json = json.dumps(spec)
        self._info = json.loads(_core.configure(self._json))

    @classmethod
    def from_file(cls, path: Union[str, os.PathLike], **kwargs: Any) -> "Model":
        """A DSL model file (``.rcm``), read now (so the model travels with its source) and
        evaluated by the compiler's interpreter."""
        p = os.fspath(path)
        try:
            with open(p, encoding="utf-8") as f:
                text = f.read()
        except OSError as e:
            raise InputError(f"cannot read model file `{p}`: {e.strerror}") from None
        return cls(p, _source={"text": {"name": p, "text": text}}, **kwargs)

    @classmethod
    def _from_spec(cls, spec_json: str) -> "Model":
        m = cls.__new__(cls)
        m._spec = json.loads(spec_json)
        m._json = spec_json
        m._info = json.loads(_core.configure(spec_json))
        return m

    def __reduce__(self):
        return (Model._from_spec, (self._json,))

    def __repr__(self) -> str:
        return f"Model({self.name!r}, deck={self.deck!r}, overrides={len(self._spec['set'])})"

    # -- what the model is -------------------------------------------------------------------

    @property
    def name(self) -> str:
        """The model's name."""
        return self._info["name"]

    @property
    def deck(self) -> str:
        """The decks applied, by name."""
        return self._info["deck"]

    @property
    def notes(self) -> List[str]:
        """Things to know about this set-up (e.g. steering elements all zero)."""
        return list(self._info["notes"])

    @property
    def fingerprint(self) -> str:
        """Identifies the set-up (model, decks, overrides): equal set-ups, equal fingerprints."""
        return self._info["fingerprint"]

    @property
    def params(self) -> Dict[str, Param]:
        """Every parameter: value (SI), unit, meaning and provenance."""
        return {p["name"]: Param(p["name"], p["value"], p["unit"], p["meaning"], p["origin"]) for p in self._info["params"]}

    @property
    def contact(self) -> Dict[str, Any]:
        """The layered contact settings (the deck's ``[contact]`` keys and overrides)."""
        return copy.deepcopy(self._info["contact"])

    @property
    def spec(self) -> Dict[str, Any]:
        """The set-up as the library's ``SetupSpec`` (plain data)."""
        return copy.deepcopy(self._spec)

    def with_params(self, values: Optional[Mapping[str, ParamValue]] = None, **kw: ParamValue) -> "Model":
        """A new model with further parameter overrides (later overrides win)."""
        spec = self.spec
        for k, v in {**(values or {}), **kw}.items():
            spec["set"].append([k, _text(v)])
        return Model._from_spec(json.dumps(spec))

    def with_contact(self, values: Optional[Mapping[str, ParamValue]] = None, **kw: ParamValue) -> "Model":
        """A new model with further contact overrides (``wheel``, ``rail``, ``law``, ``mu``, ...)."""
        spec = self.spec
        for k, v in {**(values or {}), **kw}.items():
            spec["contact"].append([k, _text(v)])
        return Model._from_spec(json.dumps(spec))

    # -- analyses ----------------------------------------------------------------------------

    def steady(
        self,
        curve_deg: Optional[float] = None,
        radius_m: Optional[float] = None,
        superelevation_in: Optional[float] = None,
        superelevation_mm: Optional[float] = None,
        speed_mps: Optional[float] = None,
        speed_fps: Optional[float] = None,
        speed_mph: Optional[float] = None,
        cant_deficiency_in: Optional[float] = None,
        left_hand: bool = False,
        rail_spacing_m: Optional[float] = None,
        check: bool = True,
    ) -> SteadyResult:
        """Steady curving on a constant curve (the keywords of ``railcurve steady``)."""
        case = _case(locals())
        r = SteadyResult(json.loads(_core.steady(self._json, json.dumps(case))))
        if check and not r.converged:
            raise NotConverged(
                f"steady curving of `{self.name}` did not converge: {_status_text(r.status)}",
                r.status,
                r.statistics,
                r,
            )
        return r

    def critical_speed(
        self,
        v_max_mps: float = 150.0,
        v_min_mps: float = 1.0,
        curve: Optional[Mapping[str, Any]] = None,
        check: bool = True,
    ) -> CriticalSpeedResult:
        """Linear critical speed in ``[v_min_mps, v_max_mps]`` about tangent track, or about the
        steady curving equilibrium of ``curve`` (steady keywords, e.g. ``{"curve_deg": 5,
        "superelevation_in": 6}``). A range stable throughout (``critical_speed_mps`` is ``None``,
        ``stable_up_to_mps == v_max_mps``) and one unstable already at ``v_min_mps`` are results,
        as on the command line; a failed analysis raises NotConverged."""
        c = json.dumps(_case(dict(curve))) if curve is not None else None
        r = CriticalSpeedResult(json.loads(_core.critical_speed(self._json, float(v_min_mps), float(v_max_mps), c)))
        kind = r.status.get("kind") if isinstance(r.status, dict) else r.status
        if check and kind not in ("found", "stable_throughout", "unstable_at_minimum"):
            raise NotConverged(
                f"critical speed of `{self.name}`: {_status_text(r.status)}", r.status, r.statistics, r
            )
        return r

    def eigen(self, speed_mps: float, curve: Optional[Mapping[str, Any]] = None, check: bool = True) -> EigenResult:
        """Eigenvalues, frequencies, damping ratios and mode shapes at ``speed_mps``."""
        c = json.dumps(_case(dict(curve))) if curve is not None else None
        r = EigenResult(json.loads(_core.eigen(self._json, float(speed_mps), c)))
        kind = r.status.get("kind") if isinstance(r.status, dict) else r.status
        if check and kind != "found":
            raise NotConverged(f"eigen analysis of `{self.name}`: {_status_text(r.status)}", r.status, None, r)
        return r

    def simulate(
        self,
        curve_deg: Optional[float] = None,
        superelevation_in: Optional[float] = None,
        spiral_ft: Optional[float] = None,
        tangent_m: Optional[float] = None,
        curve_m: Optional[float] = None,
        speed_fps: Optional[float] = None,
        speed_mps: Optional[float] = None,
        every_m: Optional[float] = None,
        rail_spacing_m: Optional[float] = None,
        fra_class: Optional[int] = None,
        irregularity_seed: int = 1,
        track: Optional[str] = None,
        track_file: Optional[str] = None,
        distance_m: Optional[float] = None,
        duration_s: Optional[float] = None,
        integrator: Optional[str] = None,
        rtol: Optional[float] = None,
        atol: Optional[float] = None,
        atol_rate: Optional[float] = None,
        max_step_s: Optional[float] = None,
        dt: Optional[float] = None,
        initial: Optional[str] = None,
        perturb: Union[str, Sequence[str], None] = None,
        unload_fraction: Optional[float] = None,
        event_resolution_m: Optional[float] = None,
        check: bool = True,
    ) -> Simulation:
        """A run along a route (the keywords of ``railcurve simulate``): the curve-entry
        shorthand (defaults: the seed's 10° curve, 6 in, 150 ft spiral at balance speed) or a
        ``track`` spec (``"tangent:50ft,spiral:150ft,curve:10deg:600ft,superelevation:6in"``) or
        ``track_file``; ``integrator`` ``rodas3`` | ``dopri5`` | ``rk4`` with ``rtol``, ``atol``,
        ``max_step_s``, ``dt``; ``initial`` ``centred`` | ``steady``; ``perturb``
        (``"ws[lead].y=5mm"`` or a list), optionally over the FRA alignment of ``fra_class``
        with ``irregularity_seed``. ``summary`` has the peaks, events and work."""
        entry = _entry(locals())
        for k in ("track", "track_file", "integrator", "initial"):
            if locals()[k] is not None:
                entry[k] = str(locals()[k])
        for k in ("distance_m", "duration_s", "rtol", "atol", "atol_rate", "max_step_s", "dt", "unload_fraction", "event_resolution_m"):
            if locals()[k] is not None:
                entry[k] = _num(k, locals()[k])
        if perturb is not None:
            entry["perturb"] = [perturb] if isinstance(perturb, str) else [str(p) for p in perturb]
        r = Simulation(json.loads(_core.simulate(self._json, json.dumps(entry), fra_class, int(irregularity_seed))))
        if check and not r.completed:
            raise NotConverged(
                f"curve entry of `{self.name}` stopped: {_status_text(r.status)}", r.status, r.statistics, r
            )
        return r

    def sweep_plan(
        self,
        vary: str,
        log: bool = False,
        curve_deg: Sequence[float] = (2.5, 5.0, 10.0, 20.0),
        superelevation_in: float = 6.0,
        cant_deficiency_in: float = 0.0,
        speed_mps: Optional[float] = None,
        rail_spacing_m: float = STANDARD_RAIL_SPACING_M,
    ) -> Dict[str, Any]:
        """The grid, curves and tasks of a sweep (what :meth:`sweep` runs; ``railcurve.dask``
        distributes the tasks)."""
        return json.loads(
            _core.sweep_plan(
                self._json,
                vary,
                bool(log),
                [float(d) for d in curve_deg],
                float(superelevation_in),
                float(rail_spacing_m),
                float(cant_deficiency_in),
                None if speed_mps is None else float(speed_mps),
            )
        )

    def sweep(self, vary: str, log: bool = False, **kw: Any) -> Sweep:
        """One parameter over a grid on several curves, steady curving at each point (the
        keywords of ``railcurve sweep``: ``vary="k_px=1e4 lbf/ft:1e7 lbf/ft:50"``, ``log``,
        ``curve_deg``, ``superelevation_in``, ``cant_deficiency_in`` or ``speed_mps``), in
        parallel on this machine. Points that do not converge are rows with
        ``converged == False``, not exceptions."""
        plan = self.sweep_plan(vary, log, **kw)
        pts = json.loads(_core.sweep_run(self._json, json.dumps(plan["vary"]), json.dumps(plan["curves"]), None))
        return Sweep({**plan, "points": pts})

    def roughness_study(
        self,
        realisations: int = 64,
        fra_class: int = 4,
        mu_range: Optional[Tuple[float, float]] = None,
        seed: int = 1,
        **entry_kw: Any,
    ) -> Dict[str, Any]:
        """The library's ``RoughnessStudy`` for these settings (what :meth:`roughness` runs)."""
        entry = _core_entry(entry_kw)
        if mu_range is None:
            mu_range = (self._info["mu"], self._info["mu"])
        study = _study(entry, fra_class, (float(mu_range[0]), float(mu_range[1])), realisations, seed)
        _core.roughness_plan(self._json, json.dumps(study))
        return study

    def roughness(self, realisations: int = 64, fra_class: int = 4, mu_range: Optional[Tuple[float, float]] = None, seed: int = 1, **entry_kw: Any) -> Roughness:
        """Monte Carlo curve entry over ``realisations`` FRA-class alignments and friction drawn
        uniformly from ``mu_range`` (default: the deck's friction for all): percentiles of peak
        lateral force, L/V and flanging-wheel work with a convergence check. Realisation ``i``
        depends on ``seed`` and ``i`` only (``railcurve.dask.roughness`` gives the same table)."""
        study = self.roughness_study(realisations, fra_class, mu_range, seed, **entry_kw)
        rs = _core.roughness_run(self._json, json.dumps(study), None)
        return Roughness(json.loads(_core.roughness_summary(json.dumps(study), rs)))


_CASE_KEYS = (
    "curve_deg",
    "radius_m",
    "left_hand",
    "superelevation_in",
    "superelevation_mm",
    "rail_spacing_m",
    "speed_mps",
    "speed_fps",
    "speed_mph",
    "cant_deficiency_in",
)

_ENTRY_KEYS = (
    "curve_deg",
    "superelevation_in",
    "rail_spacing_m",
    "spiral_ft",
    "tangent_m",
    "curve_m",
    "speed_fps",
    "speed_mps",
    "every_m",
)


def _num(key: str, v: Any) -> Any:
    if v is None or isinstance(v, bool):
        return v
    try:
        return float(v)
    except (TypeError, ValueError):
        raise InputError(f"{key} = {v!r}: give a number") from None


def _case(kw: Dict[str, Any]) -> Dict[str, Any]:
    unknown = [k for k in kw if k not in _CASE_KEYS and k not in ("self", "check")]
    if unknown:
        raise InputError(f"unknown case keyword(s) {', '.join(unknown)}; known: {', '.join(_CASE_KEYS)}")
    return {k: _num(k, kw.get(k)) for k in _CASE_KEYS if kw.get(k) is not None}


def _entry(kw: Dict[str, Any]) -> Dict[str, Any]:
    return {k: _num(k, kw[k]) for k in _ENTRY_KEYS if kw.get(k) is not None}


def _core_entry(kw: Dict[str, Any]) -> Dict[str, Any]:
    unknown = [k for k in kw if k not in _ENTRY_KEYS]
    if unknown:
        raise InputError(f"unknown curve-entry keyword(s) {', '.join(unknown)}; known: {', '.join(_ENTRY_KEYS)}")
    # Units and the balance speed are resolved once, in Rust: the study carries the SI entry.
    return json.loads(_core.resolve_entry(json.dumps(_entry(kw))))


def _study(entry: Dict[str, Any], fra_class: int, mu: Tuple[float, float], n: int, seed: int) -> Dict[str, Any]:
    if not isinstance(fra_class, (int, np.integer)) or isinstance(fra_class, bool):
        raise InputError(f"fra_class = {fra_class!r}: FRA track classes are 1 to 6")
    if fra_class < 1 or fra_class > 6:
        raise InputError(f"fra_class = {fra_class}: FRA track classes are 1 to 6")
    return {
        "entry": entry,
        "fra_class": f"Class{int(fra_class)}",
        "band_m": [1.5, 150.0],
        "components": 200,
        "mu": [mu[0], mu[1]],
        "realisations": int(n),
        "seed": int(seed),
    }


def geometry(wheel: str = "s1002", rail: str = "uic60", **kw: Any) -> Result:
    """Contact geometry of a profile pair (``railcurve geometry``): the table (``samples``),
    equivalent conicity, track and wheelset geometry. Lengths in mm as keywords
    (``gauge_mm``, ``flange_back_mm``, ``r0_mm``, ``y_max_mm``, ``step_mm``), the rail rotation
    in rad (``rail_rotation_rad``; default a 1:40 track), ``roll_kinematics``; the conventions of
    plain-text profile files and the gauge point as the ``[contact]`` keys of a deck
    (``profile_convention``, ``wheel_mirror_y``, ``wheel_flip_z``, ``rail_mirror_y``,
    ``rail_flip_z``, ``gauge_reference``, ``gauge_point_mm`` as ``(y, z)`` or ``"Y,Z"``)."""
    known = ("gauge_mm", "flange_back_mm", "r0_mm", "rail_rotation_rad", "roll_kinematics", "y_max_mm", "step_mm")
    imports = ("profile_convention", "wheel_mirror_y", "wheel_flip_z", "rail_mirror_y", "rail_flip_z",
               "gauge_reference", "gauge_point_mm")
    unknown = [k for k in kw if k not in known and k not in imports]
    if unknown:
        raise InputError(f"unknown geometry keyword(s) {', '.join(unknown)}; known: {', '.join(known + imports)}")
    args = {k: (_num(k, v) if k != "roll_kinematics" else v) for k, v in kw.items() if k in known}
    settings = {}
    for k in imports:
        if k in kw:
            v = kw[k]
            if isinstance(v, bool):
                v = "true" if v else "false"
            elif k == "gauge_point_mm" and isinstance(v, (tuple, list)):
                v = ",".join(str(float(x)) for x in v)
            settings[k] = str(v)
    if settings:
        args["import_settings"] = json.dumps(settings)
    return _Geometry(json.loads(_core.geometry(wheel, rail, **args)))


class _Geometry(Result):
    def to_pandas(self):
        """The contact table: one row per lateral position (SI)."""
        return _pandas().json_normalize(self._raw["samples"])


def creep(
    a_mm: float,
    b_mm: float,
    normal_n: float,
    xi: float,
    eta: float,
    spin_per_m: float,
    mu: float,
    law: str = "she",
    poisson: float = 0.28,
    shear_modulus_pa: float = 8.2e10,
) -> Result:
    """Creep forces of one contact patch (``railcurve creep``): ``fx_n``, ``fy_n``, ``mz_nm``,
    the saturation, the Jacobian w.r.t. the creepages."""
    vals = {k: _num(k, v) for k, v in dict(a_mm=a_mm, b_mm=b_mm, normal_n=normal_n, xi=xi, eta=eta, spin_per_m=spin_per_m, mu=mu, poisson=poisson, shear_modulus_pa=shear_modulus_pa).items()}
    return Result(json.loads(_core.creep(law=law, **vals)))
