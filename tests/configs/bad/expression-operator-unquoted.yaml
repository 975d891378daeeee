# expect: 9:12: behaviour 'unicycle', dynamic of 'x' ('v**cos(theta)'): unexpected operator "*"
# muparser rejects the second '*' (unquoted scalar).
WORLD:
  BEHAVIORS:
  - name: unicycle
    states: [x, y, theta]
    control_commands: [v, w]
    DYNAMIC_MAP:
      x: v**cos(theta)
      y: 'v*sin(theta)'
      theta: 'w'
  AGENTS:
  - agent: Agent1
    BEHAVIOR: unicycle
    INITIAL: {x: 0, y: 0, theta: 0}
