# expect: 4:13: DURATION: expected a positive number of seconds, got -10
# DURATION must be positive.
WORLD:
  DURATION: -10
  BEHAVIORS:
  - name: unicycle
    states: [x, y, theta]
    control_commands: [v, w]
    DYNAMIC_MAP:
      x: 'v*cos(theta)'
      y: 'v*sin(theta)'
      theta: 'w'
  AGENTS:
  - agent: Agent1
    BEHAVIOR: unicycle
    INITIAL: {x: 0, y: 0, theta: 0}
