"""Closed-form scaling of the tethered-particle reduction (docs/model.md section 3).

A bump at distance r from the contact centre is pressed by w(r) = w0 - r^2/(2 R_s);
with n_A bumps per area the load is F_N = 2 pi n_A R_s * int_0^w0 f(w) dw. The spring
limit S (f = K_z w), the overlap limit O (f = k_H w^1.5) and the general series model
w = f/K_z + (f/k_H)^(2/3) all integrate in closed form, the last parametrised by the
central force f_max:

    F_N = 2 pi n_A R_s [ f_max^2 / (2 K_z) + (2/5) k_H^(-2/3) f_max^(5/3) ].
"""
from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from .arrays import Floats
from .hertz import critical_force, peak_pressure
from .lattice import areal_density
from .sites import density_lattice
from .transition import BELOW_ONE

if TYPE_CHECKING:
    from .contact import ContactConstants
    from .params import DemScene, Pattern, Slider, Tethers


class SeriesModel:
    """The continuum-averaged tethered reduction for one scene's constants (SI)."""

    def __init__(self, n_a: float, r_s: float, k_z: float, k_h: float, e_eff: float, r_eff: float) -> None:
        self.n_a, self.r_s, self.k_z, self.k_h = n_a, r_s, k_z, k_h
        self.e_eff, self.r_eff = e_eff, r_eff

    # --- series model, parametrised by the central force f_max -------------------------
    def approach(self, f_max: Floats) -> Floats:
        """w0 [m] = f_max / K_z + (f_max / k_H)^(2/3)."""
        return f_max / self.k_z + (f_max / self.k_h) ** (2.0 / 3.0)

    def load(self, f_max: Floats) -> Floats:
        """F_N [N] of the series model with central contact force f_max [N]."""
        return 2 * math.pi * self.n_a * self.r_s * (
            f_max ** 2 / (2 * self.k_z) + 0.4 * self.k_h ** (-2.0 / 3.0) * f_max ** (5.0 / 3.0))

    def central_force(self, f_n: Floats) -> Floats:
        """f_max [N] at load F_N [N]: the root of load(f_max) = F_N (bisection in log f).

        Both terms of load() are positive, so the root lies below either limit's f_max;
        and since one of them is >= F_N/2 at the root, above min(limits at F_N/2).
        """
        if isinstance(f_n, (float, int)) and not isinstance(f_n, bool):
            f_n = float(f_n)
            memo = self.__dict__.setdefault("_memo", {})
            if f_n not in memo:
                if len(memo) > 256:
                    memo.clear()
                memo[f_n] = self._central_force_scalar(f_n)
            return memo[f_n]
        f = np.asarray(f_n, dtype=float)
        hi = np.minimum(self.spring_fmax(f), self.overlap_fmax(f)) * (1 + 1e-9)
        lo = np.minimum(self.spring_fmax(f / 2), self.overlap_fmax(f / 2)) * (1 - 1e-9)
        for _ in range(64):
            mid = np.sqrt(lo * hi)
            below = self.load(mid) < f
            lo, hi = np.where(below, mid, lo), np.where(below, hi, mid)
        return np.sqrt(lo * hi)

    def _central_force_scalar(self, f_n: float) -> float:
        """central_force for one float load: the same bisection on Python floats (the
        solvers call it at every F_trans evaluation; numpy on 0-d arrays costs ~3 ms)."""
        hi = min(self.spring_fmax(f_n), self.overlap_fmax(f_n)) * (1 + 1e-9)
        lo = min(self.spring_fmax(f_n / 2), self.overlap_fmax(f_n / 2)) * (1 - 1e-9)
        for _ in range(64):
            mid = math.sqrt(lo * hi)
            if self.load(mid) < f_n:
                lo = mid
            else:
                hi = mid
        return math.sqrt(lo * hi)

    def n_contacts(self, f_n: Floats) -> Floats:
        """N = 2 pi n_A R_s w0 (bumps inside the contact)."""
        return 2 * math.pi * self.n_a * self.r_s * self.approach(self.central_force(f_n))

    def contact_radius(self, f_n: Floats) -> Floats:
        """a [m] = sqrt(2 R_s w0)."""
        return np.sqrt(2 * self.r_s * self.approach(self.central_force(f_n)))

    def pmax(self, f_n: Floats) -> Floats:
        """Peak pressure of the central contact [Pa]."""
        return peak_pressure(self.central_force(f_n), self.e_eff, self.r_eff)

    def transition_load(self, p_crit: float) -> float:
        """F_trans [N]: the load at which the central contact reaches P_crit (= S + O terms)."""
        return self.load(critical_force(p_crit, self.e_eff, self.r_eff))

    # --- spring limit S: f = K_z w -----------------------------------------------------
    def spring_fmax(self, f_n: Floats) -> Floats:
        """f_max = K_z w0 = sqrt(F_N K_z / (pi n_A R_s)) ∝ F_N^(1/2)."""
        return np.sqrt(f_n * self.k_z / (math.pi * self.n_a * self.r_s))

    def spring_n_contacts(self, f_n: Floats) -> Floats:
        """N = 2 pi n_A R_s w0 = 2 sqrt(pi n_A R_s F_N / K_z) ∝ F_N^(1/2)."""
        return 2 * np.sqrt(math.pi * self.n_a * self.r_s * f_n / self.k_z)

    def spring_transition(self, p_crit: float) -> float:
        """F_trans,S = pi n_A R_s f_crit^2 / K_z ∝ P_crit^6 R^4."""
        f_c = critical_force(p_crit, self.e_eff, self.r_eff)
        return math.pi * self.n_a * self.r_s * f_c ** 2 / self.k_z

    # --- overlap limit O: f = k_H w^1.5 ------------------------------------------------
    def overlap_w0(self, f_n: Floats) -> Floats:
        return (np.asarray(f_n) / (0.8 * math.pi * self.n_a * self.k_h * self.r_s)) ** 0.4

    def overlap_fmax(self, f_n: Floats) -> Floats:
        """f_max = k_H w0^(3/2) ∝ F_N^(3/5)."""
        return self.k_h * self.overlap_w0(f_n) ** 1.5

    def overlap_n_contacts(self, f_n: Floats) -> Floats:
        """N = 2 pi n_A R_s w0 ∝ F_N^(2/5)."""
        return 2 * math.pi * self.n_a * self.r_s * self.overlap_w0(f_n)

    def overlap_transition(self, p_crit: float) -> float:
        """F_trans,O = (4 pi/5) n_A R_s f_crit^(5/3) k_H^(-2/3) ∝ P_crit^5 R^3."""
        f_c = critical_force(p_crit, self.e_eff, self.r_eff)
        return 0.8 * math.pi * self.n_a * self.r_s * f_c ** (5.0 / 3.0) * self.k_h ** (-2.0 / 3.0)


def series_model(pattern: Pattern, tethers: Tethers, slider: Slider, constants: ContactConstants) -> SeriesModel:
    """The SeriesModel of a scene (constants: contact.ContactConstants)."""
    return SeriesModel(areal_density(pattern.pitch, density_lattice(pattern)), slider.radius, tethers.k_z,
                       constants.k_h, constants.e_eff, constants.r_eff)


class SeriesReduction:
    """The series model as a reduction for transition.transition_load and the design maps:
    the continuum-averaged tethered contact (no lattice, no slider positions), whose
    central bump carries f_max(F_N). Superlubric while f_max(F_N) < f_crit, so its F_trans
    by bisection lies within transition.RTOL of the closed form SeriesModel.transition_load
    (and of the S or O limit's power law, F_trans ∝ P_crit^6 R_eff^4 or P_crit^5 R_eff^3,
    when K_z is far below or above the Hertz stiffness)."""

    def __init__(self, scene: DemScene) -> None:
        from .contact import contact_constants
        self.scene = scene
        self.c = contact_constants(scene.pattern, scene.material, scene.slider, scene.coating)
        self.series = series_model(scene.pattern, scene.tethers, scene.slider, self.c)

    def peak_ratio(self, f_n: float) -> float:
        """P_max / P_crit of the central contact at load f_n [N]: (f_max / f_crit)^(1/3)
        (Hertz, docs/model.md section 2); below 1 exactly when superlubric(f_n)."""
        f_max = float(self.series.central_force(f_n))
        ratio = (f_max / self.c.f_crit) ** (1.0 / 3.0)
        return min(ratio, BELOW_ONE) if f_max < self.c.f_crit else max(ratio, 1.0)

    def superlubric(self, f_n: float) -> bool:
        """True when the central contact's force stays below f_crit at load f_n [N]."""
        return self.peak_ratio(f_n) < 1.0
