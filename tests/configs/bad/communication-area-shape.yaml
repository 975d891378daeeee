# expect: 16:25: COMMUNICATION_AREA: expected circle(R) with R the radius in metres, got 'square(50)'
# Only circle(R) is known.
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
    COMMUNICATION_AREA: square(50)
