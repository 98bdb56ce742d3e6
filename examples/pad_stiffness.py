"""Two rail pads compared, as in the README: the track's receptance and the pass-by levels.

    pip install "./python[all]"
    python examples/pad_stiffness.py [--profile smoke] [--store artifacts] [--plot pads.png]

Each study is built once into the store (a second run reuses everything); the softer pad
changes only the nodes that depend on it.
"""

import argparse

import numpy as np

import rnpipe

p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
p.add_argument("--profile", default="smoke", help="configuration profile (default: smoke)")
p.add_argument("--store", default="artifacts", help="artifact store (default: artifacts)")
p.add_argument("--plot", help="write the receptances' figure here (needs matplotlib)")
args = p.parse_args()

pads = {
    "Table 1 (5.44e7 N/m)": {},
    "soft (2.72e7 N/m)": {"track.pad_stiffness_n_per_m": 2.72e7},
}
studies = {k: rnpipe.Study(profile=args.profile, set=v, store=args.store) for k, v in pads.items()}
for s in studies.values():
    s.build()

v = max(studies["Table 1 (5.44e7 N/m)"].config["study"]["speeds_kmh"])
rec = {k: s.export("track.receptance", speed_kmh=v)["receptance"] for k, s in studies.items()}
overall = {k: s.export("noise.overall").set_index(["receiver", "speed_kmh"]) for k, s in studies.items()}

stiff, soft = rec["Table 1 (5.44e7 N/m)"], rec["soft (2.72e7 N/m)"]
gain = 20 * np.log10(abs(soft) / abs(stiff))
print(f"track receptance at {v:g} km/h, soft / Table 1 pad (dB):")
for f in (50, 100, 200, 400, 800):
    print(f"  {f:4d} Hz  {float(gain.sel(frequency=f, method='nearest')):+6.2f}")
delta = overall["soft (2.72e7 N/m)"]["total_dba"] - overall["Table 1 (5.44e7 N/m)"]["total_dba"]
print("pass-by level L_Aeq,Tp, soft - Table 1 pad (dB(A)):")
print(delta.unstack("speed_kmh").round(2).to_string())

if args.plot:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 4))
    for k, r in rec.items():
        abs(r).plot(ax=ax, xscale="log", yscale="log", label=k)
    ax.set_ylabel(f"|receptance| ({stiff.attrs['units']})")
    ax.set_title(f"rail receptance under a load moving at {v:g} km/h")
    ax.legend()
    fig.savefig(args.plot, dpi=150, bbox_inches="tight")
    print(f"figure: {args.plot}")
