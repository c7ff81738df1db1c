# The paper's workspace and agents (examples/paper_acc2017.yaml) with recurrent tasks and infinite runs: a1 keeps
# visiting green and orange, a2 keeps visiting red and never enters black, a3 keeps visiting black and yellow.
# Solved by a one-step prefix and a loop planned back to its end (docs/automata.md, "Infinite horizons").
name: patrol_paper
description: Three coupled agents patrolling the paper's regions forever.
workspace: [[-10, 10], [-10, 10]]
regions:
  - {name: black,  box: [[-10, -4], [0, 10]],  services: [black]}
  - {name: orange, box: [[-10, -4], [-10, 0]], services: [orange]}
  - {name: red,    box: [[-4, 4], [0, 10]],    services: [red]}
  - {name: green,  box: [[-4, 4], [-10, 0]],   services: [green]}
  - {name: yellow, box: [[4, 10], [0, 10]],    services: [yellow]}
  - {name: blue,   box: [[4, 10], [-10, 0]],   services: [blue]}
agents:
  - {name: a1, start: [-6, 0], services: [green, orange], formula: "G F green & G F orange"}
  - {name: a2, start: [0, 6],  services: [red, black],    formula: "G F red & G !black"}
  - {name: a3, start: [6, 0],  services: [black, yellow], formula: "G F black & G F yellow"}
edges: [[a1, a2], [a2, a3]]
v_max: 10
abstraction:
  mode: practical
  lam: 0.6
  cell_size: 1
  dt: 0.2
horizon: null
synthesis:
  strategy: auto
  timeout: 60
