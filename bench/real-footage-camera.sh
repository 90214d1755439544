#!/usr/bin/env bash
# `vipgran camera` and `vipgran density` on a real recording that ships in a registry
# package: the 20 example frames of camera gp3 in RodTracker 0.6.7 on PyPI
# (ANP-Granular/ParticleTracking, GPL-3.0; fetched with pip, not copied into this
# repository). The package gives neither the frame rate nor the scale, so both are assumed
# (500 fps, 10 px/mm); the container's side walls are what the camera finds.
#
#     bash bench/real-footage-camera.sh [OUT]   # default OUT: out/real-footage
#
# Writes OUT/camera.toml, OUT/camera-fit.png (faces and fitted drive), OUT/density.h5 and
# its figures; copies the fit figure to docs/real-footage-camera-fit.png.
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
out="${1:-$here/out/real-footage}"
python="${PYTHON:-$here/.venv/bin/python}"
[ -x "$python" ] || python=python3
vipgran="${VIPGRAN:-$here/target/release/vipgran}"
[ -x "$vipgran" ] || (cd "$here" && cargo build --release -q -p vipgran)
mkdir -p "$out"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
"$python" -m pip download -q --no-deps rodtracker==0.6.7 -d "$work"
"$python" - "$work" <<'EOF'
import glob, sys, zipfile
work = sys.argv[1]
wheel = glob.glob(f"{work}/rodtracker-0.6.7-*.whl")[0]
with zipfile.ZipFile(wheel) as z:
    z.extractall(work, [n for n in z.namelist() if "example_data/images/gp3/" in n])
EOF
frames="$work/RodTracker/resources/example_data/images/gp3"
"$vipgran" camera "$frames" --fps 500 --px-per-mm 10 -o "$out/camera.toml" --force
"$vipgran" density "$frames" --camera "$out/camera.toml" -o "$out/density.h5" --force
cp "$out/camera-fit.png" "$here/docs/real-footage-camera-fit.png"
