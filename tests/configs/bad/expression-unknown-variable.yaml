# expect: 9:17: behaviour 'unicycle', dynamic of 'x' ('v*cos(thetta)'): unknown name 'thetta' (the dynamics may use the states x, y, theta, the control commands v, w and the time t); did you mean 'theta'?
# thetta is not a name the dynamics know.
WORLD:
  BEHAVIORS:
  - name: unicycle
    states: [x, y, theta]
    control_commands: [v, w]
    DYNAMIC_MAP:
      x: 'v*cos(thetta)'
      y: 'v*sin(theta)'
      theta: 'w'
  AGENTS:
  - agent: Agent1
    BEHAVIOR: unicycle
    INITIAL: {x: 0, y: 0, theta: 0}
