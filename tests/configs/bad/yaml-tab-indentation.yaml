# expect: 5:1: invalid YAML: illegal tab when looking for indentation (indent with spaces: YAML does not allow tabs)
# A tab used for indentation.
WORLD:
  TIME_STEP: 0.001
	SEED: 1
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
