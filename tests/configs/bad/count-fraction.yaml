# expect: 15:12: COUNT: expected a whole number from 1 to 10000000, got 'N/2' = 2.5
# COUNT must be whole.
WORLD:
  N: 5
  BEHAVIORS:
  - name: unicycle
    states: [x, y, theta]
    control_commands: [v, w]
    DYNAMIC_MAP:
      x: 'v*cos(theta)'
      y: 'v*sin(theta)'
      theta: 'w'
  AGENTS:
  - agent: robot
    COUNT: N/2
    BEHAVIOR: unicycle
    INITIAL: {x: 0, y: 0, theta: 0}
