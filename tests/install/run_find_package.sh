#!/usr/bin/env bash
# The C++ embedding path end to end: install this build's core to a scratch prefix
# (--component avhmm), configure and build examples/ against it with find_package(avhmm),
# and run wav_to_faps on a synthetic 2 s WAV. Checks: one line per video frame, as many as
# `avhmm invert` writes for the same file; the FAP columns the shipped model drives; finite
# values, and a jaw that moves with the syllable-rate loudness. And the public line: the
# installed headers are the umbrella avhmm/avhmm.h and what it includes (no SIMD kernel, no
# detail/, no header that needs nlohmann/json), each compiles on its own from the prefix,
# the exported target carries no JSON parser or JSON_NOEXCEPTION, and an embedder that uses
# nlohmann/json with exceptions (no -DJSON_NOEXCEPTION) compiles, links and runs.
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
step "check the installed headers"
python3 - "$work/prefix/include" <<'PY'
import os, re, sys
root = sys.argv[1]
installed = sorted(os.path.relpath(os.path.join(d, f), root) for d, _, fs in os.walk(root) for f in fs)
def fail(message):
    sys.exit("find_package test: " + message)
bad = [h for h in installed if not h.startswith("avhmm/") or not h.endswith(".h")]
if bad: fail(f"installed files that are not avhmm/*.h: {bad}")
for h in installed:
    if "/detail/" in h or "kernel" in os.path.basename(h): fail(f"{h} is an internal (a SIMD kernel or detail/) and must not be installed")
    if re.search(r"#\s*include\s*[<\"]nlohmann/", open(os.path.join(root, h)).read()):
        fail(f"{h} includes nlohmann/json, which stays inside the library: it must not be installed")
# The umbrella's closure, read from the installed files: every include must be installed,
# and every installed header must be reached from the umbrella.
reached, todo = set(), ["avhmm/avhmm.h"]
while todo:
    h = todo.pop()
    if h in reached: continue
    if h not in installed: fail(f"{h} is included by an installed header but not installed")
    reached.add(h)
    todo += re.findall(r'#\s*include\s*"(avhmm/[^"]+)"', open(os.path.join(root, h)).read())
extra = sorted(set(installed) - reached)
if extra: fail(f"installed but not included from avhmm/avhmm.h: {extra}")
print(f"find_package test: {len(installed)} public headers, the umbrella's closure, none internal")
PY
if grep -rl "JSON_NOEXCEPTION\|nlohmann\|avhmm_json" "$work/prefix/lib"*/cmake/avhmm/; then
  echo "the exported targets must not carry the JSON parser or JSON_NOEXCEPTION" >&2; exit 1
fi
step "compile every installed header alone, and an embedder that uses nlohmann/json with exceptions"
mkdir -p "$work/headers"
(cd "$work/prefix/include" && find avhmm -name '*.h' | sort) | while read -r h; do
  echo "#include \"$h\"" > "$work/headers/$(echo "$h" | tr / _).cc"
done
cat > "$work/headers/embedder_json.cc" <<'CC'
// An embedder with its own nlohmann/json, exceptions on: a parse error is thrown and caught
// here while the core reports its own by value.
#include <cstdio>
#include <nlohmann/json.hpp>
#include "avhmm/avhmm.h"
int main() {
  const auto model = avhmm::load_model("{", "");
  if (model.ok()) return std::puts("load_model accepted \"{\""), 1;
  try {
    (void)nlohmann::json::parse("{");
  } catch (const nlohmann::json::parse_error&) {
    return std::printf("find_package test: embedder caught its json parse_error; the core said: %s\n", model.message().c_str()) < 0;
  }
  return std::puts("nlohmann::json::parse(\"{\") did not throw"), 1;
}
CC
cat > "$work/headers/CMakeLists.txt" <<'CM'
cmake_minimum_required(VERSION 3.20)
project(avhmm_headers LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
find_package(avhmm REQUIRED)
file(GLOB headers ${CMAKE_CURRENT_SOURCE_DIR}/avhmm_*.cc)
add_library(each_header OBJECT ${headers})
target_link_libraries(each_header PRIVATE avhmm::core)
add_executable(embedder_json embedder_json.cc)
target_link_libraries(embedder_json PRIVATE avhmm::core)
CM
cmake -S "$work/headers" -B "$work/headers/build" -DCMAKE_PREFIX_PATH="$work/prefix" -DCMAKE_BUILD_TYPE=Release \
  > "$work/headers.log" 2>&1 || { cat "$work/headers.log" >&2; exit 1; }
if grep -q "JSON_NOEXCEPTION" "$work/headers/build/compile_commands.json"; then
  echo "an embedder must not inherit JSON_NOEXCEPTION" >&2; exit 1
fi
cmake --build "$work/headers/build" >> "$work/headers.log" 2>&1 || { cat "$work/headers.log" >&2; exit 1; }
"$work/headers/build/embedder_json"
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
