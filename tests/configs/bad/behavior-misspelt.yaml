# expect: 13:5: agent 'Agent1': missing BEHAVIOR (one of: unicycle); did you mean 'BEHAVIOR' for 'BEHAVOIR' at 14:5?
# BEHAVIOR misspelt: a warning would say so, and the error names it.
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
    BEHAVOIR: unicycle
    INITIAL: {x: 0, y: 0, theta: 0}
