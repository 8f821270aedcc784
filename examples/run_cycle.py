"""compressor.fmu in the simplest honest refrigeration loop, from equalized pressures through the
pull-down: mass flows, pressures, power and the bearings' minimum film against time (plot + CSV).

The loop (R134a, properties from CoolProp), each part a lumped model integrated here by explicit
Euler at the communication step:
- the condenser side (discharge line and condenser) and the evaporator side (evaporator and suction
  line) are each a fixed volume of refrigerant, state (mass m, internal energy U), its pressure and
  temperature CoolProp's at (m / V, U / m), two-phase or not;
- the condenser gives heat to the ambient, Q_c = UA_c (T_c - T_amb); the evaporator takes it from the
  cabinet, Q_e = UA_e (T_cab - T_e); the cabinet is a heat capacity C_cab with a heat leak
  UA_cab (T_amb - T_cab);
- the compressor is the FMU: its inputs the evaporator's pressure (suction), the condenser's
  (discharge) and the return gas's temperature (the suction line warms the vapour to 32.2 C, the ASHRAE
  rating's, or 5 K above its dew point where that is warmer); it draws `mass_flow` (its last
  revolution's mean) of the evaporator's vapour (saturated, or the side's own state when superheated)
  and delivers it to the condenser at its `discharge_enthalpy`;
- the capillary tube is a fixed orifice: m_cap = A_cap sqrt(2 rho (p_c - p_e)) of the condenser's
  saturated liquid (or its vapour, before any has condensed), isenthalpic into the evaporator.
Everything starts at the ambient's 32 C, the pressures equalized, the compressor at its set's speed
(a start from rest is examples/run_startup.py's). The loop is scaled to pull down in a minute
(volumes of 0.25 and 0.6 L, 80 g of R134a, a cabinet of 20 J/K: a real cabinet's is ~1000x that);
the compressor is at full scale and settles near its LBP rating point (-20 C / 54 C after 60 s, the
compressor's and the capillary's flows within a few percent: the charge still moves slowly between
the two sides, as it does for minutes in a refrigerator). Works
from any folder; the FMU is this repository's build (`python build_fmu.py`) unless --fmu names one.

    python examples/run_cycle.py [--fmu PATH] [--parameter-set NAME_OR_PATH] [--out DIR] [--stop-time S]
"""
from __future__ import annotations

import csv
import math

import CoolProp.CoolProp as CP
from CoolProp import AbstractState
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave
import matplotlib
import numpy as np

from compressor.plotting import plt, save
from fmu_example import parameter_set_value, setup

matplotlib.use("Agg")   # the scripts write files and open no window

STEP = 5e-3                 # s: communication step, and the loop's Euler step
WINDOW = 0.1                # s: the figure's smallest film over each window (5 revolutions)
T_AMBIENT = 305.15          # K: 32 C, the rating's ambient
RETURN_SUPERHEAT = 5.0      # K: the least superheat of the return gas over its dew point
LOOP = {                    # the lumped loop (SI)
    "condenser_volume": 0.25e-3, "evaporator_volume": 0.6e-3, "charge": 0.080,
    "condenser_ua": 12.0, "evaporator_ua": 14.0, "cabinet_ua": 3.0, "cabinet_capacity": 20.0,
    "capillary_area": 2.1e-8,
}
OUTPUTS = ("mass_flow", "discharge_enthalpy", "discharge_temperature", "shaft_power", "indicated_power",
           "crank_speed", "upper_h_min_step", "lower_h_min_step", "volumetric_efficiency")
COLUMNS = ("time", "evaporator_pressure", "condenser_pressure", "evaporator_temperature", "condenser_temperature",
           "cabinet_temperature", "suction_temperature", "capillary_mass_flow", *OUTPUTS)


class Side:
    """A fixed volume of refrigerant (kg, J, m^3) and its state by CoolProp."""

    def __init__(self, gas: AbstractState, volume: float, mass: float, energy: float) -> None:
        self.gas, self.volume, self.mass, self.energy = gas, volume, mass, energy

    def state(self) -> tuple[float, float, float, float]:
        """(pressure Pa, temperature K, specific enthalpy J/kg, quality: <0 or >1 outside the dome)."""
        self.gas.update(CP.DmassUmass_INPUTS, self.mass / self.volume, self.energy / self.mass)
        return self.gas.p(), self.gas.T(), self.gas.hmass(), self.gas.Q()


def equalized(gas: AbstractState, volume: float, mass: float, temperature: float) -> Side:
    """`mass` of refrigerant in `volume`, two-phase at `temperature`."""
    gas.update(CP.QT_INPUTS, 0.0, temperature)
    rho_l, u_l = gas.rhomass(), gas.umass()
    gas.update(CP.QT_INPUTS, 1.0, temperature)
    rho_v, u_v = gas.rhomass(), gas.umass()
    quality = (volume / mass - 1.0 / rho_l) / (1.0 / rho_v - 1.0 / rho_l)
    return Side(gas, volume, mass, mass * (u_l + quality * (u_v - u_l)))


def saturated(gas: AbstractState, pressure: float, quality: float) -> tuple[float, float, float]:
    """(specific enthalpy J/kg, density kg/m^3, temperature K) of the saturated state at `pressure`."""
    gas.update(CP.PQ_INPUTS, pressure, quality)
    return gas.hmass(), gas.rhomass(), gas.T()


def run_loop(fmu_path, parameter_set: str, stop_time: float, return_gas: float) -> dict[str, np.ndarray]:
    """The loop with compressor.fmu of `parameter_set` over `stop_time` (s), the suction line warming the
    vapour to `return_gas` (K, the set's suction temperature): COLUMNS against time."""
    gas = AbstractState("HEOS", "R134a")
    share = LOOP["condenser_volume"] / (LOOP["condenser_volume"] + LOOP["evaporator_volume"])
    condenser = equalized(gas, LOOP["condenser_volume"], LOOP["charge"] * share, T_AMBIENT)
    evaporator = equalized(gas, LOOP["evaporator_volume"], LOOP["charge"] * (1.0 - share), T_AMBIENT)
    cabinet = T_AMBIENT
    md = read_model_description(str(fmu_path))
    vrs = {v.name: v.valueReference for v in md.modelVariables}
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=extract(str(fmu_path)),
                    modelIdentifier=md.coSimulation.modelIdentifier, instanceName="compressor")
    fmu.instantiate()
    fmu.setString([vrs["parameter_set"]], [parameter_set])
    rows = []
    t = 0.0
    for k in range(int(round(stop_time / STEP)) + 1):
        p_c, t_c, h_c, q_c = condenser.state()
        p_e, t_e, h_e, q_e = evaporator.state()
        h_vapour, _, dew = saturated(gas, p_e, 1.0)
        suction = max(return_gas, dew + RETURN_SUPERHEAT)
        fmu.setReal([vrs["suction_pressure"], vrs["discharge_pressure"], vrs["suction_temperature"]], [p_e, p_c, suction])
        if k == 0:
            fmu.setupExperiment(startTime=0.0)
            fmu.enterInitializationMode()
            fmu.exitInitializationMode()
        else:
            fmu.doStep(currentCommunicationPoint=t, communicationStepSize=STEP)
            t += STEP
        out = dict(zip(OUTPUTS, fmu.getReal([vrs[n] for n in OUTPUTS])))
        liquid_h, liquid_rho, _ = saturated(gas, p_c, 0.0) if 0.0 <= q_c < 1.0 else (h_c, condenser.mass / condenser.volume, 0)
        capillary = LOOP["capillary_area"] * math.sqrt(2.0 * liquid_rho * max(p_c - p_e, 0.0))
        rows.append((t, p_e, p_c, t_e, t_c, cabinet, suction, capillary, *out.values()))
        # the loop's balances over the next step (explicit Euler)
        drawn = out["mass_flow"]
        delivered_h = out["discharge_enthalpy"] if drawn > 0.0 else h_c
        leaving_h = h_vapour if 0.0 <= q_e <= 1.0 else h_e
        heat_out = LOOP["condenser_ua"] * (t_c - T_AMBIENT)
        heat_in = LOOP["evaporator_ua"] * (cabinet - t_e)
        condenser.mass += STEP * (drawn - capillary)
        condenser.energy += STEP * (drawn * delivered_h - capillary * liquid_h - heat_out)
        evaporator.mass += STEP * (capillary - drawn)
        evaporator.energy += STEP * (capillary * liquid_h - drawn * leaving_h + heat_in)
        cabinet += STEP * (LOOP["cabinet_ua"] * (T_AMBIENT - cabinet) - heat_in) / LOOP["cabinet_capacity"]
    fmu.terminate()
    fmu.freeInstance()
    table = np.array(rows)
    return {name: table[:, i] for i, name in enumerate(COLUMNS)}


def plot_cycle(result: dict[str, np.ndarray], label: str, path):
    """Pressures, mass flows, power and the bearings' minimum films against time."""
    t = result["time"]
    fig, axes = plt.subplots(4, 1, figsize=(10, 11), sharex=True, layout="constrained")
    axes[0].plot(t, result["condenser_pressure"] / 1e5, "C3", label="condenser (discharge)")
    axes[0].plot(t, result["evaporator_pressure"] / 1e5, "C0", label="evaporator (suction)")
    axes[0].set_ylabel("pressure (bar)")
    axes[0].legend()
    axes[1].plot(t, result["mass_flow"] * 3600, "k", label="compressor (revolution mean)")
    axes[1].plot(t, result["capillary_mass_flow"] * 3600, "C2", label="capillary")
    axes[1].set_ylabel("mass flow (kg/h)")
    axes[1].legend()
    axes[2].plot(t, result["shaft_power"], "k", label="shaft")
    axes[2].plot(t, result["indicated_power"], "C1", label="indicated")
    axes[2].set_ylabel("power (W)")
    axes[2].legend()
    window = int(round(WINDOW / STEP))   # the smallest film over each window (a few revolutions)
    for bearing, color in (("upper", "C0"), ("lower", "C3")):
        films = result[f"{bearing}_h_min_step"][1:]
        count = len(films) // window
        smallest = films[:count * window].reshape(count, window).min(axis=1)
        axes[3].plot(t[1:][window - 1:count * window:window], smallest * 1e6, color, label=f"{bearing} bearing")
    axes[3].set_ylabel(f"smallest film over {WINDOW:g} s (um)")
    axes[3].set_xlabel("time (s)")
    axes[3].legend()
    for ax in axes:
        ax.grid(alpha=0.3)
    fig.suptitle(label)
    return save(fig, path)


def main(argv=None):
    args, fmu, params, out = setup(__doc__.splitlines()[0], "lbp_r134a", argv, stop_time=60.0)
    if params.gas.model != "real" or params.gas.refrigerant != "R134a":
        raise SystemExit(f"parameter set {params.name}: the loop is of R134a, the set must have gas.model 'real' and "
                         "gas.refrigerant 'R134a'")
    result = run_loop(fmu, parameter_set_value(args.parameter_set), args.stop_time, params.gas.suction_temperature)
    csv_path = out / f"cycle_{params.name}.csv"
    with open(csv_path, "w", newline="") as fh:
        writer = csv.writer(fh)
        writer.writerow(COLUMNS)
        writer.writerows(zip(*(result[c] for c in COLUMNS)))
    png_path = plot_cycle(result, f"{fmu.name} ({params.name}) in a lumped R134a loop, pull-down from "
                                  "equalized pressures", out / f"cycle_{params.name}.png")
    last = {k: v[-1] for k, v in result.items()}
    print(f"{fmu}: parameter set {params.name}, t = 0..{last['time']:g} s")
    print(f"evaporating {last['evaporator_temperature'] - 273.15:.1f} C at {last['evaporator_pressure'] / 1e5:.3f} bar, "
          f"condensing {last['condenser_temperature'] - 273.15:.1f} C at {last['condenser_pressure'] / 1e5:.2f} bar, "
          f"cabinet {last['cabinet_temperature'] - 273.15:.1f} C")
    print(f"mass flow {last['mass_flow'] * 3600:.3f} kg/h (capillary {last['capillary_mass_flow'] * 3600:.3f} kg/h), "
          f"shaft power {last['shaft_power']:.1f} W, discharge {last['discharge_temperature'] - 273.15:.1f} C, "
          f"volumetric efficiency {last['volumetric_efficiency']:.3f}")
    span = min(10.0, last["time"] / 2.0)   # s: how far the pressures moved over the run's last span
    earlier = result["evaporator_pressure"][-int(round(span / STEP)) - 1]
    print(f"balance: the compressor draws {last['mass_flow'] / last['capillary_mass_flow'] - 1:+.1%} of the capillary's "
          f"flow; the evaporator pressure moved {last['evaporator_pressure'] / earlier - 1:+.1%} over the last {span:g} s")
    print(f"smallest minimum film: upper {np.min(result['upper_h_min_step']) * 1e6:.2f} um, "
          f"lower {np.min(result['lower_h_min_step']) * 1e6:.2f} um")
    print(f"wrote {csv_path} ({len(result['time'])} rows)")
    print(f"wrote {png_path}")


if __name__ == "__main__":
    main()
