# expect: 5:19: CONTROL_PERIOD: expected a whole multiple of TIME_STEP (0.01 s), got 0.001 s (0.1 time steps)
# A control period shorter than the time step.
WORLD:
  TIME_STEP: 0.01
  CONTROL_PERIOD: 0.001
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
