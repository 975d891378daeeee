# Ten static beacons in a line, every one hearing all the others, through a drop stage: the
# reference for docs/experiments.md (sweep COMMUNICATION.1.probability).
WORLD:
  TIME_STEP: 0.01
  DURATION: 2
  BEHAVIORS:
  - name: beacon_bot
    states: [x, y, theta]
    control_commands: [v, w]
    DYNAMIC_MAP: {x: 'v*cos(theta)', y: 'v*sin(theta)', theta: 'w'}
  AGENTS:
  - agent: b
    COUNT: 10
    BEHAVIOR: beacon_bot
    CONTROLLER: beacon
    INITIAL: {x: 'i', y: 0, theta: 0}
  COMMUNICATION:
  - plugin: ideal
  - plugin: drop
    probability: 0.1
