"""Scene files (SPEC 3): TOML in, frozen dataclasses out, parsed once.

A scene is one TOML file. :func:`load_scene` reads a shipped scene by name
(``"fig8-fni"``, see :func:`shipped_scenes`) or any file by path, checks every
key and turns it into a :class:`Scene`: a :class:`discrete.Model` plus how far
to run it (:class:`RunSpec`) and, optionally, its finite-element counterparts
(:class:`ContinuumSpec`). Nothing downstream looks at the raw TOML again (it is
kept in :attr:`Scene.raw` only to echo it in run summaries).

Every problem is reported as a :class:`SceneError` whose message is one line,
``<file>: <key>: <problem>``, where ``key`` is the path of the offending entry,
e.g. ``leaders[1].motion.velocity`` (array indices count from 0).

Tables and keys (defaults in brackets)::

    name = "..."  description = "..."           [file stem, ""]
    [lattice]     shape = [nx, ny] | [n]; order [1]; spacing [1.0];
                  boundary_distance [= spacing]
    [initial]     kind = reference | scaled (factor) | random (amplitude, seed [0])
                  | file (path: .npz with array "positions", or .npy; relative
                  to the scene file)
    [[leaders]]   one of at = [[i, j], ...] | edge = side(s) | frame = side(s);
                  motion = "still" | {velocity = [...], until = T}
                  | {path = [[t, ux, uy], ...]}; release = step
    [fracture]    threshold [inf: nothing breaks, defects still cut]; rho [= a_b];
                  defects = [[[i, j], [k, l]], ...]; notch = {...} (needs
                  ``discrete.notch``)
    [run]         steps = N | until = "equilibrium" (tol [1e-10], max_steps
                  [100000]); pseudo_leader = [i, j] | [[i, j], ...];
                  record ["final"] (+ energy, trajectory, broken); every [1]
                  (trajectory only); method = "step" | "direct" (direct: sparse
                  equilibrium solve, no stepping; needs until = "equilibrium")
    [continuum]   models (cauchy, second_gradient, homogenized); domain
                  ["cells"]; load ["patch"]; patch [0.5]; young [1.0];
                  poisson [0.0]; plane ["strain"]; length [1.0] (units of a);
                  tolerance [1e-3] | refine = level; degree [2]; mindlin
                  (5 constants); force_point [false]
"""

from __future__ import annotations

import difflib
import inspect
import math
import re
import tomllib
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

import discrete
from discrete.lattice import Lattice, LatticeError
from discrete.leaders import LeaderGroup, MotionError, Still, Velocity
from discrete.leaders import Path as PathMotion
from discrete.model import Fracture, Initial, Model, ModelError

from ..errors import SceneError, SceneWarning
from ._catalogue import SCENES_DIR, _first_line, scene_path, shipped_scenes

__all__ = [
    "SceneError",
    "SceneWarning",
    "RunSpec",
    "ContinuumSpec",
    "Scene",
    "load_scene",
    "parse_scene",
    "shipped_scenes",
    "scene_path",
    "SCENES_DIR",
    "RECORDS",
    "CONTINUUM_MODELS",
]

RECORDS = ("final", "energy", "trajectory", "broken")
METHODS = ("step", "direct")
CONTINUUM_MODELS = ("cauchy", "second_gradient", "homogenized")
DOMAINS = ("cells", "nodes")
LOADS = ("patch", "point")
PLANES = ("strain", "stress")
INITIAL_KINDS = ("reference", "scaled", "random", "file")
_NAME_RE = re.compile(r"^[^./\\\x00-\x1f][^/\\\x00-\x1f]*$")

_TOP_KEYS = ("name", "description", "lattice", "initial", "leaders", "fracture", "run", "continuum")
_LATTICE_KEYS = ("shape", "order", "spacing", "boundary_distance")
_INITIAL_KEYS = ("kind", "factor", "amplitude", "seed", "path")
_INITIAL_ONLY = {"factor": "scaled", "amplitude": "random", "seed": "random", "path": "file"}
_LEADER_KEYS = ("at", "edge", "frame", "motion", "release")
_MOTION_KEYS = ("velocity", "until", "path")
_FRACTURE_KEYS = ("threshold", "rho", "defects", "notch")
_RUN_KEYS = ("steps", "until", "tol", "max_steps", "pseudo_leader", "record", "every", "method")
_CONTINUUM_KEYS = (
    "models",
    "domain",
    "load",
    "patch",
    "young",
    "poisson",
    "plane",
    "length",
    "tolerance",
    "refine",
    "degree",
    "mindlin",
    "force_point",
)


# --------------------------------------------------------------- dataclasses
@dataclass(frozen=True)
class RunSpec:
    """How far to run a scene (the ``[run]`` table).

    Parameters
    ----------
    steps : int or None
        Run exactly this many time steps; exclusive with ``until``.
    until : str or None
        ``"equilibrium"``: step until the largest per-step displacement is
        ``<= tol`` (after every motion ended), at most ``max_steps`` steps.
    tol : float
        Equilibrium tolerance, length units per step.
    max_steps : int
        Step limit of an ``until`` run.
    record : tuple of str
        Subset of :data:`RECORDS`; ``"final"`` is always included.
    every : int
        Trajectory stride in steps.
    method : str
        ``"step"`` (time stepping) or ``"direct"`` (the equilibrium as one
        sparse linear solve, SPEC 2.6; requires ``until = "equilibrium"``).
    """

    steps: int | None = None
    until: str | None = None
    tol: float = 1e-10
    max_steps: int = 100_000
    record: tuple[str, ...] = ("final",)
    every: int = 1
    method: str = "step"

    def __post_init__(self) -> None:
        if (self.steps is None) == (self.until is None):
            raise SceneError("<RunSpec>", "steps", "give exactly one of steps and until")
        if self.steps is not None and (isinstance(self.steps, bool) or self.steps < 1):
            raise SceneError("<RunSpec>", "steps", f"must be an integer >= 1 (got {self.steps!r})")
        if self.until not in (None, "equilibrium"):
            raise SceneError("<RunSpec>", "until", f"must be 'equilibrium' (got {self.until!r})")
        if self.method not in METHODS:
            raise SceneError("<RunSpec>", "method", f"pick one of {list(METHODS)}")
        if self.method == "direct" and self.until is None:
            raise SceneError("<RunSpec>", "method", "'direct' needs until = 'equilibrium'")
        rec = tuple(self.record)
        if "final" not in rec:
            rec = ("final", *rec)
        object.__setattr__(self, "record", rec)
        bad = [r for r in rec if r not in RECORDS]
        if bad:
            raise SceneError("<RunSpec>", "record", f"unknown entries {bad}; pick from {RECORDS}")

    @property
    def until_equilibrium(self) -> bool:
        return self.until == "equilibrium"

    def simulate_options(
        self, *, steps: int | None = None, record: tuple[str, ...] | None = None
    ) -> dict[str, Any]:
        """Keyword arguments of :func:`discrete.simulate` for this run.

        ``steps`` replaces the run length (an ``until`` run then becomes a fixed
        number of steps); ``record`` replaces the recorded quantities.
        """
        rec = tuple(self.record if record is None else record)
        kw: dict[str, Any] = {"record": rec, "every": self.every}
        if steps is not None or self.steps is not None:
            kw["steps"] = int(self.steps if steps is None else steps)
        else:
            kw.update(until_equilibrium=True, tol=self.tol, max_steps=self.max_steps)
        return kw


@dataclass(frozen=True)
class ContinuumSpec:
    """The finite-element counterparts of a scene (the ``[continuum]`` table, SPEC 4).

    ``patch`` and ``length`` are in units of the lattice spacing ``a``;
    ``tolerance`` is the target FE discretisation error relative to ``U``
    (``None`` when a fixed refinement level ``refine`` is asked for instead).
    """

    models: tuple[str, ...]
    domain: str = "cells"
    load: str = "patch"
    patch: float = 0.5
    young: float = 1.0
    poisson: float = 0.0
    plane: str = "strain"
    length: float = 1.0
    tolerance: float | None = 1e-3
    refine: int | None = None
    degree: int = 2
    mindlin: tuple[float, float, float, float, float] | None = None
    force_point: bool = False


@dataclass(frozen=True)
class Scene:
    """A parsed scene.

    Attributes
    ----------
    name : str
        Scene name (used e.g. as the default output directory name).
    description : str
        Free text; its first line is the one-line summary.
    model : discrete.Model
    run : RunSpec
    continuum : ContinuumSpec or None
    source : Path or None
        The file it was read from.
    raw : dict
        The TOML document as read, for echoing in summaries only.
    """

    name: str
    description: str
    model: Model
    run: RunSpec
    continuum: ContinuumSpec | None = None
    source: Path | None = None
    raw: dict = field(default_factory=dict, compare=False, repr=False)

    @property
    def summary_line(self) -> str:
        return _first_line(self.description)


# ------------------------------------------------------------------ loading
def load_scene(name_or_path: str | Path) -> Scene:
    """Read and validate a scene: a shipped name or a path to a TOML file.

    A string that names an existing file, ends in ``.toml`` or contains a path
    separator is a path; anything else is looked up among the shipped scenes.

    Raises
    ------
    SceneError
        On the first problem found: ``<file>: <key>: <problem>``.
    """
    path = _resolve(name_or_path)
    try:
        data = path.read_bytes()
    except OSError as e:
        raise SceneError(path, "scene", f"cannot read the file ({e.strerror or e})") from None
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as e:
        raise SceneError(path, "syntax", f"not UTF-8 text ({e.reason} at byte {e.start})") from None
    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise SceneError(path, "syntax", f"invalid TOML: {e}") from None
    return parse_scene(doc, source=path)


def _resolve(name_or_path: str | Path) -> Path:
    if isinstance(name_or_path, Path):
        path = name_or_path
    else:
        s = str(name_or_path)
        p = Path(s)
        if not (p.is_file() or s.endswith(".toml") or "/" in s or "\\" in s):
            return scene_path(s)
        path = p
    if not path.is_file():
        what = "is a directory, not a scene file" if path.is_dir() else "file not found"
        raise SceneError(path, "scene", what)
    return path


# ------------------------------------------------------------------ parsing
def parse_scene(doc: dict, *, source: str | Path | None = None) -> Scene:
    """Validate a TOML document (a ``dict`` as from :mod:`tomllib`) into a :class:`Scene`.

    ``source`` names the file in messages and anchors relative paths
    (``[initial] path``); without it they are relative to the working directory.
    """
    src = Path(source) if source is not None else None
    p = _Parser(src)
    if not isinstance(doc, dict):
        p.fail("scene", "the document must be a TOML table")
    p.keys(doc, "", _TOP_KEYS)

    name = doc.get("name", src.stem if src is not None else "scene")
    name = p.string(name, "name")
    if not _NAME_RE.match(name):
        p.fail(
            "name",
            f"{name!r} must not contain '/' or '\\' nor start with '.' (it names a directory)",
        )
    description = p.string(doc.get("description", ""), "description")

    lattice = p.lattice(p.table(doc, "lattice", required=True))
    initial = p.initial(p.table(doc, "initial"), lattice)
    leaders = p.leaders(doc.get("leaders"), lattice)
    fracture = p.fracture(p.table(doc, "fracture"), lattice)
    run, pseudo = p.run(p.table(doc, "run", required=True), lattice)
    p.check_starts(lattice, leaders, pseudo)
    p.check_run_against_model(run, leaders, fracture, pseudo)
    continuum = p.continuum(p.table(doc, "continuum"), lattice, leaders)

    try:
        model = Model(
            lattice=lattice,
            initial=initial,
            leaders=tuple(g for g, _ in leaders),
            pseudo_leaders=pseudo,
            fracture=fracture,
        )
    except (ModelError, LatticeError, MotionError) as e:
        p.fail(_key_of_model_error(str(e)), _strip_key(str(e)))
    if initial.kind in ("scaled", "random"):  # cheap, and an overflow is a bad input
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            try:
                model.x0()
            except ModelError as e:
                key = "initial.factor" if initial.kind == "scaled" else "initial.amplitude"
                p.fail(key, str(e))
    return Scene(
        name=name,
        description=description,
        model=model,
        run=run,
        continuum=continuum,
        source=src,
        raw=doc,
    )


_MODEL_KEY_RE = re.compile(r"^(leaders\[\d+\]|defects\[\d+\]|pseudo-leader)")


def _key_of_model_error(msg: str) -> str:
    m = _MODEL_KEY_RE.match(msg)
    if not m:
        return "scene"
    k = m.group(1)
    if k.startswith("defects"):
        return f"fracture.{k}"
    if k == "pseudo-leader":
        return "run.pseudo_leader"
    return k


def _strip_key(msg: str) -> str:
    m = re.match(r"^(leaders\[\d+\]|defects\[\d+\]): ", msg)
    return msg[m.end() :] if m else msg


def _join(prefix: str, key: str) -> str:
    return f"{prefix}.{key}" if prefix else key


class _Parser:
    """Typed accessors that raise :class:`SceneError` with the key path."""

    def __init__(self, source: Path | None) -> None:
        self.source = source
        self.file = str(source) if source is not None else "<scene>"

    def fail(self, key: str, problem: str) -> None:
        raise SceneError(self.file, key, problem)

    def warn(self, key: str, problem: str) -> None:
        """A harmless inconsistency (a key that has no effect): say so, go on."""
        warnings.warn(f"{self.file}: {key}: {problem}", SceneWarning, stacklevel=4)

    # ---------------------------------------------------------- primitives
    def keys(self, table: dict, prefix: str, allowed: tuple[str, ...]) -> None:
        for k in table:
            if k not in allowed:
                close = difflib.get_close_matches(k, allowed, n=1, cutoff=0.6)
                hint = (
                    f"did you mean {close[0]!r}?" if close else f"known keys: {', '.join(allowed)}"
                )
                self.fail(_join(prefix, k), f"unknown key; {hint}")

    def table(self, doc: dict, key: str, *, required: bool = False) -> dict | None:
        if key not in doc:
            if required:
                self.fail(key, f"missing; the scene needs a [{key}] table")
            return None
        t = doc[key]
        if not isinstance(t, dict):
            self.fail(key, f"must be a table [{key}] (got {_type(t)})")
        return t

    def string(self, v: Any, key: str, choices: tuple[str, ...] | None = None) -> str:
        if not isinstance(v, str):
            self.fail(key, f"must be a string (got {_type(v)})")
        if choices is not None and v not in choices:
            close = difflib.get_close_matches(v, choices, n=1)
            hint = f"did you mean {close[0]!r}? " if close else ""
            self.fail(key, f"{v!r} unknown; {hint}pick one of {list(choices)}")
        return v

    def integer(self, v: Any, key: str, *, minimum: int | None = None) -> int:
        if isinstance(v, bool) or not isinstance(v, int):
            extra = f"; write {int(v)}" if isinstance(v, float) and v.is_integer() else ""
            self.fail(key, f"must be an integer (got {_type(v)} {v!r}{extra})")
        if minimum is not None and v < minimum:
            self.fail(key, f"must be >= {minimum} (got {v})")
        return v

    def number(
        self,
        v: Any,
        key: str,
        *,
        minimum: float | None = None,
        positive: bool = False,
        allow_inf: bool = False,
    ) -> float:
        if isinstance(v, bool) or not isinstance(v, int | float):
            self.fail(key, f"must be a number (got {_type(v)} {v!r})")
        x = float(v)
        if math.isnan(x):
            self.fail(key, "must be a number, not nan")
        if math.isinf(x) and not (allow_inf and x > 0):
            self.fail(key, f"must be finite (got {x})")
        if positive and not x > 0:
            self.fail(key, f"must be > 0 (got {x})")
        if minimum is not None and x < minimum:
            self.fail(key, f"must be >= {minimum} (got {x})")
        return x

    def boolean(self, v: Any, key: str) -> bool:
        if not isinstance(v, bool):
            self.fail(key, f"must be true or false (got {_type(v)} {v!r})")
        return v

    def array(self, v: Any, key: str) -> list:
        if not isinstance(v, list):
            self.fail(key, f"must be an array (got {_type(v)} {v!r})")
        return v

    def index(self, v: Any, key: str, dim: int) -> tuple[int, ...]:
        """One element index: an array of ``dim`` integers."""
        arr = self.array(v, key)
        if len(arr) != dim:
            self.fail(key, f"an index of this {dim}D lattice has {dim} entries (got {arr!r})")
        return tuple(self.integer(c, f"{key}[{i}]") for i, c in enumerate(arr))

    def vector(self, v: Any, key: str, dim: int, what: str, where: str = "") -> tuple[float, ...]:
        arr = self.array(v, key)
        if len(arr) != dim:
            self.fail(key, f"{what} needs {dim} component(s){where} (got {len(arr)}: {arr!r})")
        return tuple(self.number(c, f"{key}[{i}]") for i, c in enumerate(arr))

    # ------------------------------------------------------------- lattice
    def lattice(self, t: dict) -> Lattice:
        self.keys(t, "lattice", _LATTICE_KEYS)
        if "shape" not in t:
            self.fail("lattice.shape", "missing; e.g. shape = [12, 12] (2D) or [20] (1D)")
        shape = self.array(t["shape"], "lattice.shape")
        if len(shape) not in (1, 2):
            self.fail("lattice.shape", f"must have 1 or 2 entries (got {len(shape)})")
        shape = tuple(
            self.integer(n, f"lattice.shape[{i}]", minimum=1) for i, n in enumerate(shape)
        )
        order = self.integer(t.get("order", 1), "lattice.order", minimum=1)
        spacing = self.number(t.get("spacing", 1.0), "lattice.spacing", positive=True)
        ab = t.get("boundary_distance", spacing)
        ab = self.number(ab, "lattice.boundary_distance", positive=True)
        try:
            return Lattice(shape=shape, order=order, spacing=spacing, boundary_distance=ab)
        except LatticeError as e:  # pragma: no cover - checked above
            self.fail("lattice", str(e))

    # ------------------------------------------------------------- initial
    def initial(self, t: dict | None, lat: Lattice) -> Initial:
        if t is None:
            return Initial()
        self.keys(t, "initial", _INITIAL_KEYS)
        kind = self.string(t.get("kind", "reference"), "initial.kind", INITIAL_KINDS)
        for k, owner in _INITIAL_ONLY.items():
            if k in t and owner != kind:
                self.warn(
                    f"initial.{k}", f"ignored: only used with kind = '{owner}' (kind is '{kind}')"
                )
        try:
            if kind == "scaled":
                if "factor" not in t:
                    self.fail("initial.factor", "missing; kind = 'scaled' needs factor = c")
                return Initial(kind=kind, factor=self.number(t["factor"], "initial.factor"))
            if kind == "random":
                if "amplitude" not in t:
                    self.fail("initial.amplitude", "missing; kind = 'random' needs amplitude")
                amp = self.number(t["amplitude"], "initial.amplitude", minimum=0.0)
                seed = self.integer(t.get("seed", 0), "initial.seed", minimum=0)
                return Initial(kind=kind, amplitude=amp, seed=seed)
            if kind == "file":
                return Initial(kind=kind, positions=self.initial_file(t, lat))
        except ModelError as e:  # pragma: no cover - checked above
            self.fail("initial", str(e))
        return Initial()

    def initial_file(self, t: dict, lat: Lattice) -> np.ndarray:
        if "path" not in t:
            self.fail("initial.path", "missing; kind = 'file' needs path = 'positions.npz'")
        rel = self.string(t["path"], "initial.path")
        base = self.source.parent if self.source is not None else Path.cwd()
        path = (base / rel).resolve()
        if not path.is_file():
            self.fail("initial.path", f"file not found: {path}")
        want = (*lat.shape, lat.dim)
        magic = {".npz": b"PK", ".npy": b"\x93NUMPY"}.get(path.suffix)
        if magic is not None:
            with path.open("rb") as fh:
                if fh.read(len(magic)) != magic:
                    self.fail("initial.path", f"{path.name} is not a NumPy {path.suffix} file")
        try:
            if path.suffix == ".npz":
                with np.load(path, allow_pickle=False) as z:
                    if "positions" not in z.files:
                        self.fail(
                            "initial.path", f"{path.name} has no array 'positions' (has {z.files})"
                        )
                    x = z["positions"]
            elif path.suffix == ".npy":
                x = np.load(path, allow_pickle=False)
            else:
                self.fail("initial.path", "must be a .npz file (array 'positions') or a .npy file")
        except (OSError, ValueError) as e:
            self.fail("initial.path", f"cannot read {path.name}: {e}")
        if not np.issubdtype(x.dtype, np.number) or np.iscomplexobj(x):
            self.fail("initial.path", f"'positions' must hold real numbers (dtype {x.dtype})")
        if x.shape != want:
            self.fail("initial.path", f"'positions' has shape {x.shape}, this lattice needs {want}")
        x = x.astype(float)
        if not np.all(np.isfinite(x)):
            self.fail("initial.path", "'positions' holds nan or inf")
        return x

    # ------------------------------------------------------------- leaders
    def leaders(self, v: Any, lat: Lattice) -> list[tuple[LeaderGroup, str]]:
        """Leader groups with the key of their selector (for later messages)."""
        if v is None:
            return []
        if isinstance(v, dict):
            self.fail("leaders", "must be an array of tables: write [[leaders]], not [leaders]")
        groups = self.array(v, "leaders")
        out: list[tuple[LeaderGroup, str]] = []
        owner: dict[int, int] = {}
        for g, t in enumerate(groups):
            pre = f"leaders[{g}]"
            if not isinstance(t, dict):
                self.fail(pre, f"must be a table (got {_type(t)})")
            self.keys(t, pre, _LEADER_KEYS)
            sel = [k for k in ("at", "edge", "frame") if k in t]
            if len(sel) != 1:
                what = "none" if not sel else " and ".join(sel)
                self.fail(pre, f"give exactly one of at, edge, frame (got {what})")
            skey = f"{pre}.{sel[0]}"
            indices = self.selector(t[sel[0]], skey, sel[0], lat)
            for k in indices:
                f = lat.flat(k)
                if f in owner:
                    self.fail(skey, f"element {list(k)} is already a leader in leaders[{owner[f]}]")
                owner[f] = g
            if "motion" not in t:
                self.fail(
                    f"{pre}.motion",
                    "missing; give motion = 'still', {velocity = [...], until = T} or "
                    "{path = [[t, ...], ...]}",
                )
            motion = self.motion(t["motion"], f"{pre}.motion", lat.dim)
            release = None
            if "release" in t:
                release = self.integer(t["release"], f"{pre}.release", minimum=0)
            try:
                group = LeaderGroup(indices=indices, motion=motion, release=release)
            except MotionError as e:  # pragma: no cover - checked above
                self.fail(pre, str(e))
            out.append((group, skey))
        return out

    def selector(self, v: Any, key: str, kind: str, lat: Lattice) -> tuple[tuple[int, ...], ...]:
        if kind == "at":
            arr = self.array(v, key)
            if not arr:
                self.fail(key, "is empty; list at least one index, e.g. at = [[11, 11]]")
            if all(isinstance(c, int) and not isinstance(c, bool) for c in arr):
                if len(arr) != lat.dim:
                    self.fail(key, f"must be a list of indices, e.g. at = [{arr!r}] (got {arr!r})")
                arr = [arr]  # one index written flat: at = [11, 11]
            idx = []
            seen = set()
            for i, k in enumerate(arr):
                ki = self.index(k, f"{key}[{i}]", lat.dim)
                if not lat.contains(ki):
                    lim = [f"{-lat.r}..{n - 1 + lat.r}" for n in lat.shape]
                    self.fail(
                        f"{key}[{i}]",
                        f"{list(ki)} is outside the lattice {list(lat.shape)} and its "
                        f"{lat.r}-layer fictitious frame (allowed per axis: {', '.join(lim)})",
                    )
                if ki in seen:
                    self.fail(f"{key}[{i}]", f"element {list(ki)} listed twice")
                seen.add(ki)
                idx.append(ki)
            return tuple(idx)
        sides = [v] if isinstance(v, str) else self.array(v, key)
        if not sides:
            self.fail(key, "is empty; name at least one side")
        valid = ("left", "right") if lat.dim == 1 else ("left", "right", "bottom", "top")
        idx: list[tuple[int, ...]] = []
        seen = set()
        for i, s in enumerate(sides):
            sk = key if isinstance(v, str) else f"{key}[{i}]"
            s = self.string(s, sk, valid)
            found = lat.edge(s) if kind == "edge" else lat.frame(s)
            for k in map(tuple, found.tolist()):
                if k not in seen:  # corners shared by two frames count once
                    seen.add(k)
                    idx.append(k)
        return tuple(idx)

    def motion(self, v: Any, key: str, dim: int):
        if isinstance(v, str):
            if v != "still":
                self.fail(key, f"{v!r} unknown; the only named motion is 'still'")
            return Still(dim=dim)
        if not isinstance(v, dict):
            self.fail(
                key,
                f"must be 'still' or a table {{velocity = ...}} / {{path = ...}} (got {_type(v)})",
            )
        self.keys(v, key, _MOTION_KEYS)
        if "velocity" in v and "path" in v:
            self.fail(f"{key}.path", "give velocity or path, not both")
        if "velocity" in v:
            vel = self.vector(
                v["velocity"], f"{key}.velocity", dim, "velocity", f" on this {dim}D lattice"
            )
            until = None
            if "until" in v:
                until = self.number(v["until"], f"{key}.until", minimum=0.0)
            return Velocity(velocity=vel, until=until)
        if "until" in v:
            self.fail(f"{key}.until", "only used with velocity")
        if "path" not in v:
            self.fail(key, "needs velocity = [...] (with until) or path = [[t, ...], ...]")
        rows = self.array(v["path"], f"{key}.path")
        if not rows:
            self.fail(f"{key}.path", "is empty; give at least one [t, u...] point")
        pts = []
        for i, row in enumerate(rows):
            rk = f"{key}.path[{i}]"
            r = self.array(row, rk)
            if len(r) != dim + 1:
                self.fail(
                    rk, f"a point is [t, {', '.join(f'u{c}' for c in 'xyz'[:dim])}] (got {r!r})"
                )
            vals = tuple(self.number(c, f"{rk}[{j}]") for j, c in enumerate(r))
            if vals[0] < 0:
                self.fail(f"{rk}[0]", f"times must be >= 0 (got {vals[0]})")
            if pts and vals[0] <= pts[-1][0]:
                self.fail(f"{rk}[0]", f"times must increase: t = {vals[0]} after t = {pts[-1][0]}")
            pts.append(vals)
        return PathMotion(points=tuple(pts))

    # ------------------------------------------------------------ fracture
    def fracture(self, t: dict | None, lat: Lattice) -> Fracture | None:
        if t is None:
            return None
        self.keys(t, "fracture", _FRACTURE_KEYS)
        # SPEC 2.4: no threshold (absent or inf) = no breaking; defects still apply
        s_f = self.number(
            t.get("threshold", math.inf), "fracture.threshold", positive=True, allow_inf=True
        )
        rho = None
        if "rho" in t:
            rho = self.number(t["rho"], "fracture.rho", minimum=0.0)
        defects = list(self.defects(t.get("defects", []), lat))
        if "notch" in t:
            defects += self.notch(t["notch"], lat)
        pairs = set()
        for b, (k, q) in enumerate(defects):
            key = (min(k, q), max(k, q))
            if key in pairs:
                self.fail(f"fracture.defects[{b}]", f"bond {list(k)}-{list(q)} listed twice")
            pairs.add(key)
        try:
            return Fracture(threshold=s_f, rho=rho, defects=tuple(defects))
        except ModelError as e:  # pragma: no cover - checked above
            self.fail("fracture", str(e))

    def defects(self, v: Any, lat: Lattice):
        out = []
        for b, pair in enumerate(self.array(v, "fracture.defects")):
            key = f"fracture.defects[{b}]"
            pr = self.array(pair, key)
            if len(pr) != 2:
                self.fail(key, f"a bond is a pair of indices [[i, j], [k, l]] (got {pr!r})")
            k = self.index(pr[0], f"{key}[0]", lat.dim)
            q = self.index(pr[1], f"{key}[1]", lat.dim)
            for i, e in enumerate((k, q)):
                if not lat.is_true(e):
                    self.fail(
                        f"{key}[{i}]", f"{list(e)} is not a true element of {list(lat.shape)}"
                    )
            cheb = max(abs(a - c) for a, c in zip(k, q, strict=True))
            if not 1 <= cheb <= lat.r:
                self.fail(
                    key,
                    f"{list(k)}-{list(q)} is not a bond: Chebyshev distance {cheb}, the "
                    f"interaction range is 1..{lat.r}",
                )
            out.append((k, q))
        return out

    def notch(self, v: Any, lat: Lattice) -> list:
        """``[fracture] notch = {side, at, depth, ...}`` through ``discrete.notch``.

        The keys are the keyword arguments of ``discrete.notch`` (read from its
        signature, so the helper can grow without touching this parser).
        """
        if not isinstance(v, dict):
            self.fail(
                "fracture.notch",
                f"must be a table, e.g. {{side = 'bottom', at = 5.5, depth = 2}} (got {_type(v)})",
            )
        notch = _notch_function()
        if notch is None:
            self.fail(
                "fracture.notch",
                "not available: this version of discrete has no notch(); list the cut bonds "
                "in fracture.defects instead",
            )
        params = tuple(p for p in inspect.signature(notch).parameters if p != "lattice")
        self.keys(v, "fracture.notch", params)
        kwargs = {}
        for k, val in v.items():
            key = f"fracture.notch.{k}"
            kwargs[k] = self.string(val, key) if k == "side" else self.number(val, key)
        try:
            bonds = notch(lat, **kwargs)
        except (TypeError, ValueError) as e:
            self.fail("fracture.notch", str(e))
        return [(tuple(int(c) for c in k), tuple(int(c) for c in q)) for k, q in bonds]

    # ----------------------------------------------------------------- run
    def run(self, t: dict, lat: Lattice) -> tuple[RunSpec, tuple[tuple[int, ...], ...]]:
        self.keys(t, "run", _RUN_KEYS)
        has_steps, has_until = "steps" in t, "until" in t
        if has_steps and has_until:
            self.fail("run.steps", "give either steps = N or until = 'equilibrium', not both")
        if not has_steps and not has_until:
            self.fail("run.steps", "missing; give steps = N or until = 'equilibrium'")
        steps = until = None
        if has_steps:
            steps = self.integer(t["steps"], "run.steps", minimum=1)
            for k in ("tol", "max_steps"):
                if k in t:
                    self.warn(f"run.{k}", "ignored: only used with until = 'equilibrium'")
        else:
            until = self.string(t["until"], "run.until", ("equilibrium",))
        tol = self.number(t.get("tol", 1e-10), "run.tol", positive=True)
        max_steps = self.integer(t.get("max_steps", 100_000), "run.max_steps", minimum=1)
        record = self.array(t.get("record", ["final"]), "run.record")
        rec: list[str] = []
        for i, r in enumerate(record):
            r = self.string(r, f"run.record[{i}]", RECORDS)
            if r in rec:
                self.fail(f"run.record[{i}]", f"{r!r} listed twice")
            rec.append(r)
        every = 1
        if "every" in t:
            every = self.integer(t["every"], "run.every", minimum=1)
            if "trajectory" not in rec:
                self.warn("run.every", "ignored: only used with 'trajectory' in run.record")
        method = self.string(t.get("method", "step"), "run.method", METHODS)
        if method == "direct":
            if until is None:
                self.fail(
                    "run.method", "'direct' solves for the equilibrium: use until = 'equilibrium'"
                )
            extra = [r for r in rec if r not in ("final",)]
            if extra:
                self.fail(
                    "run.record", f"method = 'direct' computes only the final state; drop {extra}"
                )
        pseudo = self.pseudo(t.get("pseudo_leader"), lat)
        spec = RunSpec(
            steps=steps,
            until=until,
            tol=tol,
            max_steps=max_steps,
            record=tuple(rec),
            every=every,
            method=method,
        )
        return spec, pseudo

    def pseudo(self, v: Any, lat: Lattice) -> tuple[tuple[int, ...], ...]:
        if v is None:
            return ()
        arr = self.array(v, "run.pseudo_leader")
        if not arr:
            self.fail("run.pseudo_leader", "is empty; give an index like [6, 6] or a list of them")
        nested = any(isinstance(c, list) for c in arr)
        items = arr if nested else [arr]
        out, seen = [], set()
        for i, k in enumerate(items):
            key = f"run.pseudo_leader[{i}]" if nested else "run.pseudo_leader"
            ki = self.index(k, key, lat.dim)
            if not lat.is_true(ki):
                self.fail(key, f"{list(ki)} is not a true element of {list(lat.shape)}")
            if ki in seen:
                self.fail(key, f"{list(ki)} listed twice")
            seen.add(ki)
            out.append(ki)
        return tuple(out)

    # ------------------------------------------------------ cross checks
    def check_starts(self, lat: Lattice, leaders, pseudo) -> None:
        if not leaders and not pseudo:
            self.fail(
                "leaders",
                "nothing to start from: add a [[leaders]] group or run.pseudo_leader = [i, j]",
            )
        owner = {}
        for g, (group, _) in enumerate(leaders):
            for k in group.indices:
                owner[lat.flat(k)] = g
        for i, k in enumerate(pseudo):
            f = lat.flat(k)
            if f in owner:
                key = "run.pseudo_leader" if len(pseudo) == 1 else f"run.pseudo_leader[{i}]"
                self.fail(key, f"{list(k)} is also a leader in leaders[{owner[f]}]")

    def check_run_against_model(self, run: RunSpec, leaders, fracture, pseudo) -> None:
        if run.until_equilibrium:
            for g, (group, _) in enumerate(leaders):
                if group.release is None and math.isinf(group.motion.end_time):
                    self.fail(
                        f"leaders[{g}].motion.until",
                        "run.until = 'equilibrium' needs every motion to end; give the "
                        "velocity an until = T (or a release)",
                    )
        if run.method == "direct":
            if fracture is not None and fracture.active:
                self.fail("run.method", "'direct' has no fracture; drop [fracture] or use 'step'")
            if not leaders:
                self.fail(
                    "run.method", "'direct' needs prescribed leaders (a spontaneous start has none)"
                )
            for g, (group, _) in enumerate(leaders):
                if group.release is not None:
                    self.fail(
                        f"leaders[{g}].release", "method = 'direct' holds every leader; no release"
                    )

    # ----------------------------------------------------------- continuum
    def continuum(self, t: dict | None, lat: Lattice, leaders) -> ContinuumSpec | None:
        if t is None:
            return None
        self.keys(t, "continuum", _CONTINUUM_KEYS)
        if lat.dim != 2:
            self.fail("continuum", f"FE counterparts are 2D only (the lattice is {lat.dim}D)")
        if not leaders:
            self.fail(
                "continuum", "the FE problems need prescribed leaders (loads); there are none"
            )
        if "models" not in t:
            self.fail("continuum.models", f"missing; pick from {list(CONTINUUM_MODELS)}")
        models = self.array(t["models"], "continuum.models")
        if not models:
            self.fail("continuum.models", f"is empty; pick from {list(CONTINUUM_MODELS)}")
        ms: list[str] = []
        for i, m in enumerate(models):
            m = self.string(m, f"continuum.models[{i}]", CONTINUUM_MODELS)
            if m in ms:
                self.fail(f"continuum.models[{i}]", f"{m!r} listed twice")
            ms.append(m)
        domain = self.string(t.get("domain", "cells"), "continuum.domain", DOMAINS)
        load = self.string(t.get("load", "patch"), "continuum.load", LOADS)
        force_point = self.boolean(t.get("force_point", False), "continuum.force_point")
        local = [m for m in ms if m != "second_gradient"]
        if load == "point" and local and not force_point:
            self.fail(
                "continuum.load",
                f"a point displacement has no mesh limit for {local} (only second_gradient is "
                "well posed); use load = 'patch', or force_point = true for a refinement study",
            )
        patch = self.number(t.get("patch", 0.5), "continuum.patch", minimum=0.0)
        young = self.number(t.get("young", 1.0), "continuum.young", positive=True)
        poisson = self.number(t.get("poisson", 0.0), "continuum.poisson")
        if not -1.0 < poisson < 0.5:
            self.fail("continuum.poisson", f"must be in (-1, 0.5) (got {poisson})")
        plane = self.string(t.get("plane", "strain"), "continuum.plane", PLANES)
        length = self.number(t.get("length", 1.0), "continuum.length", minimum=0.0)
        tolerance: float | None = 1e-3
        refine = None
        if "refine" in t:
            if "tolerance" in t:
                self.fail("continuum.refine", "give tolerance or refine, not both")
            refine = self.integer(t["refine"], "continuum.refine", minimum=0)
            tolerance = None
        elif "tolerance" in t:
            tolerance = self.number(t["tolerance"], "continuum.tolerance", positive=True)
        degree = self.integer(t.get("degree", 2), "continuum.degree")
        if degree not in (1, 2):
            self.fail("continuum.degree", f"must be 1 or 2 (got {degree})")
        mindlin = None
        if "mindlin" in t:
            mindlin = self.vector(t["mindlin"], "continuum.mindlin", 5, "mindlin (a1..a5)")
        return ContinuumSpec(
            models=tuple(ms),
            domain=domain,
            load=load,
            patch=patch,
            young=young,
            poisson=poisson,
            plane=plane,
            length=length,
            tolerance=tolerance,
            refine=refine,
            degree=degree,
            mindlin=mindlin,
            force_point=force_point,
        )


def _notch_function():
    notch = getattr(discrete, "notch", None)
    if notch is None:
        try:
            from discrete.crack import notch
        except ImportError:
            return None
    return notch


def _type(v: Any) -> str:
    if isinstance(v, bool):
        return "boolean"
    if isinstance(v, int):
        return "integer"
    if isinstance(v, float):
        return "float"
    if isinstance(v, str):
        return "string"
    if isinstance(v, list):
        return "array"
    if isinstance(v, dict):
        return "table"
    return type(v).__name__
