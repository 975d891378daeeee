# expect: 5:5: BEHAVIORS: expected a list of behaviours (each starting with '- name: <name>'), got a mapping
# BEHAVIORS is a mapping.
WORLD:
  BEHAVIORS:
    name: unicycle
    states: [x]
    DYNAMIC_MAP: {x: '1'}
  AGENTS:
  - agent: Agent1
    BEHAVIOR: unicycle
    INITIAL: {x: 0, y: 0, theta: 0}
