# expect: 12:5: OBSTACLES: expected {polygon: [[x, y], ...]} or {wall: [[x, y], ...]}, got a mapping
# An obstacle is a polygon or a wall.
WORLD:
  BEHAVIORS:
  - name: unicycle
    states: [x, y, theta]
    control_commands: [v, w]
    DYNAMIC_MAP: {x: 'v*cos(theta)', y: 'v*sin(theta)', theta: 'w'}
  AGENTS:
  - {agent: a, BEHAVIOR: unicycle, INITIAL: {x: 0, y: 0, theta: 0}}
  OBSTACLES:
  - {circle: [[0, 0], 1]}
