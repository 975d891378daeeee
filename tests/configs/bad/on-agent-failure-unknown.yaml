# expect: 4:21: ON_AGENT_FAILURE: unknown policy 'frezee' (expected stop or freeze); did you mean 'freeze'?
# The failure policy is stop or freeze.
WORLD:
  ON_AGENT_FAILURE: frezee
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
