#!/usr/bin/env bash
# Message throughput through the server in process mode (issue 4, section 7): 30 beacon agents
# in 30 ascari-agent processes, each broadcasting every step (period = TIME_STEP), all within
# range of each other, through COMMUNICATION [range].
#   p   30 beacons in 30 processes, a broadcast each every step (29 deliveries each)
#   s   the same 30 processes with the beacons silent (first broadcast after the end of the
#       run): the lockstep exchange alone, for comparison
#   t   the world of p with every control law in the server (--process-agents none,
#       --threads 1): the same messages without processes
# The config: 30 unicycles on a ring of radius 5 m with COMMUNICATION_AREA circle(20), driving
# circles of 1 m radius (v 1, w 1: every pair stays within 14 m), TIME_STEP 0.001. Each case runs for a fixed simulated duration
# (a few seconds of wall time); messages_sent, messages_delivered, steps and wall_time come
# from the server's --stats (wall_time covers the stepping only, not the connection phase).
# Prints one line per case and run, then the medians with min-max over the runs.
# Usage: bench/bench_messages_processes.sh [BUILD_DIR, default build] [RUNS, default 3]   (needs jq)
# Environment: BENCH_SCALE multiplies every simulated duration (default 1); BENCH_WAIT_IDLE=1
# waits before each run until the CPUs were at least 90% idle over 3 s (at most 5 minutes).
set -euo pipefail

build=${1:-build}
runs=${2:-3}
scale=${BENCH_SCALE:-1}
bin=$build/bin
bench=bench_messages_processes.sh
# shellcheck source=bench/process_bench.sh
source "$(dirname "$0")/process_bench.sh"

# world OFFSET: 30 beacons broadcasting every step from OFFSET (s) on; agents b_0 ... b_29,
# every control law in an agent process unless --process-agents says otherwise.
world() {
  cat <<EOF
WORLD:
  TIME_STEP: 0.001
  SEED: 1
  PROCESS: process
  N: 30
  BEHAVIORS:
  - name: unicycle
    states: [x, y, theta]
    control_commands: [v, w]
    DYNAMIC_MAP: {x: 'v*cos(theta)', y: 'v*sin(theta)', theta: 'w'}
  AGENTS:
  - agent: b
    COUNT: N
    BEHAVIOR: unicycle
    CONTROLLER: beacon
    COMMUNICATION_AREA: circle(20)
    INITIAL: {x: '5*cos(2*pi*i/N)', y: '5*sin(2*pi*i/N)', theta: 'rand(-pi, pi)'}
    period: 0.001
    offset: $1
    v: 1
    w: 1
  COMMUNICATION:
  - plugin: range
EOF
}
world 0 >"$tmp/p.yaml"
world 1000000 >"$tmp/s.yaml"
cp "$tmp/p.yaml" "$tmp/t.yaml"

# run_case NAME PROCESSES DURATION: runs a case, sets steps, wall, sent, delivered from its stats.
run_case() {
  local name=$1 processes=$2 duration=$3
  if [[ $processes == 0 ]]; then
    "$bin/ascari-server" "$tmp/$name.yaml" --process-agents none --threads 1 --quiet --stats "$tmp/$name.json" \
      --duration "$duration" 2>"$tmp/$name.log" ||
      { echo "$bench: $name: the server failed" >&2; cat "$tmp/$name.log" >&2; exit 1; }
  else
    local groups=() i
    for ((i = 0; i < processes; ++i)); do groups+=("b_$i"); done
    run_processes "$name" "$duration" "${groups[@]}"
  fi
  read -r steps wall sent delivered < <(jq -r '"\(.steps) \(.wall_time) \(.messages_sent) \(.messages_delivered)"' "$tmp/$name.json")
}

cases=(
  # name processes duration  description
  "p     30        $(dur 3)  30 beacons in 30 processes, a broadcast each every step"
  "s     30        $(dur 3)  30 silent beacons in 30 processes (no messages)"
  "t     0         $(dur 30) 30 beacons in the server (1 thread), a broadcast each every step"
)

declare -A msg_rate del_rate step_rate rtf_of
for ((run = 1; run <= runs; ++run)); do
  if [[ ${BENCH_WAIT_IDLE:-0} == 1 ]]; then wait_idle; fi
  for entry in "${cases[@]}"; do
    read -r name processes duration description <<<"$entry"
    run_case "$name" "$processes" "$duration"
    read -r mrate drate srate rtf < <(awk -v n="$steps" -v w="$wall" -v m="$sent" -v d="$delivered" \
      'BEGIN { printf "%.0f %.0f %.0f %.2f\n", m / w, d / w, n / w, n * 0.001 / w }')
    msg_rate[$name]+="$mrate "
    del_rate[$name]+="$drate "
    step_rate[$name]+="$srate "
    rtf_of[$name]+="$rtf "
    printf 'run %d: %s %s: %s messages/s, %s deliveries/s, %s steps/s, %sx real time (%s sent, %s delivered, %s steps in %s s)\n' \
      "$run" "$name" "$description" "$mrate" "$drate" "$srate" "$rtf" "$sent" "$delivered" "$steps" "$wall"
  done
done

# median and range of a list of numbers: "median (min-max)"
stat() { tr ' ' '\n' <<<"$*" | grep . | sort -g | awk 'function f(x) { return x >= 1000 ? sprintf("%.0f", x) : sprintf("%g", x) }
  { v[NR] = $1 } END { m = NR % 2 ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2; printf "%s (%s-%s)", f(m), f(v[1]), f(v[NR]) }'; }

echo
echo "medians over $runs run(s), (min-max):"
for entry in "${cases[@]}"; do
  read -r name processes duration description <<<"$entry"
  printf '%s %s: %s messages/s, %s deliveries/s, %s steps/s, %sx real time\n' "$name" "$description" \
    "$(stat "${msg_rate[$name]}")" "$(stat "${del_rate[$name]}")" "$(stat "${step_rate[$name]}")" "$(stat "${rtf_of[$name]}")"
done
