#!/usr/bin/env python3
"""Writes data/demo-samples.csv: SYNTHETIC spinel analyses for the embedded demo scene.

Nothing here was measured. Two made-up groups of "new analyses" are drawn around chosen
compositions, converted to oxide wt% with total iron as FeO (as a microprobe reports it), and
written with a little MnO, ZnO and TiO2, so that the demo exercises the Fe3+ recalculation:

  group A (56 grains): Cr# ~0.70, Fe3# ~0.16, Fe2# ~0.66, inside the Norilsk-Talnakh trend of
                       the demo pattern;
  group B (40 grains): Cr# ~0.48, Fe3# ~0.10, Fe2# ~0.48, more aluminous and magnesian, mostly
                       outside it.

Deterministic (fixed seed). Run from the repository root: python3 data/make-demo-samples.py
"""
import random

MASS = {"TiO2": 79.865, "Al2O3": 101.961, "Cr2O3": 151.990, "FeO": 71.844,
        "MnO": 70.937, "MgO": 40.304, "ZnO": 81.38}


def analysis(rng, cr_num, fe3_num, fe2_num):
    ti = max(0.0, rng.gauss(0.02, 0.008))          # Ti apfu
    mn = max(0.0, rng.gauss(0.008, 0.003))
    zn = max(0.0, rng.gauss(0.004, 0.002))
    # Trivalent cations fill 2 − 2Ti sites (Ti4+ + Fe2+ replace 2 R3+); divalent fill the rest.
    r3 = 2.0 - 2.0 * ti
    fe3 = fe3_num * r3
    cr = cr_num * (r3 - fe3)
    al = r3 - fe3 - cr
    r2 = 1.0 + ti - mn - zn
    fe2 = fe2_num * r2
    mg = r2 - fe2
    wt = {
        "TiO2": ti * MASS["TiO2"],
        "Al2O3": al / 2 * MASS["Al2O3"],
        "Cr2O3": cr / 2 * MASS["Cr2O3"],
        "FeO": (fe2 + fe3) * MASS["FeO"],      # total iron as FeO
        "MnO": mn * MASS["MnO"],
        "MgO": mg * MASS["MgO"],
        "ZnO": zn * MASS["ZnO"],
    }
    # A formula unit weighs ~200 g; scale to a microprobe-like total near 100 wt% with Fe3+
    # as Fe2O3 (the FeO-only total then falls short, as real data do).
    total_true = sum(wt.values()) + fe3 / 2 * (159.687 - 2 * 71.844)
    k = rng.gauss(99.3, 0.5) / total_true
    return {o: round(v * k, 3) for o, v in wt.items()}


def main():
    rng = random.Random(20261213)
    rows = []
    groups = [("A", 56, (0.70, 0.16, 0.66), (0.035, 0.05, 0.05)),
              ("B", 40, (0.48, 0.10, 0.48), (0.04, 0.03, 0.04))]
    for name, n, centre, spread in groups:
        for i in range(n):
            c = [min(0.98, max(0.02, rng.gauss(m, s))) for m, s in zip(centre, spread)]
            rows.append((f"DEMO-{name}{i + 1:02d}", name, analysis(rng, *c)))
    cols = ["TiO2", "Al2O3", "Cr2O3", "FeO", "MnO", "MgO", "ZnO"]
    with open("data/demo-samples.csv", "w") as f:
        f.write("sample,group," + ",".join(cols) + "\n")
        for sample, group, wt in rows:
            f.write(f"{sample},{group}," + ",".join(f"{wt[c]:.3f}" for c in cols) + "\n")


if __name__ == "__main__":
    main()
