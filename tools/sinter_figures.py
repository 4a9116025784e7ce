#!/usr/bin/env python3
"""PNG figures from the records `sinter analyze` writes (matplotlib, no display needed).

  sinter_figures.py snapshot STEM
      STEM.profile.png               porosity z-profile (and layer boundaries)
      STEM.section.png               section through the sample, particles coloured by material
                                     (micrograph-like: pore black, with a scale bar)
      STEM.section_coordination.png  the same section coloured by coordination number
  sinter_figures.py series RUN/analysis.csv
      RUN/series.png     TPB (total, active, E11) and pore surface (E9, E10 bound) vs porosity

Inputs are the CSV/JSON files described in docs/analysis.md.
"""
import argparse
import csv
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.collections import PatchCollection  # noqa: E402
from matplotlib.patches import Circle, Rectangle  # noqa: E402

# Colours of materials by index (pore is black in sections).
PALETTE = ["#9aa7b3", "#e0b040", "#4f8fd0", "#d06040", "#60b060", "#b070c0", "#c0c0c0", "#806040"]


def read_csv(path):
    with open(path, newline="") as f:
        rows = [r for r in f if not r.startswith("#")]
    return list(csv.DictReader(rows))


def fnum(v):
    return float(v) if v not in ("", None) else math.nan


def profile_figure(stem):
    rec = json.load(open(stem + ".analysis.json"))
    rows = read_csv(stem + ".profile.csv")
    z = [0.5 * (fnum(r["z_lo_m"]) + fnum(r["z_hi_m"])) * 1e6 for r in rows]
    eps = [fnum(r["porosity"]) for r in rows]
    fig, ax = plt.subplots(figsize=(4.5, 5.5))
    ax.plot(eps, z, "o-", color="#2060a0", ms=3, label="slab porosity")
    ax.axvline(rec["porosity"]["value"], color="k", ls="--", lw=1,
               label="region porosity %.3f" % rec["porosity"]["value"])
    for layer in rec["porosity"].get("layers", [])[1:]:
        ax.axhline(layer["z_lo_m"] * 1e6, color="#a03030", lw=1, ls=":")
    ax.set_xlabel("porosity")
    ax.set_ylabel("z (µm)")
    ax.set_title(rec["source"]["label"] or rec["source"]["snapshot"], fontsize=9)
    ax.legend(fontsize=8, loc="best")
    fig.tight_layout()
    fig.savefig(stem + ".profile.png", dpi=150)
    plt.close(fig)


def section_figure(stem, color):
    with open(stem + ".section.csv") as f:
        header = f.readline().strip()
    names = {}
    if "materials" in header:
        for tok in header.split("materials", 1)[1].split():
            k, _, v = tok.partition("=")
            names[int(k)] = v
    rows = read_csv(stem + ".section.csv")
    fig, ax = plt.subplots(figsize=(6, 6))
    ax.set_facecolor("black")
    if rows:
        u = [fnum(r["u_m"]) * 1e6 for r in rows]
        v = [fnum(r["v_m"]) * 1e6 for r in rows]
        rad = [fnum(r["r_m"]) * 1e6 for r in rows]
        patches = [Circle((a, b), c) for a, b, c in zip(u, v, rad)]
        if color == "coordination":
            coll = PatchCollection(patches, cmap="viridis", linewidths=0)
            coll.set_array([int(r["coordination"]) for r in rows])
            ax.add_collection(coll)
            fig.colorbar(coll, ax=ax, shrink=0.7, label="coordination number")
        else:
            mats = [int(r["material"]) for r in rows]
            coll = PatchCollection(patches, facecolors=[PALETTE[m % len(PALETTE)] for m in mats], linewidths=0)
            ax.add_collection(coll)
            for m in sorted(set(mats)):
                ax.plot([], [], "s", color=PALETTE[m % len(PALETTE)], label=names.get(m, str(m)))
            ax.legend(loc="upper right", fontsize=8, framealpha=0.8)
        lo_u, hi_u = min(a - c for a, c in zip(u, rad)), max(a + c for a, c in zip(u, rad))
        lo_v, hi_v = min(b - c for b, c in zip(v, rad)), max(b + c for b, c in zip(v, rad))
        pad = 0.03 * max(hi_u - lo_u, hi_v - lo_v)
        ax.set_xlim(lo_u - pad, hi_u + pad)
        ax.set_ylim(lo_v - pad, hi_v + pad)
        # Scale bar: a round length near 1/5 of the width.
        width = hi_u - lo_u
        bar = 10 ** math.floor(math.log10(width / 5))
        for m in (5, 2):
            if m * bar <= width / 4:
                bar *= m
                break
        x0, y0 = lo_u + 0.05 * width, lo_v + 0.04 * (hi_v - lo_v)
        ax.add_patch(Rectangle((x0, y0), bar, 0.012 * (hi_v - lo_v), color="white"))
        ax.text(x0 + bar / 2, y0 + 0.025 * (hi_v - lo_v), "%g µm" % bar, color="white", ha="center", fontsize=9)
    ax.set_aspect("equal")
    ax.set_xticks([])
    ax.set_yticks([])
    plane = header.lstrip("# ").split(";")[0].split()  # "section z = 4.69e-06 m"
    title = "section %s = %.3f µm" % (plane[1], float(plane[3]) * 1e6) if len(plane) >= 4 else "section"
    ax.set_title(title, fontsize=9)
    fig.tight_layout()
    suffix = ".section.png" if color == "material" else ".section_coordination.png"
    fig.savefig(stem + suffix, dpi=150)
    plt.close(fig)


def series_figure(csv_path):
    rows = read_csv(csv_path)
    rows = [r for r in rows if r["porosity"] != ""]
    eps = [fnum(r["porosity"]) for r in rows]
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 4))
    um2 = 1e-12
    a1.plot(eps, [fnum(r["tpb_total_per_m2"]) * um2 for r in rows], "o-", label="TPB total")
    a1.plot(eps, [fnum(r["tpb_active_per_m2"]) * um2 for r in rows], "s-", label="TPB active")
    a1.plot(eps, [fnum(r["tpb_e11_coordination_per_m2"]) * um2 for r in rows], "--", label="E11 (measured Z)")
    a1.plot(eps, [fnum(r["tpb_e11_thickness_per_m2"]) * um2 for r in rows], ":", label="E11 (Z = 6, t/t0)")
    a1.set_xlabel("porosity")
    a1.set_ylabel("TPB length per volume (µm⁻²)")
    a1.legend(fontsize=8)
    a2.plot(eps, [fnum(r["pore_surface_per_m"]) * 1e-6 for r in rows], "o-", label="pore surface E9")
    a2.plot(eps, [fnum(r["pore_surface_bound_per_m"]) * 1e-6 for r in rows], "--", label="E10 bound")
    a2.set_xlabel("porosity")
    a2.set_ylabel("pore surface per volume (µm⁻¹)")
    a2.legend(fontsize=8)
    for a in (a1, a2):
        a.invert_xaxis()
        a.grid(alpha=0.3)
    fig.tight_layout()
    out = os.path.join(os.path.dirname(os.path.abspath(csv_path)), "series.png")
    fig.savefig(out, dpi=150)
    plt.close(fig)
    print(out)


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = p.add_subparsers(dest="what", required=True)
    s = sub.add_parser("snapshot")
    s.add_argument("stem")
    r = sub.add_parser("series")
    r.add_argument("csv")
    a = p.parse_args()
    if a.what == "snapshot":
        profile_figure(a.stem)
        section_figure(a.stem, "material")
        section_figure(a.stem, "coordination")
        print("\n".join(a.stem + s for s in (".profile.png", ".section.png", ".section_coordination.png")))
    else:
        series_figure(a.csv)


if __name__ == "__main__":
    sys.exit(main())
