# expect: 7:17: behaviour 'unicycle': state 'y' has the name of the world variable at 4:6; rename one of them
# A state with the name of a world variable.
WORLD:
  y: 3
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
