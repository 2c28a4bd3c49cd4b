#!/usr/bin/env bash
# Embree 3 against Velum on the same PRT occlusion rays: a dev-only comparison (the PRT issue's
# speed goal is "Embree's best path in pure Rust"); Embree is never a dependency of Velum.
#   benches/embree/run.sh [SCENE.toml] [threads] [repeats]
# Needs Debian's libembree-dev (apt-get install libembree-dev) and a C compiler. Writes the
# rays (≈ 470 MB for the tier mesh) to $TMPDIR; prints Velum's occlusion time on the rays held
# in memory, then Embree's four paths on the same rays, each with its occluded-ray count.
set -euo pipefail
cd "$(dirname "$0")/../.."
scene="${1:-presets/scenes/tiers.toml}"
threads="${2:-2}"
repeats="${3:-3}"
tmp="${TMPDIR:-/tmp}"
cc -O3 -march=native -Wall -o "$tmp/velum-embree-occlusion" benches/embree/occlusion.c \
  -lembree3 -lpthread -lm
cargo build --profile bench --example prt_rays
RAYON_NUM_THREADS="$threads" target/release/examples/prt_rays "$scene" "$tmp/velum-prt-rays.bin"
"$tmp/velum-embree-occlusion" "$tmp/velum-prt-rays.bin" "$threads" "$repeats"
rm -f "$tmp/velum-prt-rays.bin"
