"""The example study's cases run until periodic against the same cases run for their duration (not a
test): cases per hour per core from each case's CPU time, side by side in one process, and how far
each case's figures move.

    python benchmarks/periodic_study.py [--study models/studies/clearance_viscosity.toml] [--limit N]

Prints both modes' cases per hour per core and their ratio; per figure (each bearing's h_min and
p_max, the mean speed and shaft power) the largest relative difference over the cases both ran ok,
against the operating point's tolerances; the cases that failed in either mode, and the periodic
ones that did not converge within the duration.
"""
import argparse
from pathlib import Path
import tomllib

from compressor.declarations import BEARINGS
from compressor.map import CONTACT_FILM_PARAMETER
from compressor.periodic import Periodicity
from compressor.sweep import generate_cases, load_study, run_case

ROOT = Path(__file__).resolve().parents[1]
FIGURES = {"upper_h_min": "h_min", "lower_h_min": "h_min", "upper_p_max": "p_max", "lower_p_max": "p_max",
           "mean_speed": "mean_speed", "mean_shaft_power": "shaft_power"}


def _on_film(record: dict) -> bool:
    """Whether both bearings' film parameter stayed at least CONTACT_FILM_PARAMETER (full film) over the run."""
    return min(record["summary"][f"{b}_min_film_parameter"] for b in BEARINGS) >= CONTACT_FILM_PARAMETER


def _short(values: dict) -> str:
    return ", ".join(f"{k.split('.')[-1]} {v:.3g}" if isinstance(v, float) else f"{k.split('.')[-1]} {v}"
                     for k, v in values.items())


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--study", default=str(ROOT / "models" / "studies" / "clearance_viscosity.toml"))
    parser.add_argument("--limit", type=int, help="run only the first N cases")
    args = parser.parse_args()
    data = tomllib.loads(Path(args.study).read_text())
    periodic_data = {k: v for k, v in data.items() if k != "settle"} | {"until": "periodic"}
    studies = {"duration": load_study(args.study), "periodic": load_study(periodic_data)}
    cases = {mode: generate_cases(study)[:args.limit] for mode, study in studies.items()}
    records = {mode: [] for mode in studies}
    for index in range(len(cases["duration"])):   # the two modes alternated, case by case
        for mode, study in studies.items():
            records[mode].append(run_case(study, cases[mode][index]))
    tolerances = Periodicity()
    rates = {}
    for mode, rows in records.items():
        cpu = sum(r["cpu_time"] for r in rows)
        rates[mode] = 3600.0 * len(rows) / cpu
        print(f"{mode:>9}: {len(rows)} cases, {cpu:.1f} CPU-s, {rates[mode]:.0f} cases per hour per core")
    print(f"ratio periodic / duration: {rates['periodic'] / rates['duration']:.2f}x")
    both = [(a, b) for a, b in zip(records["duration"], records["periodic"]) if a["status"] == b["status"] == "ok"]
    groups = {"on the film (h_min / sigma >= 3 throughout)": [(a, b) for a, b in both if _on_film(a)],
              "on the asperities (h_min / sigma < 3), periodic": [
                  (a, b) for a, b in both if not _on_film(a) and b["summary"]["periodic"]],
              "on the asperities, not periodic within the duration": [
                  (a, b) for a, b in both if not _on_film(a) and not b["summary"]["periodic"]]}
    for group, pairs in groups.items():
        print(f"{group}: {len(pairs)} cases")
        for name, kind in FIGURES.items():
            if not pairs:
                continue
            a, b = max(pairs, key=lambda ab: abs(ab[1]["summary"][name] / ab[0]["summary"][name] - 1.0))
            worst = abs(b["summary"][name] / a["summary"][name] - 1.0)
            print(f"  {name:<18} largest difference {worst:.2e} (tolerance {tolerances.tolerance(kind):.0e}) at "
                  f"{_short(a['values'])}, periodic {b['summary']['periodic']:.0f}")
    failed = [(mode, r["values"], r["message"][:80]) for mode, rows in records.items() for r in rows
              if r["status"] != "ok"]
    unsettled = [r["values"] for r in records["periodic"] if r["status"] == "ok" and not r["summary"]["periodic"]]
    runs = [r["summary"]["revolutions_run"] for r in records["periodic"] if r["status"] == "ok"]
    print(f"failed: {len(failed)} {failed[:4]}")
    print(f"periodic cases not converged within the duration: {len(unsettled)} {unsettled[:4]}")
    if runs:
        print(f"revolutions to periodic: median {sorted(runs)[len(runs) // 2]}, most {max(runs)}")


if __name__ == "__main__":
    main()
