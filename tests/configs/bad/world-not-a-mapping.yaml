# expect: 4:1: WORLD: expected a mapping (or nothing, with BEHAVIORS and AGENTS beside it), got a list
# WORLD holds a list.
WORLD:
- TIME_STEP: 0.001
