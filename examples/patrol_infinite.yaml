# Infinite-horizon patrol (horizon: null): each agent visits both ends of the corridor again and again.
# The plan is a lasso (prefix + loop): strategy auto plans a prefix by best response, then a loop back to the
# prefix's end (mitlplan solve prints which); the centralized product with a Buechi breakpoint is the complete fallback.
name: patrol_infinite
description: Two coupled agents patrolling a 4 x 1 corridor forever.
workspace: [[0, 4], [0, 1]]
regions:
  - {name: west, box: [[0, 1], [0, 1]], services: [west]}
  - {name: east, box: [[3, 4], [0, 1]], services: [east]}
agents:
  - {name: p1, start: [1.5, 0.5], services: [west, east], formula: "G F west & G F east"}
  - {name: p2, start: [2.5, 0.5], services: [east], formula: "G F[0,2] east"}
edges: [[p1, p2]]
v_max: 10
abstraction:
  lam: 0.6
  cell_size: 1
  dt: 0.2
horizon: null
