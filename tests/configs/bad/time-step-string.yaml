# expect: 4:14: TIME_STEP: expected a number or an expression, got 'fast': unknown name 'fast' (no variables are defined here)
# TIME_STEP is a number of seconds.
WORLD:
  TIME_STEP: fast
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
