
- WORLD:

  BEHAVIORS:
  - name: unicycle
    states: [x,y,theta]
    control_commands: [v,w]
  DYNAMIC_MAP:
  - x: 'v*cos(theta)'
    y: 'v*sin(theta)'
    theta: 'w'

  AGENTS:
  - agent: Agent1
    COMMUNICATION_AREA: circle(50)
    INITIAL:
    - x: '3'
      y: '3'
      theta: '0'
    BEHAVIOR: unicycle
    SIMULATED: 1
  
