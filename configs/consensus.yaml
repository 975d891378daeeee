# Average consensus over a lossy, range-limited channel: 20 agents on a 5 x 4 grid, 1 m apart,
# each hearing its grid neighbours (circle(1.2)), 20 % of the pairs lost. Their values start
# at 0, 1, ..., 19 and agree near the average 9.5. docs/examples/consensus.md
#   ascari-server configs/consensus.yaml --duration 30 --record consensus.csv --stats consensus.json
WORLD:
  TIME_STEP: 0.01
  CONTROL_PERIOD: 0.1
  SEED: 1
  DURATION: 30
  BEHAVIORS:
  - name: node
    states: [x, y, theta]
    control_commands: [v, w, consensus_value]
    DYNAMIC_MAP: {x: 'v*cos(theta)', y: 'v*sin(theta)', theta: 'w'}
  AGENTS:
  - agent: n
    COUNT: 20
    BEHAVIOR: node
    CONTROLLER: consensus
    COMMUNICATION_AREA: circle(1.2)
    INITIAL: {x: 'fmod(i, 5)', y: 'floor(i / 5)', theta: 0}
    value: 'i'
    epsilon: 0.2
  COMMUNICATION:
  - plugin: range
  - plugin: drop
    probability: 0.2
