WORLD:
  TIME_STEP: 0.01
  DURATION: 20
  SEED: 5
  COMMUNICATION:
  - plugin: range
  - plugin: build/fading.so
    range: 50
    exponent: 1
  BEHAVIORS:
  - name: unicycle
    states: [x, y, theta]
    control_commands: [v, w]
    DYNAMIC_MAP: {x: 'v*cos(theta)', y: 'v*sin(theta)', theta: 'w'}
  AGENTS:
  - agent: a
    BEHAVIOR: unicycle
    CONTROLLER: beacon
    COMMUNICATION_AREA: circle(100)
    INITIAL: {x: 0, y: 0, theta: 0}
  - agent: b
    BEHAVIOR: unicycle
    CONTROLLER: beacon
    COMMUNICATION_AREA: circle(100)
    INITIAL: {x: 25, y: 0, theta: 0}
