# expect: 14:12: COUNT: expected a whole number from 1 to 10000000, got 0
# COUNT must be at least 1.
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
  - agent: robot
    COUNT: 0
    BEHAVIOR: unicycle
    INITIAL: {x: 0, y: 0, theta: 0}
