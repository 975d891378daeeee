# expect: 13:5: behaviour 'unicycle' has a DYNAMIC_MAP inside it (at 8:5) and another here in the world's DYNAMIC_MAP
# A DYNAMIC_MAP inside the behaviour and another in the world's list.
WORLD:
  BEHAVIORS:
  - name: unicycle
    states: [x, y, theta]
    control_commands: [v, w]
    DYNAMIC_MAP:
      x: 'v*cos(theta)'
      y: 'v*sin(theta)'
      theta: 'w'
  DYNAMIC_MAP:
  - x: '1'
    y: '1'
    theta: '1'
  AGENTS:
  - agent: Agent1
    BEHAVIOR: unicycle
    INITIAL: {x: 0, y: 0, theta: 0}
