# shellcheck shell=bash
# Sourced, from the repository root, by the studies that run pavedem once or more per specimen seed, two runs at a
# time on one thread each (studies/inertia_cost.sh, studies/replicate_specimens.sh). Sources two_at_a_time.sh too.
#   specimen_runs OUT DEFAULT_SEED... -- [SEED...]   makes the run folder OUT and sets `out` to it, `seeds` to the
#                                                    SEEDs after -- (the study's own arguments) or, where there are
#                                                    none, to the DEFAULT_SEEDs, and `jobs` to an empty list for the
#                                                    study to fill
#   pavedem_run DIR ARG...                           ./build/pavedem run ARG... --out DIR --threads 1, its output in
#                                                    DIR.log; a run that stops says so on standard error and the study
#                                                    goes on
source studies/lib/two_at_a_time.sh

specimen_runs() {
  out=$1
  shift
  local defaults=()
  while (($#)) && [ "$1" != -- ]; do
    defaults+=("$1")
    shift
  done
  (($#)) && shift
  mkdir -p "$out"
  seeds=("$@")
  ((${#seeds[@]})) || seeds=("${defaults[@]}")
  jobs=()
}

pavedem_run() {
  local d=$1
  shift
  ./build/pavedem run "$@" --out "$d" --threads 1 >"$d.log" 2>&1 || echo "$d stopped: see $d.log" >&2
}
