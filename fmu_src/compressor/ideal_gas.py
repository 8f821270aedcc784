"""An ideal gas of constant specific heats, with the refrigerant tables' interface (refrigerants.py).

p = rho R T, u = c_v T, h = c_p T, c_v = R / (kappa - 1), c_p = kappa c_v, c = sqrt(kappa R T),
s = c_v ln(T / T_REF) - R ln(rho / RHO_REF): the cylinder's gas of refrigerant "ideal" (gas.ideal_gas_constant
R and, as the polytropic cylinder's gas, gas.polytropic_exponent kappa), whose isentrope is the
polytrope p V^kappa = const. Its viscosity is gas.gas_viscosity; its conductivity that of a Prandtl
number PRANDTL, lambda = mu c_p / Pr. Units SI.
"""
from __future__ import annotations

import math
from typing import ClassVar

from .errors import InputError
from .refrigerants import GasState, PropertyRangeError


class IdealGas:
    """Ideal gas of specific gas constant R (J/(kg K)), isentropic exponent kappa (1) and viscosity mu (Pa s)."""

    name = "ideal"
    # the Prandtl number of a polyatomic vapour (Eucken's factor: ~0.75..0.85 for the refrigerants'
    # vapours at low pressure); only its heat transfer (Annand) reads it
    PRANDTL: ClassVar[float] = 0.8
    T_REF: ClassVar[float] = 273.15   # K: the entropy's zero, with RHO_REF
    RHO_REF: ClassVar[float] = 1.0    # kg/m^3

    def __init__(self, gas_constant: float, kappa: float, viscosity: float) -> None:
        self.gas_constant = gas_constant
        self.kappa = kappa
        self.viscosity = viscosity
        self.cv = gas_constant / (kappa - 1.0)
        self.cp = kappa * self.cv
        self.conductivity = viscosity * self.cp / self.PRANDTL

    def state(self, rho: float, u: float) -> GasState:
        """The gas at density rho (kg/m^3) and specific internal energy u (J/kg); PropertyRangeError for
        a density or temperature that is not positive."""
        if not (rho > 0.0 and u > 0.0 and math.isfinite(rho) and math.isfinite(u)):
            raise PropertyRangeError(self.name, "T > 0", f"the state rho = {rho:.4g} kg/m^3, u = {u:.6g} J/kg "
                                     "has no positive density and temperature")
        r, cv, kappa = self.gas_constant, self.cv, self.kappa
        t = u / cv
        p = rho * r * t
        return GasState(p=p, T=t, h=kappa * u, s=cv * math.log(t / self.T_REF) - r * math.log(rho / self.RHO_REF),
                        c=math.sqrt(kappa * r * t), mu=self.viscosity, conductivity=self.conductivity,
                        dp_drho=r * t, dp_du=rho * r / cv, dT_drho=0.0, dT_du=1.0 / cv, dh_drho=0.0, dh_du=kappa)

    def _check(self, p: float, second: float, what: str) -> None:
        if not (p > 0.0 and math.isfinite(p) and math.isfinite(second)):
            raise InputError(f"{self.name}: p = {p!r} Pa and {what} = {second!r} must be finite, p > 0")

    def from_pT(self, p: float, T: float) -> tuple[float, float]:
        """(rho, u) at pressure p (Pa) and temperature T (K)."""
        self._check(p, T, "T")
        if not T > 0.0:
            raise PropertyRangeError(self.name, "T > 0", f"T = {T!r} K is not positive")
        return p / (self.gas_constant * T), self.cv * T

    def from_ph(self, p: float, h: float) -> tuple[float, float]:
        """(rho, u) at pressure p (Pa) and specific enthalpy h (J/kg)."""
        return self.from_pT(p, h / self.cp)

    def from_ps(self, p: float, s: float) -> tuple[float, float]:
        """(rho, u) at pressure p (Pa) and specific entropy s (J/(kg K))."""
        self._check(p, s, "s")
        # s = c_p ln(T / T_REF) - R ln(p / (R T_REF RHO_REF)), with rho = p / (R T)
        t = self.T_REF * math.exp((s + self.gas_constant * math.log(p / (self.gas_constant * self.T_REF
                                                                          * self.RHO_REF))) / self.cp)
        return self.from_pT(p, t)
