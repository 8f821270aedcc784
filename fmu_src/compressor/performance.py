"""A completed revolution's performance, as a refrigeration engineer reads it (declarations.REVOLUTION_FIELDS).

From the revolution's totals (declarations.TOTAL_FIELDS: what went through the valves and past the
piston, the heat, the indicated and the shaft work, and the lines' integrals over time) over its
duration dt:

    mass_flow = M_d / dt,    discharge_enthalpy = H_d / M_d,    discharge_temperature = T(p_d, H_d / M_d),
    indicated_power = W_ind / dt,    shaft_power = W_shaft / dt,
    volumetric_efficiency = M_d / (rho_s V_swept),
    isentropic_efficiency = W_is / W_ind,   W_is = integral of m_d (h(p_d, s_s) - h_s) dt,

M_d the mass discharged (the mass the compressor delivers to the discharge line: what leaks past the
piston returns to the suction side through the shell), rho_s and p_d the revolution's mean suction
density and discharge pressure, h_s, s_s the suction line's gas and h(p_d, s_s) its isentrope's
enthalpy at the discharge pressure, each at the lines of the instant (the inputs may move them
within the revolution). Without a discharged mass (the polytropic cylinder, which has no mass) the
mass flow and the figures made from it are 0; the powers are the cylinder's and the shaft's either
way. Units SI.
"""
from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from .declarations import RevolutionFigures


def revolution_figures(row: Mapping[str, float], gas: Any, swept_volume: float) -> RevolutionFigures:
    """The `RevolutionFigures` of a summary row (declarations.SUMMARY_FIELDS' names) with the gas's
    properties `gas` (a refrigerant table or ideal_gas.IdealGas; None for the polytropic cylinder)
    and the swept volume (m^3)."""
    dt = row["t_end"] - row["t_start"]
    indicated, shaft = row["indicated_work"] / dt, row["shaft_work"] / dt
    mass = row["discharge_mass"]
    if gas is None or not mass > 0.0:
        return RevolutionFigures(0.0, 0.0, 0.0, indicated, shaft, 0.0, 0.0)
    enthalpy = row["discharge_energy"] / mass
    temperature = gas.state(*gas.from_ph(row["discharge_pressure_time"] / dt, enthalpy)).T
    volumetric = mass / (row["suction_density_time"] / dt * swept_volume)
    isentropic = row["isentropic_work"] / row["indicated_work"]
    return RevolutionFigures(mass / dt, temperature, enthalpy, indicated, shaft, volumetric, isentropic)
