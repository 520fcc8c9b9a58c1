"""Griffith's energy balance read on the discrete model (paper section 3.3).

The paper writes Griffith's 2D energy (eq. 4) with the discrete variables (eq. 5),

    E_TOT = E_b + (sigma^D)^2 A - (sigma^D)^2 beta l^2,

and estimates each term from two runs with the same uniaxial load (Fig 13 and
Fig 16): the uniaxial equilibrium without fracture gives the discrete stress
(eq. 3, ``alpha = 1`` and the unit of ``sigma^D`` chosen so that ``2E = 1``),

    (sigma^D)^2 = alpha E^D / A,

with ``A`` the area of the deformed boundary polygon; the cracked run gives the
DEE left in the body, the bonds broken by the load ``l`` and the energy spent
breaking them ``E_b``. ``beta`` follows from eq. (6), where the paper's
``mu n^2`` is the area ``A`` of the body:

    beta = ((sigma^D)^2 A - alpha E^D_crack) / ((sigma^D)^2 l^2).

``E_b`` is computed two ways: as the paper estimates it (eq. 7),
``alpha n a_b^2 (s_f - 1)^2`` -- the DEE term of a bond of Chebyshev distance 1
exactly at its threshold, the same for orthogonal and diagonal bonds -- with
``n = l`` (the bonds the load broke; defects cost nothing), and as the sum of
the DEE term each of those bonds actually held when it broke
(``Result.broken_energy``), which is larger by the overshoot of the last step.
The energy balance compares ``E_b + E^D_crack`` with the DEE of the same load
without fracture (the paper: 12.68 against 12.5), and -- because the defects
alone already remove the energy their bonds would carry -- also with the DEE of
the notched body whose threshold is never reached (``E^D_notched``): the second
ratio isolates what the bonds broken by the load took away.

Only bonds of Chebyshev distance 1 enter ``E_b`` by default, because only
those enter ``E^D`` (the DEE, docs/model.md); ``range = r`` counts every bond of the range.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..errors import UserError
from ._metrics import boundary_loop, polygon_area

__all__ = [
    "GriffithError",
    "GriffithTable",
    "discrete_stress_squared",
    "paper_breaking_energy",
    "griffith_beta",
    "deformed_area",
    "bond_count",
    "griffith_table",
    "griffith_for_model",
    "notched_twin",
    "NOTCHED_TOL",
    "NOTCHED_MAX_STEPS",
]


class GriffithError(UserError):
    """The Griffith quantities are not defined for the given runs."""


def discrete_stress_squared(energy: float, area: float, alpha: float = 1.0) -> float:
    """``(sigma^D)^2 = alpha E^D / A`` (eq. 3, with ``2E = 1``).

    Parameters
    ----------
    energy : float
        DEE of the uniaxial equilibrium (length^2).
    area : float
        Area of the deformed boundary polygon (length^2).
    alpha : float
        The paper's dimensional constant between DEE and energy.
    """
    if not (area > 0):
        raise GriffithError(f"the area must be > 0 (got {area!r})")
    return float(alpha * energy / area)


def paper_breaking_energy(
    threshold: float, n: int, *, boundary_distance: float = 1.0, alpha: float = 1.0
) -> float:
    """The paper's estimate ``E_b = alpha n a_b^2 (s_f - 1)^2`` (eq. 7).

    ``a_b^2 (s_f - 1)^2`` is the DEE term of a Chebyshev-1 bond stretched exactly
    to its threshold ``s_f a_b |q - k|`` (orthogonal or diagonal alike).
    """
    return float(alpha * n * (boundary_distance * (threshold - 1.0)) ** 2)


def griffith_beta(
    sigma2: float, area: float, energy: float, l: int | float, alpha: float = 1.0
) -> float:
    """``beta = ((sigma^D)^2 A - alpha E^D) / ((sigma^D)^2 l^2)`` (eq. 6).

    Parameters
    ----------
    sigma2 : float
        ``(sigma^D)^2`` of the uniaxial equilibrium.
    area : float
        ``A``, the area of the body (the paper's ``mu n^2``), length^2.
    energy : float
        DEE ``E^D`` of the cracked body at equilibrium.
    l : int
        Number of bonds broken by the load (the paper's broken pairs in the crack).
    """
    if not (l > 0):
        raise GriffithError("beta needs at least one bond broken by the load (l = 0)")
    if not (sigma2 > 0):
        raise GriffithError(f"beta needs (sigma^D)^2 > 0 (got {sigma2!r})")
    return float((sigma2 * area - alpha * energy) / (sigma2 * l**2))


def deformed_area(shape: tuple[int, int], positions: np.ndarray) -> float:
    """Area of the deformed boundary polygon (the image of the boundary nodes' loop).

    Parameters
    ----------
    shape : (nx, ny)
    positions : (nx, ny, 2) float64
        True positions.
    """
    x = np.asarray(positions, dtype=float).reshape(-1, 2)
    return polygon_area(x[boundary_loop(tuple(shape))])


def bond_count(lattice: Any, range: int = 1) -> int:
    """Number of true-true bonds with Chebyshev distance ``<= range``."""
    k, s = lattice.bond_slots
    return int(np.sum(lattice.slot_chebyshev[s] <= range))


@dataclass(frozen=True)
class GriffithTable:
    """Griffith quantities of a cracked uniaxial run against its unbroken twin.

    All energies are DEE (length^2, ``alpha`` times it is the energy); areas in
    length^2. ``balance_*`` is ``(E_b + E^D_crack) / E^D_unbroken``.
    """

    energy_unbroken: float
    area_unbroken: float
    sigma2: float
    energy_crack: float
    area_crack: float
    n_defects: int
    l: int
    threshold: float
    breaking_paper: float
    breaking_sum: float
    beta: float
    total_paper: float
    total_sum: float
    balance_paper: float
    balance_sum: float
    removed_fraction: float
    n_bonds: int
    energy_notched: float = float("nan")
    balance_notched: float = float("nan")
    alpha: float = 1.0

    def rows(self) -> list[tuple[str, float, str]]:
        """``(name, value, definition)`` rows for a report table."""
        return [
            ("E^D unbroken", self.energy_unbroken, "DEE of the same load without fracture"),
            ("A unbroken", self.area_unbroken, "area of its deformed boundary polygon"),
            ("(sigma^D)^2", self.sigma2, "alpha E^D / A (eq. 3)"),
            ("E^D crack", self.energy_crack, "DEE of the cracked body at the end"),
            ("A crack", self.area_crack, "area of its deformed boundary polygon"),
            ("defects", self.n_defects, "bonds removed at t = 0"),
            ("l", self.l, "bonds broken by the load"),
            ("E_b paper", self.breaking_paper, "alpha l a_b^2 (s_f - 1)^2 (eq. 7, n = l)"),
            ("E_b sum", self.breaking_sum, "sum of the DEE each broken bond held"),
            ("beta", self.beta, "((sigma^D)^2 A - E^D crack) / ((sigma^D)^2 l^2) (eq. 6)"),
            ("E_b paper + E^D", self.total_paper, "total energy, paper's E_b"),
            ("E_b sum + E^D", self.total_sum, "total energy, summed E_b"),
            ("balance paper", self.balance_paper, "(E_b paper + E^D crack) / E^D unbroken"),
            ("balance sum", self.balance_sum, "(E_b sum + E^D crack) / E^D unbroken"),
            ("E^D notched", self.energy_notched, "DEE of the notched body, no bond breaking"),
            ("balance notched", self.balance_notched, "(E_b sum + E^D crack) / E^D notched"),
            ("removed fraction", self.removed_fraction, "defects / bonds (range 1)"),
        ]

    def as_dict(self) -> dict[str, float]:
        return {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}


def griffith_table(
    lattice: Any,
    unbroken_positions: np.ndarray,
    crack_positions: np.ndarray,
    crack_result: Any,
    threshold: float,
    *,
    energy_crack: float,
    energy_unbroken: float,
    energy_notched: float = float("nan"),
    alpha: float = 1.0,
    range: int = 1,
) -> GriffithTable:
    """Assemble the Griffith quantities from two runs with the same load.

    Parameters
    ----------
    lattice : discrete.Lattice
        A 2D lattice.
    unbroken_positions, crack_positions : (nx, ny, 2) float64
        Equilibrium of the load without fracture; end state of the cracked run.
    crack_result : Result-like
        ``broken`` ``(m, 2, d)``, ``broken_step`` ``(m,)``, ``broken_energy`` ``(m,)``.
    threshold : float
        ``s_f`` of the cracked run.
    energy_crack, energy_unbroken : float
        DEE of the two states (intact bonds only for the cracked one).
    energy_notched : float
        DEE of the notched body with the same load and no bond breaking (NaN: not known).
    alpha : float
    range : int
        Largest Chebyshev distance of the bonds counted in ``l`` and ``E_b``.
    """
    broken = np.asarray(crack_result.broken, dtype=np.int64).reshape(-1, 2, lattice.dim)
    step = np.asarray(crack_result.broken_step, dtype=np.int64).reshape(-1)
    held = np.asarray(crack_result.broken_energy, dtype=float).reshape(-1)
    cheb = np.abs(broken[:, 1] - broken[:, 0]).max(axis=1) if len(broken) else np.zeros(0, int)
    by_load = (step > 0) & (cheb <= range)
    l = int(by_load.sum())
    n_def = int(np.sum(step == 0))
    a_un = deformed_area(lattice.shape, unbroken_positions)
    a_cr = deformed_area(lattice.shape, crack_positions)
    s2 = discrete_stress_squared(energy_unbroken, a_un, alpha)
    eb_paper = paper_breaking_energy(threshold, l, boundary_distance=lattice.a_b, alpha=alpha)
    eb_sum = float(alpha * held[by_load].sum())
    beta = griffith_beta(s2, a_un, energy_crack, l, alpha) if l > 0 else float("nan")
    tot_p = eb_paper + alpha * energy_crack
    tot_s = eb_sum + alpha * energy_crack
    ref = alpha * energy_unbroken
    nb = bond_count(lattice, range)
    return GriffithTable(
        energy_unbroken=float(energy_unbroken),
        area_unbroken=a_un,
        sigma2=s2,
        energy_crack=float(energy_crack),
        area_crack=a_cr,
        n_defects=n_def,
        l=l,
        threshold=float(threshold),
        breaking_paper=eb_paper,
        breaking_sum=eb_sum,
        beta=beta,
        total_paper=tot_p,
        total_sum=tot_s,
        balance_paper=tot_p / ref if ref > 0 else float("nan"),
        balance_sum=tot_s / ref if ref > 0 else float("nan"),
        removed_fraction=n_def / nb if nb else float("nan"),
        n_bonds=nb,
        energy_notched=float(energy_notched),
        balance_notched=tot_s / (alpha * energy_notched) if energy_notched > 0 else float("nan"),
        alpha=float(alpha),
    )


#: How the notched twin is stepped to equilibrium (:func:`griffith_for_model`'s defaults).
NOTCHED_TOL, NOTCHED_MAX_STEPS = 1e-10, 100_000


def notched_twin(model: Any) -> Any:
    """``model`` with its defects kept and a threshold no bond reaches (``1e100``)."""
    return dataclasses.replace(model, fracture=dataclasses.replace(model.fracture, threshold=1e100))


def griffith_for_model(
    model: Any,
    crack_result: Any,
    *,
    alpha: float = 1.0,
    range: int = 1,
    tol: float = NOTCHED_TOL,
    max_steps: int = NOTCHED_MAX_STEPS,
    notched: Any = None,
) -> GriffithTable:
    """Griffith table of a cracked uniaxial run, its unbroken twin solved directly.

    The twin is ``model`` without ``fracture`` (same lattice, leaders and
    initial state): its equilibrium comes from the direct sparse solve
    (:func:`discrete.equilibrium`), so the stress ``sigma^D`` is that of an exact equilibrium. The
    notched twin keeps the defects with a threshold no bond reaches
    (``1e100``) and is stepped to equilibrium (``tol``, ``max_steps``).

    Parameters
    ----------
    model : discrete.Model
        The cracked run's model (with ``fracture``).
    crack_result : discrete.Result
        Its run, at (or near) equilibrium.
    notched : result, optional
        The notched twin's run (``positions``, ``intact``) when the caller has it,
        e.g. from a cache; :func:`notched_twin` is the model it must be a run of.
        Default: stepped here.
    """
    import discrete

    if model.fracture is None:
        raise GriffithError("the model has no [fracture]: nothing to compare against")
    lat = model.lattice
    if lat.dim != 2:
        raise GriffithError(f"Griffith quantities need a 2D lattice (got {lat.dim}D)")
    twin = dataclasses.replace(model, fracture=None)
    x_un = discrete.equilibrium(twin)
    e_un = float(discrete.dee(lat, x_un))
    e_cr = float(discrete.dee(lat, crack_result.positions, crack_result.intact))
    e_notched = float("nan")
    if model.fracture.defects:
        if notched is None:
            notched = discrete.simulate(
                notched_twin(model), until_equilibrium=True, tol=tol, max_steps=max_steps
            )
        e_notched = float(discrete.dee(lat, notched.positions, notched.intact))
    return griffith_table(
        lat,
        x_un,
        crack_result.positions,
        crack_result,
        model.fracture.threshold,
        energy_crack=e_cr,
        energy_unbroken=e_un,
        energy_notched=e_notched,
        alpha=alpha,
        range=range,
    )
