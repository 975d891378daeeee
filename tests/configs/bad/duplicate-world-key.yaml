# expect: 17:3: duplicate key 'TIME_STEP' (first at 4:3)
# TIME_STEP in the WORLD mapping and again beside it (flat layout).
- WORLD:
  TIME_STEP: 0.001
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
  TIME_STEP: 0.01
