# expect: 4:15: INTEGRATOR: unknown integrator 'rk5' (expected euler or rk4); did you mean 'rk4'?
# rk5 is not an integrator.
WORLD:
  INTEGRATOR: rk5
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
