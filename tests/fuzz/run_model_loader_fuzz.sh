#!/usr/bin/env bash
# The model loader's fuzz run (kept for its callers): run_fuzz.sh model_loader BUILD_DIR [SECONDS] [libFuzzer args…].
exec "$(cd "$(dirname "$0")" && pwd)/run_fuzz.sh" model_loader "$@"
