# The viewer's showcase (docs/viewer-and-gui.md): twelve beacons circle in a 60 m square and
# broadcast their pose twice a second; a range stage lets only agents within 12 m hear each
# other, and a drop stage loses a third of what is in range. Two patrol robots drive round
# their routes and draw them for the viewers.
#   ascari-server viewer/examples/showcase.yaml --rtf 1     then     ascari-viewer
WORLD:
  TIME_STEP: 0.01
  SEED: 7
  DURATION: 120
  BOUNDS: [-30, -30, 30, 30]   # read by the viewers: the world's edges
  N: 12

  BEHAVIORS:
  - name: beacon
    states: [x, y, theta]
    control_commands: [v, w]
    DYNAMIC_MAP: {x: 'v*cos(theta)', y: 'v*sin(theta)', theta: 'w'}
  - name: patrol
    states: [x, y, theta]
    control_commands: [v, w]
    DYNAMIC_MAP: {x: 'v*cos(theta)', y: 'v*sin(theta)', theta: 'w'}

  AGENTS:
  - agent: beacon
    COUNT: N
    BEHAVIOR: beacon
    CONTROLLER: beacon
    COMMUNICATION_AREA: circle(12)
    INITIAL: {x: 'rand(-18, 18)', y: 'rand(-18, 18)', theta: 'rand(-pi, pi)'}
    period: 0.5
    offset: 'i*0.04'
    v: 1.2
    w: 'rand(0.12, 0.25)'
  - agent: patrol
    COUNT: 2
    BEHAVIOR: patrol
    CONTROLLER: patrol
    COMMUNICATION_AREA: circle(12)
    INITIAL: {x: '-22 + 44*i', y: -22, theta: 'pi/2'}
    route: [['-22 + 44*i', -22], ['-22 + 44*i', 22], ['-8 + 16*i', 22], ['-8 + 16*i', -22]]
    v: 1.5
    colour: ['60 + 160*i', 90, '200 - 160*i']

  COMMUNICATION:
  - plugin: range
  - plugin: drop
    probability: 0.33
