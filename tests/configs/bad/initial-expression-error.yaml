# expect: 17:22: INITIAL 'x' of agent 'Agent1': expected a number or an expression, got '2*RADIUS + RADIU': unknown name 'RADIU' (defined here: RADIUS, i); did you mean 'RADIUS'?
# INITIAL x uses a world variable that does not exist.
WORLD:
  RADIUS: 5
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
    INITIAL:
      x: '2*RADIUS + RADIU'
      y: 0
      theta: 0
