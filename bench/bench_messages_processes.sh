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
for exe in ascari-server ascari-agent; do
  [[ -x $bin/$exe ]] || { echo "bench_messages_processes.sh: $bin/$exe not found (build first, or pass the build dir)" >&2; exit 2; }
done

tmp=$(mktemp -d "${TMPDIR:-/tmp}/ascari-bench-messages.XXXXXX")
pids=()
cleanup() {
  for pid in "${pids[@]}"; do kill "$pid" 2>/dev/null || true; done
  rm -rf "$tmp"
}
trap cleanup EXIT
trap 'exit 130' INT TERM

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
agents=30

# run_case NAME PROCESSES DURATION: runs a case, sets steps, wall, sent, delivered from its stats.
run_case() {
  local name=$1 processes=$2 duration=$3
  local config=$tmp/$name.yaml port_file=$tmp/$name.port stats=$tmp/$name.json log=$tmp/$name.log
  rm -f "$port_file" "$stats"
  if [[ $processes == 0 ]]; then
    "$bin/ascari-server" "$config" --process-agents none --threads 1 --quiet --stats "$stats" --duration "$duration" 2>"$log" ||
      { echo "bench_messages_processes.sh: $name: the server failed" >&2; cat "$log" >&2; exit 1; }
  else
    # The server logs every connection even with --quiet: keep it for when something fails.
    "$bin/ascari-server" "$config" --port 0 --port-file "$port_file" --process-agents all --quiet \
      --stats "$stats" --duration "$duration" 2>"$log" &
    local server=$!
    pids=("$server")
    local waited=0
    until [[ -s $port_file ]]; do
      sleep 0.05
      waited=$((waited + 1))
      ((waited < 400)) || { echo "bench_messages_processes.sh: $name: the server wrote no port file" >&2; cat "$log" >&2; exit 1; }
    done
    local port i
    port=$(<"$port_file")
    for ((i = 0; i < processes; ++i)); do
      "$bin/ascari-agent" "$config" --agent "b_$i" --server "127.0.0.1:$port" --quiet 2>>"$log" &
      pids+=($!)
    done
    wait "$server" || { echo "bench_messages_processes.sh: $name: the server failed" >&2; cat "$log" >&2; exit 1; }
    for pid in "${pids[@]:1}"; do wait "$pid" || true; done
    pids=()
  fi
  read -r steps wall sent delivered < <(jq -r '"\(.steps) \(.wall_time) \(.messages_sent) \(.messages_delivered)"' "$stats")
}

# Simulated durations: a few seconds of wall time each on a 2-core machine.
dur() { awk -v d="$1" -v s="$scale" 'BEGIN { print d * s }'; }
cases=(
  # name processes duration  description
  "p     30        $(dur 3)  30 beacons in 30 processes, a broadcast each every step"
  "s     30        $(dur 3)  30 silent beacons in 30 processes (no messages)"
  "t     0         $(dur 30) 30 beacons in the server (1 thread), a broadcast each every step"
)

# Until the machine was >= 90% idle over 3 s, or 5 minutes have passed.
wait_idle() {
  local n _ a b c d e f g h t1 i1
  for ((n = 0; n < 100; ++n)); do
    read -r _ a b c d e f g h _ </proc/stat
    t1=$((a + b + c + d + e + f + g + h)) i1=$d
    sleep 3
    read -r _ a b c d e f g h _ </proc/stat
    (((d - i1) * 100 >= 90 * (a + b + c + d + e + f + g + h - t1))) && return 0
  done
  echo "bench_messages_processes.sh: the machine stayed busy; measuring anyway" >&2
}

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
