# Shared by best_of.sh and two_cores.sh (sourced): options -n ROUNDS and -s STEPS, the settled bed of
# `bench/run_cases.sh dense`, a scratch folder, and rate BUILD THREADS BED X1 Y1: the particle-steps per second of
# BUILD's pavedem_bench on BED (an .xyz from tile_bed.py) in a box X1 x Y1 m. Sets ROOT, PY, ROUNDS, STEPS, SETTLED,
# WORK and leaves the remaining arguments in ARGS.
ROOT=$(git -C "$(dirname "${BASH_SOURCE[0]}")" rev-parse --show-toplevel)
PY=/usr/bin/python3
ROUNDS=3 STEPS=500
OPTIND=1
while getopts "n:s:" o; do
  case $o in n) ROUNDS=$OPTARG ;; s) STEPS=$OPTARG ;; *) exit 2 ;; esac
done
shift $((OPTIND - 1))
ARGS=("$@")
SETTLED=$(ls -t "$ROOT"/bench/work/cases/settled_*.xyz 2>/dev/null | head -1)
[ -n "$SETTLED" ] || { echo "$(basename "$0"): no settled bed: run bench/run_cases.sh dense first" >&2; exit 1; }
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT
rate() {  # build threads bed x1 y1
  "$1/bench/pavedem_bench" "$ROOT/bench/dense_bed/dense.toml" --threads "$2" --settle 1000 --steps "$STEPS" \
    --set "spheres_from_file.path=$3" --set "wall[2].point=[$4, 0, 0]" --set "wall[4].point=[0, $5, 0]" |
    "$PY" -c "import json, sys; j = json.load(sys.stdin); print(j['particles'] * j['steps'] / j['seconds'])"
}
