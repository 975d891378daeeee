# expect: 5:19: CONTROL_PERIOD: expected a whole multiple of TIME_STEP (0.001 s), got 0.0015 s (1.5 time steps)
# 0.0015 s is 1.5 time steps.
WORLD:
  TIME_STEP: 0.001
  CONTROL_PERIOD: 0.0015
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
