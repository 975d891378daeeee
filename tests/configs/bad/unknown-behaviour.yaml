# expect: 14:15: agent 'Agent1': unknown behaviour 'unicicle' (defined: unicycle); did you mean 'unicycle'?
# The behaviour's name misspelt: did you mean.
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
    BEHAVIOR: unicicle
    INITIAL: {x: 0, y: 0, theta: 0}
