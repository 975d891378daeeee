# expect: 5:5: behaviour 'unicycle' has no dynamics: expected a DYNAMIC_MAP (state: 'expression' for each state) or 'dynamics: <plugin>'
# A behaviour with neither a DYNAMIC_MAP nor a dynamics plugin.
WORLD:
  BEHAVIORS:
  - name: unicycle
    states: [x, y, theta]
    control_commands: [v, w]
  AGENTS:
  - agent: Agent1
    BEHAVIOR: unicycle
    INITIAL: {x: 0, y: 0, theta: 0}
