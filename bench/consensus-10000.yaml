# 10,000 consensus agents on a 100 x 100 grid, 1 m apart, each hearing its grid neighbours
# (circle(1.2)) through [range, drop 0.2]; every agent broadcasts at each control step. For
# the cost of receiving at scale (docs/performance.md, "Messages decoded on the stack"):
#   ascari-server bench/consensus-10000.yaml --threads 1 --quiet --stats S.json   (wall_time)
WORLD:
  TIME_STEP: 0.01
  CONTROL_PERIOD: 0.1
  SEED: 1
  DURATION: 20
  BEHAVIORS:
  - name: node
    states: [x, y, theta]
    control_commands: [v, w, consensus_value]
    DYNAMIC_MAP: {x: 'v*cos(theta)', y: 'v*sin(theta)', theta: 'w'}
  AGENTS:
  - agent: n
    COUNT: 10000
    BEHAVIOR: node
    CONTROLLER: consensus
    COMMUNICATION_AREA: circle(1.2)
    INITIAL: {x: 'fmod(i, 100)', y: 'floor(i / 100)', theta: 0}
    value: 'fmod(i * 7, 13)'
    epsilon: 0.2
  COMMUNICATION:
  - plugin: range
  - plugin: drop
    probability: 0.2
