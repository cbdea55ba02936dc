#!/usr/bin/env python3
"""The elastic coupling's stiffness against its vibratory torque (docs/python.md).

Loads scenarios/genset_6l.json, sets the stiffness of the shaft "elastic_coupling" to a few
values, runs the forced response for each and plots the coupling's vibratory torque against
speed with matplotlib (when importable and without --no-plot), else prints a table.

    PYTHONPATH=build/release/python python3 python/examples/coupling_stiffness.py [--no-plot]
"""

import argparse
import copy
import json
from pathlib import Path

import torsim

SCENARIO = Path(__file__).resolve().parents[2] / "scenarios" / "genset_6l.json"
COUPLING = "elastic_coupling"


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--no-plot", action="store_true", help="print a table, draw nothing")
    parser.add_argument("--scenario", default=str(SCENARIO))
    args = parser.parse_args()

    base = json.loads(Path(args.scenario).read_text())
    nominal = next(s for s in base["shafts"] if s["id"] == COUPLING)["stiffness"]
    results = {}
    for factor in (0.5, 0.75, 1.0, 1.5, 2.0):
        scenario = copy.deepcopy(base)
        for shaft in scenario["shafts"]:
            if shaft["id"] == COUPLING:
                shaft["stiffness"] = nominal * factor
        r = torsim.forced(scenario, speeds=(1000, 1650, 10))
        results[nominal * factor] = (r["speeds_rpm"], r["shafts"][COUPLING]["vibratory_torque_nm"])

    plt = None
    if not args.no_plot:
        try:
            import matplotlib.pyplot as plt
        except ImportError:
            plt = None
    if plt is not None:
        for k, (speeds, torque) in results.items():
            plt.plot(speeds, torque / 1e3, label=f"k = {k / 1e3:.0f} kN·m/rad")
        plt.xlabel("speed [rpm]")
        plt.ylabel(f"{COUPLING} vibratory torque [kN·m]")
        plt.legend()
        plt.show()
        return
    print(f"{COUPLING}: vibratory torque [kN·m] (peak over 1000-1650 rpm and at rpm)")
    print(f"{'stiffness kN·m/rad':>20} {'peak kN·m':>12} {'at rpm':>8}")
    for k, (speeds, torque) in results.items():
        i = int(torque.argmax())
        print(f"{k / 1e3:>20.0f} {torque[i] / 1e3:>12.4g} {speeds[i]:>8.0f}")


if __name__ == "__main__":
    main()
