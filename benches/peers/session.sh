#!/bin/bash
# The CPU-engine session of BENCHMARKS.md: frfsweep and the peers, interleaved, on one machine.
# Run by hand from the repository root after `cargo build --release` (not in CI; needs
# numba and numpy). Each frfsweep row is a whole process; the peers print their kernel time.
set -u
F=./target/release/frfsweep
export XDG_RUNTIME_DIR=${XDG_RUNTIME_DIR:-$(mktemp -d)}
out=$(mktemp -d)
run() { rm -rf "$out/o"; echo "== frfsweep run $*"; /usr/bin/time -f "%e s wall, %M KB RSS" $F run "$@" --out "$out/o" --quiet 2>&1 | tail -2; }
for _ in 1 2 3; do
  run sweeps/bench-bilinear-map.toml --engine cpu
  (cd benches/peers && python3 numba_tuned.py 2 1)
done
(cd benches/peers && python3 numba_tuned.py 1 3)
for _ in 1 2 3; do run sweeps/bench-nonlinear-map.toml --engine cpu; done
(cd benches/peers && python3 numba_nonlinear.py 2 3)
run sweeps/bench-bilinear-map.toml --engine cpu-reference
run sweeps/bench-bilinear-map.toml --engine gpu
(cd benches/peers && python3 numba_plain.py 2 1)
(cd benches/peers && python3 numpy_vectorised.py 20)
for e in cpu cpu-reference; do
  run sweeps/amplitude-frequency-map.toml --engine $e
  run sweeps/paper-nonlinear.toml --engine $e
  run sweeps/chirp-amplitude-map.toml --engine $e
done
rm -rf "$out"
