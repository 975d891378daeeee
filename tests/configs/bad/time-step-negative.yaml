# expect: 4:14: TIME_STEP: expected a positive number of seconds, got -0.001
# TIME_STEP must be positive.
WORLD:
  TIME_STEP: -0.001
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
