WORLD:
  TIME_STEP: 0.01
  DURATION: 60
  BEHAVIORS:
  - name: unicycle
    states: [x, y, theta]
    control_commands: [v, w]
    DYNAMIC_MAP: {x: 'v*cos(theta)', y: 'v*sin(theta)', theta: 'w'}
  AGENTS:
  - agent: satellite
    BEHAVIOR: unicycle
    CONTROLLER: build/orbit.so
    INITIAL: {x: 1, y: 0, theta: 0}
    center: [2, 3]
    radius: 4
