# expect: 10:22: behaviour 'unicycle', dynamic of 'y' ('v*sin(theta'): missing parenthesis
# A '(' never closed (double-quoted scalar).
WORLD:
  BEHAVIORS:
  - name: unicycle
    states: [x, y, theta]
    control_commands: [v, w]
    DYNAMIC_MAP:
      x: 'v*cos(theta)'
      y: "v*sin(theta"
      theta: 'w'
  AGENTS:
  - agent: Agent1
    BEHAVIOR: unicycle
    INITIAL: {x: 0, y: 0, theta: 0}
