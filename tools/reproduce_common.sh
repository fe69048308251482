# Shell helpers shared by the parts of `make reproduce` that score GRID-trained models on the
# EMA voices (tools/reproduce_latency.sh, tools/reproduce_presets.sh); sourced, not run.
# Needs CLI and W set (the avhmm binary, the work folder tools/reproduce.sh fills).

# need_corpora SCRIPT NAME...: exits 2 naming the first of $W/NAME that is not an imported corpus.
need_corpora() {
  local script=$1; shift
  for c in "$@"; do
    [ -f "$W/$c/corpus.json" ] || { echo "$script: $W/$c is missing (tools/reproduce.sh imports it)" >&2; exit 2; }
  done
}
# field FILE KEY: a top-level value of an `avhmm eval --json` file.
field() { /usr/bin/python3 -c "import json,sys; print(json.load(open(sys.argv[1]))[sys.argv[2]])" "$@"; }
# ema FILE...: "opening_r,level_r", the means over all the utterances of the `eval --opening --json` files.
ema() {
  /usr/bin/python3 -c "
import json,sys
u=[x for f in sys.argv[1:] for x in json.load(open(f))['utterances']]
print('%.6f,%.6f' % (sum(x['opening_r'] for x in u)/len(u), sum(x['level_r'] for x in u)/len(u)))" "$@"
}
