# expect: 1:1: expected a WORLD with BEHAVIORS and AGENTS, got 'just some text'
# A scalar where the world should be.
just some text
