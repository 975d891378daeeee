# expect: 16:32: COMMUNICATION_AREA: expected circle(R) with R a number or an expression, got 'circle(range)': unknown name 'range' (defined here: i)
# The radius is an unknown name.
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
  - agent: Agent1
    BEHAVIOR: unicycle
    INITIAL: {x: 0, y: 0, theta: 0}
    COMMUNICATION_AREA: circle(range)
