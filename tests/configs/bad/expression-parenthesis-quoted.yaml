# expect: 10:23: behaviour 'unicycle', dynamic of 'y' ('v*sin(theta))'): unexpected parenthesis ")"
# A ')' too many (single-quoted scalar).
WORLD:
  BEHAVIORS:
  - name: unicycle
    states: [x, y, theta]
    control_commands: [v, w]
    DYNAMIC_MAP:
      x: 'v*cos(theta)'
      y: 'v*sin(theta))'
      theta: 'w'
  AGENTS:
  - agent: Agent1
    BEHAVIOR: unicycle
    INITIAL: {x: 0, y: 0, theta: 0}
