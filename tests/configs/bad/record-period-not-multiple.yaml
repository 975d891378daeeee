# expect: 5:18: RECORD_PERIOD: expected a whole multiple of TIME_STEP (0.01 s), got 0.025 s (2.5 time steps)
# 0.025 s is 2.5 time steps.
WORLD:
  TIME_STEP: 0.01
  RECORD_PERIOD: 0.025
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
