#!/usr/bin/env bash
# The C++ embedding path end to end: install this build's core to a scratch prefix
# (--component avhmm), configure and build examples/ against it with find_package(avhmm),
# and run wav_to_faps on a synthetic 2 s WAV. Checks: one line per video frame, as many as
# `avhmm invert` writes for the same file; the FAP columns the shipped model drives; finite
# values, and a jaw that moves with the syllable-rate loudness.
# Usage: run_find_package.sh BUILD_DIR SOURCE_DIR CLI
set -euo pipefail
build=$1 source=$2 cli=$3
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
step() { echo "find_package test: $*"; }
step "install to $work/prefix"
cmake --install "$build" --prefix "$work/prefix" --component avhmm > "$work/install.log"
test -f "$work/prefix/include/avhmm/avhmm.h"
test -f "$work/prefix/lib/cmake/avhmm/avhmmConfig.cmake" || test -f "$work/prefix/lib64/cmake/avhmm/avhmmConfig.cmake"
if find "$work/prefix/include" -path '*/avhmm/io/*' | grep -q .; then
  echo "the tools' headers (avhmm/io) must not be installed" >&2; exit 1
fi
step "configure and build examples/"
cmake -S "$source/examples" -B "$work/build" -DCMAKE_PREFIX_PATH="$work/prefix" -DCMAKE_BUILD_TYPE=Release > "$work/configure.log" 2>&1 ||
  { cat "$work/configure.log" >&2; exit 1; }
cmake --build "$work/build" > "$work/build.log" 2>&1 || { cat "$work/build.log" >&2; exit 1; }
# A voiced buzz (120 Hz pulses through two formant resonators) whose loudness follows 4 Hz syllables.
python3 - "$work/speech.wav" <<'PY'
import math, struct, sys, wave
rate, n = 16000, 32000
y1 = y2 = z1 = z2 = 0.0
def resonator(f, bw):
    r = math.exp(-math.pi * bw / rate)
    return 2 * r * math.cos(2 * math.pi * f / rate), -r * r
a1, b1 = resonator(700, 130)
a2, b2 = resonator(1200, 150)
out = []
for i in range(n):
    x = 1.0 if i % (rate // 120) == 0 else 0.0
    y = x + a1 * y1 + b1 * y2; y2, y1 = y1, y
    z = y + a2 * z1 + b2 * z2; z2, z1 = z1, z
    env = max(0.0, math.sin(2 * math.pi * 4 * i / rate)) ** 2
    out.append(max(-32767, min(32767, int(300 * z * env))))
with wave.open(sys.argv[1], "wb") as w:
    w.setnchannels(1); w.setsampwidth(2); w.setframerate(rate)
    w.writeframes(struct.pack("<%dh" % n, *out))
PY
step "run wav_to_faps"
"$work/build/wav_to_faps" "$source/models/default.json" "$work/speech.wav" > "$work/faps.txt"
"$cli" invert "$source/models/default.json" "$work/speech.wav" -o "$work/visual.csv" > /dev/null
python3 - "$work/faps.txt" "$work/visual.csv" <<'PY'
import math, sys
lines = open(sys.argv[1]).read().split("\n")
header, rows = lines[0].split(), [l.split() for l in lines[1:] if l]
expected = sum(1 for l in open(sys.argv[2]) if l.strip()) - 1
assert header[0] == "t_s" and "open_jaw" in header, header
assert len(rows) == expected, f"{len(rows)} frames, avhmm invert wrote {expected}"
assert all(len(r) == len(header) for r in rows)
values = [[float(x) for x in r] for r in rows]
assert all(math.isfinite(x) for r in values for x in r)
jaw = [r[header.index("open_jaw")] for r in values]
assert max(jaw) - min(jaw) > 10, f"open_jaw hardly moves: {min(jaw)}..{max(jaw)}"
print(f"find_package test: {len(rows)} frames, {len(header) - 1} FAPs, open_jaw {min(jaw):.0f}..{max(jaw):.0f}")
PY
