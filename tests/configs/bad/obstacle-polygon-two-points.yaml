# expect: 12:15: OBSTACLES polygon: expected at least 3 points, got 2
# A polygon needs three corners.
WORLD:
  BEHAVIORS:
  - name: unicycle
    states: [x, y, theta]
    control_commands: [v, w]
    DYNAMIC_MAP: {x: 'v*cos(theta)', y: 'v*sin(theta)', theta: 'w'}
  AGENTS:
  - {agent: a, BEHAVIOR: unicycle, INITIAL: {x: 0, y: 0, theta: 0}}
  OBSTACLES:
  - {polygon: [[0, 0], [1, 1]]}
