# expect: 1:1: expected a WORLD with BEHAVIORS and AGENTS, got nothing
# Nothing but this comment.
