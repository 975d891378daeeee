# expect: 16:33: COMMUNICATION_AREA: expected a radius >= 0, got -5 from 'circle(-5)'
# A negative radius.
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
    COMMUNICATION_AREA: 'circle(-5)'
