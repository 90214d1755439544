#!/usr/bin/env bash
# vipgran's friction model side by side with LIGGGHTS 3.8 (`pair_style gran model hertz
# tangential history`) on the driven 441-sphere gas of bench/lammps-sphere-gas.in's geometry
# with Coulomb mu = 0.3 for the spheres and every wall (configs/liggghts-spheres-441-friction.toml,
# bench/liggghts-sphere-gas-friction.in), and frictionless for reference: mean translational and
# rotational kinetic energy per sphere and the x-density profile (centres, the analysis'
# slices, each frame normalised to unit integral, averaged over 2 s after 1 s of settling).
# Usage: bash bench/dem-vs-liggghts.sh
set -euo pipefail
cd "$(dirname "$0")/.."
command -v liggghts >/dev/null || { apt-get update -qq && apt-get install -y -qq liggghts >/dev/null; }
cargo build --release -q -p pipeline --example friction_effect
tmp=$(mktemp -d)
target/release/examples/friction_effect configs/liggghts-spheres-441-friction.toml > "$tmp/vipgran.txt"
cp bench/liggghts-sphere-gas-friction.in "$tmp/in.lig"
for mu in 0.3 0.0; do
  mkdir -p "$tmp/mu$mu"
  python3 - "$tmp/mu$mu" <<'PY'
import sys
# the pistons' inner faces at x = -/+20 mm, covering the 30 x 30 mm cross-section
for name, x in (("left", -0.020), ("right", 0.020)):
    v = [(x, -0.015, -0.015), (x, 0.015, -0.015), (x, 0.015, 0.015), (x, -0.015, 0.015)]
    facets = "".join(
        "  facet normal 1 0 0\n    outer loop\n" + "".join("      vertex %g %g %g\n" % v[k] for k in t)
        + "    endloop\n  endfacet\n" for t in ((0, 1, 2), (0, 2, 3)))
    open(f"{sys.argv[1]}/{name}.stl", "w").write(f"solid {name}\n{facets}endsolid {name}\n")
PY
  (cd "$tmp/mu$mu" && liggghts -var MU "$mu" -in ../in.lig -log log.lig > /dev/null)
done
python3 - "$tmp" <<'PY'
import re, sys
tmp = sys.argv[1]
lines = open(f"{tmp}/vipgran.txt").read().splitlines()
def vip(prefix):
    e = next(l for l in lines if l.startswith(prefix + ": E_trans"))
    et, er = (float(v) for v in re.search(r"E_trans = ([0-9.e+-]+) J, E_rot = ([0-9.e+-]+) J", e).groups())
    edges = [float(v) for v in re.findall(r'"([-0-9.]+)"', next(l for l in lines if l.startswith(prefix + ": edges_mm")))]
    rho = [float(v) for v in re.findall(r'"([-0-9.]+)"', next(l for l in lines if l.startswith(prefix + ": density_per_mm")))]
    return et, er, edges, rho
def liggghts(d, edges):
    log = open(f"{d}/log.lig").read().split("KinEng")[-1].split("Loop time")[0]
    rows = [l.split() for l in log.splitlines()[1:] if l.strip()]
    et = sum(float(r[2]) for r in rows) / len(rows) / 441
    er = sum(float(r[3]) for r in rows) / len(rows) / 441
    half = len(rows) // 2
    drift = sum(float(r[2]) for r in rows[half:]) / sum(float(r[2]) for r in rows[:half]) - 1
    print(f"LIGGGHTS {d.rsplit('/', 1)[-1]}: translational energy of the second second against the first {100 * drift:+.1f}%")
    frames, acc = 0, [0.0] * (len(edges) - 1)
    text = open(f"{d}/dump.x").read().split("ITEM: TIMESTEP")[1:]
    for block in text:
        xs = [float(l.split()[1]) * 1e3 for l in block.split("ITEM: ATOMS id x")[1].strip().splitlines()]
        counts = [0] * (len(edges) - 1)
        for x in xs:
            for k in range(len(edges) - 1):
                if edges[k] <= x < edges[k + 1]:
                    counts[k] += 1
                    break
        n = sum(counts)
        if n:
            frames += 1
            for k, c in enumerate(counts):
                acc[k] += c / (n * (edges[k + 1] - edges[k]))
    return et, er, [a / frames for a in acc]
print("| mu | code | E_trans per sphere (J) | E_rot per sphere (J) | E_rot/E_trans | density L1 vipgran vs LIGGGHTS |")
print("|---|---|---|---|---|---|")
for mu, prefix in (("0.3", "as configured"), ("0.0", "frictionless")):
    vt, vr, edges, vrho = vip(prefix)
    lt, lr, lrho = liggghts(f"{tmp}/mu{mu}", edges)
    l1 = sum(abs(a - b) * (edges[k + 1] - edges[k]) for k, (a, b) in enumerate(zip(vrho, lrho)))
    print(f"| {mu} | vipgran | {vt:.4e} | {vr:.4e} | {vr / vt:.4f} | {l1:.4f} |")
    rel = lambda a, b: f" ({100 * (a / b - 1):+.1f}%)" if a and b else ""
    print(f"| {mu} | LIGGGHTS 3.8 | {lt:.4e}{rel(vt, lt)} | {lr:.4e}{rel(vr, lr)} | {lr / lt:.4f} | |")
    print(f"x-density, mu = {mu}, slice edges (mm) {edges}")
    print("  vipgran  " + " ".join(f"{v:.4f}" for v in vrho))
    print("  LIGGGHTS " + " ".join(f"{v:.4f}" for v in lrho))
PY
rm -rf "$tmp"
