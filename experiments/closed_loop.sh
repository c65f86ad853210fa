# Sourced by table1.sh and learning_curve.sh: one resumable `d2tsc
# evaluate` of a group of controllers, with d2tsc, window and jobs set by
# the caller.
#
#   closed_loop_evaluate DIR NAME SCENARIO "DAYS" ARGS...
#
# Runs into DIR/NAME (log DIR/NAME.log) unless DIR/NAME/evaluation.csv
# exists; returns evaluate's status, so the caller decides what a failure
# means.
closed_loop_evaluate() {
  local dir=$1 name=$2 scenario=$3 days=$4
  shift 4
  [ -f "$dir/$name/evaluation.csv" ] && return 0
  # shellcheck disable=SC2086
  $d2tsc evaluate "$@" --scenario "$scenario" --days $days $window \
    --jobs "$jobs" --out "$dir/$name" > "$dir/$name.log" 2>&1
}
