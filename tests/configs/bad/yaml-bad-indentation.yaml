# expect: 5:10: invalid YAML: illegal map value (a 'key: value' where none may start: check the indentation, and quote a value containing ': ')
# The AGENTS line is indented one space too far.
WORLD:
  TIME_STEP: 0.001
   AGENTS: []
