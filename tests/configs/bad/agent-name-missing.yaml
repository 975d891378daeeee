# expect: 13:5: agent: missing 'agent' (the agent's name)
# An agent without its name.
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
  - BEHAVIOR: unicycle
    INITIAL: {x: 0, y: 0, theta: 0}
