#!/usr/bin/env bash
# Runs every test tier (GoogleTest via ctest, node:test on the wasm module, node:test +
# Playwright in Chromium), each to its end even when an earlier one failed, then prints one
# closing line counting the tests of all tiers. Exits non-zero when any test failed.
set -uo pipefail
cd "$(dirname "$0")/.."
logs=build/test-logs
mkdir -p "$logs"
failed_tiers=()

run_tier() {  # name, command...
  local name=$1; shift
  echo "=== $name: $*"
  "$@" 2>&1 | tee "$logs/$name.log"
  local rc=${PIPESTATUS[0]}
  [ "$rc" -eq 0 ] || failed_tiers+=("$name")
}

run_tier unit ctest --test-dir build/native --output-on-failure -j "$(nproc)"
run_tier wasm node --test tests/wasm/
# The npm package packed, installed offline into an empty folder, its README's examples run there.
run_tier package node --test tests/package/
# One browser test file at a time: node would run nproc-1 at once, each with its own real-time
# Chromium, and on a larger machine they would starve each other's audio threads.
run_tier browser node --test --test-concurrency=1 tests/browser/

# Counts: ctest's "N% tests passed, F tests failed out of T"; node's "# pass/# fail/# skipped".
passed=0 failed=0 skipped=0
if line=$(grep -E 'tests passed, [0-9]+ tests failed out of [0-9]+' "$logs/unit.log" | tail -1); then
  total=$(sed -E 's/.*out of ([0-9]+).*/\1/' <<<"$line")
  f=$(sed -E 's/.*passed, ([0-9]+) tests failed.*/\1/' <<<"$line")
  s=$(grep -cE '\*\*\*Skipped' "$logs/unit.log" || true)
  passed=$((passed + total - f - s)); failed=$((failed + f)); skipped=$((skipped + s))
fi
for tier in wasm package browser; do
  p=$(grep -E '^# pass [0-9]+' "$logs/$tier.log" | tail -1 | awk '{print $3}')
  f=$(grep -E '^# fail [0-9]+' "$logs/$tier.log" | tail -1 | awk '{print $3}')
  s=$(grep -E '^# skipped [0-9]+' "$logs/$tier.log" | tail -1 | awk '{print $3}')
  passed=$((passed + ${p:-0})); failed=$((failed + ${f:-0})); skipped=$((skipped + ${s:-0}))
done

echo
if [ "${#failed_tiers[@]}" -gt 0 ]; then
  echo "failed tiers: ${failed_tiers[*]}"
  [ "$failed" -gt 0 ] || failed=1  # a tier that crashed before counting still fails the run
  echo "total: $passed passed, $failed failed, $skipped skipped"
  exit 1
fi
echo "total: $passed passed, $failed failed, $skipped skipped"
