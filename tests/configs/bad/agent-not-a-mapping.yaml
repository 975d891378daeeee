# expect: 13:5: agent: expected a mapping with agent, BEHAVIOR and INITIAL, got 'Agent1'
# An agent given as a plain name.
WORLD:
  BEHAVIORS:
  - name: unicycle
    states: [x, y, theta]
    control_commands: [v, w]
    DYNAMIC_MAP:
      x: 'v*cos(theta)'
      y: 'v*sin(theta)'
      theta: 'w'
  AGENTS:
  - Agent1
