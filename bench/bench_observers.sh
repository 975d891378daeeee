#!/usr/bin/env bash
# Observers (issue 6): does watching a run slow it down or grow the server? Each world runs at
# --rtf max (the setting most sensitive to anything the run would wait for) for a fixed
# simulated duration, in three cases, their order turned from run to run:
#   none     no viewer attached
#   frozen   three ascari-viewer processes attached, all three frozen with SIGSTOP: what the
#            server itself spends on observers, with no viewer competing for the CPU
#   viewers  three ascari-viewer processes (offscreen) attached, the third frozen with SIGSTOP:
#            two viewers drawing at up to 30 frames a second on the same 2 cores
# Viewers attach before the run starts: the server starts --paused and is resumed through the
# control channel once they all are.
# The server runs on one thread (--threads 1): a second core is left for the viewers, which
# otherwise compete with the server's worker threads for both cores of this machine.
# Worlds:
#   goal     1,000 unicycles with go_to_goal, no messages
#   beacons  300 beacons broadcasting every 0.1 s through range + drop 0.1: message events and
#            flashes for the viewers
# The real-time factor comes from the server's --stats (time paused excluded); the CPU time
# the server used (user + system, all its threads, from GNU time) says what observers cost it
# apart from the machine's other load; its resident memory (VmRSS) is sampled every 0.1 s
# while it steps: the first sample, the largest and the last. The frozen viewer's line from the server's log says how many snapshots it was
# not sent. Prints one line per case and run, then the medians with min-max over the runs and
# the ratios frozen / none and viewers / none.
# Usage: bench/bench_observers.sh [BUILD_DIR, default build] [RUNS, default 3]   (needs jq)
# Environment: BENCH_SCALE multiplies the simulated durations (default 1); BENCH_WAIT_IDLE=1
# waits before each run until the CPUs were at least 90% idle over 3 s (at most 5 minutes).
set -euo pipefail

build=${1:-build}
runs=${2:-3}
scale=${BENCH_SCALE:-1}
bin=$build/bin
for exe in ascari-viewer ascari-control; do
  [[ -x $bin/$exe ]] || { echo "bench_observers.sh: $bin/$exe not found (build first, or pass the build dir)" >&2; exit 2; }
done
[[ -x /usr/bin/time ]] || { echo "bench_observers.sh: needs GNU time (apt-get install time)" >&2; exit 2; }

bench=bench_observers.sh
# shellcheck source=bench/process_bench.sh
source "$(dirname "$0")/process_bench.sh"
export QT_QPA_PLATFORM=offscreen

cat >"$tmp/goal.yaml" <<'EOF'
WORLD:
  TIME_STEP: 0.001
  SEED: 1
  N: 1000
  R: 100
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
    COMMUNICATION_AREA: circle(10)
    INITIAL: {x: 'R*cos(2*pi*i/N)', y: 'R*sin(2*pi*i/N)', theta: 'rand(-pi, pi)'}
    goal: ['-R*cos(2*pi*i/N)', '-R*sin(2*pi*i/N)']
EOF
cat >"$tmp/beacons.yaml" <<'EOF'
WORLD:
  TIME_STEP: 0.01
  SEED: 1
  N: 300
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
    COMMUNICATION_AREA: circle(10)
    INITIAL: {x: 'rand(-90, 90)', y: 'rand(-90, 90)', theta: 'rand(-pi, pi)'}
    period: 0.1
    offset: 'i*0.0003'
    v: 1
    w: 0.2
  COMMUNICATION:
  - plugin: range
  - plugin: drop
    probability: 0.1
EOF

status_of() { "$bin/ascari-control" --server "127.0.0.1:$1" status 2>/dev/null || true; }

# run_case WORLD DURATION VIEWERS FROZEN: VIEWERS attached, the last FROZEN of them stopped;
# sets rtf, cpu (s), rss_first, rss_max, rss_last (MiB) and frozen_line.
run_case() {
  local world=$1 duration=$2 viewers=$3 frozen=$4
  local stats=$tmp/$world-$viewers.json log=$tmp/$world-$viewers.log port_file=$tmp/$world-$viewers.port times=$tmp/$world-$viewers.time
  rm -f "$stats" "$port_file"
  /usr/bin/time -f "%U %S" -o "$times" "$bin/ascari-server" "$tmp/$world.yaml" --duration "$duration" --threads 1 --paused --observer-port 0 \
    --observer-port-file "$port_file" --stats "$stats" --quiet 2>"$log" &
  local timer=$!
  pids=("$timer")
  local waited=0
  until [[ -s $port_file ]]; do
    sleep 0.05
    waited=$((waited + 1))
    ((waited < 400)) || { echo "$bench: $world: the server wrote no port file" >&2; cat "$log" >&2; exit 1; }
  done
  local port v viewer_pids=() server
  port=$(<"$port_file")
  server=$(pgrep -P "$timer")
  for ((v = 0; v < viewers; ++v)); do
    "$bin/ascari-viewer" --server "127.0.0.1:$port" 2>/dev/null &
    viewer_pids+=($!)
    pids+=($!)
  done
  waited=0
  until [[ $(status_of "$port") == *" observers=$viewers"* ]]; do
    sleep 0.1
    waited=$((waited + 1))
    ((waited < 300)) || { echo "$bench: $world: the viewers did not attach" >&2; exit 1; }
  done
  for ((v = viewers - frozen; v < viewers; ++v)); do kill -STOP "${viewer_pids[v]}"; done
  "$bin/ascari-control" --server "127.0.0.1:$port" resume >/dev/null
  local samples=() rss
  while rss=$(awk '/^VmRSS:/ { print $2 }' "/proc/$server/status" 2>/dev/null) && [[ -n $rss ]]; do
    samples+=("$rss")
    sleep 0.1
  done
  wait "$timer" || { echo "$bench: $world: the server failed" >&2; cat "$log" >&2; exit 1; }
  for pid in "${viewer_pids[@]}"; do
    kill -CONT "$pid" 2>/dev/null || true
    kill "$pid" 2>/dev/null || true
    wait "$pid" 2>/dev/null || true
  done
  pids=()
  rtf=$(jq -r '.rtf' "$stats")
  cpu=$(awk '{ printf "%.2f", $1 + $2 }' "$times")
  read -r rss_first rss_max rss_last < <(printf '%s\n' "${samples[@]}" | awk 'NR == 1 { f = $1 } { m = $1 > m ? $1 : m; l = $1 }
    END { printf "%.1f %.1f %.1f\n", f / 1024, m / 1024, l / 1024 }')
  frozen_line=$(grep -o 'did not take the last frames.*' "$log" | head -n 1 || true)
}

# median and range of a list of numbers: "median (min-max)"
stat() { tr ' ' '\n' <<<"$*" | grep . | sort -g | awk '{ v[NR] = $1 } END {
  m = NR % 2 ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2; printf "%g (%g-%g)", m, v[1], v[NR] }'; }

worlds=("goal $(dur 120)" "beacons $(dur 2500)")
# case: viewers attached, of which frozen
declare -A case_viewers=([none]=0 [frozen]=3 [viewers]=3) case_frozen=([none]=0 [frozen]=3 [viewers]=1)
orders=("none frozen viewers" "viewers none frozen" "frozen viewers none")
declare -A rtf_of cpu_of growth_of ratio_of
for ((run = 1; run <= runs; ++run)); do
  if [[ ${BENCH_WAIT_IDLE:-0} == 1 ]]; then wait_idle; fi
  for entry in "${worlds[@]}"; do
    read -r world duration <<<"$entry"
    declare -A this_rtf=()
    for name in ${orders[$(((run - 1) % 3))]}; do
      run_case "$world" "$duration" "${case_viewers[$name]}" "${case_frozen[$name]}"
      this_rtf[$name]=$rtf
      rtf_of[$world-$name]+="$rtf "
      cpu_of[$world-$name]+="$cpu "
      growth_of[$world-$name]+="$(awk -v a="$rss_first" -v b="$rss_max" 'BEGIN { printf "%.1f", b - a }') "
      printf 'run %d: %-7s %-7s %7.1fx real time, server CPU %s s; server RSS %s MiB first, %s max, %s last%s\n' "$run" "$world" \
        "$name" "$rtf" "$cpu" "$rss_first" "$rss_max" "$rss_last" "${frozen_line:+; a frozen viewer $frozen_line}"
    done
    for name in frozen viewers; do
      ratio_of[$world-$name]+="$(awk -v a="${this_rtf[$name]}" -v b="${this_rtf[none]}" 'BEGIN { printf "%.1f", 100 * a / b }') "
    done
  done
done

echo
echo "medians over $runs run(s), (min-max):"
for entry in "${worlds[@]}"; do
  read -r world duration <<<"$entry"
  echo "$world ($duration s simulated):"
  for name in none frozen viewers; do
    printf '  %-7s %sx real time; server CPU %s s; RSS growth while stepping %s MiB%s\n' "$name" "$(stat "${rtf_of[$world-$name]}")" \
      "$(stat "${cpu_of[$world-$name]}")" "$(stat "${growth_of[$world-$name]}")" \
      "$([[ $name == none ]] || echo "; $name / none $(stat "${ratio_of[$world-$name]}") %")"
  done
done
