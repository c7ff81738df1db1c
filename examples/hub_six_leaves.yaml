# A hub coupled to six leaves, all bound for the band at the top (docs/tutorial.md, section 8).
# The hub has 6 neighbours and dt = 0.2, so N_i dt = 1.2 > 1: the paper's Euler-step transitions overshoot, and
# its transition law needs 1.63 v_max for the hub. With transitions: flow the law itself needs 0.93 v_max.
name: hub_six_leaves
description: A star of seven agents (hub and six leaves) moving up together, with flow transitions.
workspace: [[0, 15], [0, 15]]
regions:
  - {name: up, box: [[0, 15], [11, 15]], services: [up]}
agents:
  - {name: hub, start: [7.5, 7.5], services: [up], formula: "F[0.4,1.6] up"}
  - {name: leaf0, start: [7.5, 9.5], services: [up], formula: "F[0.4,1.6] up"}
  - {name: leaf1, start: [9.5, 7.5], services: [up], formula: "F[0.4,1.6] up"}
  - {name: leaf2, start: [7.5, 5.5], services: [up], formula: "F[0.4,1.6] up"}
  - {name: leaf3, start: [5.5, 7.5], services: [up], formula: "F[0.4,1.6] up"}
  - {name: leaf4, start: [9.5, 9.5], services: [up], formula: "F[0.4,1.6] up"}
  - {name: leaf5, start: [5.5, 5.5], services: [up], formula: "F[0.4,1.6] up"}
edges: [[hub, leaf0], [hub, leaf1], [hub, leaf2], [hub, leaf3], [hub, leaf4], [hub, leaf5]]
v_max: 10
abstraction:
  lam: 0.6
  cell_size: 1
  dt: 0.2
  transitions: flow
horizon: 8
synthesis:
  strategy: auto
  timeout: 30
