#!/usr/bin/env bash
# Agent processes (issue 3, section 6): the paper's scenario with its control laws in
# ascari-agent processes, against the raw lockstep ceiling measured in the same run.
#   raw     bench_lockstep_raw, K=30 (plain sockets, no simulator), right before the cases
#   a       30 unicycles with go_to_goal, 30 processes, TIME_STEP 0.001, control every step
#   b       the same with CONTROL_PERIOD 0.01 (10x the time step)
#   m300    300 agents in 10 processes (30 per process, --agent a,b,c...), control every step
#   m10     10 agents in 10 processes, control every step (the comparison for m300)
# Each case runs for a fixed simulated duration (a few seconds of wall time); steps and
# wall_time come from the server's --stats (wall_time covers the stepping only, not the
# connection phase). Prints one line per case and run, then the medians with min-max over
# the runs, the ratio a / raw and the real-time factor of b.
# Usage: bench/bench_processes.sh [BUILD_DIR, default build] [RUNS, default 3]   (needs jq)
# Environment: BENCH_SCALE multiplies every simulated duration (default 1); BENCH_WAIT_IDLE=1
# waits before each run until the CPUs were at least 90% idle over 3 s (at most 5 minutes),
# so that a run does not start in the middle of someone else's build on a shared machine.
set -euo pipefail

build=${1:-build}
runs=${2:-3}
scale=${BENCH_SCALE:-1}
bin=$build/bin
for exe in ascari-server ascari-agent bench_lockstep_raw; do
  [[ -x $bin/$exe ]] || { echo "bench_processes.sh: $bin/$exe not found (build first, or pass the build dir)" >&2; exit 2; }
done

bench=bench_processes.sh
# shellcheck source=bench/process_bench.sh
source "$(dirname "$0")/process_bench.sh"

# world N CONTROL_PERIOD: N unicycles on a ring of radius 50 m driving to the opposite side
# with go_to_goal, every control law in an agent process; agents are robot_0 ... robot_{N-1}.
world() {
  cat <<EOF
WORLD:
  TIME_STEP: 0.001
  CONTROL_PERIOD: $2
  SEED: 1
  PROCESS: process
  R: 50
  N: $1
  BEHAVIORS:
  - name: unicycle
    states: [x, y, theta]
    control_commands: [v, w]
    DYNAMIC_MAP: {x: 'v*cos(theta)', y: 'v*sin(theta)', theta: 'w'}
  AGENTS:
  - agent: robot
    COUNT: N
    BEHAVIOR: unicycle
    CONTROLLER: go_to_goal
    INITIAL: {x: 'R*cos(2*pi*i/N)', y: 'R*sin(2*pi*i/N)', theta: 'rand(-pi, pi)'}
    goal: ['-R*cos(2*pi*i/N)', '-R*sin(2*pi*i/N)']
EOF
}
world 30 0.001 >"$tmp/a.yaml"
world 30 0.01 >"$tmp/b.yaml"
world 300 0.001 >"$tmp/m300.yaml"
world 10 0.001 >"$tmp/m10.yaml"

# run_case NAME AGENTS PER_PROCESS DURATION: runs a case, sets steps and wall from its stats.
run_case() {
  local name=$1 agents=$2 per=$3 duration=$4
  local groups=() first i names
  for ((first = 0; first < agents; first += per)); do
    names=robot_$first
    for ((i = first + 1; i < first + per && i < agents; ++i)); do names+=,robot_$i; done
    groups+=("$names")
  done
  run_processes "$name" "$duration" "${groups[@]}"
  read -r steps wall < <(jq -r '"\(.steps) \(.wall_time)"' "$tmp/$name.json")
}

cases=(
  # name  agents per-process control-every duration  description
  "a      30     1           1             $(dur 3)  30 agents in 30 processes, control every step"
  "b      30     1           10            $(dur 40) 30 agents in 30 processes, CONTROL_PERIOD 10x TIME_STEP"
  "m300   300    30          1             $(dur 8)  300 agents in 10 processes (30 per process), control every step"
  "m10    10     1           1             $(dur 10) 10 agents in 10 processes, control every step"
)

declare -A control_rate step_rate rtf_of
raw_rates=()
ratios=()
for ((run = 1; run <= runs; ++run)); do
  if [[ ${BENCH_WAIT_IDLE:-0} == 1 ]]; then wait_idle; fi
  raw_line=$("$bin/bench_lockstep_raw" 3 30)
  raw=$(sed -n 's/.*K=30: \([0-9.]*\) steps\/s.*/\1/p' <<<"$raw_line")
  raw_rates+=("$raw")
  echo "run $run: $raw_line"
  for entry in "${cases[@]}"; do
    read -r name agents per every duration description <<<"$entry"
    run_case "$name" "$agents" "$per" "$duration"
    read -r crate srate rtf < <(awk -v n="$steps" -v w="$wall" -v e="$every" \
      'BEGIN { printf "%.0f %.0f %.2f\n", n / e / w, n / w, n * 0.001 / w }')
    control_rate[$name]+="$crate "
    step_rate[$name]+="$srate "
    rtf_of[$name]+="$rtf "
    printf 'run %d: %-4s %s: %s control steps/s, %s steps/s, %sx real time (%s steps in %s s)\n' \
      "$run" "$name" "$description" "$crate" "$srate" "$rtf" "$steps" "$wall"
    if [[ $name == a ]]; then ratios+=("$(awk -v a="$crate" -v r="$raw" 'BEGIN { printf "%.1f", 100 * a / r }')"); fi
  done
done

# median and range of a list of numbers: "median (min-max)"
stat() { tr ' ' '\n' <<<"$*" | grep . | sort -g | awk '{ v[NR] = $1 } END {
  m = NR % 2 ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2; printf "%g (%g-%g)", m, v[1], v[NR] }'; }

echo
echo "medians over $runs run(s), (min-max):"
echo "raw lockstep K=30: $(stat "${raw_rates[@]}") steps/s"
for entry in "${cases[@]}"; do
  read -r name agents per every duration description <<<"$entry"
  printf '%-4s %s: %s control steps/s, %s steps/s, %sx real time\n' "$name" "$description" \
    "$(stat "${control_rate[$name]}")" "$(stat "${step_rate[$name]}")" "$(stat "${rtf_of[$name]}")"
done
echo "a / raw K=30 (same run): $(stat "${ratios[@]}") % (target >= 75 %)"
echo "b real-time factor: $(stat "${rtf_of[b]}")x (target >= 12x)"
