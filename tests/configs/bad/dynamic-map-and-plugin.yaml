# expect: 12:15: behaviour 'unicycle': expected either a DYNAMIC_MAP (at 9:7) or a dynamics plugin, not both
# Both a DYNAMIC_MAP and a dynamics plugin.
WORLD:
  BEHAVIORS:
  - name: unicycle
    states: [x, y, theta]
    control_commands: [v, w]
    DYNAMIC_MAP:
      x: 'v*cos(theta)'
      y: 'v*sin(theta)'
      theta: 'w'
    dynamics: unicycle
  AGENTS:
  - agent: Agent1
    BEHAVIOR: unicycle
    INITIAL: {x: 0, y: 0, theta: 0}
