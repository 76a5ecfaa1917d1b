# %% [markdown]
# # The baseline comparative study in Python: work at the flanging wheel against curvature
#
# A notebook-style script (cells marked `# %%`; open it in Jupyter, VS Code or run it with
# `python examples/python/baseline_work_vs_curvature.py [OUT_DIR]`). It reproduces the figure of
# `railcurve study baseline` (the default job of `cargo run --release`): steady curving of the
# conventional, self-steered and forced-steered trucks with half carbody, each on its design
# deck, with the new AAR 1:20 wheel (two-point contact on the worn AAR rail) and a
# Heumann-style wheel (single-point contact), on the seed's 2.5°, 5°, 10° and 20° curves with
# 6 in superelevation at balance speed. Work at the flanging wheel is the seed's wear index:
# creep force times creepage summed over the leading outer wheel's patches, in N (= J/m).

# %%
import sys

import matplotlib

matplotlib.use("Agg")  # a file, not a window; drop this line in a notebook
import matplotlib.pyplot as plt
import pandas as pd

import railcurve as rc

DESIGNS = [  # (label, built-in model, design deck) — the library's `studies::baseline::designs`
    ("conventional", "conventional", "transit-baseline"),
    ("self-steered", "self-steered", "transit-self-steered"),
    ("forced-steered", "forced-steered-i", "transit-forced-steered-i"),
]
PROFILES = [("aar-1in20", "worn-aar", "new AAR 1:20 (two-point)"), ("heumann", "worn-aar", "Heumann (single-point)")]
CURVES_DEG = [2.5, 5.0, 10.0, 20.0]

# %% [markdown]
# One model per design and wheel; each solve is a `Model.steady` call with the seed's units.

# %%
rows = []
for label, model, deck in DESIGNS:
    for wheel, rail, family in PROFILES:
        m = rc.Model(model, deck=deck, contact={"wheel": wheel, "rail": rail})
        for d in CURVES_DEG:
            r = m.steady(curve_deg=d, superelevation_in=6, cant_deficiency_in=0)
            lead = r.wheelsets[0]
            rows.append(
                dict(
                    design=label,
                    profile=wheel,
                    family=family,
                    curve_deg=d,
                    speed_mps=r.speed_mps,
                    flanging_wheel_work_n=r.flanging_wheel_work_n,
                    total_work_n=r.total_work_n,
                    lead_angle_of_attack_rad=lead["angle_of_attack_rad"],
                    lead_two_point=lead["two_point"],
                )
            )
df = pd.DataFrame(rows)
print(df.to_string(index=False))

# %% [markdown]
# The seed's finding: radial trucks cut the flanging-wheel work, most on sharp curves; the
# single-point (Heumann) profile cuts it for every design.

# %%
fig, axes = plt.subplots(1, 2, figsize=(11, 4.2), sharey=True)
for ax, (wheel, _, family) in zip(axes, PROFILES):
    for label, _, _ in DESIGNS:
        d = df[(df.design == label) & (df.profile == wheel)]
        ax.plot(d.curve_deg, d.flanging_wheel_work_n, marker="o", label=label)
    ax.set_title(family)
    ax.set_xlabel("curvature (degree of curve)")
    ax.grid(True, alpha=0.3)
axes[0].set_ylabel("work at the flanging wheel (N = J/m)")
axes[0].legend()
fig.suptitle("Steady curving at balance speed, 6 in superelevation")
fig.tight_layout()
out = sys.argv[1] if len(sys.argv) > 1 else "."
fig.savefig(f"{out}/baseline_work_vs_curvature.png", dpi=110)
df.to_csv(f"{out}/baseline_work_vs_curvature.csv", index=False)
print(f"wrote {out}/baseline_work_vs_curvature.png and .csv")
